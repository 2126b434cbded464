#include "app/gui/annotation_panel.h"

#include <QFileInfo>
#include <QFileDialog>
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QKeySequenceEdit>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QTableWidget>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "app/gui/annotation_controller.h"
#include "app/gui/annotation_tool.h"

namespace saccade::app {

// Where Ctrl+S writes, said before it does.
QString SaveTargetText(const AnnotationController& c) {
  if (c.path().isEmpty()) return "No annotation file: Save as chooses one";
  const QString unsaved = c.document().modified() ? " (unsaved)" : "";
  if (!c.may_write())
    return "Read from " + c.path() + unsaved + ". It is outside " + c.write_root() +
           ", so Save asks where to write (Save as)";
  return "Saves to " + c.path() + unsaved;
}

namespace {

QString Q(const std::string& s) { return QString::fromStdString(s); }

const char* kShortcutGroup = "annotate/shortcuts/";

}  // namespace

AnnotationPanel::AnnotationPanel(AnnotationController* c, std::vector<AnnotationTool*> tools, QWidget* window,
                                 QWidget* parent)
    : QWidget(parent), c_(c), tools_(std::move(tools)), window_(window) {
  setObjectName("AnnotationPanel");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  auto* label_row = new QHBoxLayout();
  label_ = new QComboBox(this);
  label_->setObjectName("AnnotationLabel");
  label_->setToolTip("Label of new boxes (1-9 choose and start drawing; Ctrl+0..9 relabels the selected box)");
  auto* add_label = new QPushButton("+", this);
  add_label->setToolTip("Add a label");
  add_label->setMaximumWidth(28);
  label_row->addWidget(new QLabel("Label", this));
  label_row->addWidget(label_, 1);
  label_row->addWidget(add_label);
  layout->addLayout(label_row);

  auto* grid = new QGridLayout();
  const auto button = [&](const QString& text, const QString& tip, int r, int col, std::function<void()> fn) {
    auto* b = new QPushButton(text, this);
    b->setToolTip(tip);
    connect(b, &QPushButton::clicked, this, [fn] { fn(); });
    // Laid out in two columns (given as three): the dock stays narrow and no text is cut.
    const int index = r * 3 + col;
    grid->addWidget(b, index / 2, index % 2);
  };
  const auto arm = [this](bool shape) {
    for (AnnotationTool* t : tools_) t->arm_drawing(shape);
  };
  button("Draw", "Drag a box on the event or RGB view (N)", 0, 0, [arm] { arm(false); });
  button("Keyframe", "Make this time a keyframe of the selected track, or stop it being one (K)", 0, 1,
         [this] { c_->toggle_keyframe(); });
  button("Outside", "The selected track leaves the view here, or comes back (O)", 0, 2, [this] { c_->toggle_outside(); });
  button("Delete", "Delete the selected object (Del)", 1, 0, [this] { c_->delete_selected(); });
  button("Accept detections", "The Detection form's boxes at the playhead become shapes", 1, 1, [this] {
    if (!detections_) return;
    const int n = c_->accept_detections(detections_(), "object");
    emit c_->status(QString("Accepted %1 detection(s) as annotations").arg(n));
  });
  button("To other camera", "Copy the selected object to the other camera through the rig (10 m plane)", 1, 2,
         [this] { c_->derive_to_other_camera(); });
  button("Save", "Save the annotations (Ctrl+S; Ctrl+Shift+S: Save as)", 2, 0, [this] { save(); });
  button("Export...", "COCO, CVAT video XML, YOLO, MOT, event-box .npy, CSV", 2, 1, [this] { emit export_requested(); });
  button("Import...", "Replace the annotations with a file's (undoable)", 2, 2, [this] { emit import_requested(); });
  layout->addLayout(grid);

  progress_ = new QProgressBar(this);
  progress_->setObjectName("AnnotationProgress");
  progress_->setRange(0, 1000);
  progress_->setTextVisible(true);
  layout->addWidget(progress_);

  filter_ = new QLineEdit(this);
  filter_->setPlaceholderText("Filter objects (label, id, camera, track/shape)");
  filter_->setClearButtonEnabled(true);
  layout->addWidget(filter_);
  objects_ = new QTreeWidget(this);
  objects_->setObjectName("AnnotationObjects");
  objects_->setHeaderLabels({"id", "label", "camera", "kind", "keys", "flags"});
  objects_->setRootIsDecorated(false);
  objects_->setSelectionMode(QAbstractItemView::SingleSelection);
  objects_->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
  layout->addWidget(objects_, 1);
  info_ = new QLabel(this);
  info_->setWordWrap(true);
  info_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  layout->addWidget(info_);
  attrs_box_ = new QWidget(this);
  attrs_ = new QFormLayout(attrs_box_);
  attrs_->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(attrs_box_);

  connect(label_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) { c_->set_current_label(i); });
  connect(add_label, &QPushButton::clicked, this, [this] {
    bool ok = false;
    const QString name = QInputDialog::getText(this, "Add a label", "Name:", QLineEdit::Normal, QString(), &ok);
    if (ok) c_->add_label(name);
  });
  connect(filter_, &QLineEdit::textChanged, this, [this] { refresh(); });
  connect(objects_, &QTreeWidget::itemSelectionChanged, this, [this] {
    if (refreshing_) return;
    const auto items = objects_->selectedItems();
    c_->select(items.isEmpty() ? std::nullopt : std::optional<int64_t>(items.front()->text(0).toLongLong()));
  });
  connect(objects_, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
    const annot::Object* o = c_->annotations().object(item->text(0).toLongLong());
    if (o && seek_ && !o->keyframes.empty()) seek_(c_->timeline_time(o->camera, o->keyframes.front().t_us));
  });
  connect(c_, &AnnotationController::changed, this, [this] { refresh(); });
  // The playhead moves often (playback): only the selection's read-out follows it.
  connect(c_, &AnnotationController::time_changed, this, [this] {
    if (c_->selected_object()) refresh();
  });
  for (AnnotationTool* t : tools_)
    connect(t, &AnnotationTool::drawn, this, [this] {
      for (AnnotationTool* o : tools_) o->cancel();
    });

  // CVAT's default shortcuts.
  add("draw", "Draw a track", Qt::Key_N, [arm] { arm(false); });
  add("draw-shape", "Draw a single-frame shape", Qt::SHIFT | Qt::Key_N, [arm] { arm(true); });
  add("keyframe", "Keyframe on / off", Qt::Key_K, [this] { c_->toggle_keyframe(); });
  add("outside", "Outside on / off", Qt::Key_O, [this] { c_->toggle_outside(); });
  add("next-keyframe", "Next keyframe", Qt::Key_R, [this] {
    if (auto t = c_->next_keyframe(); t && seek_) seek_(*t);
  });
  add("previous-keyframe", "Previous keyframe", Qt::Key_E, [this] {
    if (auto t = c_->previous_keyframe(); t && seek_) seek_(*t);
  });
  add("occluded", "Occluded on / off", Qt::Key_Q, [this] { c_->toggle_occluded(); });
  add("lock", "Lock / unlock", Qt::Key_L, [this] { c_->toggle_lock(); });
  add("hide", "Hide / show", Qt::Key_H, [this] { c_->toggle_hide(); });
  add("delete", "Delete", Qt::Key_Delete, [this] { c_->delete_selected(); });
  add("copy", "Copy", QKeySequence::Copy, [this] { c_->copy(); });
  add("paste", "Paste", QKeySequence::Paste, [this] { c_->paste(); });
  add("propagate", "Propagate to the next frames", Qt::CTRL | Qt::Key_B, [this] {
    bool ok = false;
    const int n = QInputDialog::getInt(this, "Propagate", "Copy the box to the next frames:", 10, 1, 10000, 1, &ok);
    if (ok) c_->propagate(n);
  });
  add("undo", "Undo", Qt::CTRL | Qt::Key_Z, [this] { c_->undo(); });
  add("redo", "Redo", Qt::CTRL | Qt::SHIFT | Qt::Key_Z, [this] { c_->redo(); });
  add("redo-y", "Redo", Qt::CTRL | Qt::Key_Y, [this] { c_->redo(); });
  add("save", "Save", QKeySequence::Save, [this] { save(); });
  add("save-as", "Save as...", Qt::CTRL | Qt::SHIFT | Qt::Key_S, [this] { save_as(); });
  add("shortcuts", "Shortcuts", Qt::Key_F1, [this] { show_shortcuts(); });
  add("cancel", "Cancel drawing", Qt::Key_Escape, [this] {
    for (AnnotationTool* t : tools_) t->cancel();
  });
  add("nudge-up", "Nudge up", Qt::Key_Up, [this] { arrow(0, -1, false); });
  add("nudge-down", "Nudge down", Qt::Key_Down, [this] { arrow(0, 1, false); });
  add("nudge-up-10", "Nudge up 10 px", Qt::SHIFT | Qt::Key_Up, [this] { arrow(0, -1, true); });
  add("nudge-down-10", "Nudge down 10 px", Qt::SHIFT | Qt::Key_Down, [this] { arrow(0, 1, true); });
  for (int i = 1; i <= 9; ++i) {
    add(QString("label-%1").arg(i), QString("Draw with label %1").arg(i), Qt::Key_0 + i, [this, i, arm] {
      if (i - 1 < static_cast<int>(c_->annotations().labels.size())) {
        c_->set_current_label(i - 1);
        arm(false);
      }
    });
  }
  for (int i = 0; i <= 9; ++i) {
    add(QString("relabel-%1").arg(i), QString("Change the label to %1").arg(i), Qt::CTRL | (Qt::Key_0 + i),
        [this, i] { c_->set_label_of_selected(i == 0 ? 9 : i - 1); });
  }
  set_active(false);
  refresh();
}

