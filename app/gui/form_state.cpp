#include "app/gui/form_state.h"

#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QSpinBox>
#include <QWidget>

namespace saccade::app {

namespace {

// The fields of `form` of type T with their keys, in a fixed order (creation).
template <typename T>
std::vector<std::pair<std::string, T*>> Fields(const QWidget* form, const char* kind) {
  std::vector<std::pair<std::string, T*>> out;
  int n = 0;
  for (T* w : form->findChildren<T*>()) {
    // The line edits inside spin boxes and editable combo boxes are theirs, not fields.
    if constexpr (std::is_same_v<T, QLineEdit>)
      if (qobject_cast<QAbstractSpinBox*>(w->parentWidget()) || qobject_cast<QComboBox*>(w->parentWidget())) continue;
    const QString name = w->objectName();
    out.emplace_back(name.isEmpty() ? std::string(kind) + "/" + std::to_string(n) : name.toStdString(), w);
    ++n;
  }
  return out;
}

}  // namespace

nlohmann::json CaptureForm(const QWidget* form) {
  nlohmann::json j = nlohmann::json::object();
  for (auto& [k, w] : Fields<QComboBox>(form, "QComboBox")) j[k] = w->currentText().toStdString();
  for (auto& [k, w] : Fields<QSpinBox>(form, "QSpinBox")) j[k] = w->value();
  for (auto& [k, w] : Fields<QDoubleSpinBox>(form, "QDoubleSpinBox")) j[k] = w->value();
  for (auto& [k, w] : Fields<QCheckBox>(form, "QCheckBox")) j[k] = w->isChecked();
  for (auto& [k, w] : Fields<QLineEdit>(form, "QLineEdit")) j[k] = w->text().toStdString();
  return j;
}

void RestoreForm(QWidget* form, const nlohmann::json& state) {
  if (!state.is_object()) return;
  const auto at = [&](const std::string& k) -> const nlohmann::json* {
    auto it = state.find(k);
    return it == state.end() ? nullptr : &*it;
  };
  for (auto& [k, w] : Fields<QComboBox>(form, "QComboBox"))
    if (const auto* v = at(k); v && v->is_string())
      if (const int i = w->findText(QString::fromStdString(v->get<std::string>())); i >= 0) w->setCurrentIndex(i);
  for (auto& [k, w] : Fields<QSpinBox>(form, "QSpinBox"))
    if (const auto* v = at(k); v && v->is_number_integer()) {
      const auto x = v->get<int64_t>();
      if (x >= w->minimum() && x <= w->maximum()) w->setValue(static_cast<int>(x));
    }
  for (auto& [k, w] : Fields<QDoubleSpinBox>(form, "QDoubleSpinBox"))
    if (const auto* v = at(k); v && v->is_number()) {
      const double x = v->get<double>();
      if (x >= w->minimum() && x <= w->maximum()) w->setValue(x);
    }
  for (auto& [k, w] : Fields<QCheckBox>(form, "QCheckBox"))
    if (const auto* v = at(k); v && v->is_boolean()) w->setChecked(v->get<bool>());
  for (auto& [k, w] : Fields<QLineEdit>(form, "QLineEdit"))
    if (const auto* v = at(k); v && v->is_string()) w->setText(QString::fromStdString(v->get<std::string>()));
}

void WatchForm(QWidget* form, QObject* context, const std::function<void()>& changed) {
  for (auto& [k, w] : Fields<QComboBox>(form, "QComboBox"))
    QObject::connect(w, QOverload<int>::of(&QComboBox::currentIndexChanged), context, [changed] { changed(); });
  for (auto& [k, w] : Fields<QSpinBox>(form, "QSpinBox"))
    QObject::connect(w, QOverload<int>::of(&QSpinBox::valueChanged), context, [changed] { changed(); });
  for (auto& [k, w] : Fields<QDoubleSpinBox>(form, "QDoubleSpinBox"))
    QObject::connect(w, QOverload<double>::of(&QDoubleSpinBox::valueChanged), context, [changed] { changed(); });
  for (auto& [k, w] : Fields<QCheckBox>(form, "QCheckBox"))
    QObject::connect(w, &QCheckBox::toggled, context, [changed] { changed(); });
  for (auto& [k, w] : Fields<QLineEdit>(form, "QLineEdit"))
    QObject::connect(w, &QLineEdit::textChanged, context, [changed] { changed(); });
}

}  // namespace saccade::app
