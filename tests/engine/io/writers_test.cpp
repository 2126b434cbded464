// Synthetic events -> each writer -> the matching reader give identical events.
#include "engine/io/writers.h"

#include <gtest/gtest.h>

#include <hdf5.h>

#include <filesystem>

#include "engine/core/event_buffer.h"
#include "engine/io/hdf5_event_writer.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

struct Fixture {
  EventBuffer buffer;
  WriteInput in;
};

Fixture Make() {
  Fixture f;
  f.buffer = std::move(EventBuffer::FromVector(test::RandomEvents(30000, 640, 480, 12345, 3'012'345, 9))).value();
  f.in.events = f.buffer.span();
  f.in.width = 640;
  f.in.height = 480;
  Trigger a, b;
  a.t_us = 20000, a.id = 3, a.value = 1;
  b.t_us = 2'500'000, b.id = 3, b.value = 0;
  f.in.triggers = {a, b};
  ImuSample s;
  s.t_us = 40000;
  s.gyro_rad_s[2] = 0.25f;
  s.accel_m_s2[1] = -9.81f;
  s.temperature_c = 31.5f;
  f.in.imu = {s};
  f.in.metadata["serial_number"] = "S123";
  return f;
}

TEST(WritersTest, CsvRoundTrip) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.csv";
  ASSERT_TRUE(WriteCsv(p, f.in).ok());
  ReadOptions o;
  o.width = 640;
  o.height = 480;
  auto r = test::OpenOrDie(p, o);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
}

TEST(WritersTest, Hdf5RoundTripKeepsGeometryTriggersAndImu) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.h5";
  ASSERT_TRUE(WriteHdf5(p, f.in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "hdf5-saccade");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(r->info.height, 480);
  EXPECT_FALSE(r->info.geometry_from_data);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
  // The side streams come back too.
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[0].t_us, 20000);
  EXPECT_EQ(r->triggers[0].id, 3);
  EXPECT_EQ(r->triggers[0].value, 1);
  EXPECT_EQ(r->triggers[1].t_us, 2'500'000);
  EXPECT_EQ(r->triggers[1].value, 0);
  ASSERT_EQ(r->imu.size(), 1u);
  EXPECT_EQ(r->imu[0].t_us, 40000);
  EXPECT_FLOAT_EQ(r->imu[0].gyro_rad_s[2], 0.25f);
  EXPECT_FLOAT_EQ(r->imu[0].accel_m_s2[1], -9.81f);
  EXPECT_FLOAT_EQ(r->imu[0].temperature_c, 31.5f);
  // And through the native cache.
  auto cached = test::OpenOrDie(p, {}, test::ScratchDir("h5cache"));
  ASSERT_TRUE(cached);
  EXPECT_EQ(cached->triggers.size(), 2u);
  EXPECT_EQ(cached->imu.size(), 1u);
}

TEST(WritersTest, Evt2RoundTripWithTriggersAndHeader) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.raw";
  ASSERT_TRUE(WriteEvt2(p, f.in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt2");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(r->info.metadata.at("serial_number"), "S123");
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[0].t_us, 20000);
  EXPECT_EQ(r->triggers[1].value, 0);
}

TEST(WritersTest, SliceForWritingCutsEveryStream) {
  Fixture f = Make();
  Recording rec;
  rec.events = std::move(f.buffer);
  rec.triggers = f.in.triggers;
  rec.imu = f.in.imu;
  rec.info.width = 640;
  rec.info.height = 480;
  const WriteInput cut = SliceForWriting(rec, 1'000'000, 2'000'000);
  EXPECT_EQ(cut.events.size(), rec.events.slice(1'000'000, 2'000'000).size());
  EXPECT_TRUE(cut.triggers.empty());
  EXPECT_TRUE(cut.imu.empty());
  EXPECT_GE(cut.events.front().t_us, 1'000'000);
  EXPECT_LT(cut.events.back().t_us, 2'000'000);
}

