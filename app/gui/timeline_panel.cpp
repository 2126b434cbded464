#include "app/gui/timeline_panel.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QShortcut>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>

#include "app/gui/timeline_controller.h"
#include "widgets/timeline_widget.h"

namespace saccade::app {

TimelinePanel::TimelinePanel(TimelineController* c, QWidget* window, QWidget* parent)
    : QWidget(parent), c_(c), timeline_(new widgets::TimelineWidget(this)), play_(new QToolButton(this)),
      speed_(new QComboBox(this)), label_(new QLabel(this)) {
  label_->setObjectName("TimelineTime");
  play_->setText("Play");
  play_->setToolTip("Play / pause (Space)");
  for (double s : {0.001, 0.01, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0})
    speed_->addItem(s < 1 ? QString("1/%1x").arg(std::lround(1 / s)) : QString("%1x").arg(s), s);
  speed_->setCurrentIndex(5);
  speed_->setToolTip("Playback speed (+ / -)");
  // Live mode (a recording still arriving): lit while the playhead follows the
  // newest data; a click (or End, Ctrl+L) brings it back after scrubbing.
  auto* live = new QToolButton(this);
  live->setObjectName("LiveButton");
  live->setText("Back to live");
  live->setCheckable(true);
  live->setToolTip("Follow the newest data (End, Ctrl+L); scrubbing leaves Live mode");
  live->hide();
  connect(live, &QToolButton::clicked, this, [this, live] {
    c_->back_to_live();
    live->setChecked(c_->live());
  });
  connect(c_, &TimelineController::live_available_changed, live, &QWidget::setVisible);
  connect(c_, &TimelineController::live_changed, live, [live](bool on) {
    live->setChecked(on);
    live->setText(on ? "LIVE" : "Back to live");
    live->setStyleSheet(on ? "QToolButton { color: rgb(255, 96, 96); font-weight: bold; }" : "");
  });
  auto* controls = new QHBoxLayout();
  controls->setContentsMargins(6, 2, 6, 0);
  controls->addWidget(play_);
  controls->addWidget(speed_);
  controls->addWidget(live);
  controls->addSpacing(12);
  controls->addWidget(label_, 1);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  layout->addLayout(controls);
  layout->addWidget(timeline_, 1);

  connect(play_, &QToolButton::clicked, c_, &TimelineController::toggle_play);
  connect(speed_, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          [this](int i) { c_->set_speed(speed_->itemData(i).toDouble()); });
  connect(c_, &TimelineController::play_state_changed, this, [this](bool on) { play_->setText(on ? "Pause" : "Play"); });
  connect(c_, &TimelineController::time_changed, timeline_, &widgets::TimelineWidget::set_time);
  connect(c_, &TimelineController::time_origin_changed, this, [this](qint64 o) {
    timeline_->set_time_origin(o);
    update_label();
  });
  connect(c_, &TimelineController::time_changed, this, [this] { update_label(); });
  connect(c_, &TimelineController::range_changed, this, [this] { update_label(); });
  connect(c_, &TimelineController::visible_changed, timeline_, &widgets::TimelineWidget::set_visible);
  connect(c_, &TimelineController::in_out_changed, timeline_, &widgets::TimelineWidget::set_in_out);
  connect(timeline_, &widgets::TimelineWidget::seek_requested, c_, &TimelineController::seek);
  connect(timeline_, &widgets::TimelineWidget::visible_requested, c_, &TimelineController::set_visible);

  const auto key = [&](const QKeySequence& k, auto fn) {
    auto* s = new QShortcut(k, window);
    s->setContext(Qt::WindowShortcut);
    connect(s, &QShortcut::activated, this, fn);
  };
  key(Qt::Key_Space, [this] { c_->toggle_play(); });
  const auto step = [this](int dx, bool shift) {
    if (arrow_hook_ && arrow_hook_(dx, shift)) return;
    c_->step(dx * (shift ? 100000 : 10000));
  };
  key(Qt::Key_Right, [step] { step(1, false); });
  key(Qt::Key_Left, [step] { step(-1, false); });
  key(Qt::SHIFT | Qt::Key_Right, [step] { step(1, true); });
  key(Qt::SHIFT | Qt::Key_Left, [step] { step(-1, true); });
  key(Qt::Key_Home, [this] { c_->seek(c_->range().begin_us); });
  key(Qt::Key_End, [this] {
    if (c_->live_available()) c_->back_to_live();
    else c_->seek(c_->range().end_us);
  });
  key(Qt::Key_BracketLeft, [this] { c_->set_in(c_->time()); });
  key(Qt::Key_BracketRight, [this] { c_->set_out(c_->time()); });
  key(Qt::Key_Plus, [this] { speed_->setCurrentIndex(std::min(speed_->count() - 1, speed_->currentIndex() + 1)); });
  key(Qt::Key_Minus, [this] { speed_->setCurrentIndex(std::max(0, speed_->currentIndex() - 1)); });
  update_label();
}

void TimelinePanel::update_label() {
  const TimeRange r = c_->range();
  const qint64 o = c_->time_origin();
  // The time base every view uses, and the other clock beside it.
  if (!c_->absolute_time())
    label_->setText(QString("t = %1 s of %2 s  (sensor clock %3 s)")
                        .arg((c_->time() - o) * 1e-6, 0, 'f', 4)
                        .arg(r.duration_us() * 1e-6, 0, 'f', 3)
                        .arg(c_->time() * 1e-6, 0, 'f', 6));
  else
    label_->setText(QString("t = %1 s (sensor clock; recording %2 .. %3 s, %4 s in)")
                        .arg(c_->time() * 1e-6, 0, 'f', 4)
                        .arg(r.begin_us * 1e-6, 0, 'f', 4)
                        .arg(r.end_us * 1e-6, 0, 'f', 4)
                        .arg((c_->time() - r.begin_us) * 1e-6, 0, 'f', 4));
}

}  // namespace saccade::app