QAction* AnnotationPanel::add(const QString& name, const QString& text, const QKeySequence& key,
                              std::function<void()> fn) {
  auto* a = new QAction(text, window_);
  a->setObjectName("annot-" + name);
  const QSettings settings;
  a->setShortcut(QKeySequence(settings.value(kShortcutGroup + name, key.toString()).toString()));
  a->setProperty("default_shortcut", key.toString());
  a->setShortcutContext(Qt::WindowShortcut);
  connect(a, &QAction::triggered, this, [fn] { fn(); });
  window_->addAction(a);
  actions_[name] = a;
  return a;
}

void AnnotationPanel::set_active(bool on) {
  active_ = on;
  for (QAction* a : actions_) a->setEnabled(on);
  for (AnnotationTool* t : tools_) t->set_enabled(on);
}

bool AnnotationPanel::arrow(int dx, int dy, bool shift) {
  if (!active_ || !c_->selected()) return false;
  const double step = shift ? 10 : 1;
  c_->nudge(dx * step, dy * step);
  return true;
}

void AnnotationPanel::show_shortcuts() {
  QDialog d(this);
  d.setWindowTitle("Annotate shortcuts");
  auto* layout = new QVBoxLayout(&d);
  layout->addWidget(new QLabel("CVAT's defaults. Click a shortcut to change it; changes are kept.", &d));
  auto* table = new QTableWidget(static_cast<int>(actions_.size()), 2, &d);
  table->setHorizontalHeaderLabels({"Action", "Shortcut"});
  table->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  std::vector<std::pair<QString, QKeySequenceEdit*>> edits;
  int row = 0;
  for (auto it = actions_.begin(); it != actions_.end(); ++it, ++row) {
    table->setItem(row, 0, new QTableWidgetItem(it.value()->text()));
    auto* e = new QKeySequenceEdit(it.value()->shortcut(), table);
    table->setCellWidget(row, 1, e);
    edits.emplace_back(it.key(), e);
  }
  layout->addWidget(table);
  layout->addWidget(new QLabel("Also: Space play, Left / Right step (nudge the selected box in Annotate mode), "
                               "Shift for 10 px or 100 ms.",
                               &d));
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel | QDialogButtonBox::RestoreDefaults, &d);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  connect(buttons->button(QDialogButtonBox::RestoreDefaults), &QPushButton::clicked, &d, [&] {
    for (auto& [name, e] : edits) e->setKeySequence(QKeySequence(actions_[name]->property("default_shortcut").toString()));
  });
  d.resize(460, 560);
  if (d.exec() != QDialog::Accepted) return;
  QSettings settings;
  for (auto& [name, e] : edits) {
    actions_[name]->setShortcut(e->keySequence());
    settings.setValue(kShortcutGroup + name, e->keySequence().toString());
  }
}