TEST(WritersTest, FailedWritesLeaveNothingBehind) {
  Fixture f = Make();
  const Status st = WriteCsv("/proc/definitely/not/here.csv", f.in);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_FALSE(WriteByExtension(test::ScratchDir("") + "/x.mp4", f.in).ok());
  WriteInput neg = f.in;
  std::vector<Event> early = {Event(-5, 1, 1, 1)};
  neg.events = EventSpan(early.data(), early.size());
  EXPECT_EQ(WriteEvt2(test::ScratchDir("n") + "/n.raw", neg).code(), StatusCode::kInvalidArgument);
}

TEST(WritersTest, CsvTextIsExact) {
  // Times shared by several events, coordinates of every digit count, the
  // largest coordinates a sensor has, negative times.
  std::vector<Event> ev = {Event(-12, 0, 0, 0),      Event(0, 9, 10, 1),       Event(0, 99, 100, 0),
                           Event(7, 999, 1000, 1),   Event(7, 9999, 8191, 1),  Event(123456789012, 65535, 1, 0)};
  WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  const std::string p = test::ScratchDir("") + "/exact.csv";
  ASSERT_TRUE(WriteCsv(p, in).ok());
  EXPECT_EQ(test::ReadFile(p),
            "t,x,y,p\n-12,0,0,0\n0,9,10,1\n0,99,100,0\n7,999,1000,1\n7,9999,8191,1\n123456789012,65535,1,0\n");
}

TEST(WritersTest, LargeCsvSpansManyBuffersInOrder) {
  // 700 k events: more than one 8 MiB buffer of text, handed to the writing thread.
  EventBuffer b = std::move(EventBuffer::FromVector(test::RandomEvents(700000, 1280, 720, 0, 5'000'000, 3))).value();
  WriteInput in;
  in.events = b.span();
  in.width = 1280;
  in.height = 720;
  const std::string p = test::ScratchDir("") + "/large.csv";
  ASSERT_TRUE(WriteCsv(p, in, WriteOptions{"evt2", "none", /*sync=*/true}).ok());
  ReadOptions o;
  o.width = 1280;
  o.height = 720;
  auto r = test::OpenOrDie(p, o);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(in.events));
}

TEST(WritersTest, DecodingStraightToCsvWritesWhatOpeningAndWritingDoes) {
  // 700 k events in a RAW file: several rounds of both cores' groups.
  const auto ev = test::RandomEvents(700000, 1280, 720, 1'000, 5'000'000, 8);
  const std::string dir = test::ScratchDir("");
  const std::string raw = dir + "/in.raw";
  test::WriteFile(raw, test::RawFile({"evt 2.0", "geometry 1280x720"}, test::EncodeEvt2(ev)));
  auto rec = test::OpenOrDie(raw);
  ASSERT_TRUE(rec);
  for (const auto& [t0, t1] : {std::pair<int64_t, int64_t>{INT64_MIN, INT64_MAX}, {1'234'567, 3'000'001}}) {
    ASSERT_TRUE(WriteCsv(dir + "/opened.csv", SliceForWriting(*rec, t0, t1)).ok());
    auto n = DecodeToCsv(raw, {}, dir + "/streamed.csv", t0, t1);
    ASSERT_TRUE(n.ok()) << n.status().ToString();
    EXPECT_EQ(*n, rec->events.slice(t0, t1).size());
    EXPECT_EQ(test::ReadFile(dir + "/streamed.csv"), test::ReadFile(dir + "/opened.csv"));
  }
  // The checks of opening apply: an event outside the declared sensor is bad input, and nothing is left behind.
  ReadOptions small;
  ASSERT_TRUE(small.set_size("640x480").ok());
  auto bad = DecodeToCsv(raw, small, dir + "/bad.csv", INT64_MIN, INT64_MAX);
  EXPECT_EQ(bad.status().code(), StatusCode::kBadInput);
  EXPECT_NE(bad.status().message().find("outside the 640x480 sensor"), std::string::npos)
      << bad.status().message();
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.csv"));
}

TEST(WritersTest, Hdf5EveryCompressionReadsBack) {
  Fixture f = Make();
  for (const char* z : {"none", "gzip", "lz4", "zstd"}) {
    SCOPED_TRACE(z);
    WriteOptions o;
    o.compression = z;
    const std::string p = test::ScratchDir(z) + "/out.h5";
    ASSERT_TRUE(WriteHdf5(p, f.in, o).ok());
    auto r = test::OpenOrDie(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->info.width, 640);
    EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
  }
  // Compression makes the file smaller than the raw columns.
  EXPECT_LT(std::filesystem::file_size(test::ScratchDir("zstd") + "/out.h5"),
            std::filesystem::file_size(test::ScratchDir("none") + "/out.h5"));
  WriteOptions bad;
  bad.compression = "brotli";
  const Status st = WriteHdf5(test::ScratchDir("bad") + "/x.h5", f.in, bad);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("none, gzip, lz4 or zstd"), std::string::npos);
}

