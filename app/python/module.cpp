// The `saccade` Python module's native part (_saccade): recordings as NumPy
// arrays that view the engine's memory (the mapped native cache) without a
// copy, the writers, and saccade-cli run in process for the pipelines, so that
// their results are the CLI's own. No Qt. The Python side (saccade/__init__.py)
// gives the public names.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/cli_app.h"
#include "engine/core/json_file.h"
#include "engine/annot/formats.h"
#include "engine/annot/saccade_json.h"
#include "engine/core/rig.h"
#include "engine/io/writers.h"
#include "engine/detect/obstacle.h"
#include "engine/motion/contrast.h"
#include "engine/motion/window_events.h"
#include "engine/repr/event_frame.h"
#include "engine/repr/linear_time_surface.h"
#include "engine/session/sequence.h"

namespace py = pybind11;
using namespace saccade;

namespace {

PyObject* g_error = nullptr;
PyObject* g_bad_input = nullptr;
PyObject* g_not_found = nullptr;
PyObject* g_invalid = nullptr;

// A Status as a Python exception: BadInput for damaged or unreadable files (the
// CLI's exit code 3), NotFound, InvalidArgument, else Error.
struct StatusError : std::runtime_error {
  StatusCode code;
  StatusError(const Status& st) : std::runtime_error(st.message()), code(st.code()) {}
};

[[noreturn]] void Throw(const Status& st) {
  if (st.code() == StatusCode::kCancelled && PyErr_Occurred()) throw py::error_already_set();  // Ctrl-C
  throw StatusError(st);
}

// A NumPy structured dtype of a C++ record: field names, formats, offsets, size.
py::dtype StructDtype(std::initializer_list<const char*> names, std::initializer_list<const char*> formats,
                      std::initializer_list<int> offsets, int itemsize) {
  py::list n, f, o;
  for (const char* x : names) n.append(x);
  for (const char* x : formats) f.append(x);
  for (int x : offsets) o.append(x);
  py::dict d;
  d["names"] = n;
  d["formats"] = f;
  d["offsets"] = o;
  d["itemsize"] = itemsize;
  return py::dtype::from_args(d);
}

// The Event record as a NumPy dtype: {t: i8, x: u2, y: u2, p: i1}, itemsize 16.
py::dtype EventDtype() { return StructDtype({"t", "x", "y", "p"}, {"<i8", "<u2", "<u2", "i1"}, {0, 8, 10, 12}, 16); }
static_assert(sizeof(Event) == 16 && offsetof(Event, x) == 8 && offsetof(Event, y) == 10 &&
                  offsetof(Event, polarity) == 12,
              "the NumPy dtype mirrors Event");

// A progress that lets Ctrl-C (Python's SIGINT) stop a long call, and reports to
// `callback(fraction, stage)` when one is given (returning False cancels): at
// most every 100 ms, with the GIL taken only then.
Progress Interruptible(py::object callback = py::none()) {
  // A callback hears the first report at once, then at most every 100 ms.
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(
      callback.is_none() ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point());
  auto cb = std::make_shared<py::object>(std::move(callback));
  return Progress([last, cb](double f, const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    if (now - *last < std::chrono::milliseconds(100)) return true;
    *last = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) return false;
    if (!cb->is_none()) {
      try {
        const py::object r = (*cb)(f, stage);
        if (!r.is_none() && !r.cast<bool>()) return false;
      } catch (py::error_already_set&) {
        return false;  // the callback raised: stop (its exception is lost; the call says cancelled)
      }
    }
    return true;
  });
}

class PyRecording {
 public:
  explicit PyRecording(std::shared_ptr<Sequence> seq) : seq_(std::move(seq)) {}

