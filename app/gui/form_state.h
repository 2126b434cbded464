// The values of a form's fields (combo boxes, spin boxes, check boxes, line
// edits) as JSON, so that a session can bring a pipeline form back as it was.
// Fields are keyed by their object name, or by their kind and position among the
// form's fields of that kind ("QSpinBox/2") when they have none; values that no
// longer fit (a choice the combo box does not offer, a number out of range) are
// left alone.
#pragma once

#include <QObject>
#include <functional>
#include <nlohmann/json.hpp>

class QWidget;

namespace saccade::app {

nlohmann::json CaptureForm(const QWidget* form);
void RestoreForm(QWidget* form, const nlohmann::json& state);
// Calls `changed` whenever the user (or RestoreForm) changes one of the fields.
void WatchForm(QWidget* form, QObject* context, const std::function<void()>& changed);

}  // namespace saccade::app
