// RAW output straight from the decoder gives the bytes of the whole-recording
// writers: EVT 3.0 vectors across the decoder's batches, triggers that come
// after the events, a geometry known only at the end, triggers out of order
// (for which the whole-recording writers were wrong too).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "engine/core/progress.h"
#include "engine/io/writers.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

// Runs of 3-14 events at one microsecond, row and polarity with x rising (what
// EVT 3.0 puts into vectors), 300 k in all over about 23 ms: the decoder's
// batches of 32 k end inside runs.
std::vector<Event> Runs(int width, int height, size_t count = 300000) {
  std::vector<Event> ev;
  uint32_t s = 12345;
  const auto next = [&s] { return s = s * 1664525u + 1013904223u, s >> 8; };
  int64_t t = 10;
  while (ev.size() < count) {
    t += 1 + next() % 3;
    for (int r = 0; r < 3; ++r) {
      const auto y = static_cast<uint16_t>(next() % static_cast<uint32_t>(height));
      const auto x0 = static_cast<uint16_t>(next() % static_cast<uint32_t>(width - 40));
      const int8_t p = static_cast<int8_t>(next() % 2);
      const int len = 3 + static_cast<int>(next() % 12);
      for (int k = 0; k < len; ++k) ev.emplace_back(t, static_cast<uint16_t>(x0 + k + (k > 5)), y, p);
    }
  }
  return ev;
}

std::vector<Trigger> Triggers() {
  std::vector<Trigger> tr(5);
  for (int i = 0; i < 5; ++i) {
    tr[i].t_us = 3'000 * (i + 1) + (i == 2 ? 0 : 1);
    tr[i].id = 0;
    tr[i].value = static_cast<uint8_t>(i % 2);
  }
  return tr;
}

void ExpectStreamedIsWritten(const std::string& in, const std::string& dir, const ReadOptions& read = {}) {
  OpenOptions o;
  o.read = read;
  o.use_cache = false;
  auto rec = OpenRecording(in, o);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  for (const char* enc : {"evt2", "evt3"}) {
    for (const auto& [t0, t1] : {std::pair<int64_t, int64_t>{INT64_MIN, INT64_MAX}, {5'001, 13'000}}) {
      SCOPED_TRACE(std::string(enc) + " from " + std::to_string(t0));
      WriteOptions w;
      w.encoding = enc;
      const WriteInput slice = SliceForWriting(**rec, t0, t1);
      ASSERT_TRUE(WriteByExtension(dir + "/opened.raw", slice, w).ok());
      auto n = DecodeToRaw(in, read, dir + "/streamed.raw", t0, t1, w);
      ASSERT_TRUE(n.ok()) << n.status().ToString();
      EXPECT_EQ(*n, slice.events.size());
      const std::string a = test::ReadFile(dir + "/streamed.raw"), b = test::ReadFile(dir + "/opened.raw");
      EXPECT_EQ(a.size(), b.size());
      EXPECT_TRUE(a == b) << "the streamed file differs from the written one";
      auto back = test::OpenOrDie(dir + "/streamed.raw");
      ASSERT_TRUE(back);
      EXPECT_EQ(test::ToVector(back->events.span()), test::ToVector(slice.events));
      EXPECT_EQ(back->triggers.size(), slice.triggers.size());
      EXPECT_GT(slice.events.size(), 100000u);
      EXPECT_LT(slice.events.back().t_us, t1);
    }
  }
}

