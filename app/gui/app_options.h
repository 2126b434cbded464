// Command line of the saccade GUI (also what GUI tests and scripts/demo use):
//   saccade [SESSION|FILE] [--demo SCENARIO] [--mode inspect|calibrate|annotate|demo]
//           [--at T_US] [--screenshot PNG] [--quit] [--allow-outside-paths]
//           [--detect dbscan|mreq|fast|falanga [--classifier MODEL.json]] [--ttc METHOD]
//           [--representation polarity|count|time-surface|mreq] [--follow] [--record FILE]
//   saccade tcp://HOST:PORT [--record FILE]
#pragma once

#include <QSize>
#include <QString>
#include <QStringList>
#include <optional>

namespace saccade::app {

enum class Mode { kInspect, kCalibrate, kAnnotate, kDemo };

const char* ModeName(Mode m);
std::optional<Mode> ParseMode(const QString& name);

struct AppOptions {
  QString input;           // session or recording to open
  QString demo_scenario;   // scenario to generate and open
  Mode mode = Mode::kInspect;
  bool mode_given = false;  // --mode set: it wins over the session's saved mode
  std::optional<qint64> at_us;  // playhead to start at
  QString screenshot_path;  // grab the main window to this PNG once it is drawn
  bool quit = false;        // quit after start-up (and after the screenshot)
  bool allow_outside_paths = false;  // open sessions naming files outside their folder without asking
  QString detect;           // detection method to run at the playhead once loaded ("" = none)
  QString classifier;       // with --detect dbscan: run over the range, proposals labelled by this HOG-SVM model
  QString ttc;              // TTC method to estimate at the playhead once loaded ("" = none)
  QString representation;   // event view representation ("" = polarity)
  QString save_session;     // once loaded, save the workspace as this session file
  bool autosave = true;     // autosave the workspace's session file (off with --quit or --no-autosave)
  QSize window_size{1600, 1000};
  double wait_s = 0;        // before the screenshot / quit, after loading
  bool follow = false;      // follow FILE while it is being written (Live mode)
  QString record;           // record the live stream to this file
};

// Parses the arguments; on failure returns false and sets *error to what to print.
bool ParseAppOptions(const QStringList& arguments, AppOptions* options, QString* error, bool* help_shown);

}  // namespace saccade::app
