// Exporting the plots of a PlotPanel: the picture (PNG, or SVG as vectors) and
// the data of the visible time range (CSV, every raw sample, not the decimated
// points), as PlotJuggler users expect.
#pragma once

#include <QString>

namespace saccade::widgets {

class PlotPanel;

// One row per sample in the visible range: plot,series,unit,t_us,value
// (long format, since the series need not share their times).
QString PlotsCsv(const PlotPanel& panel);
// Writes `path` by its suffix: .png, .svg or .csv. False with *error on failure.
bool ExportPlots(PlotPanel& panel, const QString& path, QString* error);
// Asks for a file (PNG, SVG or CSV) and exports; reports failures in a message box.
void ExportPlotsDialog(PlotPanel& panel);

}  // namespace saccade::widgets
