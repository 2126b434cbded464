#include "app/gui/view_menu.h"

#include <QAction>
#include <QActionGroup>
#include <QInputDialog>
#include <QMessageBox>
#include <algorithm>
#include <cmath>
#include <QRect>
#include <QMenu>
#include <QWidget>

#include "app/gui/sequence_views.h"
#include "engine/repr/event_frame.h"

namespace saccade::app {

namespace {

using Overlay = SequenceViews::Overlay;

struct OverlayEntry {
  Overlay overlay;
  const char* key;   // in the session and the action's name
  const char* text;
};
constexpr OverlayEntry kOverlays[] = {
    {Overlay::kGroundTruth, "gt", "&Ground-truth boxes"},
    {Overlay::kAnnotations, "annotations", "&Annotation boxes"},
    {Overlay::kPipelines, "pipelines", "&Pipeline results (TTC region and FoE, detections, tracks)"},
    {Overlay::kInsets, "insets", "Pipeline &insets (IWE, detection image)"},
};

const std::pair<const char*, const char*> kPalettes[] = {
    {"&Dark (Metavision)", "dark"}, {"&Light (Metavision)", "light"}, {"&Cool-warm", "coolwarm"}, {"&Grey", "gray"}};

QString WindowName(int64_t us, int64_t events) {
  return events > 0 ? QString("window-%1ev").arg(events) : QString("window-%1us").arg(us);
}

}  // namespace

void AddRepresentationMenu(QMenu* view, SequenceViews* views, const std::function<void()>& changed) {
  QMenu* reps = view->addMenu("Event &representation");
  auto* group = new QActionGroup(reps);
  const auto add = [&](const QString& text, const QString& name, int key, std::function<void()> apply) {
    QAction* a = reps->addAction(text);
    a->setCheckable(true);
    a->setShortcut(QKeySequence(key));  // from F6: F5 is Reload
    a->setObjectName("rep-" + name);
    group->addAction(a);
    QObject::connect(a, &QAction::triggered, reps, [apply, changed] {
      apply();
      changed();
    });
    return a;
  };
  using repr::Representation;
  int key = Qt::Key_F6;
  for (Representation r : {Representation::kPolarity, Representation::kCount, Representation::kTimeSurface})
    add(repr::RepresentationName(r), repr::RepresentationName(r), key++, [views, r] { views->set_representation(r); })
        ->setChecked(r == Representation::kPolarity);
  add("MREQ image (paper 002)", "mreq", key++, [views] { views->set_mreq_representation(); });
  add("Linear time surface (paper 000)", repr::RepresentationName(Representation::kLinearTimeSurface), key++,
      [views] { views->set_representation(Representation::kLinearTimeSurface); });
  add("Image of warped events (TTC motion)", "iwe", key++, [views] { views->set_iwe_representation(); });
}

void AddEventViewMenus(QMenu* view, SequenceViews* views, const std::function<void()>& changed) {
  QMenu* window = view->addMenu("Event &window");
  auto* group = new QActionGroup(window);
  const auto add = [&](const QString& text, int64_t us, int64_t events) {
    QAction* a = window->addAction(text);
    a->setCheckable(true);
    a->setObjectName(WindowName(us, events));
    a->setChecked(events == 0 && us == views->window_us() && views->window_events() == 0);
    group->addAction(a);
    QObject::connect(a, &QAction::triggered, window, [views, us, events, changed] {
      if (events > 0) views->set_window_events(events);
      else views->set_window_us(us);
      changed();
    });
  };
  for (int64_t ms : {1, 5, 10, 20, 33, 50, 100, 200}) add(QString("%1 ms").arg(ms), ms * 1000, 0);
  window->addSeparator();
  for (int64_t n : {10000, 50000, 100000, 500000}) add(QString("last %1 k events").arg(n / 1000), 0, n);

  QMenu* palettes = view->addMenu("&Palette");
  auto* pgroup = new QActionGroup(palettes);
  for (const auto& [text, key] : kPalettes) {
    QAction* a = palettes->addAction(text);
    a->setCheckable(true);
    a->setObjectName(QString("palette-") + key);
    const repr::Palette p = *repr::ParsePalette(key);
    a->setChecked(p == views->palette());
    pgroup->addAction(a);
    QObject::connect(a, &QAction::triggered, palettes, [views, p, changed] {
      views->set_palette(p);
      changed();
    });
  }

  QMenu* noise = view->addMenu("&Noise filter");
  const auto filter = [&](const QString& text, const char* name, bool repr::NoiseFilterOptions::*flag) {
    QAction* a = noise->addAction(text);
    a->setCheckable(true);
    a->setObjectName(name);
    QObject::connect(a, &QAction::toggled, noise, [views, flag, changed](bool on) {
      repr::NoiseFilterOptions o = views->noise_filter();
      o.*flag = on;
      views->set_noise_filter(o);
      changed();
    });
  };
  filter("&Background activity (a neighbour within 2 ms)", "noise-background-activity",
         &repr::NoiseFilterOptions::background_activity);
  filter("&Refractory (1 ms per pixel)", "noise-refractory", &repr::NoiseFilterOptions::refractory);

  QMenu* overlays = view->addMenu("&Overlays");
  for (const auto& e : kOverlays) {
    QAction* a = overlays->addAction(e.text);
    a->setCheckable(true);
    a->setChecked(views->overlay_visible(e.overlay));
    a->setObjectName(QString("overlay-") + e.key);
    const Overlay o = e.overlay;
    QObject::connect(a, &QAction::toggled, overlays, [views, o, changed](bool on) {
      views->set_overlay_visible(o, on);
      changed();
    });
  }
}

void AddRoiMenu(QMenu* view, QWidget* parent, SequenceViews* views, const std::function<void(const QRect&)>& use_as_ttc_box,
                const std::function<void()>& changed) {
  QMenu* menu = view->addMenu("Region of &interest");
  menu->addAction("Draw: Shift + drag in the event view")->setEnabled(false);
  QAction* clear = menu->addAction("&Clear ROI");
  clear->setObjectName("roi-clear");
  QObject::connect(clear, &QAction::triggered, menu, [views, changed] {
    views->set_roi(std::nullopt);
    changed();
  });
  QAction* ttc = menu->addAction("Use the ROI as the &TTC target box");
  ttc->setObjectName("roi-to-ttc");
  QObject::connect(ttc, &QAction::triggered, menu, [parent, views, use_as_ttc_box] {
    if (!views->roi()) {
      QMessageBox::information(parent, "Region of interest", "Draw a region first: Shift + drag in the event view.");
      return;
    }
    use_as_ttc_box(*views->roi());
  });
}

void Add3dViewMenu(QMenu* view, SequenceViews* views, const std::function<void()>& reset,
                   const std::function<void()>& changed) {
  QMenu* menu = view->addMenu("&3-D view");
  auto* group = new QActionGroup(menu);
  for (const bool by_time : {false, true}) {
    QAction* a = menu->addAction(by_time ? "Colour by &time" : "Colour by &polarity");
    a->setCheckable(true);
    a->setChecked(by_time == views->cloud_color_by_time());
    a->setObjectName(by_time ? "cloud-time" : "cloud-polarity");
    group->addAction(a);
    QObject::connect(a, &QAction::triggered, menu, [views, by_time, changed] {
      views->set_cloud_color_by_time(by_time);
      changed();
    });
  }
  menu->addSeparator();
  menu->addAction("&Reset camera", menu, reset);
}

void AddStreamOffsetActions(QMenu* view, QWidget* parent, SequenceViews* views,
                            const std::function<void(const std::string&)>& changed) {
  struct Stream {
    const char* role;
    const char* text;
    const char* name;  // in the dialogs
    bool (*present)(const Sequence&);
  };
  static const Stream kStreams[] = {
      {"frames", "&RGB frames...", "RGB", [](const Sequence& s) { return s.frames != nullptr; }},
      {"depth", "&Depth...", "depth", [](const Sequence& s) { return s.depth != nullptr; }},
      {"imu", "&IMU...", "IMU", [](const Sequence& s) { return !s.imu.empty(); }},
      {"odometry", "&Odometry...", "odometry", [](const Sequence& s) { return !s.odometry.empty(); }},
  };
  QMenu* menu = view->addMenu("Stream time &offsets");
  for (const Stream& st : kStreams) {
    QAction* a = menu->addAction(st.text);
    a->setObjectName(QString(st.role) + "-offset");
    QObject::connect(a, &QAction::triggered, parent, [parent, views, changed, &st] {
      const QString title = QString("%1 stream time offset").arg(st.name);
      if (!views->sequence() || !st.present(*views->sequence())) {
        QMessageBox::information(parent, title, QString("This sequence has no %1 stream.").arg(st.name));
        return;
      }
      const std::string role = st.role;
      const int64_t rig = role == "frames" ? views->frame_shift_us() - views->frames_offset_us() : 0;
      bool ok = false;
      const double ms = QInputDialog::getDouble(
          parent, title,
          QString("Milliseconds added to the %1 timestamps to put them on the event timeline%2:")
              .arg(st.name)
              .arg(rig != 0 ? QString(" (on top of the rig's %1 ms)").arg(rig / 1000.0) : QString()),
          views->stream_offset_us(role) / 1000.0, -kMaxStreamOffsetUs / 1000.0, kMaxStreamOffsetUs / 1000.0, 3, &ok);
      if (!ok) return;
      views->set_stream_offset_us(role, static_cast<int64_t>(std::llround(ms * 1000.0)));
      changed(role);
    });
  }
}

nlohmann::json CaptureEventView(const SequenceViews& views) {
  nlohmann::json overlays = nlohmann::json::object();
  for (const auto& e : kOverlays) overlays[e.key] = views.overlay_visible(e.overlay);
  std::string palette = "dark";
  for (const auto& [text, key] : kPalettes)
    if (*repr::ParsePalette(key) == views.palette()) palette = key;
  return {{"window_us", views.window_us()},
          {"window_events", views.window_events()},
          {"palette", palette},
          {"cloud_color", views.cloud_color_by_time() ? "time" : "polarity"},
          {"roi", views.roi() ? nlohmann::json::array({views.roi()->left(), views.roi()->top(),
                                                       views.roi()->left() + views.roi()->width(),
                                                       views.roi()->top() + views.roi()->height()})
                              : nlohmann::json()},
          {"noise", {{"background_activity", views.noise_filter().background_activity},
                     {"refractory", views.noise_filter().refractory}}},
          {"overlays", overlays}};
}

void RestoreEventView(QWidget* window, SequenceViews* views, const nlohmann::json& state) {
  if (!state.is_object()) return;
  const auto integer = [&](const char* key) -> int64_t {
    const auto it = state.find(key);
    return it != state.end() && it->is_number_integer() ? it->get<int64_t>() : -1;
  };
  const int64_t us = integer("window_us"), events = integer("window_events");
  if (events > 0 || us > 0) {
    if (QAction* a = window->findChild<QAction*>(WindowName(us, events))) {
      a->setChecked(true);
    } else {
      // A value the menu does not offer: applied, with no entry checked.
      for (QAction* other : window->findChildren<QAction*>())
        if (other->objectName().startsWith("window-")) other->setChecked(false);
    }
    if (events > 0) views->set_window_events(events);
    else views->set_window_us(us);
  }
  if (const auto it = state.find("palette"); it != state.end() && it->is_string())
    if (QAction* a = window->findChild<QAction*>("palette-" + QString::fromStdString(it->get<std::string>()))) a->trigger();
  if (const auto it = state.find("roi"); it != state.end()) {
    // Four whole pixel coordinates x0, y0, x1, y1 (set_roi clips them to the sensor); anything else: none.
    std::optional<QRect> roi;
    if (it->is_array() && it->size() == 4 &&
        std::all_of(it->begin(), it->end(), [](const nlohmann::json& v) {
          return v.is_number_integer() && std::llabs(v.get<int64_t>()) <= 1 << 20;
        })) {
      const int x0 = (*it)[0].get<int>(), y0 = (*it)[1].get<int>(), x1 = (*it)[2].get<int>(), y1 = (*it)[3].get<int>();
      if (x1 > x0 && y1 > y0) roi = QRect(x0, y0, x1 - x0, y1 - y0);
    }
    views->set_roi(roi);
  }
  if (const auto it = state.find("cloud_color"); it != state.end() && it->is_string())
    if (QAction* a = window->findChild<QAction*>("cloud-" + QString::fromStdString(it->get<std::string>()))) a->trigger();
  if (const auto it = state.find("noise"); it != state.end() && it->is_object())
    for (const auto& [key, name] : {std::pair<const char*, const char*>{"background_activity", "noise-background-activity"},
                                    {"refractory", "noise-refractory"}})
      if (const auto v = it->find(key); v != it->end() && v->is_boolean())
        if (QAction* a = window->findChild<QAction*>(name)) a->setChecked(v->get<bool>());
  if (const auto it = state.find("overlays"); it != state.end() && it->is_object())
    for (const auto& e : kOverlays)
      if (const auto v = it->find(e.key); v != it->end() && v->is_boolean()) {
        if (QAction* a = window->findChild<QAction*>(QString("overlay-") + e.key)) a->setChecked(v->get<bool>());
        views->set_overlay_visible(e.overlay, v->get<bool>());
      }
}

}  // namespace saccade::app
