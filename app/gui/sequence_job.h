// SequenceJob: opens a sequence (or generates the built-in demo first) on a
// worker thread, so the window stays responsive; progress and the result come
// back to the GUI thread as signals. The worker hands them over through a queue
// under a mutex of its own, and only a payload-free queued call goes through
// Qt's event queue: the handover is then visible to ThreadSanitizer, which does
// not see the locks inside Qt.
#pragma once

#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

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
  // Runs on the GUI thread: what the worker handed over, in order.
  Q_INVOKABLE void deliver();
  void post(std::function<void()> fn);  // from the worker

  std::mutex handed_mutex_;
  std::vector<std::function<void()>> handed_;
  std::thread worker_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
};

}  // namespace saccade::app
