#include "engine/eval/coco.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace saccade::eval {

std::vector<double> NumpyLinspace(double start, double stop, int num) {
  std::vector<double> y(static_cast<size_t>(std::max(num, 0)));
  if (num == 1) {
    y[0] = start;
  } else if (num > 1) {
    const double step = (stop - start) / (num - 1);
    for (int i = 0; i < num; ++i) y[static_cast<size_t>(i)] = static_cast<double>(i) * step + start;
    y.back() = stop;
  }
  return y;
}

// numpy/core/src/umath/loops_utils.h.src pairwise_sum: blocks of 128 summed
// with eight accumulators, halves (rounded down to a multiple of 8) recursively.
double NumpySum(const double* a, size_t n) {
  if (n < 8) {
    double res = 0.0;
    for (size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + static_cast<size_t>(j)];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return NumpySum(a, n2) + NumpySum(a + n2, n - n2);
}

double BoxIou(const CocoBox& d, const CocoBox& g, bool gt_crowd) {
  const double w = std::fmin(d.w + d.x, g.w + g.x) - std::fmax(d.x, g.x);
  if (w <= 0) return 0.0;
  const double h = std::fmin(d.h + d.y, g.h + g.y) - std::fmax(d.y, g.y);
  if (h <= 0) return 0.0;
  const double i = w * h;
  const double da = d.w * d.h, ga = g.w * g.h;
  return i / (gt_crowd ? da : da + ga - i);
}

namespace {

double MeanDefined(const std::vector<double>& v) {
  std::vector<double> kept;
  kept.reserve(v.size());
  for (double x : v)
    if (x > -1) kept.push_back(x);
  if (kept.empty()) return -1.0;
  return NumpySum(kept.data(), kept.size()) / static_cast<double>(kept.size());
}

// The outcome of evaluateImg for one (category, area range, image).
struct ImageEval {
  bool present = false;
  std::vector<double> dt_scores;  // D, by descending score
  std::vector<int64_t> dtm;       // T x D: matched GT id, 0 = none
  std::vector<char> dt_ignore;    // T x D
  std::vector<char> gt_ignore;    // G
};

struct Group {
  std::vector<size_t> gt, dt;  // indices into the data, in file order
};

}  // namespace

double CocoEvaluation::ApAtIou(size_t t) const {
  std::vector<double> v;
  for (size_t r = 0; r < R; ++r)
    for (size_t k = 0; k < K; ++k) v.push_back(Precision(t, r, k, 0, M - 1));
  return MeanDefined(v);
}

double CocoEvaluation::ApOfCategoryAtIou(size_t k, size_t t) const {
  std::vector<double> v;
  for (size_t r = 0; r < R; ++r) v.push_back(Precision(t, r, k, 0, M - 1));
  return MeanDefined(v);
}

double CocoEvaluation::ApOfCategory(size_t k) const {
  std::vector<double> v;
  for (size_t t = 0; t < T; ++t)
    for (size_t r = 0; r < R; ++r) v.push_back(Precision(t, r, k, 0, M - 1));
  return MeanDefined(v);
}

Result<CocoEvaluation> EvaluateCoco(const CocoData& data, const CocoParams& p) {
  if (p.max_dets.size() < 3) return Status::InvalidArgument("COCO evaluation needs at least three maxDets values (e.g. 1,10,100)");
  if (p.iou_thrs.empty() || p.rec_thrs.empty()) return Status::InvalidArgument("COCO evaluation needs IoU and recall thresholds");
  if (p.area_rngs.empty() || p.area_rngs.size() != p.area_labels.size())
    return Status::InvalidArgument("COCO evaluation needs one label per area range");
  for (int m : p.max_dets)
    if (m < 0) return Status::InvalidArgument("maxDets values must not be negative");

  std::vector<int64_t> img_ids = data.image_ids;
  std::sort(img_ids.begin(), img_ids.end());
  img_ids.erase(std::unique(img_ids.begin(), img_ids.end()), img_ids.end());
  std::vector<int64_t> cat_ids = data.category_ids;
  std::sort(cat_ids.begin(), cat_ids.end());
  cat_ids.erase(std::unique(cat_ids.begin(), cat_ids.end()), cat_ids.end());
  std::unordered_map<int64_t, size_t> img_index, cat_index;
  for (size_t i = 0; i < img_ids.size(); ++i) img_index[img_ids[i]] = i;
  for (size_t k = 0; k < cat_ids.size(); ++k) cat_index[cat_ids[k]] = k;
  for (size_t d = 0; d < data.dt.size(); ++d)
    if (!img_index.count(data.dt[d].image_id))
      return Status::BadInput("detection " + std::to_string(d) + " is on image " + std::to_string(data.dt[d].image_id) +
                              ", which the ground truth does not list");

  const size_t I = img_ids.size(), Kc = cat_ids.size();
  // (category, image) -> its GT and detections, in file order.
  std::vector<Group> groups(Kc * I);
  for (size_t g = 0; g < data.gt.size(); ++g) {
    const auto ii = img_index.find(data.gt[g].image_id);
    const auto kk = cat_index.find(data.gt[g].category_id);
    if (ii != img_index.end() && kk != cat_index.end()) groups[kk->second * I + ii->second].gt.push_back(g);
  }
  for (size_t d = 0; d < data.dt.size(); ++d) {
    const auto kk = cat_index.find(data.dt[d].category_id);
    if (kk != cat_index.end()) groups[kk->second * I + img_index[data.dt[d].image_id]].dt.push_back(d);
  }

  CocoEvaluation ev;
  ev.params = p;
  ev.category_ids = p.use_cats ? cat_ids : std::vector<int64_t>{-1};
  const size_t T = p.iou_thrs.size(), R = p.rec_thrs.size(), K = ev.category_ids.size(), A = p.area_rngs.size(),
               M = p.max_dets.size();
  ev.T = T, ev.R = R, ev.K = K, ev.A = A, ev.M = M;
  const size_t max_det = static_cast<size_t>(p.max_dets.back());

  // evaluateImg for every (k, a, i).
  std::vector<ImageEval> evals(K * A * I);
  std::vector<size_t> gts, dts;
  std::vector<double> ious;
  for (size_t k = 0; k < K; ++k) {
    for (size_t i = 0; i < I; ++i) {
      gts.clear(), dts.clear();
      if (p.use_cats) {
        gts = groups[k * I + i].gt, dts = groups[k * I + i].dt;
      } else {
        for (size_t c = 0; c < Kc; ++c) {
          const Group& gr = groups[c * I + i];
          gts.insert(gts.end(), gr.gt.begin(), gr.gt.end());
          dts.insert(dts.end(), gr.dt.begin(), gr.dt.end());
        }
      }
      if (gts.empty() && dts.empty()) continue;
      // Detections by descending score (stable), the first max_det kept; their
      // ids are their 1-based positions in the results (loadRes).
      std::stable_sort(dts.begin(), dts.end(), [&](size_t a, size_t b) { return -data.dt[a].score < -data.dt[b].score; });
      if (dts.size() > max_det) dts.resize(max_det);
      const size_t D = dts.size(), G = gts.size();
      ious.assign(D * G, 0.0);
      for (size_t d = 0; d < D; ++d)
        for (size_t g = 0; g < G; ++g)
          ious[d * G + g] = BoxIou(data.dt[dts[d]].bbox, data.gt[gts[g]].bbox, data.gt[gts[g]].iscrowd);

      for (size_t a = 0; a < A; ++a) {
        const double lo = p.area_rngs[a][0], hi = p.area_rngs[a][1];
        std::vector<char> ig(G);
        for (size_t g = 0; g < G; ++g) {
          const CocoGt& gt = data.gt[gts[g]];
          ig[g] = gt.iscrowd || gt.area < lo || gt.area > hi;
        }
        std::vector<size_t> order(G);  // not-ignored GT first, stable
        std::iota(order.begin(), order.end(), size_t{0});
        std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return ig[x] < ig[y]; });

        ImageEval& e = evals[(k * A + a) * I + i];
        e.present = true;
        e.dt_scores.resize(D);
        for (size_t d = 0; d < D; ++d) e.dt_scores[d] = data.dt[dts[d]].score;
        e.gt_ignore.resize(G);
        for (size_t g = 0; g < G; ++g) e.gt_ignore[g] = ig[order[g]];
        e.dtm.assign(T * D, 0);
        e.dt_ignore.assign(T * D, 0);
        std::vector<size_t> gtm(T * G, 0);  // matched detection id, 0 = none
        if (D > 0 && G > 0) {
          for (size_t t = 0; t < T; ++t) {
            for (size_t d = 0; d < D; ++d) {
              double best = std::min(p.iou_thrs[t], 1 - 1e-10);
              long m = -1;
              for (size_t g = 0; g < G; ++g) {
                const CocoGt& gt = data.gt[gts[order[g]]];
                if (gtm[t * G + g] > 0 && !gt.iscrowd) continue;
                if (m > -1 && !e.gt_ignore[static_cast<size_t>(m)] && e.gt_ignore[g]) break;
                const double iou = ious[d * G + order[g]];
                if (iou < best) continue;
                best = iou;
                m = static_cast<long>(g);
              }
              if (m == -1) continue;
              const size_t mg = static_cast<size_t>(m);
              e.dt_ignore[t * D + d] = e.gt_ignore[mg];
              e.dtm[t * D + d] = data.gt[gts[order[mg]]].id;
              gtm[t * G + mg] = dts[d] + 1;
            }
          }
        }
        for (size_t d = 0; d < D; ++d) {
          const CocoBox& b = data.dt[dts[d]].bbox;
          const double area = b.w * b.h;
          if (area < lo || area > hi)
            for (size_t t = 0; t < T; ++t)
              if (e.dtm[t * D + d] == 0) e.dt_ignore[t * D + d] = 1;
        }
      }
    }
  }

  // accumulate
  ev.precision.assign(T * R * K * A * M, -1.0);
  ev.recall.assign(T * K * A * M, -1.0);
  constexpr double kEps = std::numeric_limits<double>::epsilon();  // np.spacing(1)
  std::vector<std::pair<double, size_t>> cat;  // (score, position in the concatenation)
  std::vector<int64_t> dtm_all;
  std::vector<char> ig_all;
  std::vector<double> rc, pr;
  for (size_t k = 0; k < K; ++k) {
    for (size_t a = 0; a < A; ++a) {
      for (size_t m = 0; m < M; ++m) {
        const size_t md = static_cast<size_t>(p.max_dets[m]);
        // Concatenate each image's first md detections, keeping where each came from.
        struct Src { const ImageEval* e; size_t d; };
        std::vector<Src> srcs;
        std::vector<double> scores;
        size_t npig = 0;
        bool any = false;
        for (size_t i = 0; i < I; ++i) {
          const ImageEval& e = evals[(k * A + a) * I + i];
          if (!e.present) continue;
          any = true;
          const size_t n = std::min(md, e.dt_scores.size());
          for (size_t d = 0; d < n; ++d) {
            srcs.push_back({&e, d});
            scores.push_back(e.dt_scores[d]);
          }
          for (char g : e.gt_ignore) npig += g == 0;
        }
        if (!any || npig == 0) continue;
        std::vector<size_t> inds(scores.size());
        std::iota(inds.begin(), inds.end(), size_t{0});
        std::stable_sort(inds.begin(), inds.end(), [&](size_t x, size_t y) { return -scores[x] < -scores[y]; });
        const size_t nd = inds.size();
        for (size_t t = 0; t < T; ++t) {
          rc.resize(nd), pr.resize(nd);
          double tp = 0, fp = 0;
          for (size_t j = 0; j < nd; ++j) {
            const Src& s = srcs[inds[j]];
            const size_t D = s.e->dt_scores.size();
            const bool matched = s.e->dtm[t * D + s.d] != 0;
            const bool ignored = s.e->dt_ignore[t * D + s.d] != 0;
            if (!ignored) (matched ? tp : fp) += 1;
            rc[j] = tp / static_cast<double>(npig);
            pr[j] = tp / (fp + tp + kEps);
          }
          ev.recall[((t * K + k) * A + a) * M + m] = nd ? rc[nd - 1] : 0.0;
          for (size_t j = nd; j-- > 1;)
            if (pr[j] > pr[j - 1]) pr[j - 1] = pr[j];
          for (size_t r = 0; r < R; ++r) {
            const size_t pi = static_cast<size_t>(std::lower_bound(rc.begin(), rc.end(), p.rec_thrs[r]) - rc.begin());
            ev.precision[(((t * R + r) * K + k) * A + a) * M + m] = pi < nd ? pr[pi] : 0.0;
          }
        }
      }
    }
  }

  // summarize
  auto summarize = [&](bool ap, const double* iou_thr, const std::string& area, int max_dets) {
    std::vector<size_t> ts;
    for (size_t t = 0; t < T; ++t)
      if (!iou_thr || p.iou_thrs[t] == *iou_thr) ts.push_back(t);
    std::vector<double> vals;
    for (size_t a = 0; a < A; ++a) {
      if (p.area_labels[a] != area) continue;
      for (size_t m = 0; m < M; ++m) {
        if (p.max_dets[m] != max_dets) continue;
        for (size_t t : ts) {
          if (ap) {
            for (size_t r = 0; r < R; ++r)
              for (size_t k = 0; k < K; ++k) vals.push_back(ev.Precision(t, r, k, a, m));
          } else {
            for (size_t k = 0; k < K; ++k) vals.push_back(ev.Recall(t, k, a, m));
          }
        }
      }
    }
    const double mean = MeanDefined(vals);
    char iou_str[32];
    if (iou_thr)
      std::snprintf(iou_str, sizeof iou_str, "%0.2f", *iou_thr);
    else
      std::snprintf(iou_str, sizeof iou_str, "%0.2f:%0.2f", p.iou_thrs.front(), p.iou_thrs.back());
    char line[160];
    std::snprintf(line, sizeof line, " %-18s %s @[ IoU=%-9s | area=%6s | maxDets=%3d ] = %0.3f",
                  ap ? "Average Precision" : "Average Recall", ap ? "(AP)" : "(AR)", iou_str, area.c_str(), max_dets, mean);
    ev.summary_lines.emplace_back(line);
    return mean;
  };
  const double i50 = .5, i75 = .75;
  const int md2 = p.max_dets[2];
  ev.stats[0] = summarize(true, nullptr, "all", 100);
  ev.stats[1] = summarize(true, &i50, "all", md2);
  ev.stats[2] = summarize(true, &i75, "all", md2);
  ev.stats[3] = summarize(true, nullptr, "small", md2);
  ev.stats[4] = summarize(true, nullptr, "medium", md2);
  ev.stats[5] = summarize(true, nullptr, "large", md2);
  ev.stats[6] = summarize(false, nullptr, "all", p.max_dets[0]);
  ev.stats[7] = summarize(false, nullptr, "all", p.max_dets[1]);
  ev.stats[8] = summarize(false, nullptr, "all", md2);
  ev.stats[9] = summarize(false, nullptr, "small", md2);
  ev.stats[10] = summarize(false, nullptr, "medium", md2);
  ev.stats[11] = summarize(false, nullptr, "large", md2);
  return ev;
}

}  // namespace saccade::eval
