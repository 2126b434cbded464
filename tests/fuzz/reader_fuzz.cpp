// libFuzzer target of one event reader (SACCADE_FUZZ_FORMAT, e.g. "raw"), picked
// by --format as a user would force it: the header is read, then the whole file
// is decoded, strictly and with salvage. Any outcome but a crash, a leak, a hang or
// events out of order is fine; a reader that returns events must keep their
// contract (time order, coordinates inside the declared sensor).
#include <pthread.h>
#include <sanitizer/common_interface_defs.h>

#include <cstdint>

#include "engine/io/reader.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

class CheckingSink final : public saccade::io::DecodeSink {
 public:
  CheckingSink(int w, int h) : w_(w), h_(h) {}
  saccade::Status on_events(const saccade::Event* e, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      if (e[i].t_us < last_) __builtin_trap();  // readers deliver time order or fail
      if (w_ > 0 && h_ > 0 && (e[i].x >= w_ || e[i].y >= h_)) __builtin_trap();
      last_ = e[i].t_us;
    }
    return saccade::Status::Ok();
  }

 private:
  int w_, h_;
  int64_t last_ = INT64_MIN;
};

}  // namespace

// Readers that run in a child process (HDF5) may crash there by design; such a
// crash is not the fuzzer's finding, so the child must not report it as one.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  pthread_atfork(nullptr, nullptr, [] { __sanitizer_set_death_callback(nullptr); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = saccade::fuzz::WriteInput(data, size, "input" SACCADE_FUZZ_EXT);
  for (bool salvage : {false, true}) {
    saccade::io::ReadOptions opts;
    opts.format = SACCADE_FUZZ_FORMAT;
    opts.salvage = salvage;
    auto reader = saccade::io::CreateReader(path, opts);
    if (!reader.ok()) return 0;
    const auto& info = (*reader)->info();
    CheckingSink sink(info.width, info.height);
    (void)(*reader)->decode(sink, saccade::Progress());
  }
  return 0;
}
