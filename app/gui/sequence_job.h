// SequenceJob: opens a sequence (or generates the built-in demo first) on a
// worker thread, so the window stays responsive; progress and the result come
// back to the GUI thread as signals, through a GuiHandover.
#pragma once

#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <thread>

#include "app/gui/gui_handover.h"

#include "engine/session/sequence.h"

namespace saccade::app {

class SequenceJob : public QObject {
  Q_OBJECT
 public:
  explicit SequenceJob(QObject* parent = nullptr);
  ~SequenceJob() override;  // cancels and joins a running job

  // Opens `path` (a session or recording). With an empty path, generates the
  // scenario `demo` into the cache (once) and opens that. `allow_outside_paths`:
  // the user agreed to a session naming files outside its folder.
  // `read`: how to read the events (a text file's column order from the import dialog).
  void start(const QString& path, const QString& demo, bool allow_outside_paths = false,
             const io::ReadOptions& read = io::ReadOptions());
  void cancel();
  bool running() const { return running_; }

  // Where the built-in demo of `scenario` lives (reused once generated).
  static QString DemoFolder(const QString& scenario);

 signals:
  void progress(double fraction, const QString& stage);
  void loaded(std::shared_ptr<saccade::Sequence> sequence);
  void failed(const QString& message);

 private:
  GuiHandover handover_;  // before the worker: it outlives the join
  std::thread worker_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
};

}  // namespace saccade::app
