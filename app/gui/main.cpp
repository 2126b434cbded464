#include <QAction>
#include <QApplication>
#include <QFile>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>

#include "app/gui/app_options.h"
#include "app/gui/detection_panel.h"
#include "app/gui/main_window.h"
#include "app/gui/theme.h"
#include "app/gui/screenshot.h"
#include "app/gui/session_controller.h"
#include "app/gui/ttc_job.h"
#include "app/gui/ttc_panel.h"

int main(int argc, char** argv) {
  Q_INIT_RESOURCE(saccade);  // resources live in a static library
  // VTK needs its surface format set before QApplication exists.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("Saccade");
  QApplication::setOrganizationName("Saccade");

  saccade::app::AppOptions options;
  QString error;
  bool help_shown = false;
  if (!saccade::app::ParseAppOptions(QApplication::arguments(), &options, &error, &help_shown)) {
    std::fprintf(help_shown ? stdout : stderr, "%s%s\n", help_shown ? "" : "saccade: ", qPrintable(error));
    return help_shown ? 0 : 2;
  }

  saccade::app::ApplyAppTheme(&app);
  QApplication::setWindowIcon(QIcon(":/saccade/icons/saccade.svg"));

  saccade::app::MainWindow window;
  window.resize(options.window_size);
  window.set_interactive(!options.quit);  // before the mode: demo mode plays only for a user
  window.set_mode(options.mode);
  window.set_allow_outside_paths(options.allow_outside_paths);
  window.set_autosave(options.autosave);
  window.show();

  if (options.at_us) window.set_start_time(*options.at_us);
  const auto representation = [&] {
    if (!options.representation.isEmpty())
      if (QAction* a = window.findChild<QAction*>("rep-" + options.representation)) a->trigger();
  };
  representation();

  int exit_code = 0;
  // Once loaded: what the command line asks for wins over the session's saved view,
  // then --save-session writes the workspace.
  QObject::connect(&window, &saccade::app::MainWindow::ready, &window, [&](bool ok) {
    if (!ok) return;
    if (options.mode_given) window.set_mode(options.mode);
    representation();
    if (options.save_session.isEmpty()) return;
    const saccade::Status st = window.session()->save_as(options.save_session);
    if (st.ok()) {
      std::printf("saccade: session written to %s\n", qPrintable(window.session()->path()));
    } else {
      std::fprintf(stderr, "saccade: cannot save the session: %s\n", st.message().c_str());
      exit_code = 1;
    }
  });
  const auto finish = [&] {
    // Let the window lay out and the OpenGL views render before grabbing.
    QTimer::singleShot(300 + static_cast<int>(options.wait_s * 1000), &window, [&] {
      if (!options.screenshot_path.isEmpty()) {
        QString err;
        if (saccade::app::SaveScreenshot(&window, options.screenshot_path, &err)) {
          std::printf("saccade: screenshot written to %s\n", qPrintable(options.screenshot_path));
        } else {
          std::fprintf(stderr, "saccade: screenshot failed: %s\n", qPrintable(err));
          exit_code = 1;
        }
      }
      if (options.quit) QApplication::exit(exit_code);
    });
  };
  // --detect: once loaded, detect at the playhead (with --classifier: over the
  // range); a screenshot then waits for the result.
  saccade::app::DetectionPanel* detection = window.detection_panel();
  if (!options.detect.isEmpty()) {
    QObject::connect(&window, &saccade::app::MainWindow::ready, &window, [&, detection](bool ok) {
      if (!ok) return;
      for (auto m : {saccade::app::DetectionMethod::kDbscan, saccade::app::DetectionMethod::kMreq,
                     saccade::app::DetectionMethod::kFast, saccade::app::DetectionMethod::kFalanga})
        if (options.detect == saccade::app::DetectionMethodName(m)) detection->set_method(m);
      if (options.classifier.isEmpty()) {
        detection->set_at_playhead(true);
      } else {
        detection->set_classifier(options.classifier);
        detection->run_range();
      }
    });
  }
  // --ttc: once loaded, estimate at the playhead with this method; a screenshot waits for it.
  saccade::app::TtcPanel* ttc = window.ttc_panel();
  if (!options.ttc.isEmpty()) {
    QObject::connect(&window, &saccade::app::MainWindow::ready, &window, [&, ttc](bool ok) {
      if (!ok) return;
      ttc->set_method(*saccade::ttc::ParseTtcMethod(options.ttc.toStdString()));
      ttc->set_at_playhead(true);
    });
  }
  if (!options.screenshot_path.isEmpty() || options.quit) {
    QObject::connect(&window, &saccade::app::MainWindow::ready, &window, [&, detection, ttc](bool ok) {
      if (!ok && options.quit) exit_code = 1;
      if (ok && !options.ttc.isEmpty()) {
        auto* once = new QObject(&window);
        QObject::connect(ttc->job(), &saccade::app::TtcJob::playhead_result, once,
                         [&, once](qint64, const QString& summary) {
                           once->deleteLater();
                           std::printf("saccade: ttc: %s\n", qPrintable(QString(summary).replace('\n', "; ")));
                           finish();
                         });
        return;
      }
      if (ok && !options.detect.isEmpty()) {
        auto* once = new QObject(&window);
        if (options.classifier.isEmpty()) {
          QObject::connect(detection->job(), &saccade::app::DetectionJob::playhead_result, once, [&, once] {
            once->deleteLater();
            finish();
          });
        } else {
          QObject::connect(detection->job(), &saccade::app::DetectionJob::finished, once, [&, once](bool ran, const QString& message) {
            once->deleteLater();
            if (!ran) {
              std::fprintf(stderr, "saccade: detection: %s\n", message.toLocal8Bit().constData());
              exit_code = 1;
            }
            finish();
          });
        }
        return;
      }
      finish();
    });
  }
  // With no input, the workstation opens on the built-in demo. (After the
  // connection above: a refused session reports at once.)
  window.set_follow_next(options.follow);
  if (!options.record.isEmpty()) window.set_record_on_open(options.record);
  if (!options.input.isEmpty()) window.open_path(options.input);
  else window.open_demo(options.demo_scenario.isEmpty() ? "forward-collision" : options.demo_scenario);
  const int rc = app.exec();
  return rc != 0 ? rc : exit_code;
}
