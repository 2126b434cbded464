#include "engine/detect/proposals.h"

#include <algorithm>
#include <chrono>

namespace saccade::detect {

std::vector<int64_t> WindowEnds(const EventSpan& events, const ProposalOptions& opt) {
  std::vector<int64_t> ends;
  if (events.empty() || opt.window_us <= 0) return ends;
  const TimeRange r = events.time_range();
  const int64_t step = opt.step_us > 0 ? opt.step_us : opt.window_us;
  const int64_t first = std::max(r.begin_us, opt.from_us) + opt.window_us;
  const int64_t last = std::min(r.end_us, opt.to_us);
  for (int64_t t = first; t <= last; t += step) ends.push_back(t);
  return ends;
}

Result<std::vector<WindowProposals>> RunProposals(const EventSpan& events, int width, int height,
                                                  const ProposalOptions& opt, const Progress& progress) {
  if (width <= 0 || height <= 0) return Status::InvalidArgument("region proposals need the sensor size");
  if (opt.window_us <= 0 || opt.step_us < 0) return Status::InvalidArgument("the window must be positive and the step not negative");
  if (opt.cluster.dbscan.eps <= 0 || opt.cluster.dbscan.min_pts < 1)
    return Status::InvalidArgument("DBSCAN needs eps > 0 and minPts >= 1");
  const std::vector<int64_t> ends = WindowEnds(events, opt);
  EventClusterer clusterer(width, height);
  std::vector<WindowProposals> out;
  out.reserve(ends.size());
  for (size_t i = 0; i < ends.size(); ++i) {
    if (!progress.report(static_cast<double>(i) / static_cast<double>(ends.size()), "clustering events"))
      return Status::Cancelled();
    WindowProposals w;
    w.t_us = ends[i];
    const EventSpan win = events.slice(ends[i] - opt.window_us, ends[i]);
    const auto t0 = std::chrono::steady_clock::now();
    w.boxes = clusterer.Run(win, opt.cluster);
    w.cluster_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    w.events = win.size();
    w.active_pixels = clusterer.active().size();
    out.push_back(std::move(w));
  }
  progress.report(1.0, "clustering events");
  return out;
}

std::vector<io::Box> ProposalBoxes(const std::vector<WindowProposals>& windows) {
  std::vector<io::Box> out;
  for (const WindowProposals& w : windows)
    for (const ClusterBox& c : w.boxes) {
      io::Box b;
      b.t_us = w.t_us;
      b.label = "object";
      b.x = c.x0, b.y = c.y0, b.w = c.width(), b.h = c.height();
      b.score = c.pixels / (c.pixels + 100.0);
      b.camera = "event";
      out.push_back(b);
    }
  return out;
}

}  // namespace saccade::detect