TEST(RawStreamTest, TriggersThatComeAfterTheEventsAndVectorsAcrossBatches) {
  const std::string dir = test::ScratchDir("");
  const std::string raw = dir + "/in.raw";
  // RAW's decoder gives its triggers after every event: a second pass places them.
  const auto ev = Runs(640, 480);
  ASSERT_GT(ev.back().t_us, Triggers().back().t_us);
  test::WriteFile(raw, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(ev, Triggers())));
  auto rec = test::OpenOrDie(raw);
  ASSERT_TRUE(rec);
  ASSERT_EQ(rec->triggers.size(), 5u);
  ExpectStreamedIsWritten(raw, dir);
  // The second pass shows its own progress from the start: 3 M events, more
  // than one of the decoder's 8 MiB pieces of a file.
  const std::string big = dir + "/big.raw";
  const auto many = Runs(640, 480, 3'000'000);
  test::WriteFile(big, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(many, Triggers())));
  std::vector<std::pair<double, std::string>> seen;
  const Progress progress([&seen](double f, const std::string& stage) {
    seen.emplace_back(f, stage);
    return true;
  });
  ASSERT_TRUE(DecodeToRaw(big, {}, dir + "/p.raw", INT64_MIN, INT64_MAX, {}, progress).ok());
  const auto second = std::find_if(seen.begin(), seen.end(), [](const auto& s) {
    return s.second.find("again, placing the triggers") != std::string::npos;
  });
  ASSERT_NE(second, seen.end());
  EXPECT_LT(second->first, 1.0);  // the first pass had reached 1
  EXPECT_GE(seen.back().first, 1.0);
  EXPECT_NE(seen.back().second.find("again"), std::string::npos);
}

TEST(RawStreamTest, WithoutTriggersAndWithTheGeometryFromTheData) {
  const std::string dir = test::ScratchDir("");
  const std::string raw = dir + "/in.raw";
  test::WriteFile(raw, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(Runs(640, 480))));
  ExpectStreamedIsWritten(raw, dir);
  // A CSV gives no geometry: the header's is known at the end.
  WriteInput in;
  const auto ev = Runs(300, 200);
  EventBuffer b = std::move(EventBuffer::FromVector(std::vector<Event>(ev))).value();
  in.events = b.span();
  ASSERT_TRUE(WriteCsv(dir + "/in.csv", in).ok());
  ExpectStreamedIsWritten(dir + "/in.csv", dir);
}

// RAW words carry time deltas: the writers put triggers in time order, or every
// event after one out of order would read back at another time.
TEST(RawStreamTest, TriggersOutOfTimeOrderAreWrittenInTimeOrder) {
  const std::string dir = test::ScratchDir("");
  const auto ev = Runs(640, 480);
  EventBuffer b = std::move(EventBuffer::FromVector(std::vector<Event>(ev))).value();
  WriteInput in;
  in.events = b.span();
  in.width = 640;
  in.height = 480;
  in.triggers = Triggers();
  std::swap(in.triggers[1], in.triggers[3]);
  // HDF5 keeps the triggers as written and its reader gives them so.
  ASSERT_TRUE(WriteHdf5(dir + "/in.h5", in).ok());
  ExpectStreamedIsWritten(dir + "/in.h5", dir);
}

TEST(RawStreamTest, WhatRawCannotHoldAndBadInputLeaveNoFile) {
  const std::string dir = test::ScratchDir("");
  test::WriteFile(dir + "/neg.csv", "t,x,y,p\n-5,1,1,1\n3,2,2,0\n");
  auto neg = DecodeToRaw(dir + "/neg.csv", {}, dir + "/neg.raw", INT64_MIN, INT64_MAX);
  EXPECT_EQ(neg.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(neg.status().message().find("cannot hold negative timestamps (first event at t=-5 us)"),
            std::string::npos)
      << neg.status().message();
  EXPECT_FALSE(std::filesystem::exists(dir + "/neg.raw"));
  // The cut after the negative event is fine.
  auto cut = DecodeToRaw(dir + "/neg.csv", {}, dir + "/cut.raw", 0, INT64_MAX);
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(*cut, 1u);

  const std::string raw = dir + "/in.raw";
  test::WriteFile(raw, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(Runs(640, 480))));
  struct Case {
    const char* size;
    StatusCode code;
    const char* says;
  };
  for (const Case& c : {Case{"320x240", StatusCode::kBadInput, "outside the 320x240 sensor"},
                        Case{"4096x480", StatusCode::kInvalidArgument, "up to 2047"}}) {
    SCOPED_TRACE(c.size);
    ReadOptions read;
    ASSERT_TRUE(read.set_size(c.size).ok());
    const std::string out = dir + "/" + c.size + ".raw";
    auto r = DecodeToRaw(raw, read, out, INT64_MIN, INT64_MAX);
    EXPECT_EQ(r.status().code(), c.code);
    EXPECT_NE(r.status().message().find(c.says), std::string::npos) << r.status().message();
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
}  // namespace saccade::io
