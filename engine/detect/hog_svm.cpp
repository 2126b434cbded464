#include "engine/detect/hog_svm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <opencv2/objdetect.hpp>
#include <random>

#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::detect {

namespace {

// Dalal and Triggs' layout: 8x8-pixel cells, 2x2-cell blocks on an 8-pixel stride, 9 orientations.
cv::HOGDescriptor MakeHog(cv::Size window) {
  return cv::HOGDescriptor(window, cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8), 9);
}

bool ValidWindow(cv::Size w) { return w.width >= 16 && w.height >= 16 && w.width % 8 == 0 && w.height % 8 == 0 && w.width <= 512 && w.height <= 512; }

// A JSON number as a float; false when it is not a number or not a finite float
// (a double beyond the float range must not be cast: that is undefined).
bool FiniteFloat(const nlohmann::json& j, float* out) {
  if (!j.is_number()) return false;
  const double v = j.get<double>();
  if (!(std::abs(v) <= static_cast<double>(std::numeric_limits<float>::max()))) return false;
  *out = static_cast<float>(v);
  return true;
}

double Sigmoid(double m) { return 1.0 / (1.0 + std::exp(-m)); }

double Iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

// The object box grown by the margin, cut from the image (edge pixels repeated
// outside it) and resampled to the window.
cv::Mat Patch(const cv::Mat& bgr, const cv::Rect2d& box, double margin, cv::Size window) {
  const cv::Rect2d g(box.x - margin * box.width, box.y - margin * box.height, box.width * (1 + 2 * margin),
                     box.height * (1 + 2 * margin));
  const int x0 = static_cast<int>(std::floor(g.x)), y0 = static_cast<int>(std::floor(g.y));
  const int x1 = std::max(x0 + 1, static_cast<int>(std::ceil(g.x + g.width)));
  const int y1 = std::max(y0 + 1, static_cast<int>(std::ceil(g.y + g.height)));
  const cv::Rect inside = cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat cut;
  if (inside.empty()) {
    cut = cv::Mat(y1 - y0, x1 - x0, bgr.type(), cv::Scalar::all(0));
  } else {
    cv::copyMakeBorder(bgr(inside), cut, inside.y - y0, y1 - inside.br().y, inside.x - x0, x1 - inside.br().x,
                       cv::BORDER_REPLICATE);
  }
  cv::Mat out;
  const bool shrink = cut.cols > window.width || cut.rows > window.height;
  cv::resize(cut, out, window, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

std::vector<float> Features(cv::HOGDescriptor& hog, const cv::Mat& patch) {
  std::vector<float> d;
  hog.compute(patch, d);
  return d;
}

double Decision(const HogSvmClass& c, const std::vector<float>& f) {
  double s = c.bias;
  for (size_t i = 0; i < f.size() && i < c.weights.size(); ++i) s += static_cast<double>(c.weights[i]) * f[i];
  return s;
}

struct Examples {
  std::vector<std::vector<float>> pos, neg;
};

Result<HogSvmClass> Fit(const std::string& label, cv::Size window, const Examples& ex, double c) {
  const size_t n = ex.pos.size() + ex.neg.size();
  const int dims = static_cast<int>(ex.pos.front().size());
  cv::Mat x(static_cast<int>(n), dims, CV_32F);
  cv::Mat y(static_cast<int>(n), 1, CV_32S);
  int r = 0;
  for (const auto* set : {&ex.pos, &ex.neg}) {
    for (const auto& f : *set) {
      std::copy(f.begin(), f.end(), x.ptr<float>(r));
      y.at<int>(r++) = set == &ex.pos ? 1 : -1;
    }
  }
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::LINEAR);
  svm->setC(c);
  // Balanced: a positive weighs as much as all negatives together over all positives
  // (otherwise thousands of background windows push every positive under the margin).
  // OpenCV orders the weights by class label: -1, then +1.
  svm->setClassWeights((cv::Mat_<double>(2, 1) << 1.0, static_cast<double>(ex.neg.size()) / static_cast<double>(ex.pos.size())));
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20000, 1e-5));
  try {
    svm->train(x, cv::ml::ROW_SAMPLE, y);
  } catch (const cv::Exception& e) {
    return Status::Failure("training the " + label + " SVM: " + e.what());
  }
  // A linear SVM keeps one compressed support vector: decision = sv . x - rho.
  const cv::Mat sv = svm->getSupportVectors();
  cv::Mat alpha, idx;
  const double rho = svm->getDecisionFunction(0, alpha, idx);
  if (sv.rows != 1 || sv.cols != dims) return Status::Failure("training the " + label + " SVM gave no linear decision");
  HogSvmClass out;
  out.label = label;
  out.window = window;
  out.weights.assign(sv.ptr<float>(0), sv.ptr<float>(0) + dims);
  out.bias = static_cast<float>(-rho);
  // OpenCV's sign depends on the label order it met: make positives score above negatives.
  double mp = 0, mn = 0;
  for (const auto& f : ex.pos) mp += Decision(out, f);
  for (const auto& f : ex.neg) mn += Decision(out, f);
  if (mp / static_cast<double>(ex.pos.size()) < mn / static_cast<double>(ex.neg.size())) {
    for (float& w : out.weights) w = -w;
    out.bias = -out.bias;
  }
  return out;
}