  // Events in [t0, t1) as a read-only structured array viewing the recording's
  // memory; the array keeps the recording alive.
  py::array events(std::optional<int64_t> t0, std::optional<int64_t> t1) const {
    const EventBuffer& b = seq_->events->events;
    const EventSpan s = t0 || t1 ? b.slice(t0.value_or(INT64_MIN), t1.value_or(INT64_MAX)) : b.span();
    auto* keep = new std::shared_ptr<Sequence>(seq_);
    py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<Sequence>*>(p); });
    py::array a(EventDtype(), {static_cast<py::ssize_t>(s.size())}, {static_cast<py::ssize_t>(sizeof(Event))},
                s.empty() ? static_cast<const void*>(b.data()) : static_cast<const void*>(s.data()), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  }

  py::dict info() const {
    nlohmann::json j = seq_->events->info;
    j["cache"] = seq_->events->cache_path;
    return py::module_::import("json").attr("loads")(DumpJson(j, -1));
  }

  // Events per bin of bin_us (centres, counts) from the per-millisecond index.
  py::tuple event_rate(int64_t bin_us) const {
    if (bin_us <= 0) Throw(Status::InvalidArgument("bin_us must be positive"));
    const EventSpan all = seq_->events->events.span();
    std::vector<int64_t> t;
    std::vector<double> rate;
    if (!all.empty()) {
      const int64_t t0 = all.front().t_us, t1 = all.back().t_us + 1;
      for (int64_t a = t0; a < t1; a += bin_us) {
        t.push_back(a + bin_us / 2);
        rate.push_back(static_cast<double>(all.slice(a, a + bin_us).size()) / (bin_us * 1e-6));
      }
    }
    return py::make_tuple(py::array_t<int64_t>(t.size(), t.data()), py::array_t<double>(rate.size(), rate.data()));
  }

  py::array imu() const {
    static_assert(sizeof(io::ImuSample) == 40, "the dtype mirrors ImuSample");
    const py::dtype dt =
        StructDtype({"t", "gyro", "accel", "temperature"}, {"<i8", "(3,)<f4", "(3,)<f4", "<f4"}, {0, 8, 20, 32}, 40);
    const auto& v = seq_->imu;
    py::array a(dt, {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(40)});
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * 40);
    return a;
  }

  py::array triggers() const {
    const py::dtype dt = StructDtype({"t", "id", "value"}, {"<i8", "u1", "u1"}, {0, 8, 9}, 16);
    const auto& v = seq_->events->triggers;
    py::array a(dt, {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(16)});
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * 16);
    return a;
  }

  py::list boxes() const {
    py::list out;
    for (const io::Box& b : seq_->gt_boxes) {
      py::dict d;
      d["t"] = b.t_us;
      d["track_id"] = b.track_id;
      d["label"] = b.label;
      d["x"] = b.x;
      d["y"] = b.y;
      d["w"] = b.w;
      d["h"] = b.h;
      d["score"] = b.score;
      d["camera"] = b.camera;
      d["visibility"] = b.visibility;
      out.append(d);
    }
    return out;
  }

  py::object rig() const {
    if (!seq_->rig) return py::none();
    return py::module_::import("json").attr("loads")(DumpJson(RigToJson(*seq_->rig), -1));
  }

  size_t frame_count() const { return seq_->frames ? seq_->frames->size() : 0; }
  py::array_t<int64_t> frame_times() const {
    if (!seq_->frames) return py::array_t<int64_t>(0);
    const auto& t = seq_->frames->timestamps();
    return py::array_t<int64_t>(t.size(), t.data());
  }
  py::array frame(size_t i) const {
    if (!seq_->frames) Throw(Status::NotFound(seq_->path + " has no frames"));
    if (i >= seq_->frames->size())
      Throw(Status::InvalidArgument("frame " + std::to_string(i) + " of " + std::to_string(seq_->frames->size())));
    Result<cv::Mat> m = [&] {
      py::gil_scoped_release release;
      return seq_->frames->read(i);
    }();
    if (!m.ok()) Throw(m.status());
    const cv::Mat img = m->isContinuous() ? *m : m->clone();
    std::vector<py::ssize_t> shape = {img.rows, img.cols};
    if (img.channels() > 1) shape.push_back(img.channels());
    const std::string fmt = img.depth() == CV_16U ? "<u2" : img.depth() == CV_32F ? "<f4" : "u1";
    py::array a(py::dtype(fmt), shape);
    std::memcpy(a.mutable_data(), img.data, img.total() * img.elemSize());
    return a;
  }

  std::string path() const { return seq_->path; }
  // For the tests: where the events lie (compared with an array's data pointer).
  uintptr_t events_address() const { return reinterpret_cast<uintptr_t>(seq_->events->events.data()); }
  bool mapped() const { return seq_->events->events.is_mapped(); }

 private:
  std::shared_ptr<Sequence> seq_;
};

