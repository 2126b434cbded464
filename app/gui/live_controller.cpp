#include "app/gui/live_controller.h"

#include <chrono>

#include "app/gui/timeline_controller.h"
#include "engine/core/log.h"
#include "engine/session/sequence.h"
#include "widgets/timeline_widget.h"

namespace saccade::app {

namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr uint64_t kRateBinMs = 10;  // the live event-rate plot's bins

}  // namespace

LiveController::LiveController(TimelineController* timeline, widgets::TimelineWidget* overview,
                               widgets::PlotPanel* plots, QObject* parent)
    : QObject(parent), timeline_(timeline), overview_(overview), plots_(plots) {
  timer_.setInterval(16);
  connect(&timer_, &QTimer::timeout, this, &LiveController::tick);
}

LiveController::~LiveController() {
  // The window is going away: stop reading and write a pending recording, but
  // leave the (perhaps already destroyed) timeline and views alone.
  timer_.stop();
  if (!source_) return;
  source_->stop();
  source_->wait_done(3000);
  if (recording()) {
    const auto n = live::WriteReceived(*source_, record_path_.toStdString(), "evt2", record_from_);
    if (n.ok()) LogInfo("recorded {} events to {}", *n, record_path_.toStdString());
    else LogError("recording to {} failed: {}", record_path_.toStdString(), n.status().message());
  }
}

Status LiveController::start(const QString& input, const live::LiveOptions& options) {
  stop();
  live::LiveOptions o = options;
  o.input = input.toStdString();
  auto src = live::LiveSource::Start(o);
  if (!src.ok()) return src.status();
  source_ = std::move(src).value();
  input_ = input;
  seq_.reset();
  count_ = 0;
  gaps_shown_ = 0;
  state_ = live::LiveState::kWaiting;
  rate_ = widgets::TimeSeries{"event rate", "M events/s", QColor(64, 126, 200), {}, {}};
  rate_next_bin_ = 0;
  rate_count_ = 0;
  rate_ev_s_ = 0;
  to_draw_.clear();
  to_estimate_.clear();
  drawn_count_ = 0;
  since_overview_.start();
  since_rate_.start();
  since_rate_sample_.start();
  state_text_ = "waiting for data from " + input;
  emit state_changed(state_text_);
  timer_.start();
  return Status::Ok();
}

void LiveController::stop() {
  timer_.stop();
  if (!source_) return;
  source_->stop();
  source_->wait_done(3000);
  if (recording()) write_recording();
  source_.reset();
  timeline_->set_live_available(false);
  state_text_.clear();
  emit state_changed(state_text_);
}

Status LiveController::start_recording(const QString& path, bool from_start) {
  if (path.isEmpty()) return Status::InvalidArgument("no file to record to");
  if (!source_) return Status::InvalidArgument("there is no live stream to record");
  record_path_ = path;
  record_from_ = from_start ? 0 : source_->store()->count();
  emit message("Recording " + input_ + " to " + path, false);
  return Status::Ok();
}

Result<uint64_t> LiveController::stop_recording() {
  if (!recording()) return Status::InvalidArgument("not recording");
  if (!source_) return Status::InvalidArgument("the stream is closed");
  const auto n = live::WriteReceived(*source_, record_path_.toStdString(), "evt2", record_from_);
  const QString path = std::exchange(record_path_, QString());
  if (n.ok()) emit message(QString("Recorded %1 events to %2").arg(*n).arg(path), false);
  else emit message("Recording to " + path + " failed: " + QString::fromStdString(n.status().message()), true);
  return n;
}

void LiveController::write_recording() { (void)stop_recording(); }

void LiveController::note_painted() {
  if (to_draw_.empty()) return;
  const int64_t now = NowNs();
  while (!to_draw_.empty() && to_draw_.front().first <= drawn_count_) {
    latency_.drawn_ms.push_back((now - to_draw_.front().second) * 1e-6);
    to_draw_.pop_front();
  }
}

void LiveController::note_ttc_shown(qint64 t_us) {
  if (!source_ || to_estimate_.empty()) return;
  const int64_t now = NowNs();
  const Event* ev = source_->store()->data();
  // Every piece whose events all lie at or before the estimate's window end.
  while (!to_estimate_.empty() && ev[to_estimate_.front().first - 1].t_us <= t_us) {
    latency_.ttc_ms.push_back((now - to_estimate_.front().second) * 1e-6);
    to_estimate_.pop_front();
  }
}

