// LogView: the engine's log messages as a read-only, bounded text view. Messages
// may come from any thread; they are appended on the GUI thread.
#pragma once

#include <QPlainTextEdit>
#include <memory>

namespace saccade {
class LogSink;
}

namespace saccade::widgets {

class LogView : public QPlainTextEdit {
  Q_OBJECT
 public:
  explicit LogView(QWidget* parent = nullptr);
  ~LogView() override;

 public slots:
  // level: 0 trace .. 4 error (saccade::LogLevel order).
  void append_message(int level, const QString& text);

 private:
  std::shared_ptr<LogSink> sink_;
};

}  // namespace saccade::widgets
