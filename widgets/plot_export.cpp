#include "widgets/plot_export.h"

#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QPainter>
#include <QSaveFile>
#include <QSvgGenerator>
#include <algorithm>

#include "widgets/plot_panel.h"

namespace saccade::widgets {

namespace {

// A CSV field, quoted when it holds a separator, a quote or a line break (RFC 4180).
QString Field(const QString& s) {
  if (!s.contains(',') && !s.contains('"') && !s.contains('\n')) return s;
  QString q = s;
  q.replace('"', "\"\"");
  return '"' + q + '"';
}

bool WriteText(const QString& path, const QByteArray& bytes, QString* error) {
  QSaveFile f(path);  // the old file stays whole if anything fails
  if (!f.open(QIODevice::WriteOnly) || f.write(bytes) != bytes.size() || !f.commit()) {
    *error = path + ": " + f.errorString();
    return false;
  }
  return true;
}

}  // namespace

QString PlotsCsv(const PlotPanel& panel) {
  const auto [t0, t1] = panel.visible_range();
  QString out = "plot,series,unit,t_us,value\n";
  for (int p = 0; p < panel.plot_count(); ++p)
    for (int s = 0; s < panel.series_count(p); ++s) {
      const TimeSeries& ts = panel.series(p, s);
      const QString head = Field(panel.plot_title(p)) + ',' + Field(ts.name) + ',' + Field(ts.unit) + ',';
      const auto first = std::lower_bound(ts.t_us.begin(), ts.t_us.end(), t0);
      const auto last = std::upper_bound(first, ts.t_us.end(), t1);
      for (auto it = first; it != last; ++it) {
        const size_t i = static_cast<size_t>(it - ts.t_us.begin());
        out += head + QString::number(*it) + ',' + QString::number(ts.value[i], 'g', 12) + '\n';
      }
    }
  return out;
}

bool ExportPlots(PlotPanel& panel, const QString& path, QString* error) {
  const QString suffix = QFileInfo(path).suffix().toLower();
  if (suffix == "csv") return WriteText(path, PlotsCsv(panel).toUtf8(), error);
  if (panel.plot_count() == 0) {
    *error = "there are no plots to export";
    return false;
  }
  if (suffix == "png") {
    if (panel.grab().save(path, "PNG")) return true;
    *error = path + ": cannot write the PNG";
    return false;
  }
  if (suffix == "svg") {
    QSvgGenerator svg;
    const QString tmp = path + ".part";
    svg.setFileName(tmp);
    svg.setSize(panel.size());
    svg.setViewBox(QRect(QPoint(0, 0), panel.size()));
    svg.setTitle("Saccade plots");
    QPainter painter;
    if (!painter.begin(&svg)) {
      *error = path + ": cannot write the SVG";
      return false;
    }
    panel.render(&painter);
    painter.end();
    QFile::remove(path);
    if (QFile::rename(tmp, path)) return true;
    QFile::remove(tmp);
    *error = path + ": cannot write the SVG";
    return false;
  }
  *error = path + ": choose a .png, .svg or .csv file";
  return false;
}

void ExportPlotsDialog(PlotPanel& panel) {
  QString filter;
  QString path = QFileDialog::getSaveFileName(&panel, "Export plots", "plots.png",
                                              "PNG image (*.png);;SVG drawing (*.svg);;CSV of the visible range (*.csv)",
                                              &filter);
  if (path.isEmpty()) return;
  // The filter's suffix when the name has none.
  if (QFileInfo(path).suffix().isEmpty()) path += filter.contains("svg") ? ".svg" : filter.contains("csv") ? ".csv" : ".png";
  QString error;
  if (!ExportPlots(panel, path, &error)) QMessageBox::warning(&panel, "Export plots", error);
}

}  // namespace saccade::widgets
