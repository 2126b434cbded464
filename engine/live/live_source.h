// LiveSource: a recording that is still arriving, decoded on a thread of its own
// into a LiveEventStore that viewers read while it grows.
//
//  - A file another program is appending to (RAW, AEDAT 4.0, AEDAT 2.0, CSV) is
//    tailed: new bytes are decoded as they land, a record cut at the current end
//    waits for its rest, and the native cache is written as the file grows. A
//    file that stops growing for `idle_finish_s` is finished: its cache is
//    completed and named for the file as it is then (what a cold open of the
//    finished file finds). A file that shrinks or is replaced is reported and
//    nothing after it is mixed in.
//  - A network stream (tcp://HOST:PORT: DV's AEDAT 4.0 framing, or RAW EVT words
//    with or without a header) is read as it comes; after a drop the source
//    reconnects and marks the gap; a stream that breaks mid-record, sends
//    garbage or stalls is reported, and nothing received before is lost.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/live_event_store.h"
#include "engine/core/status.h"
#include "engine/io/read_options.h"
#include "engine/io/recording.h"

namespace saccade::live {

struct LiveOptions {
  std::string input;  // a file path, or tcp://HOST:PORT
  io::ReadOptions read;
  // Files.
  int poll_ms = 10;            // how often the end of the file is looked at
  double idle_finish_s = 5;    // no growth for this long: finished (0: never, until stop())
  bool cache = true;           // write the native cache while the file grows
  std::string cache_dir;       // "" = DefaultCacheDir()
  // Streams.
  bool reconnect = true;       // after a drop or a closed stream, connect again
  int reconnect_ms = 500;      // wait before each new attempt
  int connect_timeout_ms = 2000;
  double stall_s = 2;          // no bytes for this long: reported as stalled
  uint64_t capacity_events = LiveEventStore::kDefaultCapacity;
};

enum class LiveState { kWaiting, kLive, kStalled, kReconnecting, kFinished, kFailed, kStopped };
const char* LiveStateName(LiveState s);

// Events are missing between these times: the stream dropped and came back.
struct LiveGap {
  int64_t from_us = 0;  // the last event before the drop
  int64_t to_us = 0;    // the first event after it
};

struct LiveMessage {
  bool error = false;
  std::string text;
};

struct LiveStatus {
  LiveState state = LiveState::kWaiting;
  bool ready = false;          // the header is read: info has format and geometry
  io::SourceInfo info;         // counts and time range as of now
  uint64_t bytes = 0;          // bytes received
  uint64_t dropped = 0;        // events older than those kept (a stream that restarted) that were left out
  int connections = 0;
  std::vector<LiveGap> gaps;
  std::string cache_path;      // the finished cache ("" before, or without one)
  bool is_stream = false;
};

class LiveSource {
 public:
  // Checks the input (a file that exists, a well-formed URL) and starts reading.
  static Result<std::unique_ptr<LiveSource>> Start(const LiveOptions& options);
  ~LiveSource();  // stops and joins

  void stop();
  const std::shared_ptr<const LiveEventStore>& store() const { return store_view_; }
  LiveStatus status() const;
  // What happened since the last call: messages, triggers, IMU samples, and for
  // each decoded piece the event count after it with its arrival time
  // (steady clock, ns).
  std::vector<LiveMessage> take_messages();
  std::vector<io::Trigger> take_triggers();
  std::vector<io::ImuSample> take_imu();
  std::vector<std::pair<uint64_t, int64_t>> take_arrivals();
  // Every trigger and IMU sample received (for writing what was received).
  std::vector<io::Trigger> all_triggers() const;
  std::vector<io::ImuSample> all_imu() const;
  // Waits until the source is finished, failed or stopped; false on timeout.
  bool wait_done(int timeout_ms) const;
  bool done() const;

 private:
  class Sink;
  explicit LiveSource(const LiveOptions& o);
  void run_file();
  void run_stream();
  void message(bool error, const std::string& text);
  void set_state(LiveState s);

  LiveOptions opts_;
  std::shared_ptr<LiveEventStore> store_;
  std::shared_ptr<const LiveEventStore> store_view_;
  std::atomic<bool> stop_{false};
  std::thread thread_;

  mutable std::mutex mu_;
  mutable std::condition_variable done_cv_;
  LiveStatus status_;
  std::vector<LiveMessage> messages_;
  std::vector<io::Trigger> new_triggers_, triggers_;
  std::vector<io::ImuSample> new_imu_, imu_;
  std::deque<std::pair<uint64_t, int64_t>> arrivals_;
};

// Writes what a source received (events, triggers, IMU) to `path`, by its
// extension as convert does (.csv, .h5, .raw with `encoding`): every event from
// the `from_event`-th on (0: all), with the side streams from its time on.
// Returns the number of events written.
Result<uint64_t> WriteReceived(const LiveSource& source, const std::string& path, const std::string& encoding = "evt2",
                               uint64_t from_event = 0);

}  // namespace saccade::live