void AnnotationPanel::refresh() {
  refreshing_ = true;
  const auto& a = c_->annotations();
  label_->clear();
  for (size_t i = 0; i < a.labels.size(); ++i)
    label_->addItem((i < 9 ? QString("%1  ").arg(i + 1) : QString()) + Q(a.labels[i].name));
  label_->setCurrentIndex(c_->current_label());
  const QString f = filter_->text().trimmed();
  objects_->clear();
  QTreeWidgetItem* selected = nullptr;
  for (const auto& o : a.objects) {
    QString flags;
    if (o.locked) flags += "locked ";
    if (o.hidden) flags += "hidden ";
    if (o.source != "manual") flags += Q(o.source);
    const QStringList cols{QString::number(o.id), Q(o.label), Q(o.camera),
                           o.kind == annot::ObjectKind::kTrack ? "track" : "shape",
                           QString::number(o.keyframes.size()), flags.trimmed()};
    if (!f.isEmpty() && !cols.join(' ').contains(f, Qt::CaseInsensitive)) continue;
    auto* item = new QTreeWidgetItem(objects_, cols);
    if (c_->selected() && *c_->selected() == o.id) selected = item;
  }
  if (selected) selected->setSelected(true);
  double fe = 0, fr = 0;
  c_->coverage("event", &fe);
  c_->coverage("rgb", &fr);
  progress_->setValue(static_cast<int>(fe * 1000));
  progress_->setFormat(QString("Annotated: event %1 %, RGB %2 %").arg(fe * 100, 0, 'f', 0).arg(fr * 100, 0, 'f', 0));
  const annot::Object* o = c_->selected_object();
  if (o) {
    auto s = annot::StateAt(*o, c_->time_for(o->camera), c_->shape_tolerance(o->camera));
    info_->setText(QString("%1 %2 on %3: %4 keyframe(s)%5%6")
                       .arg(Q(o->label))
                       .arg(o->id)
                       .arg(Q(o->camera))
                       .arg(o->keyframes.size())
                       .arg(s ? QString(", box %1, %2, %3 x %4").arg(s->box.x, 0, 'f', 1).arg(s->box.y, 0, 'f', 1)
                                    .arg(s->box.w, 0, 'f', 1).arg(s->box.h, 0, 'f', 1)
                              : QString(", not visible here"))
                       .arg(s && s->keyframe ? " (keyframe)" : ""));
  } else {
    info_->setText(SaveTargetText(*c_));
  }
  refreshing_ = false;
  // Later, not now: the change may come from one of the form's own editors.
  QMetaObject::invokeMethod(this, [this] { rebuild_attributes(); }, Qt::QueuedConnection);
}

