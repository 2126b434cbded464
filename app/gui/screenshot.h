// Saving a picture of a widget (the main window, for --screenshot and tests).
#pragma once

#include <QImage>
#include <QString>

class QWidget;

namespace saccade::app {

// Renders `widget` (including its OpenGL/VTK children) into an image.
QImage GrabWidget(QWidget* widget);
// Grabs and saves as PNG; returns false and sets *error on failure.
bool SaveScreenshot(QWidget* widget, const QString& path, QString* error);

}  // namespace saccade::app