std::shared_ptr<PyRecording> Open(const std::string& path, const py::dict& kw) {
  io::OpenOptions o;
  py::object callback = py::none();
  for (const auto& [k, v] : kw) {
    const std::string key = py::str(k);
    if (key == "progress") callback = py::reinterpret_borrow<py::object>(v);
    else if (key == "cache") o.use_cache = v.cast<bool>();
    else if (key == "cache_dir") o.cache_dir = v.cast<std::string>();
    else if (key == "allow_outside_paths") o.allow_outside_paths = v.cast<bool>();
    else if (key == "format") o.read.format = v.cast<std::string>();
    else if (key == "columns") o.read.columns = v.cast<std::string>();
    else if (key == "separator") o.read.separator = v.cast<std::string>();
    else if (key == "header") o.read.header = v.cast<std::string>();
    else if (key == "time_unit") o.read.time_unit = v.cast<std::string>();
    else if (key == "subpixel") o.read.subpixel = v.cast<bool>();
    else if (key == "salvage") o.read.salvage = v.cast<bool>();
    else if (key == "size") {
      const Status st = o.read.set_size(v.cast<std::string>());
      if (!st.ok()) Throw(st);
    } else {
      Throw(Status::InvalidArgument("open(): unknown option '" + key +
                                    "' (format, columns, separator, header, time_unit, subpixel, size, salvage, "
                                    "cache, cache_dir, allow_outside_paths, progress)"));
    }
  }
  const Progress progress = Interruptible(callback);
  Result<std::unique_ptr<Sequence>> seq = [&] {
    py::gil_scoped_release release;
    return LoadSequence(path, o, progress);
  }();
  if (!seq.ok()) Throw(seq.status());
  return std::make_shared<PyRecording>(std::shared_ptr<Sequence>(std::move(seq).value()));
}

// Writes a structured array with fields t, x, y, p (by name, any integer types).
void Write(const std::string& path, const py::array& events, int width, int height, const std::string& encoding,
           const std::string& compression) {
  const py::object dtype = events.attr("dtype");
  if (dtype.attr("names").is_none()) Throw(Status::InvalidArgument("write(): events must be a structured array with fields t, x, y, p"));
  const auto col = [&](const char* name) {
    if (!py::cast<py::tuple>(dtype.attr("names")).contains(name))
      Throw(Status::InvalidArgument(std::string("write(): the events have no field '") + name + "'"));
    return py::array_t<int64_t, py::array::forcecast>(events[py::str(name)]);
  };
  const auto t = col("t"), x = col("x"), y = col("y"), p = col("p");
  const size_t n = static_cast<size_t>(t.size());
  std::vector<Event> ev(n);
  const auto T = t.unchecked<1>(), X = x.unchecked<1>(), Y = y.unchecked<1>(), P = p.unchecked<1>();
  for (size_t i = 0; i < n; ++i) {
    if (X(i) < 0 || Y(i) < 0 || X(i) >= width || Y(i) >= height)
      Throw(Status::InvalidArgument("write(): event " + std::to_string(i) + " at (" + std::to_string(X(i)) + ", " +
                                    std::to_string(Y(i)) + ") lies outside the " + std::to_string(width) + "x" +
                                    std::to_string(height) + " sensor"));
    ev[i] = Event(T(i), static_cast<uint16_t>(X(i)), static_cast<uint16_t>(Y(i)), P(i) > 0 ? 1 : 0);
  }
  Status st;
  {
    py::gil_scoped_release release;
    auto buf = EventBuffer::FromVector(std::move(ev));
    if (!buf.ok()) {
      st = buf.status();
    } else {
      io::WriteInput in;
      in.events = buf->span();
      in.width = width;
      in.height = height;
      io::WriteOptions w;
      w.encoding = encoding;
      w.compression = compression;
      st = w.Check();
      if (st.ok()) st = io::WriteByExtension(path, in, w);
    }
  }
  if (!st.ok()) Throw(st);
}

