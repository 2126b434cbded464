// File > Cache settings: the native cache folder (engine/io/cache_dir.h), its
// size against its limit, the limit itself (shared with `saccade-cli cache
// limit` through the folder's settings.json), pruning and clearing.
#pragma once

#include <QDialog>
#include <QString>

#include "engine/io/cache_dir.h"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;

namespace saccade::app {

class CacheDialog : public QDialog {
  Q_OBJECT
 public:
  explicit CacheDialog(const QString& dir, QWidget* parent = nullptr);

  // Shows the folder's contents and limit afresh.
  void refresh();
  // What the dialog's buttons do (public for tests).
  void apply_limit();
  void prune();
  void clear();

  QLabel* summary() const { return summary_; }
  QDoubleSpinBox* limit_gib() const { return limit_; }
  QCheckBox* default_limit() const { return default_; }

 private:
  void show_result(const Result<io::PruneResult>& r);

  QString dir_;
  QLabel* summary_ = nullptr;
  QLabel* result_ = nullptr;
  QDoubleSpinBox* limit_ = nullptr;
  QCheckBox* default_ = nullptr;
};

}  // namespace saccade::app