void LiveController::tick() {
  if (!source_) return;
  for (const auto& m : source_->take_messages()) emit message(QString::fromStdString(m.text), m.error);
  const live::LiveStatus st = source_->status();
  const uint64_t count = source_->store()->count();
  for (const auto& a : source_->take_arrivals()) {
    if (a.first == 0) continue;
    to_draw_.push_back(a);
    to_estimate_.push_back(a);
  }
  // Bounded: pieces nobody draws or estimates (Live mode off) are not kept forever.
  while (to_draw_.size() > 100000) to_draw_.pop_front();
  while (to_estimate_.size() > 100000) to_estimate_.pop_front();
  const bool done = st.state == live::LiveState::kFinished || st.state == live::LiveState::kFailed ||
                    st.state == live::LiveState::kStopped;
  if (!seq_) {
    if (st.ready && count > 0) {
      auto rec = std::make_unique<io::Recording>();
      rec->info = st.info;
      rec->info.path = input_.toStdString();
      rec->info.event_count = count;
      rec->info.t_last_us = source_->store()->data()[count - 1].t_us;
      rec->events = EventBuffer::Live(source_->store());
      auto seq = std::make_shared<Sequence>();
      seq->path = input_.toStdString();
      seq->events = std::move(rec);
      seq_ = seq;
      count_ = count;
      emit sequence_ready(seq_);
      timeline_->set_live_available(!done);
      timeline_->set_live(!done);
      drawn_count_ = count;
    } else if (done) {
      timer_.stop();
      QString why = "no events arrived from " + input_;
      emit failed(why);
      source_.reset();
      return;
    }
  } else if (count > count_) {
    io::SourceInfo& info = seq_->events->info;
    const Event* ev = source_->store()->data();
    info.event_count = count;
    info.on_events = st.info.on_events;
    info.t_last_us = ev[count - 1].t_us;
    count_ = count;
    timeline_->extend_to(info.t_last_us);
    if (timeline_->live()) drawn_count_ = count;
    if (since_overview_.elapsed() >= 100) {
      overview_->events_grew();
      since_overview_.restart();
    }
    emit grew();
  }
  if (seq_ && since_rate_.elapsed() >= 250) {
    update_rate_plot();
    since_rate_.restart();
  }
  if (st.gaps.size() != gaps_shown_) {
    std::vector<std::pair<qint64, qint64>> g;
    for (const auto& x : st.gaps) g.emplace_back(x.from_us, x.to_us);
    overview_->set_gaps(std::move(g));
    gaps_shown_ = st.gaps.size();
  }
  // The state line.
  if (since_rate_sample_.elapsed() >= 500) {
    rate_ev_s_ = (count - rate_count_) / (since_rate_sample_.elapsed() * 1e-3);
    rate_count_ = count;
    since_rate_sample_.restart();
  }
  QString text;
  switch (st.state) {
    case live::LiveState::kWaiting: text = "waiting for data from " + input_; break;
    case live::LiveState::kLive:
      text = QString("LIVE  %1 M events/s").arg(rate_ev_s_ * 1e-6, 0, 'f', 2);
      break;
    case live::LiveState::kStalled: text = "stream stalled: no data"; break;
    case live::LiveState::kReconnecting: text = "reconnecting to " + input_; break;
    case live::LiveState::kFinished: text = "finished"; break;
    case live::LiveState::kFailed: text = "stopped on an error (data before it kept)"; break;
    case live::LiveState::kStopped: text = "stopped"; break;
  }
  if (recording()) text += "  REC";
  if (text != state_text_) {
    state_text_ = text;
    emit state_changed(text);
  }
  if (done && state_ != st.state) {
    state_ = st.state;
    timeline_->set_live_available(false);
    if (recording()) write_recording();
    update_rate_plot();
    overview_->events_grew();
    timer_.stop();
    emit ended(text);
    return;
  }
  state_ = st.state;
}

void LiveController::update_rate_plot() {
  if (!seq_ || !source_) return;
  const uint64_t n = source_->store()->count();
  const MsIndexView ix = source_->store()->index(n);
  if (!ix.valid()) return;
  // Whole bins only (the newest millisecond may still be filling), 10 ms each.
  const uint64_t complete = ix.bins - 1;
  bool added = false;
  while (rate_next_bin_ + kRateBinMs <= complete) {
    const uint64_t a = ix.first[rate_next_bin_], b = ix.first[rate_next_bin_ + kRateBinMs];
    rate_.t_us.push_back(ix.base_us + static_cast<int64_t>(rate_next_bin_ * MsIndexView::kBinUs) +
                         static_cast<int64_t>(kRateBinMs * MsIndexView::kBinUs / 2));
    rate_.value.push_back(static_cast<double>(b - a) / (kRateBinMs * 1e3));  // M events per s
    rate_next_bin_ += kRateBinMs;
    added = true;
  }
  if (!added) return;
  int p = plots_->find_plot("Event rate");
  if (p < 0) p = plots_->add_plot("Event rate", {});
  plots_->set_series(p, rate_);
}

}  // namespace saccade::app
