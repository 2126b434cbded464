#include "calibration/corner_truth.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/io/csv_table.h"

namespace saccade::calib {

namespace {

Status Column(const io::CsvTable& t, const char* name, int* col) {
  auto c = t.require({name});
  if (!c.ok()) return c.status();
  *col = *c;
  return Status::Ok();
}

Status Number(const io::CsvTable& t, size_t row, int col, double* v) {
  auto n = t.number(row, col);
  if (!n.ok()) return n.status();
  *v = *n;
  return Status::Ok();
}

}  // namespace

Result<std::vector<TruePose>> ReadCornerTruth(const std::string& poses_csv,
                                              const std::string& corners_csv) {
  auto poses = io::CsvTable::Read(poses_csv);
  if (!poses.ok()) return poses.status();
  auto corners = io::CsvTable::Read(corners_csv);
  if (!corners.ok()) return corners.status();
  int pc = 0;
  SACCADE_RETURN_IF_ERROR(Column(*poses, "pose", &pc));
  int t0c = 0;
  SACCADE_RETURN_IF_ERROR(Column(*poses, "t_still_begin_us", &t0c));
  int t1c = 0;
  SACCADE_RETURN_IF_ERROR(Column(*poses, "t_still_end_us", &t1c));
  std::map<long, size_t> index;
  std::vector<TruePose> out;
  for (size_t r = 0; r < poses->rows(); ++r) {
    double id = 0;
    SACCADE_RETURN_IF_ERROR(Number(*poses, r, pc, &id));
    double t0 = 0;
    SACCADE_RETURN_IF_ERROR(Number(*poses, r, t0c, &t0));
    double t1 = 0;
    SACCADE_RETURN_IF_ERROR(Number(*poses, r, t1c, &t1));
    if (t1 < t0 || !std::isfinite(id))
      return Status::BadInput(poses_csv + " line " + std::to_string(poses->line(r)) +
                              ": the still interval ends before it begins");
    index[std::lround(id)] = out.size();
    TruePose p;
    p.t0_us = std::llround(t0);
    p.t1_us = std::llround(t1);
    out.push_back(p);
  }
  int cp = 0;
  SACCADE_RETURN_IF_ERROR(Column(*corners, "pose", &cp));
  int cc = 0;
  SACCADE_RETURN_IF_ERROR(Column(*corners, "camera", &cc));
  int ci = 0;
  SACCADE_RETURN_IF_ERROR(Column(*corners, "corner", &ci));
  int cx = 0;
  SACCADE_RETURN_IF_ERROR(Column(*corners, "x", &cx));
  int cy = 0;
  SACCADE_RETURN_IF_ERROR(Column(*corners, "y", &cy));
  for (size_t r = 0; r < corners->rows(); ++r) {
    const std::string where = corners_csv + " line " + std::to_string(corners->line(r));
    double id = 0;
    SACCADE_RETURN_IF_ERROR(Number(*corners, r, cp, &id));
    double k = 0;
    SACCADE_RETURN_IF_ERROR(Number(*corners, r, ci, &k));
    double x = 0;
    SACCADE_RETURN_IF_ERROR(Number(*corners, r, cx, &x));
    double y = 0;
    SACCADE_RETURN_IF_ERROR(Number(*corners, r, cy, &y));
    const auto it = index.find(std::lround(id));
    if (it == index.end())
      return Status::BadInput(where + ": pose " + std::to_string(std::lround(id)) + " is not in " +
                              poses_csv);
    const std::string& cam = corners->text(r, cc);
    if (cam != "event" && cam != "rgb")
      return Status::BadInput(where + ": camera '" + cam + "' is not event or rgb");
    if (k < 0 || k > 10000) return Status::BadInput(where + ": corner index out of range");
    auto& v = cam == "event" ? out[it->second].event : out[it->second].rgb;
    const size_t n = static_cast<size_t>(std::lround(k));
    if (v.size() <= n) v.resize(n + 1, cv::Point2f(NAN, NAN));
    v[n] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
  }
  return out;
}

namespace {

struct Accumulator {
  double sum2 = 0, max = 0;
  cv::Point2d bias;
  size_t n = 0, views = 0;
  // Adds a view, in whichever of the two orders matches the truth.
  void add(const std::vector<cv::Point2f>& found, const std::vector<cv::Point2f>& truth) {
    if (found.size() != truth.size() || found.empty()) return;
    for (const auto& t : truth)
      if (!std::isfinite(t.x)) return;
    double direct = 0, reversed = 0;
    const size_t m = found.size();
    for (size_t k = 0; k < m; ++k) {
      direct += cv::norm(found[k] - truth[k]);
      reversed += cv::norm(found[m - 1 - k] - truth[k]);
    }
    const bool rev = reversed < direct;
    for (size_t k = 0; k < m; ++k) {
      const cv::Point2f e = (rev ? found[m - 1 - k] : found[k]) - truth[k];
      sum2 += e.dot(e);
      max = std::max(max, static_cast<double>(cv::norm(e)));
      bias += cv::Point2d(e.x, e.y);
      ++n;
    }
    ++views;
  }
};

}  // namespace

CornerError CornerErrors(const std::vector<PosePair>& poses, const std::vector<TruePose>& truth) {
  Accumulator ev, rgb;
  for (const auto& p : poses) {
    const TruePose* best = nullptr;
    int64_t best_overlap = 0;
    for (const auto& t : truth) {
      const int64_t o = std::min(t.t1_us, p.still.t1_us) - std::max(t.t0_us, p.still.t0_us);
      if (o > best_overlap) best_overlap = o, best = &t;
    }
    if (!best) continue;
    if (p.event.found) ev.add(p.event.corners, best->event);
    if (p.rgb.found) rgb.add(p.rgb.corners, best->rgb);
  }
  CornerError e;
  const auto fill = [](const Accumulator& a, double* rms, double* mx, size_t* views,
                       cv::Point2d* bias) {
    *rms = a.n ? std::sqrt(a.sum2 / static_cast<double>(a.n)) : 0.0;
    *mx = a.max;
    *views = a.views;
    *bias = a.n ? a.bias / static_cast<double>(a.n) : cv::Point2d();
  };
  fill(ev, &e.event_rms_px, &e.event_max_px, &e.event_views, &e.event_bias_px);
  fill(rgb, &e.rgb_rms_px, &e.rgb_max_px, &e.rgb_views, &e.rgb_bias_px);
  return e;
}

}  // namespace saccade::calib
