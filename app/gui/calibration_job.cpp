#include "app/gui/calibration_job.h"

#include <QMetaObject>
#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "app/gui/progress_throttle.h"
#include "app/gui/sequence_views.h"
#include "calibration/blink_latency.h"
#include "calibration/event_only.h"
#include "engine/session/open_input.h"
#include "engine/session/sequence.h"

namespace saccade::app {

namespace {

RigidTransform FromCv(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  RigidTransform t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.rotation(r, c) = R.at<double>(r, c);
    t.translation[r] = tvec[r];
  }
  return t;
}

}  // namespace

cv::Mat CornersView(const cv::Mat& image, const calib::CornerView& view, cv::Size pattern,
                    int max_height) {
  if (image.empty()) return {};
  cv::Mat bgr;
  if (image.channels() == 1)
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = image.clone();
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U, 1.0 / 257.0);
  double scale = 1.0;
  if (max_height > 0 && bgr.rows > max_height) {
    scale = static_cast<double>(max_height) / bgr.rows;
    cv::resize(bgr, bgr, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  if (view.found && !view.corners.empty()) {
    std::vector<cv::Point2f> c = view.corners;
    for (auto& p : c) p *= static_cast<float>(scale);
    cv::drawChessboardCorners(bgr, pattern, c, true);  // coloured rows: a reversed detection shows
  }
  return bgr;
}

CalibrationJob::CalibrationJob(QObject* parent) : QObject(parent) {}

CalibrationJob::~CalibrationJob() {
  cancel_ = true;
  join();
}

void CalibrationJob::join() {
  if (worker_.joinable()) worker_.join();
}

void CalibrationJob::start(std::function<void(const Post&, const Progress&)> work) {
  cancel_ = true;
  join();
  cancel_ = false;
  running_ = true;
  worker_ = std::thread([this, work = std::move(work)] {
    const Post post = [this](std::function<void(CalibrationJob*)> fn) { handover_.post([this, fn] { fn(this); }); };
    auto throttle = std::make_shared<ProgressThrottle>();
    const Progress progress([this, post, throttle](double f, const std::string& stage) {
      if (throttle->due(f))
        post([f, s = QString::fromStdString(stage)](CalibrationJob* j) { emit j->progress(f, s); });
      return !cancel_.load();
    });
    work(post, progress);
  });
}

void CalibrationJob::extract(ExtractRequest req) {
  start([this, req = std::move(req)](const Post& post, const Progress& progress) {
    const auto fail = [post, this](const std::string& m) {
      post([m, this](CalibrationJob* j) {
        running_ = false;
        emit j->extracted(false, QString::fromStdString(m));
      });
    };
    std::unique_ptr<io::Recording> own;
    const io::Recording* rec = nullptr;
    if (req.sequence && req.sequence->events && req.sequence->session &&
        req.sequence->session->source("events") == req.events) {
      rec = req.sequence->events.get();
    } else {
      auto r = OpenEventInput(req.events, req.open, progress.sub(0, 0.3));
      if (!r.ok()) return fail(req.events + ": " + r.status().message());
      own = std::move(r).value();
      rec = own.get();
    }
    Result<std::unique_ptr<io::FrameSource>> frames = std::unique_ptr<io::FrameSource>();
    if (!req.frames.empty()) {
      frames = io::OpenFrames(req.frames);
      if (!frames.ok()) return fail(req.frames + ": " + frames.status().message());
    }
    auto out = std::make_shared<ExtractedPoses>();
    out->event_only = req.frames.empty();
    out->event_size = cv::Size(rec->info.width, rec->info.height);
    if (*frames) out->rgb_size = cv::Size((*frames)->width(), (*frames)->height());
    std::vector<calib::BlinkFrame> blink;  // the flash periods, for the clocks' offset
    calib::BlinkOptions blink_options = req.blink;
    blink_options.latency_corners = out->event_only;
    auto pairs = calib::ExtractPosePairs(rec->events.span(), rec->info.width, rec->info.height,
                                         frames->get(), req.board, blink_options, req.detector,
                                         progress.sub(own ? 0.3 : 0.0, 0.95), &blink);
    if (!pairs.ok()) return fail(pairs.status().message());
    out->poses = std::move(pairs).value();
    if (out->event_only) {
      out->time_offset_why = "an event camera alone";
    } else if (req.rgb_exposure_us > 0) {
      calib::TimeOffsetOptions to;
      to.exposure_us = req.rgb_exposure_us;
      auto est = calib::EstimateRgbTimeOffset(rec->events.span(), blink, out->poses, frames->get(), req.board,
                                              req.blink.period_us, to);
      if (est.ok()) out->time_offset = *est;
      else out->time_offset_why = est.status().message();
    } else {
      out->time_offset_why = "the RGB exposure is not known (the session's board has no rgb_exposure_us)";
    }
    if (!req.true_poses.empty()) {
      auto truth = calib::ReadCornerTruth(req.true_poses, req.true_corners);
      if (!truth.ok()) return fail("ground truth: " + truth.status().message());
      out->truth = std::move(truth).value();
    }
    const cv::Size pattern(req.board.inner_cols, req.board.inner_rows);
    for (const auto& p : out->poses) {
      if (cancel_) return fail("cancelled");
      out->event_views.push_back(CornersView(p.event_image, p.event, pattern, 0));
      cv::Mat rgb;
      if (p.rgb_frame >= 0 && *frames)
        if (auto m = (*frames)->read(static_cast<size_t>(p.rgb_frame)); m.ok()) rgb = *m;
      out->rgb_views.push_back(CornersView(rgb, p.rgb, pattern, 480));
    }
    post([out, this](CalibrationJob* j) {
      poses_ = out;
      outcome_.reset();
      running_ = false;
      emit j->extracted(true, QString("%1 still poses found").arg(out->poses.size()));
    });
  });
}

void CalibrationJob::calibrate(std::vector<int> indices, calib::CheckerboardOptions board,
                               calib::MonoOptions options) {
  if (!poses_) return;
  start(
      [this, indices, board, options, poses = poses_](const Post& post, const Progress& progress) {
        std::vector<calib::PosePair> chosen;  // also kept for the corner error
        auto out = std::make_shared<CalibrationOutcome>();
        for (int i : indices)
          if (i >= 0 && i < static_cast<int>(poses->poses.size()))
            chosen.push_back(poses->poses[static_cast<size_t>(i)]);
        if (poses->event_only) {
          std::vector<calib::CornerView> ev;
          std::vector<std::vector<calib::CornerView>> by_lead(calib::LatencyLeads().size());
          bool refined = false;
          for (size_t k = 0; k < chosen.size(); ++k) {
            if (!chosen[k].event.found) continue;
            ev.push_back(chosen[k].event);
            out->pose_indices.push_back(indices[k]);
            const auto& lead = chosen[k].event_by_lead;
            refined |= !lead.empty();
            for (size_t l = 0; l < by_lead.size(); ++l) by_lead[l].push_back(l < lead.size() ? lead[l] : chosen[k].event);
          }
          if (!refined) by_lead.clear();
          auto m = calib::CalibrateWithBestCorners(ev, by_lead, board, options, calib::CornerSource::kAuto);
          if (!m.ok()) {
            post([msg = QString::fromStdString(m.status().message()), this](CalibrationJob* j) {
              running_ = false;
              emit j->calibrated(false, msg);
            });
            return;
          }
          ev = m->corners;
          out->event_corners = calib::DescribeCornerFits(m->fits);
          out->event_only = m->mono;
          out->event_residuals = calib::Residuals(m->mono, ev, board);
          out->event_coverage = calib::CoverageMap(ev, poses->event_size, 16, 12);
          for (size_t k = 0; k < m->mono.rvecs.size(); ++k)
            out->event_from_board.push_back(FromCv(m->mono.rvecs[k], m->mono.tvecs[k]));
          progress.report(1.0, "done");
          post([out, this](CalibrationJob* j) {
            outcome_ = out;
            running_ = false;
            emit j->calibrated(true, QString("calibrated the event camera from %1 poses").arg(out->event_only->views.size()));
          });
          return;
        }
        if (!poses->truth.empty()) out->corner_error = calib::CornerErrors(chosen, poses->truth);
        auto r = calib::CalibrateEventRgb(std::move(chosen), board, options, progress.sub(0, 0.85));
        if (!r.ok()) {
          post([m = QString::fromStdString(r.status().message()), this](CalibrationJob* j) {
            running_ = false;
            emit j->calibrated(false, m);
          });
          return;
        }
        out->result = std::move(r).value();
        progress.report(0.9, "diagnostics");
        const calib::StereoResult& st = out->result.stereo;
        std::vector<calib::CornerView> ev, rgb;
        for (size_t k = 0; k < indices.size(); ++k) {
          const auto& p = poses->poses[static_cast<size_t>(indices[k])];
          if (p.event.found && p.rgb.found) {
            ev.push_back(p.event);
            rgb.push_back(p.rgb);
            out->pose_indices.push_back(indices[k]);
          }
        }
        out->event_residuals = calib::Residuals(st.first, ev, board);
        out->rgb_residuals = calib::Residuals(st.second, rgb, board);
        out->event_coverage = calib::CoverageMap(ev, poses->event_size, 16, 12);
        out->rgb_coverage = calib::CoverageMap(rgb, poses->rgb_size, 16, 12);
        out->rectified_row_error_px = calib::RectifiedRowErrorPx(st, ev, rgb);
        const auto corners = board.corner_positions();
        const Eigen::Vector3d centre = 0.5 * (corners.front() + corners.back());
        std::vector<double> depths;
        for (size_t k = 0; k < st.first.rvecs.size(); ++k) {
          out->event_from_board.push_back(FromCv(st.first.rvecs[k], st.first.tvecs[k]));
          depths.push_back(out->event_from_board.back().apply(centre).z());
        }
        if (!depths.empty()) {
          std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2),
                           depths.end());
          out->pattern_depth_m = depths[depths.size() / 2];
        }
        progress.report(1.0, "done");
        post([out, this](CalibrationJob* j) {
          outcome_ = out;
          running_ = false;
          emit j->calibrated(
              true, QString("calibrated from %1 pose pairs").arg(out->result.stereo.pairs.size()));
        });
      });
}

}  // namespace saccade::app
