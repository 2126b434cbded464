#include "widgets/message_panel.h"

#include <QLabel>
#include <QVBoxLayout>

namespace saccade::widgets {

MessagePanel::MessagePanel(const QString& title, const QString& body, QWidget* parent)
    : QWidget(parent), title_(new QLabel(this)), body_(new QLabel(this)) {
  title_->setObjectName("MessageTitle");
  body_->setObjectName("MessageBody");
  title_->setAlignment(Qt::AlignCenter);
  body_->setAlignment(Qt::AlignCenter);
  body_->setWordWrap(true);
  title_->setWordWrap(true);
  // A message wraps to the width it is given; it never sets the window's minimum width.
  for (QLabel* l : {title_, body_}) l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  auto* layout = new QVBoxLayout(this);
  layout->addStretch(1);
  layout->addWidget(title_);
  layout->addWidget(body_);
  layout->addStretch(1);
  set_message(title, body);
}

void MessagePanel::set_message(const QString& title, const QString& body) {
  title_->setText(title);
  body_->setText(body);
}

QString MessagePanel::title() const { return title_->text(); }

}  // namespace saccade::widgets
