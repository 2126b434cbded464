#include "app/gui/dock_fit.h"

#include <QLayout>
#include <QScrollArea>
#include <QScrollBar>
#include <QStyle>
#include <algorithm>

namespace saccade::app {

void FitScrollToForm(QScrollArea* scroll) {
  QWidget* form = scroll->widget();
  if (!form) return;
  // Layouts keep their sizes until the next event loop pass: measure them afresh.
  // (layout items cache their widgets' sizes until the widget says it changed).
  for (QWidget* w : form->findChildren<QWidget*>()) w->updateGeometry();
  for (QLayout* l : form->findChildren<QLayout*>()) l->invalidate();  // nested ones too
  if (form->layout()) {
    form->layout()->invalidate();
    form->layout()->activate();
  }
  const int bar = scroll->style()->pixelMetric(QStyle::PM_ScrollBarExtent);
  const int width = form->layout() ? form->layout()->totalMinimumSize().width() : form->minimumSizeHint().width();
  scroll->setMinimumWidth(width + bar + 2 * scroll->frameWidth() + 2);
}

}  // namespace saccade::app
