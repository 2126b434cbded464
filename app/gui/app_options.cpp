#include "app/gui/app_options.h"

#include "engine/repr/event_frame.h"

#include <QCommandLineParser>
#include <QSize>

#include "engine/core/version.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::app {

const char* ModeName(Mode m) {
  switch (m) {
    case Mode::kInspect: return "inspect";
    case Mode::kCalibrate: return "calibrate";
    case Mode::kAnnotate: return "annotate";
    case Mode::kDemo: return "demo";
  }
  return "inspect";
}

std::optional<Mode> ParseMode(const QString& name) {
  for (Mode m : {Mode::kInspect, Mode::kCalibrate, Mode::kAnnotate, Mode::kDemo})
    if (name == ModeName(m)) return m;
  return std::nullopt;
}

bool ParseAppOptions(const QStringList& arguments, AppOptions* o, QString* error, bool* help_shown) {
  QCommandLineParser p;
  p.setApplicationDescription("Saccade: analysis workstation for event cameras paired with RGB cameras.");
  p.addHelpOption();
  p.addVersionOption();
  p.addPositionalArgument("input", "Session file or recording to open, or a network event stream tcp://HOST:PORT "
                                    "(DV's AEDAT 4.0 output, or RAW EVT 2.0 / 3.0 words), shown live.",
                           "[SESSION|FILE|tcp://HOST:PORT]");
  const QCommandLineOption demo("demo", "Open a generated demo scenario.", "SCENARIO");
  const QCommandLineOption mode("mode", "Start in this mode: inspect, calibrate, annotate or demo.", "MODE", "inspect");
  const QCommandLineOption at("at", "Put the playhead at this time (microseconds).", "T_US");
  const QCommandLineOption shot("screenshot", "Save a PNG of the main window once it is drawn.", "PNG");
  const QCommandLineOption quit("quit", "Quit after start-up (after the screenshot, if any).");
  const QCommandLineOption size("size", "Window size WIDTHxHEIGHT in pixels.", "WxH", "1600x1000");
  const QCommandLineOption outside("allow-outside-paths",
                                   "Open a session naming files outside its folder (../) without asking.");
  const QCommandLineOption detect("detect", "Detect at the playhead with this method: dbscan, mreq, fast or falanga.",
                                  "METHOD");
  const QCommandLineOption classifier("classifier",
                                      "With --detect dbscan: detect over the range, the proposals labelled on the RGB "
                                      "frames by this HOG-SVM model (saccade-cli train-detector).",
                                      "MODEL");
  const QCommandLineOption ttc("ttc",
                               "Estimate the time to collision at the playhead with this method: ettc, ettc-cmax, "
                               "cmax-affine, cmax-tv-affine, scaling or rgb-foe.",
                               "METHOD");
  const QCommandLineOption rep("representation", "Event view: polarity, count, time-surface, mreq, linear-time-surface or iwe.", "NAME");
  const QCommandLineOption save_session("save-session",
                                        "Once loaded, save the workspace as this session file (with the view the "
                                        "other options set up).",
                                        "SESSION");
  const QCommandLineOption no_autosave("no-autosave", "Do not autosave the session file of the workspace.");
  const QCommandLineOption follow("follow",
                                  "FILE is still being written (RAW, AEDAT 4.0 / 2.0, CSV): follow it in Live mode, "
                                  "the view growing with the file.");
  const QCommandLineOption wait("wait-s", "With --screenshot / --quit: wait this long after loading first (a live view filling).",
                                "S", "0");
  const QCommandLineOption record("record", "Record the live stream (or followed file) to this file (.raw, .csv, .h5).",
                                  "FILE");
  p.addOptions({demo, mode, at, shot, quit, size, outside, detect, classifier, ttc, rep, save_session, no_autosave,
                follow, record, wait});
  *help_shown = false;
  if (!p.parse(arguments)) {
    *error = p.errorText();
    return false;
  }
  if (p.isSet("help")) {
    *help_shown = true;
    *error = p.helpText();
    return false;
  }
  if (p.isSet("version")) {
    *help_shown = true;
    *error = QString("saccade %1\n").arg(kVersion);
    return false;
  }
  const QStringList pos = p.positionalArguments();
  if (pos.size() > 1) {
    *error = "expected at most one SESSION or FILE, got " + QString::number(pos.size());
    return false;
  }
  if (!pos.isEmpty()) o->input = pos.front();
  o->demo_scenario = p.value(demo);
  const auto m = ParseMode(p.value(mode));
  if (!m) {
    *error = "--mode '" + p.value(mode) + "' is not one of inspect, calibrate, annotate, demo";
    return false;
  }
  o->mode = *m;
  o->mode_given = p.isSet(mode);
  if (p.isSet(at)) {
    bool ok = false;
    const qint64 t = p.value(at).toLongLong(&ok);
    if (!ok) {
      *error = "--at '" + p.value(at) + "' is not a whole number of microseconds";
      return false;
    }
    o->at_us = t;
  }
  o->follow = p.isSet(follow);
  {
    bool ok = false;
    o->wait_s = p.value(wait).toDouble(&ok);
    if (!ok || o->wait_s < 0) {
      *error = "--wait-s '" + p.value(wait) + "' is not a number of seconds";
      return false;
    }
  }
  o->record = p.value(record);
  if ((o->follow || !o->record.isEmpty()) && o->input.isEmpty()) {
    *error = QString(o->follow ? "--follow" : "--record") + " needs a FILE or tcp://HOST:PORT to read";
    return false;
  }
  o->screenshot_path = p.value(shot);
  o->quit = p.isSet(quit);
  o->save_session = p.value(save_session);
  o->autosave = !p.isSet(no_autosave) && !o->quit;
  o->allow_outside_paths = p.isSet(outside);
  if (p.isSet(detect)) {
    const QString d = p.value(detect);
    if (d != "dbscan" && d != "mreq" && d != "fast" && d != "falanga") {
      *error = "--detect '" + d + "' is not one of dbscan, mreq, fast, falanga";
      return false;
    }
    o->detect = d;
  }
  if (p.isSet(ttc)) {
    const QString m = p.value(ttc);
    if (!ttc::ParseTtcMethod(m.toStdString())) {
      *error = "--ttc '" + m + "' is not one of ettc, ettc-cmax, cmax-affine, cmax-tv-affine, scaling, rgb-foe";
      return false;
    }
    o->ttc = m;
  }
  if (p.isSet(classifier)) {
    if (o->detect != "dbscan") {
      *error = "--classifier needs --detect dbscan";
      return false;
    }
    o->classifier = p.value(classifier);
  }
  if (p.isSet(rep)) {
    const QString r = p.value(rep);
    if (r != "mreq" && r != "iwe" && !repr::ParseRepresentation(r.toStdString()).ok()) {
      *error = "--representation '" + r + "' is not one of polarity, count, time-surface, mreq, linear-time-surface, iwe";
      return false;
    }
    o->representation = r;
  }
  const QStringList wh = p.value(size).split('x');
  bool okw = false, okh = false;
  if (wh.size() == 2) o->window_size = QSize(wh[0].toInt(&okw), wh[1].toInt(&okh));
  if (!okw || !okh || o->window_size.width() < 320 || o->window_size.height() < 240) {
    *error = "--size '" + p.value(size) + "' must be WIDTHxHEIGHT, at least 320x240";
    return false;
  }
  return true;
}

}  // namespace saccade::app
