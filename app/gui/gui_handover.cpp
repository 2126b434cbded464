#include "app/gui/gui_handover.h"

#include <QMetaObject>

namespace saccade::app {

void GuiHandover::post(std::function<void()> fn) {
  {
    std::lock_guard<std::mutex> lock(m_);
    handed_.push_back(std::move(fn));
  }
  // A call by name carries nothing built on this thread; an object destroyed
  // before it is delivered takes the call with it (QObject drops its posted events).
  QMetaObject::invokeMethod(this, "deliver", Qt::QueuedConnection);
}

void GuiHandover::deliver() {
  std::vector<std::function<void()>> handed;
  {
    std::lock_guard<std::mutex> lock(m_);
    handed.swap(handed_);
  }
  for (auto& fn : handed) fn();
}

}  // namespace saccade::app
