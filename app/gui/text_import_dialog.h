// The import dialog of a text event file whose column order the values do not
// settle (engine/io/text_columns.h): a preview of its first lines, the meaning
// of each of the first four columns, the time unit and the sensor size, like a
// spreadsheet's or PlotJuggler's CSV import. What it returns is read options;
// the session keeps them (read_options.events) and the window remembers them
// per file.
#pragma once

#include <QDialog>
#include <QString>
#include <array>
#include <optional>

#include "engine/io/read_options.h"
#include "engine/io/text_columns.h"

class QComboBox;
class QLabel;
class QSpinBox;
class QTableWidget;

namespace saccade::app {

class TextImportDialog : public QDialog {
  Q_OBJECT
 public:
  TextImportDialog(const QString& path, const io::TextPreview& preview, const io::ReadOptions& start,
                   QWidget* parent = nullptr);

  // The options chosen: columns (the meaning of the first four fields), time
  // unit, sensor size (0 x 0: from the data), on top of the ones it started from.
  io::ReadOptions options() const;
  // "" when the choice is complete, else what is missing (each of t, x, y, p once).
  QString problem() const;

  // The column combo of field i (0..3): t, x, y, p.
  QComboBox* column(int i) const { return columns_[static_cast<size_t>(i)]; }

 private:
  void update_state();

  io::ReadOptions start_;
  std::array<QComboBox*, 4> columns_{};
  QComboBox* unit_ = nullptr;
  QSpinBox* width_ = nullptr;
  QSpinBox* height_ = nullptr;
  QLabel* problem_ = nullptr;
  QTableWidget* table_ = nullptr;
};

// The read options to open `path` with: for a text event file (.csv, .txt,
// .tsv), the ones remembered for it, else the import dialog's answer when the
// column guess is not certain (and `interactive`), else the defaults. nullopt:
// the user cancelled the dialog.
std::optional<io::ReadOptions> ReadOptionsToOpen(const QString& path, bool interactive, QWidget* parent);
// Remembers the options a text file was opened with (the fields that differ from the defaults).
void RememberReadOptions(const QString& path, const io::ReadOptions& options);

}  // namespace saccade::app
