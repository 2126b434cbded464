#include "widgets/pattern_window.h"

#include <QCloseEvent>
#include <QGuiApplication>
#include <QKeyEvent>
#include <QPainter>
#include <QScreen>
#include <QTimer>
#include <QWindow>
#include <algorithm>
#include <cmath>

namespace saccade::widgets {

PatternWindow::PatternWindow(QWidget* parent) : QWidget(parent, Qt::Window) {
  setWindowTitle("Saccade - calibration pattern");
  setObjectName("PatternWindow");
  setAttribute(Qt::WA_OpaquePaintEvent);
  setCursor(Qt::BlankCursor);
  timer_ = new QTimer(this);
  timer_->setTimerType(Qt::PreciseTimer);
  connect(timer_, &QTimer::timeout, this, [this] {
    if (paused_) return;
    board_shown_ = !board_shown_;
    ++switches_;
    update();
  });
}

void PatternWindow::set_pattern(const Pattern& p) {
  pattern_ = p;
  pattern_.squares_x = std::max(3, p.squares_x);
  pattern_.squares_y = std::max(3, p.squares_y);
  pattern_.square_px = std::clamp(p.square_px, 8, 400);
  pattern_.period_ms = std::max(4, p.period_ms);
  restart_timer();
  update();
}

void PatternWindow::restart_timer() { timer_->start(std::max(2, pattern_.period_ms / 2)); }

void PatternWindow::show_on(QScreen* screen, bool full_screen) {
  if (screen) {
    setGeometry(screen->geometry());
    if (windowHandle()) windowHandle()->setScreen(screen);
  }
  switches_ = 0;
  board_shown_ = true;
  if (full_screen)
    showFullScreen();
  else
    show();
  raise();
  activateWindow();
  restart_timer();
}

void PatternWindow::set_paused(bool paused) {
  paused_ = paused;
  if (paused_) board_shown_ = true;
  update();
}

double PatternWindow::square_mm() const {
  const QScreen* s = screen();
  if (!s || s->physicalDotsPerInchX() <= 1) return 0;
  return pattern_.square_px * 25.4 / s->physicalDotsPerInchX();
}

QString PatternWindow::info_text() const {
  const double mm = square_mm();
  return QString(
             "%1x%2 squares (board %3x%4 inner corners), square %5 px%6, period %7 ms, phase: %8%9")
      .arg(pattern_.squares_x)
      .arg(pattern_.squares_y)
      .arg(pattern_.squares_x - 1)
      .arg(pattern_.squares_y - 1)
      .arg(pattern_.square_px)
      .arg(mm > 0 ? QString(" = %1 mm on this screen (measure it)").arg(mm, 0, 'f', 2) : QString())
      .arg(pattern_.period_ms)
      .arg(board_shown_ ? "board" : "white")
      .arg(paused_ ? " (paused: Space resumes)"
                   : "  -  Esc closes, Space pauses, Up/Down square size");
}

QString PatternWindow::warning_text() const {
  const QScreen* s = screen();
  const double hz = s ? s->refreshRate() : 60.0;
  if (hz <= 0 || pattern_.period_ms / 2.0 >= 2000.0 / hz) return {};
  return QString(
             "The half period (%1 ms) is shorter than two refreshes of this %2 Hz monitor: use at "
             "least %3 ms.")
      .arg(pattern_.period_ms / 2.0)
      .arg(hz, 0, 'f', 0)
      .arg(static_cast<int>(std::ceil(4000.0 / hz)));
}

void PatternWindow::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::white);
  const int s = pattern_.square_px;
  const int w = pattern_.squares_x * s, h = pattern_.squares_y * s;
  const int x0 = (width() - w) / 2, y0 = (height() - h) / 2;
  if (board_shown_) {
    for (int j = 0; j < pattern_.squares_y; ++j)
      for (int i = 0; i < pattern_.squares_x; ++i)
        if ((i + j) % 2 == 0) p.fillRect(x0 + i * s, y0 + j * s, s, s, Qt::black);
  }
  // The text is drawn in both phases, away from the board (only its phase word changes).
  QFont f = font();
  f.setPointSizeF(std::max(9.0, f.pointSizeF()));
  p.setFont(f);
  p.setPen(QColor(90, 90, 90));
  const int line = p.fontMetrics().height();
  p.drawText(QRect(12, height() - 2 * line - 10, width() - 24, line), Qt::AlignLeft, info_text());
  const QString warn = warning_text();
  if (!warn.isEmpty()) {
    p.setPen(QColor(200, 40, 40));
    p.drawText(QRect(12, height() - line - 6, width() - 24, line), Qt::AlignLeft, warn);
  }
}

void PatternWindow::keyPressEvent(QKeyEvent* e) {
  Pattern p = pattern_;
  switch (e->key()) {
    case Qt::Key_Escape:
      close();
      return;
    case Qt::Key_Space:
      set_paused(!paused_);
      return;
    case Qt::Key_Up:
      p.square_px += 4;
      set_pattern(p);
      return;
    case Qt::Key_Down:
      p.square_px -= 4;
      set_pattern(p);
      return;
    default:
      QWidget::keyPressEvent(e);
  }
}

void PatternWindow::closeEvent(QCloseEvent* e) {
  timer_->stop();
  emit closed();
  QWidget::closeEvent(e);
}

}  // namespace saccade::widgets
