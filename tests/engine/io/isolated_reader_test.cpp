// Readers run in a child process: what they decode arrives unchanged, and a crash,
// a hang or a failing sink ends in a clear status with the caller still running.
#include "engine/io/isolated_reader.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <vector>

#include "engine/io/decode_sink.h"
#include "engine/io/reader_util.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

enum class Mode { kDecode, kCrashInHeader, kCrashInDecode, kHang, kRefuse };

// A reader whose behaviour the test picks: decodes a known stream (events in
// several batches, sub-pixel positions, triggers, IMU, progress, a salvage warning)
// or crashes, hangs, refuses the file.
class ScriptedReader final : public EventReader {
 public:
  explicit ScriptedReader(Mode mode) : mode_(mode) {
    info_.format = "scripted";
    info_.width = 64;
    info_.height = 48;
    info_.metadata["camera"] = "left";
  }
  Status decode(DecodeSink& sink, const Progress& progress) override {
    if (mode_ == Mode::kCrashInDecode) ::raise(SIGSEGV);
    if (mode_ == Mode::kHang) {
      for (;;) ::pause();
    }
    for (int b = 0; b < 3; ++b) {
      std::vector<Event> ev;
      std::vector<float> xy;
      for (int i = 0; i < 1000 * (b + 1); ++i) {
        ev.emplace_back(b * 100000 + i, static_cast<uint16_t>(i % 64), static_cast<uint16_t>(i % 48), i % 2);
        xy.push_back(static_cast<float>(i % 64) + 0.25f);
        xy.push_back(static_cast<float>(i % 48) - 0.25f);
      }
      SACCADE_RETURN_IF_ERROR(sink.on_events(ev.data(), ev.size()));
      SACCADE_RETURN_IF_ERROR(sink.on_subpixel(xy.data(), ev.size()));
      if (!progress.report((b + 1) / 3.0, "batches")) return CancelledReading("scripted");
    }
    Trigger t;
    t.t_us = 42;
    t.id = 3;
    t.value = 1;
    SACCADE_RETURN_IF_ERROR(sink.on_triggers(&t, 1));
    ImuSample s;
    s.t_us = 43;
    s.gyro_rad_s[1] = 0.5f;
    s.accel_m_s2[2] = 9.81f;
    SACCADE_RETURN_IF_ERROR(sink.on_imu(&s, 1));
    info_.warnings.push_back("salvaged 6000 events");
    return Status::Ok();
  }

 private:
  Mode mode_;
};

ReaderFactory Scripted(Mode mode) {
  return [mode](const std::string& path, const ReadOptions&) -> Result<std::unique_ptr<EventReader>> {
    if (mode == Mode::kCrashInHeader) ::raise(SIGFPE);
    if (mode == Mode::kRefuse) return Status::BadInput(path + ": not a scripted file");
    return std::unique_ptr<EventReader>(new ScriptedReader(mode));
  };
}

TEST(IsolatedReaderTest, WhatTheChildDecodesArrivesUnchanged) {
  auto r = CreateIsolatedReader("in.bin", ReadOptions(), Scripted(Mode::kDecode), "libscripted");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ((*r)->info().format, "scripted");
  EXPECT_EQ((*r)->info().width, 64);
  EXPECT_EQ((*r)->info().metadata.at("camera"), "left");
  MemorySink sink;
  std::vector<double> reported;
  const Progress progress([&](double f, const std::string& stage) {
    EXPECT_EQ(stage, "batches");
    reported.push_back(f);
    return true;
  });
  ASSERT_TRUE((*r)->decode(sink, progress).ok());
  const auto ev = sink.events.span();
  ASSERT_EQ(ev.size(), 6000u);
  EXPECT_EQ(ev[0], Event(0, 0, 0, 0));
  EXPECT_EQ(ev[1000], Event(100000, 0, 0, 0));
  EXPECT_EQ(ev[5999], Event(200000 + 2999, 2999 % 64, 2999 % 48, 1));
  ASSERT_EQ(sink.subpixel_xy.size(), 12000u);
  EXPECT_FLOAT_EQ(sink.subpixel_xy[2], 1.25f);
  EXPECT_FLOAT_EQ(sink.subpixel_xy[3], 0.75f);
  ASSERT_EQ(sink.triggers.size(), 1u);
  EXPECT_EQ(sink.triggers[0].t_us, 42);
  EXPECT_EQ(sink.triggers[0].id, 3);
  ASSERT_EQ(sink.imu.size(), 1u);
  EXPECT_FLOAT_EQ(sink.imu[0].accel_m_s2[2], 9.81f);
  ASSERT_EQ(reported.size(), 3u);
  EXPECT_DOUBLE_EQ(reported.back(), 1.0);
  // What the decode added to the header facts (a salvage warning) comes back too.
  ASSERT_EQ((*r)->info().warnings.size(), 1u);
  EXPECT_EQ((*r)->info().warnings[0], "salvaged 6000 events");
}

