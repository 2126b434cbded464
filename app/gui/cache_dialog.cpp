#include "app/gui/cache_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QVBoxLayout>

#include "engine/io/cache_dir.h"

namespace saccade::app {

namespace {
constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
QString Size(uint64_t bytes) { return QString::fromStdString(io::FormatByteSize(bytes)); }
}  // namespace

CacheDialog::CacheDialog(const QString& dir, QWidget* parent) : QDialog(parent), dir_(dir) {
  setObjectName("CacheDialog");
  setWindowTitle("Cache settings");
  auto* layout = new QVBoxLayout(this);
  auto* intro = new QLabel(
      "Every recording is decoded once into this folder; later opens map it without decoding. "
      "The least recently used caches are removed when the folder grows past its limit.");
  intro->setWordWrap(true);
  layout->addWidget(intro);
  auto* form = new QFormLayout();
  auto* folder = new QLabel(dir_);
  folder->setTextInteractionFlags(Qt::TextSelectableByMouse);
  folder->setWordWrap(true);
  form->addRow("Folder:", folder);
  summary_ = new QLabel();
  summary_->setObjectName("CacheSummary");
  summary_->setWordWrap(true);
  form->addRow("Holds:", summary_);
  auto* limit_row = new QHBoxLayout();
  limit_ = new QDoubleSpinBox();
  limit_->setObjectName("CacheLimitGiB");
  limit_->setRange(0.1, 1.0e6);
  limit_->setDecimals(1);
  limit_->setSuffix(" GiB");
  default_ = new QCheckBox("default (a tenth of the disk)");
  default_->setObjectName("CacheLimitDefault");
  connect(default_, &QCheckBox::toggled, limit_, [this](bool on) { limit_->setEnabled(!on); });
  auto* apply = new QPushButton("&Apply");
  apply->setObjectName("CacheApplyLimit");
  apply->setToolTip("Store the limit (shared with saccade-cli cache limit)");
  connect(apply, &QPushButton::clicked, this, &CacheDialog::apply_limit);
  limit_row->addWidget(limit_);
  limit_row->addWidget(default_);
  limit_row->addWidget(apply);
  form->addRow("Size limit:", limit_row);
  layout->addLayout(form);
  result_ = new QLabel();
  result_->setObjectName("CacheResult");
  result_->setWordWrap(true);
  layout->addWidget(result_);

  auto* buttons = new QDialogButtonBox();
  QPushButton* prune_b = buttons->addButton("&Prune now", QDialogButtonBox::ActionRole);
  QPushButton* clear_b = buttons->addButton("C&lear cache...", QDialogButtonBox::DestructiveRole);
  buttons->addButton(QDialogButtonBox::Close);
  connect(prune_b, &QPushButton::clicked, this, &CacheDialog::prune);
  connect(clear_b, &QPushButton::clicked, this, [this] {
    if (QMessageBox::question(this, "Clear the cache",
                              "Remove every cache in " + dir_ + "? Recordings are decoded again at their next open.") ==
        QMessageBox::Yes)
      clear();
  });
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  layout->addWidget(buttons);
  refresh();
}

void CacheDialog::refresh() {
  const std::string dir = dir_.toStdString();
  auto listing = io::ListCache(dir);
  const io::CacheLimit limit = io::CacheSizeLimit(dir);
  if (!listing.ok()) {
    summary_->setText(QString::fromStdString(listing.status().message()));
  } else {
    QString text = QString("%1 cache(s), %2 of a %3 limit").arg(listing->entries.size()).arg(Size(listing->total_bytes),
                                                                                             Size(limit.bytes));
    if (listing->temporaries)
      text += QString("; %1 temporary file(s), %2").arg(listing->temporaries).arg(Size(listing->temporary_bytes));
    summary_->setText(text);
  }
  limit_->setValue(static_cast<double>(limit.bytes) / kGiB);
  default_->setChecked(limit.origin == "default");
  limit_->setEnabled(limit.origin != "environment" && limit.origin != "default");
  default_->setEnabled(limit.origin != "environment");
  if (limit.origin == "environment") default_->setText("set by SACCADE_CACHE_MAX_SIZE");
}

void CacheDialog::apply_limit() {
  const uint64_t bytes = default_->isChecked() ? 0 : static_cast<uint64_t>(limit_->value() * kGiB);
  const Status st = io::SetCacheSizeLimit(dir_.toStdString(), bytes);
  result_->setText(st.ok() ? "Limit saved." : QString::fromStdString(st.message()));
  refresh();
}

void CacheDialog::prune() {
  const std::string dir = dir_.toStdString();
  show_result(io::PruneCache(dir, io::CacheSizeLimit(dir).bytes));
}

void CacheDialog::clear() { show_result(io::ClearCache(dir_.toStdString())); }

void CacheDialog::show_result(const Result<io::PruneResult>& r) {
  result_->setText(r.ok() ? QString("Removed %1 cache(s), %2.").arg(r->removed).arg(Size(r->freed_bytes))
                          : QString::fromStdString(r.status().message()));
  refresh();
}

}  // namespace saccade::app