TEST(WritersTest, Hdf5SlabsCoverMoreThanOneMillionEvents) {
  EventBuffer b = std::move(EventBuffer::FromVector(test::RandomEvents(1'300'000, 640, 480, 0, 3'000'000, 5))).value();
  WriteInput in;
  in.events = b.span();
  in.width = 640;
  in.height = 480;
  const std::string p = test::ScratchDir("") + "/slabs.h5";
  ASSERT_TRUE(WriteHdf5(p, in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(in.events));
}

// The datasets of `name` in an HDF5 file, as bytes (for comparing two files
// whose object headers differ in their creation times).
std::vector<uint8_t> DatasetBytes(const std::string& file, const char* name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  const hid_t type = H5Dget_type(d);
  const hid_t space = H5Dget_space(d);
  std::vector<uint8_t> bytes(static_cast<size_t>(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type));
  if (!bytes.empty()) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  H5Sclose(space);
  H5Tclose(type);
  H5Dclose(d);
  H5Fclose(f);
  return bytes;
}

TEST(WritersTest, DecodingStraightToHdf5WritesWhatOpeningAndWritingDoes) {
  // More events than one slab of the columns' positioned writes (2^21), and a
  // count that leaves every column a tail shorter than a 4 KiB block.
  const auto ev = test::RandomEvents(2'300'001, 1280, 720, 1'000, 5'000'000, 8);
  std::vector<Trigger> triggers(3);
  for (int i = 0; i < 3; ++i) triggers[i].t_us = 1'000'000 * (i + 1), triggers[i].value = static_cast<uint8_t>(i % 2);
  const std::string dir = test::ScratchDir("");
  const std::string raw = dir + "/in.raw";
  test::WriteFile(raw, test::RawFile({"evt 2.0", "geometry 1280x720"}, test::EncodeEvt2(ev, triggers)));
  auto rec = test::OpenOrDie(raw);
  ASSERT_TRUE(rec);
  ASSERT_EQ(rec->triggers.size(), 3u);
  for (const char* z : {"none", "lz4"}) {
    for (const auto& [t0, t1] : {std::pair<int64_t, int64_t>{INT64_MIN, INT64_MAX}, {1'234'567, 3'000'001}}) {
      SCOPED_TRACE(std::string(z) + " from " + std::to_string(t0));
      WriteOptions o;
      o.compression = z;
      const WriteInput slice = SliceForWriting(*rec, t0, t1);
      ASSERT_TRUE(WriteHdf5(dir + "/opened.h5", slice, o).ok());
      auto n = DecodeToHdf5(raw, {}, dir + "/streamed.h5", t0, t1, o);
      ASSERT_TRUE(n.ok()) << n.status().ToString();
      EXPECT_EQ(*n, slice.events.size());
      for (const char* name : {"/events/t", "/events/x", "/events/y", "/events/p", "/ms_to_idx", "/t_offset",
                               "/triggers/t", "/triggers/value"})
        EXPECT_EQ(DatasetBytes(dir + "/streamed.h5", name), DatasetBytes(dir + "/opened.h5", name)) << name;
      auto back = test::OpenOrDie(dir + "/streamed.h5");
      ASSERT_TRUE(back);
      EXPECT_EQ(test::ToVector(back->events.span()), test::ToVector(slice.events));
      EXPECT_EQ(back->triggers.size(), slice.triggers.size());
      EXPECT_EQ(back->info.width, 1280);
    }
  }
  ReadOptions small;
  ASSERT_TRUE(small.set_size("640x480").ok());
  auto bad = DecodeToHdf5(raw, small, dir + "/bad.h5", INT64_MIN, INT64_MAX);
  EXPECT_EQ(bad.status().code(), StatusCode::kBadInput);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.h5"));
}

// Uncompressed columns grow in chunks that start on 4 KiB boundaries (so that
// they can be written past the page cache), with the events where they belong.
TEST(WritersTest, Hdf5ColumnChunksAreBlockAligned) {
  EventBuffer b = std::move(EventBuffer::FromVector(test::RandomEvents(150'000, 640, 480, 0, 1'000'000, 2))).value();
  const std::string dir = test::ScratchDir("");
  WriteInput in;
  in.events = b.span();
  in.width = 640;
  in.height = 480;
  ASSERT_TRUE(WriteHdf5(dir + "/a.h5", in).ok());
  const hid_t f = H5Fopen((dir + "/a.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  for (const char* name : {"/events/t", "/events/x", "/events/y", "/events/p"}) {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    hsize_t chunks = 0;
    const hid_t space = H5Dget_space(d);
    ASSERT_GE(H5Dget_num_chunks(d, space, &chunks), 0);
    EXPECT_EQ(chunks, 3u) << name;  // 150 k events in chunks of 65,536
    for (hsize_t k = 0; k < chunks; ++k) {
      hsize_t offset = 0, bytes = 0;
      haddr_t at = HADDR_UNDEF;
      ASSERT_GE(H5Dget_chunk_info(d, space, k, &offset, nullptr, &at, &bytes), 0);
      EXPECT_EQ(at % 4096, 0u) << name << " chunk " << k;
    }
    H5Sclose(space);
    H5Dclose(d);
  }
  H5Fclose(f);
  // A file system that refuses O_DIRECT still gets every byte (the buffered path).
  auto r = test::OpenOrDie(dir + "/a.h5");
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(in.events));

  // The writer's own count and index, fed in pieces.
  Hdf5EventWriter w(dir + "/pieces.h5", "pieces.h5", "none");
  ASSERT_TRUE(w.create().ok());
  for (size_t i = 0; i < 150'000; i += 7'001) ASSERT_TRUE(w.append(b.span().data() + i, std::min<size_t>(7'001, 150'000 - i)).ok());
  EXPECT_EQ(w.events(), 150'000u);
  ASSERT_TRUE(w.finish(Hdf5Extras{640, 480, {}, {}}).ok());
  auto back = test::OpenOrDie(dir + "/pieces.h5");
  ASSERT_TRUE(back);
  EXPECT_EQ(test::ToVector(back->events.span()), test::ToVector(in.events));
}

// A recording on a Unix-time clock (as DV's AEDAT4 files are): /events/t and
// /ms_to_idx are relative to /t_offset, as DSEC's are, and read back absolute.
TEST(WritersTest, Hdf5OfAnAbsoluteClockStoresTimesRelativeToTOffset) {
  const int64_t t0 = 1'605'537'493'718'345;
  EventBuffer b = std::move(EventBuffer::FromVector(test::RandomEvents(20000, 320, 240, t0, t0 + 589'917, 3))).value();
  WriteInput in;
  in.events = b.span();
  in.width = 320;
  in.height = 240;
  const std::string p = test::ScratchDir("") + "/unix_time.h5";
  ASSERT_TRUE(WriteHdf5(p, in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(in.events));

  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  long long offset = 0;
  const hid_t off = H5Dopen2(f, "/t_offset", H5P_DEFAULT);
  ASSERT_GE(H5Dread(off, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &offset), 0);
  EXPECT_EQ(offset, b.span().front().t_us / 1000 * 1000);
  const hid_t ms = H5Dopen2(f, "/ms_to_idx", H5P_DEFAULT);
  const hid_t space = H5Dget_space(ms);
  hsize_t dims = 0;
  H5Sget_simple_extent_dims(space, &dims, nullptr);
  EXPECT_EQ(dims, static_cast<hsize_t>((b.span().back().t_us - offset) / 1000 + 1));  // 0.59 s: 591 entries
  H5Sclose(space);
  H5Dclose(ms);
  H5Dclose(off);
  H5Fclose(f);
}

// Events that make EVT 3.0 use each of its words: runs along a row (vectors),
// lone events, both polarities, several rows at one time, triggers, and gaps in
// time longer than the 24-bit time base's 16.8 s wrap.
std::vector<Event> Evt3Events() {
  std::vector<Event> ev;
  int64_t t = 11'750'970;  // a sensor clock that does not start at 0
  for (int k = 0; k < 4000; ++k) {
    const uint16_t y = static_cast<uint16_t>((k * 37) % 720);
    const uint16_t x0 = static_cast<uint16_t>((k * 101) % 1260);
    for (int i = 0; i < 1 + k % 14; ++i) ev.emplace_back(t, static_cast<uint16_t>(x0 + i + (i > 6)), y, k % 2);
    if (k % 5 == 0) ev.emplace_back(t, 1279, static_cast<uint16_t>((y + 1) % 720), 1);  // another row, same time
    t += (k % 3 == 0) ? 1 : (k % 7 == 0 ? 4096 : 37);
    if (k == 2000) t += 40'000'000;  // 40 s without events: more than two wraps
  }
  return ev;
}

TEST(WritersTest, Evt3RoundTripEventForEvent) {
  std::vector<Event> ev = Evt3Events();
  WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  in.width = 1280;
  in.height = 720;
  Trigger a;
  a.t_us = ev.front().t_us + 5, a.id = 2, a.value = 1;
  Trigger b;
  b.t_us = ev.back().t_us, b.id = 2, b.value = 0;
  in.triggers = {a, b};
  in.metadata["serial_number"] = "S9";
  const std::string p = test::ScratchDir("") + "/out3.raw";
  WriteOptions o;
  o.encoding = "evt3";
  ASSERT_TRUE(WriteByExtension(p, in, o).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt3");
  EXPECT_EQ(r->info.width, 1280);
  EXPECT_EQ(r->info.metadata.at("serial_number"), "S9");
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[0].t_us, a.t_us);
  EXPECT_EQ(r->triggers[1].t_us, b.t_us);
  EXPECT_EQ(r->triggers[1].value, 0);
  // Vectors make the file smaller than one word per event.
  const uint64_t bytes = std::filesystem::file_size(p);
  EXPECT_LT(bytes, 2 * ev.size());
}

TEST(WritersTest, Evt3RefusesWhatItCannotHold) {
  std::vector<Event> early = {Event(-5, 1, 1, 1)};
  WriteInput in;
  in.events = EventSpan(early.data(), early.size());
  in.width = 640;
  in.height = 480;
  EXPECT_EQ(WriteEvt3(test::ScratchDir("n3") + "/n.raw", in).code(), StatusCode::kInvalidArgument);
  in.width = 4096;
  std::vector<Event> ok = {Event(5, 1, 1, 1)};
  in.events = EventSpan(ok.data(), ok.size());
  EXPECT_EQ(WriteEvt3(test::ScratchDir("n3") + "/w.raw", in).code(), StatusCode::kInvalidArgument);
  WriteOptions o;
  o.encoding = "evt4";
  EXPECT_EQ(WriteByExtension(test::ScratchDir("n3") + "/e.raw", in, o).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace saccade::io