// Events of a structured array as Saccade's records: a view when the array has
// Saccade's own layout (what Recording.events returns), else a converted copy.
struct EventsIn {
  std::vector<Event> copy;
  EventSpan span;
};
EventsIn ToEvents(const py::array& a) {
  EventsIn in;
  const py::dtype want = EventDtype();
  if (a.dtype().equal(want) && a.ndim() == 1 && (a.size() == 0 || a.strides(0) == 16)) {
    in.span = EventSpan(static_cast<const Event*>(a.data()), static_cast<size_t>(a.size()));
    return in;
  }
  const py::object dtype = a.attr("dtype");
  if (dtype.attr("names").is_none()) Throw(Status::InvalidArgument("events must be a structured array with fields t, x, y, p"));
  const auto col = [&](const char* name) { return py::array_t<int64_t, py::array::forcecast>(a[py::str(name)]); };
  const auto t = col("t"), x = col("x"), y = col("y"), p = col("p");
  const auto T = t.unchecked<1>(), X = x.unchecked<1>(), Y = y.unchecked<1>(), P = p.unchecked<1>();
  in.copy.resize(static_cast<size_t>(t.size()));
  for (size_t i = 0; i < in.copy.size(); ++i)
    in.copy[i] = Event(T(i), static_cast<uint16_t>(X(i)), static_cast<uint16_t>(Y(i)), P(i) > 0 ? 1 : 0);
  in.span = EventSpan(in.copy.data(), in.copy.size());
  return in;
}

void CheckInside(const EventSpan& s, int width, int height) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
    Throw(Status::InvalidArgument("the sensor size must be 1..8192 pixels a side"));
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i].x >= width || s[i].y >= height)
      Throw(Status::InvalidArgument("event " + std::to_string(i) + " at (" + std::to_string(s[i].x) + ", " +
                                    std::to_string(s[i].y) + ") lies outside the " + std::to_string(width) + "x" +
                                    std::to_string(height) + " sensor"));
}

py::array FromMat(const cv::Mat& m) {
  const cv::Mat img = m.isContinuous() ? m : m.clone();
  std::vector<py::ssize_t> shape = {img.rows, img.cols};
  if (img.channels() > 1) shape.push_back(img.channels());
  const std::string fmt = img.depth() == CV_32F ? "<f4" : img.depth() == CV_16U ? "<u2" : "u1";
  py::array a(py::dtype(fmt), shape);
  std::memcpy(a.mutable_data(), img.data, img.total() * img.elemSize());
  return a;
}

template <class F>
py::array Representation(const py::array& events, int width, int height, F make) {
  const EventsIn in = ToEvents(events);
  CheckInside(in.span, width, height);
  cv::Mat m;
  {
    py::gil_scoped_release release;
    m = make(in.span);
  }
  return FromMat(m);
}

// Annotations in any format Saccade reads, as Saccade's JSON document (a str)
// with the import's notes; and written back in any format.
py::tuple LoadAnnotations(const std::string& path, const std::string& format, const std::string& camera) {
  annot::ImportOptions o;
  o.camera = camera;
  auto r = [&] {
    py::gil_scoped_release release;
    if (format.empty() || format == "auto") return annot::ImportAnnotations(path, o);
    const auto f = annot::ParseFormat(format);
    if (!f) return Result<annot::ImportResult>(Status::InvalidArgument("annotation format '" + format + "'"));
    return annot::ImportAnnotations(path, *f, o);
  }();
  if (!r.ok()) Throw(r.status());
  return py::make_tuple(DumpJson(annot::ToJson(r->annotations), -1), r->notes);
}

