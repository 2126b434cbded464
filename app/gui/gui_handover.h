// GuiHandover: what a worker thread hands to the GUI thread. The worker queues
// functions under a mutex of this object's own, and only a payload-free queued
// call goes through Qt's event queue; the functions then run in order on the
// thread this object lives in. The handover is visible to ThreadSanitizer,
// which does not see the locks inside Qt (a QPointer read on the worker, or a
// functor built there and run on the GUI thread, is a race to it).
//
// The owner joins its worker before this object is destroyed (a member, declared
// with the worker); functions not yet delivered then go with it unrun.
#pragma once

#include <QObject>
#include <functional>
#include <mutex>
#include <vector>

namespace saccade::app {

class GuiHandover : public QObject {
  Q_OBJECT
 public:
  explicit GuiHandover(QObject* parent = nullptr) : QObject(parent) {}
  // From any thread: run `fn` on this object's thread, after what was posted before.
  void post(std::function<void()> fn);

 private:
  Q_INVOKABLE void deliver();

  std::mutex m_;
  std::vector<std::function<void()>> handed_;
};

}  // namespace saccade::app
