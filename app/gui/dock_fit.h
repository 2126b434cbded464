// Forms in narrow docks: nothing may be cut mid-word. The dock is given the
// form's minimum width (Qt clips, and does not elide, a combo box's or a
// button's text that does not fit), so labels, check boxes, buttons and combo
// boxes always show their whole text; forms keep that width small by laying
// buttons out in two columns and keeping choices short.
#pragma once

class QScrollArea;
class QWidget;

namespace saccade::app {

// Gives `scroll` (holding a form) the width at which its form shows everything:
// the form's minimum size hint, its vertical scroll bar and frame.
void FitScrollToForm(QScrollArea* scroll);

}  // namespace saccade::app
