#include "engine/ttc/ttc_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace saccade::ttc {

const char* TtcMethodName(TtcMethod m) {
  switch (m) {
    case TtcMethod::kEttc: return "ettc";
    case TtcMethod::kEttcCmax: return "ettc-cmax";
    case TtcMethod::kCmaxAffine: return "cmax-affine";
    case TtcMethod::kCmaxTvAffine: return "cmax-tv-affine";
    case TtcMethod::kScaling: return "scaling";
    case TtcMethod::kRgb: return "rgb-foe";
  }
  return "?";
}

std::vector<TtcMethod> AllTtcMethods() {
  return {TtcMethod::kEttc, TtcMethod::kEttcCmax, TtcMethod::kCmaxAffine, TtcMethod::kCmaxTvAffine,
          TtcMethod::kScaling, TtcMethod::kRgb};
}

std::optional<TtcMethod> ParseTtcMethod(const std::string& name) {
  for (TtcMethod m : AllTtcMethods())
    if (name == TtcMethodName(m)) return m;
  return std::nullopt;
}

std::string TtcCsvHeader() {
  return "t_us,ttc_s,a_x,a_y,a_z,iwe_contrast,n_events,runtime_ms,valid,fallback_ttc_s,reason";
}

std::string TtcCsvRow(const TtcEstimate& e) {
  std::ostringstream s;
  s << std::setprecision(9) << e.t_us << ',';
  if (e.valid) {
    if (std::isfinite(e.ttc_s) && e.ttc_s > 0) s << e.ttc_s;
    s << ',';
    if (e.has_foe) s << e.a.x() << ',' << e.a.y();
    else s << ',';
    s << ',' << e.a.z() << ',';
    if (std::isfinite(e.iwe_contrast)) s << e.iwe_contrast;
  } else {
    s << ",,,,";
  }
  s << ',' << e.n_events << ',' << std::setprecision(6) << e.runtime_ms << ',' << (e.valid ? 1 : 0) << ',';
  if (e.fallback && std::isfinite(e.ttc_s)) s << std::setprecision(9) << e.ttc_s;
  s << ',';
  // The reason is free text; commas become semicolons so that the row stays one field a column.
  for (char c : e.reason) s << (c == ',' ? ';' : c);
  return s.str();
}

TtcRunner::TtcRunner(TtcInputs inputs, TtcRunOptions options) : in_(std::move(inputs)), opt_(std::move(options)) {}

bool TtcRunner::GatherWindow(int64_t begin_us, int64_t end_us, size_t max_events, motion::WindowEvents* out,
                             motion::PixelRoi* roi) const {
  thread_local std::vector<Event> picked;
  picked.clear();
  const int W = in_.undistorter.width(), H = in_.undistorter.height();
  // Walk back from the end one millisecond at a time, with that millisecond's box.
  for (int64_t t1 = end_us; t1 > begin_us; t1 -= 1000) {
    const int64_t t0 = std::max(begin_us, t1 - 1000);
    const auto box = in_.track.at((t0 + t1) / 2);
    if (!box) continue;
    const Rect outer = box->shrunk(opt_.box_shrink);
    const Rect inner = box->shrunk(opt_.inner_fraction);
    const bool annulus = opt_.inner_fraction > 0;
    for (const Event& e : in_.events.slice(t0, t1)) {
      if (e.x >= W || e.y >= H || !outer.contains(e.x, e.y)) continue;
      if (annulus && inner.contains(e.x, e.y)) continue;
      picked.push_back(e);
    }
    if (max_events > 0 && picked.size() >= max_events) break;
  }
  if (picked.empty()) return false;
  if (opt_.max_events > 0 && picked.size() > opt_.max_events) {
    // Even thinning keeps every part of the window; deterministic.
    const double stride = static_cast<double>(picked.size()) / static_cast<double>(opt_.max_events);
    for (size_t i = 0; i < opt_.max_events; ++i) picked[i] = picked[static_cast<size_t>(static_cast<double>(i) * stride)];
    picked.resize(opt_.max_events);
  }
  int64_t tmin = INT64_MAX, tmax = INT64_MIN;
  for (const Event& e : picked) {
    tmin = std::min(tmin, e.t_us);
    tmax = std::max(tmax, e.t_us);
  }
  out->clear();
  out->frame = in_.undistorter.frame();
  out->image_width = W;
  out->image_height = H;
  out->t_ref_us = (tmin + tmax) / 2;
  out->span_s = static_cast<double>(tmax - tmin) * 1e-6;
  out->reserve(picked.size());
  // Oldest first, as the events were recorded.
  for (auto it = picked.rbegin(); it != picked.rend(); ++it)
    out->push(in_.undistorter.normalised(it->x, it->y), static_cast<float>(static_cast<double>(out->t_ref_us - it->t_us) * 1e-6),
              it->polarity ? int8_t{1} : int8_t{-1});
  motion::SortByRow(out);
  const auto box = in_.track.at(out->t_ref_us);
  if (!box) return false;
  *roi = motion::PixelRoi{static_cast<int>(std::floor(box->x0)), static_cast<int>(std::floor(box->y0)),
                          static_cast<int>(std::ceil(box->x1)), static_cast<int>(std::ceil(box->y1))}
             .grown(opt_.roi_margin_px)
             .clipped(W, H);
  return !roi->empty();
}

