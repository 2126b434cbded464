// What a decoded recording holds: the event stream (heap or mapped cache), the
// side streams that event files carry (external triggers, IMU), and the facts a
// user asks about (format, geometry, counts, time range, header metadata).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/event_buffer.h"
#include "engine/core/status.h"

namespace saccade::io {

// External trigger / special signal. 16 bytes (stored as is in the cache).
struct Trigger {
  int64_t t_us = 0;
  uint8_t id = 0;     // trigger channel (RAW id, or AEDAT4 source type)
  uint8_t value = 0;  // 1 rising edge / pulse, 0 falling edge
  uint8_t pad_[6] = {0, 0, 0, 0, 0, 0};
};
static_assert(sizeof(Trigger) == 16, "Trigger is stored as is");

// One IMU sample in SI units. 40 bytes (stored as is in the cache).
struct ImuSample {
  int64_t t_us = 0;
  float gyro_rad_s[3] = {0, 0, 0};     // angular rate about x, y, z
  float accel_m_s2[3] = {0, 0, 0};     // specific force along x, y, z
  float temperature_c = 0;             // NaN when unknown
  float pad_ = 0;
};
static_assert(sizeof(ImuSample) == 40, "ImuSample is stored as is");

struct StreamInfo {
  std::string name;   // "events", "triggers", "imu", "frames"
  std::string kind;   // "events", "triggers", "imu", "frames"
  uint64_t count = 0;
  int64_t t_first_us = 0;
  int64_t t_last_us = 0;
};

// The largest sensor side Saccade takes (events carry 16-bit coordinates, but a
// header or data claiming more than this is damaged, and every view would allocate
// an image of that size).
inline constexpr int kMaxSensorSide = 8192;

struct SourceInfo {
  std::string path;
  std::string format;           // "evt2", "evt21", "evt3", "dat", "aedat4", "hdf5-dsec", "csv", ...
  int width = 0;                // sensor geometry, pixels (0 = unknown)
  int height = 0;
  bool geometry_from_data = false;  // true when width/height were inferred from max x / y
  uint64_t event_count = 0;
  uint64_t on_events = 0;
  int64_t t_first_us = 0;
  int64_t t_last_us = 0;
  std::map<std::string, std::string> metadata;  // header keys (sensor, serial, date, ...)
  std::vector<StreamInfo> streams;
  std::vector<std::string> warnings;  // e.g. geometry inferred, salvaged part of a damaged file
};

void to_json(nlohmann::json& j, const SourceInfo& info);
void from_json(const nlohmann::json& j, SourceInfo& info);

// A decoded recording. Owns its events (heap or memory-mapped cache); spans from
// events.span() stay valid while the Recording lives.
// A check of a cache file's contents running beside its use (see MapCache).
class CacheVerification {
 public:
  virtual ~CacheVerification() = default;
  // Blocks until the check is done: Ok, or BadInput naming the damage.
  virtual Status wait() = 0;
  // Whether the check is done (and then its result is final).
  virtual bool done() const = 0;
};

struct Recording {
  SourceInfo info;
  EventBuffer events;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  // Sub-pixel positions (x0, y0, x1, y1, ...) when the reader was asked to keep them;
  // empty otherwise. events[i] holds the rounded position of subpixel_xy[2i..2i+1].
  std::vector<float> subpixel_xy;
  bool from_cache = false;  // true when mapped from a valid native cache file
  std::string cache_path;   // the cache file used or written ("" without cache)
  // When the cache was mapped with its contents still being checked: the check
  // (stopped and joined when the recording goes away).
  std::shared_ptr<CacheVerification> verification;
};

}  // namespace saccade::io