void AnnotationPanel::rebuild_attributes() {
  const annot::Object* o = c_->selected_object();
  while (attrs_->rowCount() > 0) attrs_->removeRow(0);
  if (!o) return;
  const annot::Label* l = c_->annotations().label(o->label);
  auto s = annot::StateAt(*o, c_->time_for(o->camera), c_->shape_tolerance(o->camera));
  if (!l || !s) return;
  for (const auto& spec : l->attributes) {
    const QString name = Q(spec.name);
    const auto it = s->attributes.find(spec.name);
    const QString value = it != s->attributes.end() ? Q(it->second) : Q(spec.default_value);
    const QString title = name + (spec.is_mutable ? " (per keyframe)" : "");
    switch (spec.type) {
      case annot::AttrType::kSelect:
      case annot::AttrType::kRadio: {
        auto* cb = new QComboBox(attrs_box_);
        for (const auto& v : spec.values) cb->addItem(Q(v));
        cb->setCurrentText(value);
        connect(cb, QOverload<int>::of(&QComboBox::activated), this,
                [this, name, cb](int) { c_->set_attribute_of_selected(name, cb->currentText()); });
        attrs_->addRow(title, cb);
        break;
      }
      case annot::AttrType::kCheckbox: {
        auto* cb = new QCheckBox(attrs_box_);
        cb->setChecked(value == "true");
        connect(cb, &QCheckBox::clicked, this,
                [this, name](bool on) { c_->set_attribute_of_selected(name, on ? "true" : "false"); });
        attrs_->addRow(title, cb);
        break;
      }
      case annot::AttrType::kNumber: {
        auto* sb = new QDoubleSpinBox(attrs_box_);
        sb->setRange(spec.values.size() >= 2 ? Q(spec.values[0]).toDouble() : -1e9,
                     spec.values.size() >= 2 ? Q(spec.values[1]).toDouble() : 1e9);
        if (spec.values.size() >= 3) sb->setSingleStep(Q(spec.values[2]).toDouble());
        sb->setValue(value.toDouble());
        connect(sb, &QDoubleSpinBox::editingFinished, this,
                [this, name, sb] { c_->set_attribute_of_selected(name, QString::number(sb->value())); });
        attrs_->addRow(title, sb);
        break;
      }
      case annot::AttrType::kText: {
        auto* le = new QLineEdit(value, attrs_box_);
        connect(le, &QLineEdit::editingFinished, this, [this, name, le] { c_->set_attribute_of_selected(name, le->text()); });
        attrs_->addRow(title, le);
        break;
      }
    }
  }
}

void AnnotationPanel::save() {
  if (!c_->path().isEmpty() && c_->may_write()) {
    (void)c_->save();
    return;
  }
  if (!c_->interactive()) {
    (void)c_->save();  // says why it does not write
    return;
  }
  save_as();
}

void AnnotationPanel::save_as() {
  const QString start = c_->write_root() + "/" + (c_->path().isEmpty() ? QString("annotations.json")
                                                                          : QFileInfo(c_->path()).fileName());
  const QString path = QFileDialog::getSaveFileName(this, "Save the annotations as", start, "Saccade annotations (*.json)");
  if (path.isEmpty()) return;
  (void)c_->save_as(path);
}

}  // namespace saccade::app
