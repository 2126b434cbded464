// PatternWindow: the blinking checkerboard to record a calibration with, full
// screen on a chosen monitor. The board and a white screen alternate, each for
// half the period (an event camera sees only what changes, paper 001's method).
// The corner of the screen shows what a user must enter later: the board's
// squares and inner corners, the square's side in pixels and in millimetres on
// this monitor (from its physical size), the period and the current phase.
// Keys: Esc closes, Space pauses on the board, Up / Down change the square size.
#pragma once

#include <QElapsedTimer>
#include <QWidget>

class QScreen;
class QTimer;

namespace saccade::widgets {

class PatternWindow : public QWidget {
  Q_OBJECT
 public:
  struct Pattern {
    int squares_x = 10, squares_y = 7;  // squares: the inner corners are one fewer each way
    int square_px = 80;
    int period_ms = 100;  // board for half of it, white for the other half
  };

  explicit PatternWindow(QWidget* parent = nullptr);
  void set_pattern(const Pattern& p);
  const Pattern& pattern() const { return pattern_; }
  // Shows the window on `screen` (full screen unless `full_screen` is false) and starts blinking.
  void show_on(QScreen* screen, bool full_screen = true);
  void set_paused(bool paused);
  bool paused() const { return paused_; }
  // The phase now shown: true while the board is on the screen.
  bool board_shown() const { return board_shown_; }
  // Board switches since show_on (a test checks the blinking with it).
  int switches() const { return switches_; }
  // The square's side in millimetres on the screen the window is on (0 if unknown).
  double square_mm() const;
  // The information line drawn on the screen.
  QString info_text() const;
  // A half period shorter than two refreshes of the monitor cannot be shown faithfully.
  QString warning_text() const;

 signals:
  void closed();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void restart_timer();
  Pattern pattern_;
  QTimer* timer_ = nullptr;
  bool board_shown_ = true;
  bool paused_ = false;
  int switches_ = 0;
};

}  // namespace saccade::widgets
