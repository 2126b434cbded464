#include "app/gui/text_import_dialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QCryptographicHash>
#include <QSettings>
#include <algorithm>
#include <nlohmann/json.hpp>

#include "engine/core/log.h"
#include "engine/session/open_input.h"

namespace saccade::app {

namespace {

constexpr const char* kMeanings[] = {"t (time)", "x", "y", "p (polarity)"};
constexpr char kLetters[] = {'t', 'x', 'y', 'p'};

}  // namespace

TextImportDialog::TextImportDialog(const QString& path, const io::TextPreview& preview, const io::ReadOptions& start,
                                   QWidget* parent)
    : QDialog(parent), start_(start) {
  setWindowTitle("Import text events: " + QFileInfo(path).fileName());
  setObjectName("TextImportDialog");
  auto* l = new QVBoxLayout(this);
  auto* intro = new QLabel(
      QString("The columns of %1 are not named by a header, and its values fit more than one order (%2). Say what "
              "each of the first four columns holds.")
          .arg(QFileInfo(path).fileName(), QString::fromStdString(preview.guess.why)),
      this);
  intro->setWordWrap(true);
  l->addWidget(intro);

  size_t cols = 4;
  for (const auto& f : preview.fields) cols = std::max(cols, f.size());
  table_ = new QTableWidget(static_cast<int>(preview.fields.size()), static_cast<int>(cols), this);
  table_->setObjectName("TextImportPreview");
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setDefaultSectionSize(20);
  for (size_t r = 0; r < preview.fields.size(); ++r)
    for (size_t c = 0; c < preview.fields[r].size(); ++c)
      table_->setItem(static_cast<int>(r), static_cast<int>(c),
                      new QTableWidgetItem(QString::fromStdString(preview.fields[r][c])));
  QStringList heads;
  for (size_t c = 0; c < cols; ++c) heads << (c < 4 ? QString("column %1").arg(c + 1) : QString("(not read)"));
  table_->setHorizontalHeaderLabels(heads);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->setMinimumHeight(200);

  auto* mapping = new QHBoxLayout;
  for (int i = 0; i < 4; ++i) {
    auto* c = new QComboBox(this);
    c->setObjectName(QString("TextImportColumn%1").arg(i + 1));
    for (const char* m : kMeanings) c->addItem(m);
    c->setToolTip(QString("What column %1 holds").arg(i + 1));
    columns_[static_cast<size_t>(i)] = c;
    auto* box = new QVBoxLayout;
    box->addWidget(new QLabel(QString("Column %1").arg(i + 1), this));
    box->addWidget(c);
    mapping->addLayout(box);
  }
  // Start from the guess (or the options given).
  const std::string cols_text = !start.columns.empty() ? start.columns : preview.guess.columns;
  for (int i = 0; i < 4 && 2 * i < static_cast<int>(cols_text.size()); ++i) {
    const char* at = std::find(std::begin(kLetters), std::end(kLetters), cols_text[static_cast<size_t>(2 * i)]);
    if (at != std::end(kLetters)) columns_[static_cast<size_t>(i)]->setCurrentIndex(static_cast<int>(at - kLetters));
  }
  l->addLayout(mapping);
  l->addWidget(table_, 1);

  auto* form = new QFormLayout;
  unit_ = new QComboBox(this);
  unit_->setObjectName("TextImportTimeUnit");
  unit_->addItems({"us", "ms", "s"});
  const std::string unit = start.time_unit != "auto" ? start.time_unit : preview.time_unit;
  unit_->setCurrentIndex(unit == "s" ? 2 : unit == "ms" ? 1 : 0);
  form->addRow("Time unit", unit_);
  auto* size = new QHBoxLayout;
  width_ = new QSpinBox(this);
  height_ = new QSpinBox(this);
  for (QSpinBox* s : {width_, height_}) {
    s->setRange(0, 65535);
    s->setSpecialValueText("from the data");
  }
  width_->setObjectName("TextImportWidth");
  height_->setObjectName("TextImportHeight");
  width_->setValue(start.width);
  height_->setValue(start.height);
  size->addWidget(width_);
  size->addWidget(new QLabel("x", this));
  size->addWidget(height_);
  form->addRow("Sensor size", size);
  l->addLayout(form);

  problem_ = new QLabel(this);
  problem_->setObjectName("TextImportProblem");
  problem_->setStyleSheet("color: #e0a040;");
  l->addWidget(problem_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  l->addWidget(buttons);
  for (QComboBox* c : columns_)
    connect(c, qOverload<int>(&QComboBox::currentIndexChanged), this, [this, buttons](int) {
      update_state();
      buttons->button(QDialogButtonBox::Open)->setEnabled(problem().isEmpty());
    });
  update_state();
  buttons->button(QDialogButtonBox::Open)->setEnabled(problem().isEmpty());
  resize(720, 480);
}

QString TextImportDialog::problem() const {
  std::array<int, 4> count{};
  for (QComboBox* c : columns_) ++count[static_cast<size_t>(c->currentIndex())];
  QStringList missing, twice;
  for (int k = 0; k < 4; ++k) {
    if (count[static_cast<size_t>(k)] == 0) missing << kMeanings[k];
    if (count[static_cast<size_t>(k)] > 1) twice << kMeanings[k];
  }
  if (missing.isEmpty()) return QString();
  return "Each of t, x, y, p once: " + (twice.isEmpty() ? QString() : twice.join(", ") + " chosen twice, ") +
         missing.join(", ") + " not chosen";
}

void TextImportDialog::update_state() {
  problem_->setText(problem());
  problem_->setVisible(!problem().isEmpty());
  for (int i = 0; i < 4; ++i)
    table_->setHorizontalHeaderItem(i, new QTableWidgetItem(columns_[static_cast<size_t>(i)]->currentText()));
}

io::ReadOptions TextImportDialog::options() const {
  io::ReadOptions o = start_;
  std::string cols;
  for (int i = 0; i < 4; ++i) {
    if (i) cols += ',';
    cols += kLetters[columns_[static_cast<size_t>(i)]->currentIndex()];
  }
  o.columns = cols;
  o.time_unit = unit_->currentText().toStdString();
  o.width = width_->value();
  o.height = height_->value();
  if (o.width == 0 || o.height == 0) o.width = o.height = 0;
  return o;
}

namespace {

QString SettingsKey(const QString& path) {
  const QByteArray abs = QFileInfo(path).absoluteFilePath().toUtf8();
  return "textImport/" + QString::fromLatin1(QCryptographicHash::hash(abs, QCryptographicHash::Sha1).toHex());
}

bool IsTextEvents(const QString& path) {
  const QString ext = QFileInfo(path).suffix().toLower();
  return ext == "csv" || ext == "txt" || ext == "tsv";
}

}  // namespace

void RememberReadOptions(const QString& path, const io::ReadOptions& options) {
  if (!IsTextEvents(path)) return;
  const nlohmann::json changed = ChangedReadOptions(options);
  if (changed.empty()) QSettings().remove(SettingsKey(path));  // the defaults: nothing to remember
  else QSettings().setValue(SettingsKey(path), QString::fromStdString(changed.dump()));
}

std::optional<io::ReadOptions> ReadOptionsToOpen(const QString& path, bool interactive, QWidget* parent) {
  io::ReadOptions o;
  if (!IsTextEvents(path)) return o;
  const QString saved = QSettings().value(SettingsKey(path)).toString();
  if (!saved.isEmpty()) {
    const auto j = nlohmann::json::parse(saved.toStdString(), nullptr, false);
    io::ReadOptions r;
    if (j.is_object() && io::ReadOptions::Fields().FromJson(j, &r).ok() && r.Check().ok()) return r;
  }
  auto preview = io::PreviewTextFile(path.toStdString(), o);
  if (!preview.ok() || preview->header || preview->guess.certain) return o;  // the reader says what is wrong
  if (!interactive) {
    LogWarn("{}: the column order is a guess ({}); read as {}", path.toStdString(), preview->guess.why,
            preview->guess.columns);
    return o;
  }
  TextImportDialog d(path, *preview, o, parent);
  if (d.exec() != QDialog::Accepted) return std::nullopt;
  return d.options();
}

}  // namespace saccade::app