cv::Size WindowFor(const std::vector<cv::Rect2d>& boxes, int long_side) {
  std::vector<double> aspect;
  for (const auto& b : boxes) aspect.push_back(b.width / b.height);
  std::nth_element(aspect.begin(), aspect.begin() + static_cast<long>(aspect.size() / 2), aspect.end());
  const double a = aspect[aspect.size() / 2];  // width / height of the object and so of the grown window
  const auto round8 = [](double v) { return std::max(16, static_cast<int>(std::lround(v / 8.0)) * 8); };
  return a >= 1 ? cv::Size(long_side, round8(long_side / a)) : cv::Size(round8(long_side * a), long_side);
}

class HogSvmDetector final : public ImageDetector {
 public:
  HogSvmDetector(HogSvmModel m, HogSvmDetectOptions o) : m_(std::move(m)), o_(o) {
    for (const HogSvmClass& c : m_.classes) {
      hogs_.push_back(MakeHog(c.window));
      std::vector<float> det = c.weights;
      det.push_back(c.bias);
      hogs_.back().setSVMDetector(det);
    }
  }
  std::string name() const override { return "hog-svm"; }

  Result<std::vector<ImageDetection>> Detect(const cv::Mat& bgr) override {
    std::vector<cv::Rect2d> rects;
    std::vector<float> scores;
    std::vector<int> cls;
    for (size_t k = 0; k < m_.classes.size(); ++k) {
      const cv::Size w = m_.classes[k].window;
      if (bgr.cols < w.width || bgr.rows < w.height) continue;
      std::vector<cv::Rect> found;
      std::vector<double> weights;
      try {
        hogs_[k].detectMultiScale(bgr, found, weights, o_.hit_margin, cv::Size(8, 8), cv::Size(), o_.scale_step, 0.0);
      } catch (const cv::Exception& e) {
        return Status::Failure(std::string("HOG-SVM detector: ") + e.what());
      }
      const double g = 1 + 2 * m_.margin;
      for (size_t i = 0; i < found.size(); ++i) {
        const cv::Rect2d f(found[i]);
        rects.emplace_back(f.x + f.width * m_.margin / g, f.y + f.height * m_.margin / g, f.width / g, f.height / g);
        scores.push_back(static_cast<float>(i < weights.size() ? weights[i] : o_.hit_margin));
        cls.push_back(static_cast<int>(k));
      }
    }
    // Suppression within each class, then across classes (the higher decision wins).
    std::vector<int> kept;
    for (size_t k = 0; k < m_.classes.size(); ++k) {
      std::vector<cv::Rect2d> r;
      std::vector<float> s;
      std::vector<int> at;
      for (size_t i = 0; i < rects.size(); ++i)
        if (cls[i] == static_cast<int>(k)) r.push_back(rects[i]), s.push_back(scores[i]), at.push_back(static_cast<int>(i));
      std::vector<int> keep;
      if (!r.empty()) cv::dnn::NMSBoxes(r, s, static_cast<float>(o_.hit_margin), static_cast<float>(o_.nms_iou), keep);
      for (int i : keep) kept.push_back(at[static_cast<size_t>(i)]);
    }
    std::sort(kept.begin(), kept.end(), [&](int a, int b) { return scores[static_cast<size_t>(a)] > scores[static_cast<size_t>(b)]; });
    std::vector<ImageDetection> out;
    std::vector<cv::Rect2d> taken;
    for (int i : kept) {
      const cv::Rect2d& r = rects[static_cast<size_t>(i)];
      if (std::any_of(taken.begin(), taken.end(), [&](const cv::Rect2d& t) { return Iou(t, r) > o_.nms_iou; })) continue;
      taken.push_back(r);
      out.push_back({r, m_.classes[static_cast<size_t>(cls[static_cast<size_t>(i)])].label, Sigmoid(scores[static_cast<size_t>(i)])});
    }
    return out;
  }

