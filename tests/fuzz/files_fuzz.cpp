// libFuzzer target of the other files users hand to Saccade (SACCADE_FUZZ_KIND):
// session files, rig files (Saccade JSON, OpenCV YAML, Kalibr camchain), box
// lists (CSV, Gen1 / 1Mpx .npy), IMU / odometry CSV and TTC series. The first
// byte picks the variant, the rest is the file. Any outcome but a crash, a leak
// or a hang is fine.
#include <cstdint>
#include <string>

#include "calibration/rig_files.h"
#include "engine/io/boxes.h"
#include "engine/io/sensors.h"
#include "engine/io/ttc_series.h"
#include "engine/session/session_file.h"
#include "tests/fuzz/fuzz_input.h"

using namespace saccade;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int variant = data[0];
  ++data;
  --size;
  const std::string kind = SACCADE_FUZZ_KIND;
  if (kind == "session") {
    (void)ReadSessionFile(fuzz::WriteInput(data, size, "input.saccade"));
  } else if (kind == "rig") {
    static const char* names[] = {"rig.json", "rig.yaml", "camchain.yaml"};
    (void)calib::ReadRigFile(fuzz::WriteInput(data, size, names[variant % 3]));
  } else if (kind == "boxes") {
    if (variant % 2) (void)io::ReadBoxesNpy(fuzz::WriteInput(data, size, "boxes.npy"));
    else (void)io::ReadBoxesCsv(fuzz::WriteInput(data, size, "boxes.csv"));
  } else if (kind == "series") {
    const std::string path = fuzz::WriteInput(data, size, "series.csv");
    switch (variant % 3) {
      case 0: (void)io::ReadImuCsv(path); break;
      case 1: (void)io::ReadOdometryCsv(path); break;
      default: (void)io::ReadTtcCsv(path); break;
    }
  }
  return 0;
}
