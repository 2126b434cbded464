// Writes jAER AEDAT 2.0 (DAVIS layout) and cAER AEDAT 3.1 files, for reader tests
// of what the real DVS128 recordings do not hold (DAVIS addresses, APS and IMU
// words, packets, overflow, IMU6 and special events).
#pragma once

#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/io/recording.h"

namespace saccade::test {

struct Aedat2DavisContent {
  std::string chip = "eu.seebetter.ini.chips.davis.DAVIS240C";  // "" writes no AEChip line
  int height = 180;                   // for jAER's bottom-up y
  std::vector<Event> events;          // in Saccade's image frame
  std::vector<int64_t> external_us;   // external input events
  int aps_samples_per_event = 0;      // APS words written after each event
  int imu_words_per_event = 0;        // IMU words written after each event
};
std::string BuildAedat2Davis(const Aedat2DavisContent& c);

// DVS128 records (raw address fields) with a plain jAER header.
std::string BuildAedat2Dvs128(const std::vector<Event>& events_in_image_frame);

struct Aedat3Content {
  std::string source = "DAVIS346B";
  std::vector<std::vector<Event>> polarity_packets;
  std::vector<std::vector<io::ImuSample>> imu_packets;  // SI units; written as g and deg/s
  std::vector<io::Trigger> triggers;                    // value 1 rising, 0 falling
  int frame_packets = 0;                                // one 2x2 frame each
  int invalid_per_packet = 0;                           // events with the valid bit clear
};
std::string BuildAedat31(const Aedat3Content& c);

}  // namespace saccade::test