std::vector<std::string> SaveAnnotations(const std::string& json_text, const std::string& path,
                                         const std::string& format, const std::string& camera, int width, int height) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const std::exception& e) {
    Throw(Status::InvalidArgument(std::string("the annotations are not JSON: ") + e.what()));
  }
  auto a = annot::AnnotationsFromJson(j, "annotations");
  if (!a.ok()) Throw(a.status());
  const auto f = annot::ParseFormat(format);
  if (!f) Throw(Status::InvalidArgument("annotation format '" + format + "' (saccade, coco, cvat-video, yolo, mot, npy, csv)"));
  annot::ExportOptions o;
  o.camera = camera;
  o.width = width;
  o.height = height;
  auto r = [&] {
    py::gil_scoped_release release;
    return annot::ExportAnnotations(*a, path, *f, o);
  }();
  if (!r.ok()) Throw(r.status());
  return *r;
}

// saccade-cli in process: (exit code, stdout, stderr).
py::tuple RunCliInProcess(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  int rc;
  {
    py::gil_scoped_release release;
    std::vector<std::string> argv = {"saccade-cli"};
    argv.insert(argv.end(), args.begin(), args.end());
    rc = cli::RunCli(argv, out, err);
  }
  return py::make_tuple(rc, out.str(), err.str());
}

}  // namespace

