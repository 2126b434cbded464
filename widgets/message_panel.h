// A centred title and explanation, for views that have nothing to show yet
// ("No sequence loaded") or that report why they cannot show anything.
#pragma once

#include <QWidget>

class QLabel;

namespace saccade::widgets {

class MessagePanel : public QWidget {
  Q_OBJECT
 public:
  MessagePanel(const QString& title, const QString& body, QWidget* parent = nullptr);
  void set_message(const QString& title, const QString& body);
  QString title() const;

 private:
  QLabel* title_;
  QLabel* body_;
};

}  // namespace saccade::widgets
