#include "widgets/log_view.h"

#include <QDateTime>
#include <QMetaObject>
#include <QPointer>
#include <algorithm>

#include "engine/core/log.h"

namespace saccade::widgets {

namespace {
class ForwardingSink final : public LogSink {
 public:
  explicit ForwardingSink(LogView* view) : view_(view) {}
  void write(LogLevel level, const std::string& message) override {
    QPointer<LogView> view = view_;
    const QString text = QString::fromStdString(message);
    QMetaObject::invokeMethod(
        view_, [view, level, text] {
          if (view) view->append_message(static_cast<int>(level), text);
        },
        Qt::QueuedConnection);
  }

 private:
  LogView* view_;
};
}  // namespace

LogView::LogView(QWidget* parent) : QPlainTextEdit(parent) {
  setReadOnly(true);
  setMaximumBlockCount(5000);
  sink_ = std::make_shared<ForwardingSink>(this);
  AddLogSink(sink_);
}

LogView::~LogView() { RemoveLogSink(sink_); }

void LogView::append_message(int level, const QString& text) {
  static const char* kNames[] = {"trace", "debug", "info", "warn", "error", "off"};
  const QString stamp = QDateTime::currentDateTime().toString("HH:mm:ss.zzz");
  appendPlainText(QString("%1 %2  %3").arg(stamp, QString(kNames[std::clamp(level, 0, 5)]).leftJustified(5), text));
}

}  // namespace saccade::widgets
