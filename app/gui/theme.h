// The application's look: the dark theme (resources/themes/dark.qss) on every
// widget, the wizard's pages and dialogs included. The workstation and its GUI
// tests apply the same one, so screenshots show what users see.
#pragma once

class QApplication;

namespace saccade::app {

// Returns false when the theme could not be read (the widgets keep Qt's look).
bool ApplyAppTheme(QApplication* app);

}  // namespace saccade::app