  bool can_classify() const override { return true; }
  Result<std::optional<ImageDetection>> Classify(const cv::Mat& bgr, const cv::Rect2d& box) override {
    std::optional<ImageDetection> best;
    double best_m = o_.hit_margin;
    for (size_t k = 0; k < m_.classes.size(); ++k) {
      const double m = Decision(m_.classes[k], Features(hogs_[k], Patch(bgr, box, m_.margin, m_.classes[k].window)));
      if (m > best_m) best_m = m, best = ImageDetection{box, m_.classes[k].label, Sigmoid(m)};
    }
    return best;
  }

 private:
  HogSvmModel m_;
  HogSvmDetectOptions o_;
  std::vector<cv::HOGDescriptor> hogs_;
};

}  // namespace

Result<HogSvmModel> TrainHogSvm(const std::vector<LabelledFrame>& frames, const HogSvmTrainOptions& o, const Progress& progress,
                                std::vector<HogSvmClassStats>* stats) {
  if (o.window_long_side < 16 || o.window_long_side > 512 || o.window_long_side % 8)
    return Status::InvalidArgument("the window's long side must be a multiple of 8 in 16..512");
  std::map<std::string, std::vector<cv::Rect2d>> by_label;
  for (const LabelledFrame& f : frames)
    for (size_t i = 0; i < f.boxes.size() && i < f.labels.size(); ++i)
      if (!f.labels[i].empty() && std::min(f.boxes[i].width, f.boxes[i].height) >= o.min_box_px)
        by_label[f.labels[i]].push_back(f.boxes[i]);
  for (auto it = by_label.begin(); it != by_label.end();) it = it->second.size() < 2 ? by_label.erase(it) : std::next(it);
  if (by_label.empty())
    return Status::InvalidArgument("no class has two GT boxes of at least " + std::to_string(static_cast<int>(o.min_box_px)) +
                                   " px in the training frames");
  HogSvmModel model;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  size_t step = 0;
  // Components: a class whose boxes' shapes differ widely (cars from behind and
  // from the side) gets two, split at the median aspect, each with its own
  // window and SVM, as the deformable-part models split theirs (Felzenszwalb et al. 2010).
  struct Component {
    std::string label;
    double lo, hi;  // aspect (width / height) range of its positives
    std::vector<cv::Rect2d> boxes;
  };
  std::vector<Component> components;
  for (const auto& [label, boxes] : by_label) {
    std::vector<double> a;
    for (const auto& b : boxes) a.push_back(b.width / b.height);
    std::sort(a.begin(), a.end());
    const double q1 = a[a.size() / 4], q3 = a[a.size() * 3 / 4], median = a[a.size() / 2];
    if (o.split_aspect > 1 && a.size() >= 8 && q3 > o.split_aspect * q1) {
      Component narrow{label, 0, median, {}}, wide{label, median, 1e9, {}};
      for (const auto& b : boxes) (b.width / b.height < median ? narrow : wide).boxes.push_back(b);
      components.push_back(std::move(narrow));
      components.push_back(std::move(wide));
    } else {
      components.push_back({label, 0, 1e9, boxes});
    }
  }
  const size_t steps = components.size() * static_cast<size_t>(1 + o.hard_negative_rounds);
  for (const Component& comp : components) {
    const std::string& label = comp.label;
    const cv::Size window = WindowFor(comp.boxes, o.window_long_side);
    cv::HOGDescriptor hog = MakeHog(window);
    Examples ex;
    const double aspect = static_cast<double>(window.width) / window.height;
    for (const LabelledFrame& f : frames) {
      for (size_t i = 0; i < f.boxes.size() && i < f.labels.size(); ++i) {
        const cv::Rect2d& b = f.boxes[i];
        if (f.labels[i].empty() || std::min(b.width, b.height) < o.min_box_px) continue;
        const double ba = b.width / b.height;
        const bool mine = f.labels[i] == label;
        if (mine && (ba < comp.lo || ba >= comp.hi)) continue;  // the class's other component
        cv::Mat p = Patch(f.bgr, b, model.margin, window);
        if (mine) {
          ex.pos.push_back(Features(hog, p));
          cv::Mat mirrored;
          cv::flip(p, mirrored, 1);
          ex.pos.push_back(Features(hog, mirrored));
          // Loose boxes too (shifted and scaled by up to `jitter`): region proposals rarely fit tightly.
          for (int j = 0; o.jitter > 0 && j < o.jittered_copies; ++j) {
            const double sx = 1 + o.jitter * (2 * u(rng) - 1), sy = 1 + o.jitter * (2 * u(rng) - 1);
            const cv::Rect2d jb(b.x + b.width * (o.jitter * (2 * u(rng) - 1) + (1 - sx) / 2),
                                b.y + b.height * (o.jitter * (2 * u(rng) - 1) + (1 - sy) / 2), b.width * sx, b.height * sy);
            ex.pos.push_back(Features(hog, Patch(f.bgr, jb, model.margin, window)));
          }
        } else {
          ex.neg.push_back(Features(hog, p));  // the other classes are this one's negatives
        }
      }
      // Background: random windows of this class's shape that overlap no GT box much.
      for (int n = 0, tries = 0; n < o.negatives_per_frame && tries < 20 * o.negatives_per_frame; ++tries) {
        const double h = o.min_box_px * 2 + u(rng) * (f.bgr.rows / 2.0 - o.min_box_px * 2);
        const double w = h * aspect;
        if (w >= f.bgr.cols || h >= f.bgr.rows) continue;
        const cv::Rect2d r(u(rng) * (f.bgr.cols - w), u(rng) * (f.bgr.rows - h), w, h);
        if (std::any_of(f.boxes.begin(), f.boxes.end(), [&](const cv::Rect2d& b) { return Iou(b, r) > 0.3; })) continue;
        ex.neg.push_back(Features(hog, Patch(f.bgr, r, model.margin, window)));
        ++n;
      }
    }
    if (ex.pos.size() < 4 || ex.neg.empty()) continue;
    if (!progress.report(static_cast<double>(step++) / static_cast<double>(steps), "training " + label))
      return Status::Cancelled();
    auto fit = Fit(label, window, ex, o.c);
    if (!fit.ok()) return fit.status();
    size_t hard_count = 0;
    for (int round = 0; round < o.hard_negative_rounds; ++round) {
      // Dalal and Triggs' retraining: the false positives of the first SVM on the training frames.
      HogSvmModel one;
      one.margin = model.margin;
      one.classes = {*fit};
      HogSvmDetector det(one, HogSvmDetectOptions{});
      std::vector<std::pair<double, std::vector<float>>> hard;
      for (const LabelledFrame& f : frames) {
        auto found = det.Detect(f.bgr);
        if (!found.ok()) return found.status();
        for (const ImageDetection& d : *found) {
          bool matches = false;
          for (size_t i = 0; i < f.boxes.size() && i < f.labels.size(); ++i)
            matches = matches || ((f.labels[i] == label || f.labels[i].empty()) && Iou(f.boxes[i], d.box) > 0.3);
          if (!matches) hard.emplace_back(d.score, Features(hog, Patch(f.bgr, d.box, model.margin, window)));
        }
      }
      if (!progress.report(static_cast<double>(step++) / static_cast<double>(steps), "retraining " + label))
        return Status::Cancelled();
      if (hard.empty()) break;
      std::stable_sort(hard.begin(), hard.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      if (hard.size() > static_cast<size_t>(o.max_hard_negatives)) hard.resize(static_cast<size_t>(o.max_hard_negatives));
      hard_count += hard.size();
      for (auto& h : hard) ex.neg.push_back(std::move(h.second));
      fit = Fit(label, window, ex, o.c);
      if (!fit.ok()) return fit.status();
    }
    if (stats) {
      HogSvmClassStats st;
      st.label = label;
      st.positives = ex.pos.size(), st.negatives = ex.neg.size(), st.hard_negatives = hard_count;
      for (const auto& f : ex.pos) st.positives_right += Decision(*fit, f) > 0;
      for (const auto& f : ex.neg) st.negatives_right += Decision(*fit, f) <= 0;
      stats->push_back(st);
    }
    model.classes.push_back(std::move(*fit));
  }
  if (model.classes.empty()) return Status::InvalidArgument("no class has enough examples to train on");
  progress.report(1.0, "trained");
  return model;
}

Status SaveHogSvm(const std::string& path, const HogSvmModel& model) {
  nlohmann::json j = {{"format", "saccade-hog-svm"}, {"version", 1}, {"margin", model.margin}, {"classes", nlohmann::json::array()}};
  for (const HogSvmClass& c : model.classes)
    j["classes"].push_back({{"label", c.label}, {"window", {c.window.width, c.window.height}}, {"bias", c.bias}, {"weights", c.weights}});
  return WriteFileAtomically(path, DumpJson(j) + "\n");
}

Result<HogSvmModel> LoadHogSvm(const std::string& path) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  const nlohmann::json& root = *j;
  if (!root.is_object() || root.value("format", nlohmann::json()) != "saccade-hog-svm")
    return Status::BadInput(path + ": not a Saccade HOG-SVM model (format: saccade-hog-svm)");
  if (root.value("version", nlohmann::json()) != 1) return Status::BadInput(path + ": unsupported model version");
  HogSvmModel m;
  const auto margin = root.find("margin");
  if (margin == root.end() || !margin->is_number() || !(margin->get<double>() >= 0 && margin->get<double>() <= 1))
    return Status::BadInput(path + ": margin must be a number in 0..1");
  m.margin = margin->get<double>();
  const auto classes = root.find("classes");
  if (classes == root.end() || !classes->is_array() || classes->empty())
    return Status::BadInput(path + ": the model has no classes");
  for (size_t i = 0; i < classes->size(); ++i) {
    const nlohmann::json& n = (*classes)[i];
    std::string where = path + ": classes[" + std::to_string(i) + "]: ";
    if (!n.is_object()) return Status::BadInput(where + "expected an object");
    HogSvmClass c;
    const auto label = n.find("label");
    if (label == n.end() || !label->is_string() || label->get<std::string>().empty())
      return Status::BadInput(where + "no label");
    c.label = label->get<std::string>();
    where = path + ": classes[" + std::to_string(i) + "] (" + c.label + "): ";
    const auto window = n.find("window");
    if (window == n.end() || !window->is_array() || window->size() != 2 || !(*window)[0].is_number_integer() ||
        !(*window)[1].is_number_integer())
      return Status::BadInput(where + "window must be [width, height]");
    const int64_t ww = (*window)[0].get<int64_t>(), wh = (*window)[1].get<int64_t>();
    if (ww < 16 || ww > 512 || wh < 16 || wh > 512)
      return Status::BadInput(where + "the window must be multiples of 8 in 16..512 px");
    c.window = cv::Size(static_cast<int>(ww), static_cast<int>(wh));
    if (!ValidWindow(c.window)) return Status::BadInput(where + "the window must be multiples of 8 in 16..512 px");
    const auto bias = n.find("bias");
    if (bias == n.end() || !FiniteFloat(*bias, &c.bias)) return Status::BadInput(where + "bias must be a finite number");
    const size_t dims = MakeHog(c.window).getDescriptorSize();
    const auto weights = n.find("weights");
    if (weights == n.end() || !weights->is_array() || weights->size() != dims)
      return Status::BadInput(where + "needs " + std::to_string(dims) + " weights for its window, has " +
                              std::to_string(weights != n.end() && weights->is_array() ? weights->size() : 0));
    c.weights.resize(dims);
    for (size_t k = 0; k < dims; ++k)
      if (!FiniteFloat((*weights)[k], &c.weights[k]))
        return Status::BadInput(where + "weights[" + std::to_string(k) + "] must be a finite number");
    m.classes.push_back(std::move(c));
  }
  return m;
}

std::unique_ptr<ImageDetector> MakeHogSvmDetector(HogSvmModel model, const HogSvmDetectOptions& options) {
  return std::make_unique<HogSvmDetector>(std::move(model), options);
}

}  // namespace saccade::detect