PYBIND11_MODULE(_saccade, m) {
  m.doc() = "Saccade's engine: recordings, writers and the command-line pipelines (see the saccade package)";
  g_error = PyErr_NewExceptionWithDoc("saccade.Error", "A Saccade operation failed (the message says what and where).",
                                      nullptr, nullptr);
  g_bad_input = PyErr_NewExceptionWithDoc(
      "saccade.BadInput", "A file is damaged or not what it claims (saccade-cli's exit code 3).", g_error, nullptr);
  g_not_found = PyErr_NewExceptionWithDoc("saccade.NotFound", "A file or stream is not there.", g_error, nullptr);
  g_invalid = PyErr_NewExceptionWithDoc("saccade.InvalidArgument", "An option or argument is not valid.", g_error, nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("BadInput") = py::handle(g_bad_input);
  m.attr("NotFound") = py::handle(g_not_found);
  m.attr("InvalidArgument") = py::handle(g_invalid);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      PyObject* type = e.code == StatusCode::kBadInput          ? g_bad_input
                       : e.code == StatusCode::kNotFound        ? g_not_found
                       : e.code == StatusCode::kInvalidArgument ? g_invalid
                                                                : g_error;
      PyErr_SetString(type, e.what());
    }
  });

  py::class_<PyRecording, std::shared_ptr<PyRecording>>(m, "Recording")
      .def("events", &PyRecording::events, py::arg("t0_us") = py::none(), py::arg("t1_us") = py::none())
      .def_property_readonly("info", &PyRecording::info)
      .def("event_rate", &PyRecording::event_rate, py::arg("bin_us") = 1000)
      .def_property_readonly("imu", &PyRecording::imu)
      .def_property_readonly("triggers", &PyRecording::triggers)
      .def_property_readonly("boxes", &PyRecording::boxes)
      .def_property_readonly("rig", &PyRecording::rig)
      .def_property_readonly("path", &PyRecording::path)
      .def_property_readonly("mapped", &PyRecording::mapped)
      .def("frame_count", &PyRecording::frame_count)
      .def("frame_times", &PyRecording::frame_times)
      .def("frame", &PyRecording::frame, py::arg("index"))
      .def("_events_address", &PyRecording::events_address);
  m.def("open", &Open, py::arg("path"), py::arg("options") = py::dict());
  m.def("write", &Write, py::arg("path"), py::arg("events"), py::arg("width"), py::arg("height"),
        py::arg("encoding") = "evt2", py::arg("compression") = "none");
  m.def("run_cli", &RunCliInProcess, py::arg("args"));
  m.def("load_annotations", &LoadAnnotations, py::arg("path"), py::arg("format") = "auto", py::arg("camera") = "");
  m.def("save_annotations", &SaveAnnotations, py::arg("json"), py::arg("path"), py::arg("format") = "saccade",
        py::arg("camera") = "", py::arg("width") = 0, py::arg("height") = 0);
  py::module_ r = m.def_submodule("representations", "Event images of a window of events (the workstation's views)");
  r.def(
      "polarity_image",
      [](const py::array& ev, int w, int h, const std::string& palette) {
        auto p = repr::ParsePalette(palette);
        if (!p.ok()) Throw(p.status());
        return Representation(ev, w, h, [&](const EventSpan& s) { return repr::PolarityImage(s, w, h, *p); });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), py::arg("palette") = "dark",
      "Each pixel the colour of its last event's polarity (H x W x 3, BGR, uint8), Metavision's palettes");
  r.def(
      "count",
      [](const py::array& ev, int w, int h) {
        return Representation(ev, w, h, [&](const EventSpan& s) { return repr::CountMap(s, w, h); });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), "Events per pixel (H x W, float32)");
  r.def(
      "time_surface",
      [](const py::array& ev, int w, int h, int64_t t_ref_us, double tau_us, bool signed_by_polarity) {
        return Representation(ev, w, h, [&](const EventSpan& s) {
          return repr::TimeSurface(s, w, h, t_ref_us, tau_us, signed_by_polarity);
        });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), py::arg("t_ref_us"), py::arg("tau_us") = 50000.0,
      py::arg("signed_by_polarity") = false,
      "exp(-(t_ref - t_last) / tau) of each pixel's last event (H x W, float32; signed by polarity if asked)");
  r.def(
      "linear_time_surface",
      [](const py::array& ev, int w, int h) {
        return Representation(ev, w, h, [&](const EventSpan& s) { return repr::LinearTimeSurfaceImage(s, w, h); });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), "Paper 000's linear time surface of the window, as an image");
  r.def(
      "mreq",
      [](const py::array& ev, int w, int h, int k) {
        if (k < 1) Throw(Status::InvalidArgument("mreq: k must be at least 1"));
        return Representation(ev, w, h, [&](const EventSpan& s) { return detect::MreqDisplayImage(s, w, h, k); });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), py::arg("k") = 4,
      "Paper 002's Most Recent Event Queue image of the window (the K-queue mean, as the workstation draws it)");
  r.def(
      "iwe",
      [](const py::array& ev, int w, int h, std::array<double, 3> a, std::optional<int64_t> t_ref_us) {
        return Representation(ev, w, h, [&](const EventSpan& s) {
          // The ideal camera the TTC methods use without a rig: principal point at the centre.
          const motion::Undistorter und(w, h, motion::PixelFrame::ImageCentre(w, h));
          const motion::WindowEvents win =
              motion::MakeWindow(s, und, t_ref_us.value_or(s.empty() ? 0 : s.back().t_us));
          motion::PixelRoi roi{0, 0, w, h};
          motion::ContrastFunction fn(win, {motion::WarpKind::kTimeVariantAffine}, roi);
          cv::Mat iwe = fn.Iwe(a.data());
          cv::Mat f;
          iwe.convertTo(f, CV_32F);
          return f;
        });
      },
      py::arg("events"), py::arg("width"), py::arg("height"), py::arg("a") = std::array<double, 3>{0, 0, 0},
      py::arg("t_ref_us") = py::none(),
      "The image of warped events (H x W, float32): the window carried to t_ref (default its last event) by\n"
      "paper 000's time-variant affine motion a = (a_x, a_y, a_z), as ttc's estimate gives it");
  m.attr("event_dtype") = EventDtype();
}
