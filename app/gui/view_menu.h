// The View menu's event-view entries: the event window (by time or by event
// count, as Metavision Studio's accumulation time and jAER's frame by events)
// and the overlay toggles. Actions carry object names ("window-10ms",
// "window-50000ev", "overlay-gt", ...) so that sessions and tests find them.
#pragma once

#include <functional>
#include <string>
#include <nlohmann/json.hpp>

class QMenu;
class QRect;
class QWidget;

namespace saccade::app {

class SequenceViews;

// View > Event representation: polarity, count, time surface (F6..F8), paper
// 002's MREQ image (F9), paper 000's linear time surface (F10) and the image of
// warped events by the TTC estimate's motion (F11); actions "rep-<name>".
// `changed` after the user picks one.
void AddRepresentationMenu(QMenu* view, SequenceViews* views, const std::function<void()>& changed);

// Adds the entries to `view`; `changed` is called when the user picks one.
void AddEventViewMenus(QMenu* view, SequenceViews* views, const std::function<void()>& changed);

// View > Region of interest: how to draw it, "roi-clear", and "roi-to-ttc",
// which hands the ROI to `use_as_ttc_box` (the TTC panel's fixed box).
void AddRoiMenu(QMenu* view, QWidget* parent, SequenceViews* views, const std::function<void(const QRect&)>& use_as_ttc_box,
                const std::function<void()>& changed);

// View > 3-D view: colour the cloud by polarity or by time ("cloud-polarity",
// "cloud-time"), and reset its camera (`reset`).
void Add3dViewMenu(QMenu* view, SequenceViews* views, const std::function<void()>& reset,
                   const std::function<void()>& changed);

// View > Stream time offsets > RGB frames / Depth / IMU / Odometry: the user
// aligns streams recorded on another clock by hand (paper 001 had to); actions
// "<role>-offset"; `changed(role)` after a new offset is applied.
void AddStreamOffsetActions(QMenu* view, QWidget* parent, SequenceViews* views,
                            const std::function<void(const std::string&)>& changed);

// The window and overlays as a session keeps them, and back (through the
// actions under `window`, so that the menu shows what is applied).
nlohmann::json CaptureEventView(const SequenceViews& views);
void RestoreEventView(QWidget* window, SequenceViews* views, const nlohmann::json& state);

}  // namespace saccade::app