namespace {

// Divergence candidates (1/s) for the CMax methods' coarse start: slow looming
// (landing, distant targets: TTC 10-100 s) up to imminent collisions.
std::vector<double> DivergenceGrid() { return {-0.5, 0, 0.02, 0.05, 0.1, 0.25, 0.5, 1, 2, 4}; }

// No estimate, with the reason in *why when asked for.
std::optional<TtcEstimate> NoEstimate(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return std::nullopt;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// The reason of a CMax solve that stopped before meeting its tolerances.
std::string CmaxNotConverged(const motion::CmaxResult& r) {
  std::string why = r.termination;
  std::replace(why.begin(), why.end(), '\n', ' ');
  return "CMax did not converge after " + std::to_string(r.iterations) + " iterations" +
         (why.empty() ? std::string() : " (" + why + ")");
}

// ettc's estimate: its registration on the LTS, or the linear estimate the
// registration started from when that one's warp sharpens the window's events more
// (*how says which). On sparse windows the LTS (each pixel's latest event) drags the
// registration towards faster expansion, and the linear estimate is the sharper (on
// ventral-landing's first six batches, where it is also the closer to the truth); on
// dense ones the registration improves the linear step, as paper 000 has it.
Eigen::Vector3d SharperEttc(motion::ContrastFunction& fn, const EttcEstimate& est, std::string* how,
                            std::optional<double>* contrast) {
  if (!est.ok || !est.registration.ok || est.a == est.a_linear) return est.a;
  const double linear = fn.Evaluate(est.a_linear.data()), registered = fn.Evaluate(est.a.data());
  *how = linear > registered ? "kept the linear estimate (sharper)" : "applied";
  *contrast = std::max(linear, registered);
  return linear > registered ? est.a_linear : est.a;
}

// ettc's motion: the sharper of the linear and the registered estimate, then its
// magnitude from the sharpest warp along it (scale_search.h), both judged by the
// cheap unblurred sharpness (a whole-sensor batch: an eighth of a blurred variance).
Eigen::Vector3d SharpestEttc(const motion::WindowEvents& w, const motion::PixelRoi& roi, const EttcEstimate& est,
                             const ScaleSearchOptions& o, std::string* how, double* scale) {
  TvAffineSharpness sharpness(w, roi, o.max_events);
  Eigen::Vector3d a = est.a;
  std::optional<double> value;  // sharpness(a), once known
  if (est.registration.ok && est.a != est.a_linear) {
    const double linear = sharpness(est.a_linear), registered = sharpness(est.a);
    *how = linear > registered ? "kept the linear estimate (sharper)" : "applied";
    if (linear > registered) a = est.a_linear;
    value = std::max(linear, registered);
  }
  *scale = SharpestScale(sharpness, a, o, value).scale;
  return *scale * a;
}

bool DefaultContrast(const motion::ContrastOptions& o) {
  const motion::ContrastOptions d;
  return o.objective == d.objective && o.normalized == d.normalized && o.sigma_px == d.sigma_px;
}

}  // namespace

std::optional<TtcEstimate> TtcRunner::Estimate(const motion::WindowEvents& w, const motion::PixelRoi& roi) {
  TtcEstimate e;
  e.t_us = w.t_ref_us;
  e.n_events = w.size();
  const auto start = std::chrono::steady_clock::now();
  bool ok = false;
  // The time-variant affine contrast of the window in single precision, made once when
  // first needed: ettc's choice of estimate and the reported IWE contrast share it (a
  // whole-sensor function costs an event sort and image buffers, and each double
  // evaluation twice a float one). `known` is its value at e.a when already evaluated.
  std::optional<motion::ContrastFunction> tv_fn;
  const auto tv = [&]() -> motion::ContrastFunction& {
    motion::ContrastOptions o;
    o.single_precision = true;
    if (!tv_fn) tv_fn.emplace(w, motion::WarpModel{motion::WarpKind::kTimeVariantAffine}, roi, o);
    return *tv_fn;
  };
  std::optional<double> known;
  // The IWE contrast of a time-variant affine CMax result with the default options,
  // from its own (double) function.
  std::optional<double> cmax_iwe;
  // The grid is used with --grid, or always when `use_grid` says so.
  const auto cmax = [&](motion::WarpModel model, const double* theta0, std::vector<std::vector<double>> grid,
                        bool use_grid = false) {
    motion::ContrastFunction fn(w, model, roi, opt_.cmax.contrast);
    motion::CmaxOptions co = opt_.cmax;
    if (opt_.cmax_grid || use_grid) co.grid = std::move(grid);
    const auto r = motion::MaximizeContrast(fn, theta0, co);
    if (model.kind == motion::WarpKind::kTimeVariantAffine && DefaultContrast(opt_.cmax.contrast)) {
      const double zero[motion::kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
      const double identity = fn.Evaluate(zero);
      cmax_iwe = identity > 0 ? r.contrast / identity : r.contrast;
    }
    return r;
  };
  const double zero[motion::kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
  // A CMax result that never left its start is no estimate: the start's zero
  // motion would pass for a measured one.
  const auto cmax_ok = [&](const motion::CmaxResult& r) {
    if (!r.moved) e.reason = "CMax found no warp sharper than its start (contrast " + Fixed(r.start_contrast, 4) + ")";
    else if (!r.converged) e.reason = CmaxNotConverged(r);
    return r.moved && r.converged;
  };
  switch (opt_.method) {
    case TtcMethod::kEttc: {
      const EttcEstimate est = EstimateEttc(w, roi, opt_.ettc);
      // Normal flows that move only a few pixels over the window come out too fast:
      // there the magnitude is searched.
      const ScaleSearchOptions& so = opt_.ettc.scale_search;
      if (est.ok && so.iterations > 0 && est.flow_px < so.max_flow_px)
        e.a = SharpestEttc(w, roi, est, so, &e.registration, &e.scale);
      else
        e.a = SharperEttc(tv(), est, &e.registration, &known);
      ok = est.ok;
      e.reason = est.reason;
      e.normal_flow = est.normal_flow;
      break;
    }
    case TtcMethod::kEttcCmax: {
      const EttcEstimate est = EstimateEttc(w, roi, opt_.ettc);
      // From ettc's estimate; where the linear step failed, from the best point of
      // a coarse divergence grid (the result says which).
      const bool linear = est.ok;
      e.init = linear ? "linear" : "grid";
      e.normal_flow = est.normal_flow;
      std::optional<double> start_contrast;  // of the start, not of CMax's result
      const Eigen::Vector3d start = linear ? SharperEttc(tv(), est, &e.registration, &start_contrast) : est.a;
      const auto r = linear ? cmax({motion::WarpKind::kTimeVariantAffine}, start.data(), {})
                            : cmax({motion::WarpKind::kTimeVariantAffine}, zero, {{}, {}, DivergenceGrid()}, true);
      e.a = Eigen::Vector3d(r.theta[0], r.theta[1], r.theta[2]);
      // From ettc's estimate, CMax may rightly stay there; from the grid it must move.
      // Either way its solve must have converged.
      ok = linear ? r.converged : cmax_ok(r);
      if (linear && !r.converged) e.reason = CmaxNotConverged(r);
      break;
    }
    case TtcMethod::kCmaxTvAffine: {
      const auto r = cmax({motion::WarpKind::kTimeVariantAffine}, zero, {{}, {}, DivergenceGrid()});
      e.a = Eigen::Vector3d(r.theta[0], r.theta[1], r.theta[2]);
      ok = cmax_ok(r);
      break;
    }
    case TtcMethod::kCmaxAffine: {
      const auto r = cmax({motion::WarpKind::kAffine}, zero, {DivergenceGrid(), {}, {}, DivergenceGrid()});
      // Flow M p + b; in the time-variant affine terms a_xy = -b and a_z = trace / 2.
      e.a = Eigen::Vector3d(-r.theta[4], -r.theta[5], 0.5 * (r.theta[0] + r.theta[3]));
      ok = cmax_ok(r);
      break;
    }
    case TtcMethod::kScaling: {
      // Divergence about the optical axis (the focus of expansion of a camera moving
      // straight ahead), as the scaling model of ETTCM.
      motion::WarpModel m{motion::WarpKind::kScaling, 0, 0};
      const auto r = cmax(m, zero, {DivergenceGrid()});
      e.a = Eigen::Vector3d(r.theta[0] * m.cx, r.theta[0] * m.cy, r.theta[0]);
      ok = cmax_ok(r);
      break;
    }
    case TtcMethod::kRgb: return std::nullopt;
  }
  e.runtime_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  e.valid = ok && e.a.allFinite();
  if (ok && !e.a.allFinite()) e.reason = "the estimate is not a finite number";
  if (e.valid && cmax_iwe) {
    e.iwe_contrast = *cmax_iwe;
  } else if (e.valid) {
    // The variance at e.a over the identity warp's (1 where that is not positive).
    const double value = known ? *known : tv().Evaluate(e.a.data());
    const double identity = tv().Evaluate(zero);
    e.iwe_contrast = identity > 0 ? value / identity : value;
  }
  e.ttc_s = e.a.z() > 0 ? 1.0 / e.a.z() : std::numeric_limits<double>::infinity();
  return e;
}

std::optional<TtcEstimate> TtcRunner::EstimateRgb(int64_t t_end_us, std::string* why) {
  const auto none = [why](const std::string& r) { return NoEstimate(why, r); };
  if (!in_.frames || in_.frames->size() < 2) return none("rgb-foe needs at least two RGB frames");
  // Frames and their boxes are on the RGB clock; estimates go on the event timeline.
  const int64_t shift = in_.frames_shift_us;
  const size_t k = in_.frames->at_or_before(t_end_us - shift);
  if (k >= in_.frames->size() || k == 0) return none("no two RGB frames before this time");
  const auto& ts = in_.frames->timestamps();
  const auto b1 = in_.rgb_track.at(ts[k]);
  if (!b1) return none("the target has no RGB box at frame " + std::to_string(k));
  // The earlier frame: the latest one in which the box was smaller by min_growth
  // (a scale change of a few pixels is below what matched features resolve), at
  // most max_gap_us back, at least the previous frame.
  size_t j = k - 1;
  const double size1 = 0.5 * (b1->width() + b1->height());
  for (size_t c = k; c-- > 0;) {
    if (ts[k] - ts[c] > opt_.rgb.max_gap_us || ts[c] + shift < range_begin_us_) break;
    const auto bc = in_.rgb_track.at(ts[c]);
    if (!bc) break;
    j = c;
    if (size1 >= (1 + opt_.rgb.min_growth) * 0.5 * (bc->width() + bc->height())) break;
  }
  const auto b0 = in_.rgb_track.at(ts[j]);
  if (!b0) return none("the target has no RGB box at frame " + std::to_string(j));
  auto f0 = in_.frames->read(j);
  auto f1 = in_.frames->read(k);
  if (!f0.ok()) return none(f0.status().message());
  if (!f1.ok()) return none(f1.status().message());
  TtcEstimate e;
  e.t_us = ts[k] + shift;
  e.window_begin_us = ts[j] + shift;
  e.window_end_us = ts[k] + shift;
  const auto start = std::chrono::steady_clock::now();
  const RgbTtcResult r = EstimateRgbTtc(*f0, *b0, *f1, *b1, static_cast<double>(ts[k] - ts[j]) * 1e-6, opt_.rgb);
  e.runtime_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  e.n_events = static_cast<size_t>(r.inliers);
  e.valid = r.ok;
  if (!r.ok) e.reason = "too few consistent feature matches in the box (" + std::to_string(r.inliers) + ")";
  e.a = Eigen::Vector3d(0, 0, r.divergence);
  e.has_foe = false;  // the scale change of the box gives the divergence only
  e.ttc_s = r.divergence > 0 ? 1.0 / r.divergence : std::numeric_limits<double>::infinity();
  return e;
}

std::optional<TtcEstimate> TtcRunner::EstimateWindow(int64_t t_end_us, motion::WindowEvents* window_out,
                                                     motion::PixelRoi* roi_out, std::string* why) {
  if (opt_.method == TtcMethod::kRgb) return EstimateRgb(t_end_us, why);
  const auto none = [why](const std::string& r) { return NoEstimate(why, r); };
  motion::WindowEvents local_w;
  motion::PixelRoi local_roi;
  motion::WindowEvents& w = window_out ? *window_out : local_w;
  motion::PixelRoi& roi = roi_out ? *roi_out : local_roi;
  // Windows lie inside the range: one that would need data before its start
  // (too few events, or a box that has not grown enough yet) gives no estimate.
  const int64_t earliest = std::max(range_begin_us_, t_end_us - opt_.max_window_us);
  int64_t begin = t_end_us - opt_.window_us;
  if (opt_.events_per_estimate > 0) {
    begin = earliest;
  } else if (opt_.growth > 0 || opt_.growth_px > 0) {
    const auto end_box = in_.track.at(t_end_us);
    if (!end_box) return none("the target has no box at this time");
    const double end_size = 0.5 * (end_box->width() + end_box->height());
    const double target = opt_.growth > 0 ? end_size / (1 + opt_.growth) : end_size - opt_.growth_px;
    begin = INT64_MIN;
    for (int64_t t = t_end_us - opt_.min_window_us; t >= earliest; t -= 2000) {
      const auto b = in_.track.at(t);
      if (!b) break;
      if (0.5 * (b->width() + b->height()) <= target) {
        begin = t;
        break;
      }
    }
    if (begin == INT64_MIN) {
      if (t_end_us - opt_.max_window_us < range_begin_us_)
        return none("the box has not grown enough since the start of the range for a window");
      begin = t_end_us - opt_.max_window_us;  // a slow target: the longest window
    }
  }
  if (begin < range_begin_us_) return none("the window would start before the range");
  if (!GatherWindow(begin, t_end_us, opt_.events_per_estimate, &w, &roi)) return none("no events in the box in the window");
  if (w.size() < opt_.min_events)
    return none(std::to_string(w.size()) + " events in the box in the window; at least " + std::to_string(opt_.min_events) +
                " needed");
  if (opt_.events_per_estimate > 0 && w.size() < std::min(opt_.events_per_estimate, opt_.max_events > 0 ? opt_.max_events : SIZE_MAX) &&
      t_end_us - opt_.max_window_us < range_begin_us_)
    return none("fewer than " + std::to_string(opt_.events_per_estimate) + " box events since the start of the range");
  auto e = Estimate(w, roi);
  if (e) {
    e->window_begin_us = e->t_us - static_cast<int64_t>(std::llround(w.span_s * 5e5));
    e->window_end_us = t_end_us;
  }
  return e;
}

void TtcRunner::Gate(TtcEstimate* e) {
  const bool in_range = std::isfinite(e->ttc_s) && e->ttc_s >= opt_.ttc_min_s && e->ttc_s <= opt_.ttc_max_s;
  if (e->valid && !in_range)
    e->reason = (std::isfinite(e->ttc_s) ? "TTC " + Fixed(e->ttc_s, 2) + " s" : "divergence " + Fixed(e->a.z(), 4) + " /s") +
                " outside the gate " + Fixed(opt_.ttc_min_s, 2) + " .. " + Fixed(opt_.ttc_max_s, 2) + " s";
  e->valid = e->valid && in_range;
  if (e->valid) {
    last_valid_ = *e;
    return;
  }
  if (last_valid_) e->reason += "; the previous estimate is kept";
  e->fallback = last_valid_.has_value();
  if (last_valid_) {
    e->ttc_s = last_valid_->ttc_s;
    e->a = last_valid_->a;
  } else {
    e->ttc_s = std::numeric_limits<double>::infinity();
  }
}

Result<std::vector<TtcEstimate>> TtcRunner::Run(int64_t from_us, int64_t to_us, const Progress& progress,
                                                const std::function<void(const TtcEstimate&)>& on_estimate) {
  if (opt_.step_us <= 0) return Status::InvalidArgument("the step must be positive");
  if (opt_.events_per_estimate == 0 && opt_.window_us <= 0) return Status::InvalidArgument("the window must be positive");
  if (to_us <= from_us) return Status::InvalidArgument("the time range is empty");
  last_valid_.reset();
  range_begin_us_ = from_us;
  std::vector<TtcEstimate> out;
  const bool fixed_window = opt_.events_per_estimate == 0 && opt_.growth <= 0 && opt_.growth_px <= 0 && opt_.method != TtcMethod::kRgb;
  const int64_t first = fixed_window ? from_us + opt_.window_us : from_us + opt_.step_us;
  for (int64_t t = first; t <= to_us; t += opt_.step_us) {
    if (progress.cancelled()) return Status::Cancelled("TTC run cancelled");
    progress.report(static_cast<double>(t - from_us) / static_cast<double>(to_us - from_us));
    auto e = EstimateWindow(t);
    if (!e) continue;
    Gate(&*e);
    if (on_estimate) on_estimate(*e);
    out.push_back(*e);
  }
  progress.report(1.0);
  return out;
}

Result<TtcEstimate> TtcRunner::Single(int64_t from_us, int64_t to_us) {
  if (to_us <= from_us) return Status::InvalidArgument("the time range is empty");
  if (opt_.method == TtcMethod::kRgb) {
    auto e = EstimateRgb(to_us);
    if (!e) return Status::InvalidArgument("no two frames with boxes before the end of the range");
    return *e;
  }
  motion::WindowEvents w;
  motion::PixelRoi roi;
  range_begin_us_ = from_us;
  if (!GatherWindow(from_us, to_us, 0, &w, &roi)) return Status::InvalidArgument("no events inside the box in the range");
  auto e = Estimate(w, roi);
  if (!e) return Status::InvalidArgument("no estimate");
  e->window_begin_us = from_us;
  e->window_end_us = to_us;
  return *e;
}

}  // namespace saccade::ttc
