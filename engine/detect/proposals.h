// Paper 001's event region proposals over a recording: the events of each
// window (33,333 us, the RGB frame period, by default) clustered by DBSCAN, one
// box per cluster, with the time each window took.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/detect/dbscan.h"
#include "engine/io/boxes.h"

namespace saccade::detect {

struct ProposalOptions {
  EventClusterParams cluster;
  int64_t window_us = 33333;
  int64_t step_us = 0;  // between window ends; 0 = window_us
  int64_t from_us = INT64_MIN, to_us = INT64_MAX;  // window ends lie in [from + window, to]
};

struct WindowProposals {
  int64_t t_us = 0;  // end of the window (exclusive)
  size_t events = 0;
  size_t active_pixels = 0;
  std::vector<ClusterBox> boxes;
  double cluster_ms = 0;  // accumulate + DBSCAN + boxes
};

// Window ends at from + window, then every step, up to `to`.
std::vector<int64_t> WindowEnds(const EventSpan& events, const ProposalOptions& opt);

Result<std::vector<WindowProposals>> RunProposals(const EventSpan& events, int width, int height,
                                                  const ProposalOptions& opt, const Progress& progress = Progress());

// Proposal boxes as the boxes CSV writes them: class "object", score
// pixels / (pixels + 100) so that larger clusters rank first, camera "event".
std::vector<io::Box> ProposalBoxes(const std::vector<WindowProposals>& windows);

}  // namespace saccade::detect