TEST(IsolatedReaderTest, TheReadersOwnErrorsPassThrough) {
  auto r = CreateIsolatedReader("in.bin", ReadOptions(), Scripted(Mode::kRefuse), "libscripted");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(r.status().message(), "in.bin: not a scripted file");
}

TEST(IsolatedReaderTest, ACrashBecomesADamagedFileMessage) {
  auto header = CreateIsolatedReader("bad.h5", ReadOptions(), Scripted(Mode::kCrashInHeader), "libscripted");
  ASSERT_FALSE(header.ok());
  EXPECT_EQ(header.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(header.status().message().rfind("bad.h5: libscripted crashed reading the file (", 0), 0u)
      << header.status().message();
  EXPECT_NE(header.status().message().find("damaged"), std::string::npos);

  auto r = CreateIsolatedReader("bad.h5", ReadOptions(), Scripted(Mode::kCrashInDecode), "libscripted");
  ASSERT_TRUE(r.ok());
  MemorySink sink;
  const Status st = (*r)->decode(sink, Progress());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("libscripted crashed reading the file"), std::string::npos) << st.message();
  EXPECT_EQ(sink.events.span().size(), 0u);
}

TEST(IsolatedReaderTest, CancellingStopsAHungChild) {
  auto r = CreateIsolatedReader("slow.h5", ReadOptions(), Scripted(Mode::kHang), "libscripted");
  ASSERT_TRUE(r.ok());
  MemorySink sink;
  const Progress progress([](double, const std::string&) { return true; });
  progress.cancel();
  const Status st = (*r)->decode(sink, progress);
  EXPECT_EQ(st.code(), StatusCode::kCancelled) << st.ToString();
}

class FailingSink final : public DecodeSink {
 public:
  Status on_events(const Event*, size_t) override { return Status::IoError("cache disk full"); }
};

TEST(IsolatedReaderTest, ASinkErrorStopsTheChildAndIsReturned) {
  auto r = CreateIsolatedReader("in.bin", ReadOptions(), Scripted(Mode::kDecode), "libscripted");
  ASSERT_TRUE(r.ok());
  FailingSink sink;
  const Status st = (*r)->decode(sink, Progress());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_EQ(st.message(), "cache disk full");
}

TEST(IsolatedReaderTest, RunIsolatedReturnsTheStatusOrTheCrash) {
  EXPECT_TRUE(RunIsolated([] { return Status::Ok(); }, "f.h5", "libscripted").ok());
  const Status refused = RunIsolated([] { return Status::NotFound("f.h5: no frames"); }, "f.h5", "libscripted");
  EXPECT_EQ(refused.code(), StatusCode::kNotFound);
  EXPECT_EQ(refused.message(), "f.h5: no frames");
  const Status crashed = RunIsolated(
      [] {
        ::raise(SIGBUS);
        return Status::Ok();
      },
      "f.h5", "libscripted");
  EXPECT_EQ(crashed.code(), StatusCode::kBadInput);
  EXPECT_EQ(crashed.message().rfind("f.h5: libscripted crashed reading the file (", 0), 0u) << crashed.message();
}

// Files on which libhdf5 1.10 itself crashed (found by fuzzing): the HDF5 reader
// reports them as damaged and the process lives on.
TEST(IsolatedReaderTest, Hdf5FilesThatCrashLibhdf5AreReportedAsDamaged) {
  const char* src = std::getenv("SACCADE_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const std::filesystem::path dir = std::filesystem::path(src) / "tests" / "fuzz" / "seeds" / "hdf5";
  int crashes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind("crash-", 0) != 0) continue;
    ++crashes;
    ReadOptions opts;
    opts.format = "hdf5";
    auto r = CreateReader(entry.path().string(), opts);
    Status st = r.status();
    if (r.ok()) {
      MemorySink sink;
      st = (*r)->decode(sink, Progress());
    }
    EXPECT_EQ(st.code(), StatusCode::kBadInput) << entry.path() << ": " << st.ToString();
    EXPECT_EQ(st.message().rfind(entry.path().string() + ": ", 0), 0u) << st.message();
  }
  EXPECT_GE(crashes, 1);
}

}  // namespace
}  // namespace saccade::io
