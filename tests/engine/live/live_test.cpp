// Live sources: the stream decoders against the file readers (every real
// recording, fed in odd pieces), the live store, the network framing, and a
// stream that breaks, sends garbage, stalls, drops and comes back, or a
// followed file that shrinks.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "engine/core/live_event_store.h"
#include "engine/core/mapped_file.h"
#include "engine/io/open.h"
#include "engine/io/writers.h"
#include "engine/live/live_source.h"
#include "engine/live/net.h"
#include "engine/live/replay_server.h"
#include "engine/live/stream_decoder.h"
#include "engine/live/stream_encoder.h"
#include "tests/support/generators.h"
#include "tests/support/stream_server.h"
#include "tests/support/test_data.h"

namespace saccade::live {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::unique_ptr<io::Recording> Cold(const std::string& path, io::ReadOptions read = {}) {
  io::OpenOptions o;
  o.use_cache = false;
  o.read = read;
  auto r = io::OpenRecording(path, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

// Feeds `bytes` to a decoder in pieces of `piece` bytes.
Status Decode(const std::string& bytes, size_t piece, io::MemorySink* sink, std::unique_ptr<StreamDecoder>* out,
              io::ReadOptions read = {}) {
  auto dec = MakeStreamDecoder(bytes.substr(0, 64), read, "test");
  if (!dec.ok()) return dec.status();
  for (size_t i = 0; i < bytes.size(); i += piece) {
    const size_t n = std::min(piece, bytes.size() - i);
    SACCADE_RETURN_IF_ERROR((*dec)->feed(reinterpret_cast<const uint8_t*>(bytes.data() + i), n, *sink));
  }
  *out = std::move(dec).value();
  return Status::Ok();
}

TEST(StreamDecoderTest, EveryRealRecordingDecodesInOddPiecesToTheReadersEvents) {
  for (const char* name : {"evt3_sample.raw", "evt2_sample.raw", "sample.aedat4", "dvs128_blink/calibration_1.aedat"}) {
    SCOPED_TRACE(name);
    const std::string path = test::RealData(name);
    auto ref = Cold(path);
    ASSERT_TRUE(ref);
    io::MemorySink sink;
    std::unique_ptr<StreamDecoder> dec;
    ASSERT_TRUE(Decode(ReadAll(path), 7777, &sink, &dec).ok());
    const EventSpan a = ref->events.span(), b = sink.events.span();
    ASSERT_EQ(b.size(), a.size());
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
    EXPECT_EQ(dec->info().width, ref->info.width);
    EXPECT_EQ(dec->info().height, ref->info.height);
    EXPECT_EQ(sink.imu.size(), ref->imu.size());
    EXPECT_EQ(sink.triggers.size(), ref->triggers.size());
    if (std::string(name) == "sample.aedat4") {
      // The FileDataTable at the end is not a packet: it waits, and finish() says where.
      const Status fin = dec->finish();
      EXPECT_EQ(fin.code(), StatusCode::kBadInput);
    } else {
      EXPECT_TRUE(dec->finish().ok());
    }
  }
}

TEST(StreamDecoderTest, CsvLinesCutAnywhereDecodeWithTheSensorSizeGiven) {
  const std::string path = test::ScratchDir("live_csv") + "/e.csv";
  auto ev = EventBuffer::FromVector(test::RandomEvents(5000, 320, 240, 0, 100000, 3));
  ASSERT_TRUE(ev.ok());
  io::WriteInput in;
  in.events = ev->span();
  in.width = 320;
  in.height = 240;
  ASSERT_TRUE(io::WriteCsv(path, in).ok());
  io::ReadOptions read;
  io::MemorySink sink;
  std::unique_ptr<StreamDecoder> dec;
  // Without the size: a clear refusal.
  EXPECT_EQ(Decode(ReadAll(path), 13, &sink, &dec, read).code(), StatusCode::kInvalidArgument);
  read.width = 320;
  read.height = 240;
  io::MemorySink sink2;
  ASSERT_TRUE(Decode(ReadAll(path), 13, &sink2, &dec, read).ok());
  ASSERT_EQ(sink2.events.size(), 5000u);
  EXPECT_TRUE(std::equal(ev->span().begin(), ev->span().end(), sink2.events.span().begin()));
  EXPECT_TRUE(dec->finish().ok());
}

TEST(StreamDecoderTest, DamageNamesTheStreamByteAndGarbageIsRefused) {
  std::string raw = ReadAll(test::RealData("evt2_sample.raw"));
  const size_t header = raw.find("\n", raw.rfind("% ")) + 1;
  // A CD word with an x beyond the 640x480 sensor, 400 words into the payload.
  const uint32_t bad = (0u << 28) | (63u << 22) | (2000u << 11) | 5u;
  std::memcpy(&raw[header + 4 * 400], &bad, 4);
  io::MemorySink sink;
  std::unique_ptr<StreamDecoder> dec;
  const Status st = Decode(raw, 1000, &sink, &dec);
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("byte " + std::to_string(header + 4 * 400)), std::string::npos) << st.message();
  const std::string garbage = "\x01\x02\x03\x04\xff\xfe\x00\x11garbage-bytes!!";
  auto g = MakeStreamDecoder(garbage, io::ReadOptions(), "tcp://x:1");
  ASSERT_FALSE(g.ok());
  EXPECT_EQ(g.status().code(), StatusCode::kBadInput);
  EXPECT_NE(g.status().message().find("none of RAW"), std::string::npos);
}

TEST(LiveEventStoreTest, PublishedSpansMatchAnIndexedBufferAndOldEventsAreRefused) {
  const std::vector<Event> ev = test::RandomEvents(20000, 64, 64, 5'000'123, 5'900'000, 4);
  LiveEventStore store(1 << 20);
  for (size_t i = 0; i < ev.size(); i += 333) ASSERT_TRUE(store.append(ev.data() + i, std::min<size_t>(333, ev.size() - i)).ok());
  ASSERT_EQ(store.count(), ev.size());
  auto ref = EventBuffer::FromVector(ev);
  ASSERT_TRUE(ref.ok());
  const EventSpan s = store.span(store.count());
  for (int64_t t : {5'000'000, 5'000'500, 5'123'456, 5'899'999, 6'000'000}) {
    EXPECT_EQ(s.slice(t - 20000, t).size(), ref->slice(t - 20000, t).size()) << t;
    EXPECT_EQ(s.lower_bound(t), ref->span().lower_bound(t)) << t;
  }
  const Event old(5'000'000, 1, 1, 1);
  EXPECT_EQ(store.append(&old, 1).code(), StatusCode::kBadInput);
  EXPECT_EQ(store.count(), ev.size());
  // A live EventBuffer follows the store.
  auto shared = std::make_shared<LiveEventStore>(1024);
  EventBuffer live = EventBuffer::Live(shared);
  EXPECT_TRUE(live.empty());
  ASSERT_TRUE(shared->append(ev.data(), 10).ok());
  EXPECT_EQ(live.size(), 10u);
  EXPECT_EQ(live.span().back(), ev[9]);
}

TEST(StreamEncoderTest, DvNetworkFramingRoundTripsEventsTriggersAndImu) {
  auto rec = Cold(test::RealData("sample.aedat4"));
  ASSERT_TRUE(rec);
  io::WriteInput about;
  about.width = rec->info.width;
  about.height = rec->info.height;
  for (const char* comp : {"none", "lz4"}) {
    auto enc = MakeStreamEncoder("aedat4", about, rec->info.t_last_us, comp);
    ASSERT_TRUE(enc.ok());
    std::string bytes = (*enc)->header();
    io::WriteInput all = io::SliceForWriting(*rec, INT64_MIN, INT64_MAX);
    ASSERT_TRUE((*enc)->encode(all, &bytes).ok());
    io::MemorySink sink;
    std::unique_ptr<StreamDecoder> dec;
    ASSERT_TRUE(Decode(bytes, 4096, &sink, &dec).ok());
    EXPECT_TRUE(dec->finish().ok());
    ASSERT_EQ(sink.events.size(), rec->events.size());
    EXPECT_TRUE(std::equal(rec->events.span().begin(), rec->events.span().end(), sink.events.span().begin()));
    ASSERT_EQ(sink.triggers.size(), rec->triggers.size());
    for (size_t i = 0; i < sink.triggers.size(); ++i) EXPECT_EQ(sink.triggers[i].t_us, rec->triggers[i].t_us);
    ASSERT_EQ(sink.imu.size(), rec->imu.size());
    for (size_t i = 0; i < sink.imu.size(); ++i) EXPECT_NEAR(sink.imu[i].accel_m_s2[2], rec->imu[i].accel_m_s2[2], 1e-5);
  }
  // EVT 2.0 cannot carry a Unix-time clock: refused with the limit.
  EXPECT_EQ(MakeStreamEncoder("evt2", about, rec->info.t_last_us).status().code(), StatusCode::kInvalidArgument);
}

using test::MakeAedat4TestStream;
using test::ScriptedStreamServer;

bool HasMessage(LiveSource& s, const std::string& part, std::vector<LiveMessage>* seen) {
  for (auto& m : s.take_messages()) seen->push_back(m);
  for (const auto& m : *seen)
    if (m.text.find(part) != std::string::npos) return true;
  return false;
}

TEST(LiveSourceTest, AStreamBrokenMidPacketKeepsEverythingBeforeAndSaysWhere) {
  const auto stream = MakeAedat4TestStream(0, 50000);
  const auto& [header, packets, ev] = stream;
  std::string whole;
  for (int k = 0; k < 30; ++k) whole += packets[k];
  const size_t events_sent = EventBuffer::FromVector(ev)->slice(0, 30000).size();
  const std::string half = packets[30].substr(0, packets[30].size() / 2);
  ScriptedStreamServer server({{{0, header}, {0, whole}, {50, half}}});
  LiveOptions o;
  o.input = server.url();
  o.reconnect = false;
  auto src = LiveSource::Start(o);
  ASSERT_TRUE(src.ok());
  ASSERT_TRUE((*src)->wait_done(10000));
  std::vector<LiveMessage> seen;
  EXPECT_TRUE(HasMessage(**src, "ended inside a record", &seen));
  EXPECT_EQ((*src)->store()->count(), events_sent);
  EXPECT_TRUE(std::equal(ev.begin(), ev.begin() + static_cast<ptrdiff_t>(events_sent), (*src)->store()->data()));
}

TEST(LiveSourceTest, GarbageIsReportedAndAStallIsSaidThenCleared) {
  {
    ScriptedStreamServer server({{{0, std::string(64, '\x07') + "\x01\x02garbage"}}});
    LiveOptions o;
    o.input = server.url();
    o.reconnect = false;
    auto src = LiveSource::Start(o);
    ASSERT_TRUE(src.ok());
    ASSERT_TRUE((*src)->wait_done(10000));
    std::vector<LiveMessage> seen;
    EXPECT_TRUE(HasMessage(**src, "none of RAW", &seen));
    EXPECT_EQ((*src)->status().state, LiveState::kFailed);
  }
  const auto stream = MakeAedat4TestStream(0, 20000);
  const auto& [header, packets, ev] = stream;
  ScriptedStreamServer server({{{0, header}, {0, packets[0]}, {900, packets[1]}}});
  LiveOptions o;
  o.input = server.url();
  o.reconnect = false;
  o.stall_s = 0.3;
  auto src = LiveSource::Start(o);
  ASSERT_TRUE(src.ok());
  ASSERT_TRUE((*src)->wait_done(10000));
  std::vector<LiveMessage> seen;
  EXPECT_TRUE(HasMessage(**src, "stalled", &seen));
  EXPECT_TRUE(HasMessage(**src, "data again", &seen));
  EXPECT_EQ((*src)->store()->count(), EventBuffer::FromVector(ev)->slice(0, 2000).size());
}

TEST(LiveSourceTest, AfterADropTheSourceReconnectsAndMarksTheGap) {
  const auto s1 = MakeAedat4TestStream(0, 10000), s2 = MakeAedat4TestStream(30000, 40000);
  const std::vector<Event>& a = s1.events;
  const std::vector<Event>& b = s2.events;
  std::string p1, p2;
  for (const auto& p : s1.packets) p1 += p;
  for (const auto& p : s2.packets) p2 += p;
  ScriptedStreamServer server({{{0, s1.header}, {0, p1}}, {{0, s2.header}, {0, p2}}});
  LiveOptions o;
  o.input = server.url();
  o.reconnect_ms = 50;
  auto src = LiveSource::Start(o);
  ASSERT_TRUE(src.ok());
  for (int i = 0; i < 200 && (*src)->store()->count() < a.size() + b.size(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ((*src)->store()->count(), a.size() + b.size());
  const LiveStatus st = (*src)->status();
  ASSERT_EQ(st.gaps.size(), 1u);
  EXPECT_EQ(st.gaps[0].from_us, a.back().t_us);
  EXPECT_EQ(st.gaps[0].to_us, b.front().t_us);
  EXPECT_EQ(st.connections, 2);
  (*src)->stop();
}

TEST(LiveSourceTest, AFollowedFileThatShrinksIsReportedAndNothingIsMixedIn) {
  const std::string dir = test::ScratchDir("live_shrink");
  const std::string path = dir + "/f.raw";
  std::string raw = ReadAll(test::RealData("evt2_sample.raw"));
  { std::ofstream(path, std::ios::binary) << raw.substr(0, 400000); }
  LiveOptions o;
  o.input = path;
  o.cache = false;
  o.idle_finish_s = 0;
  auto src = LiveSource::Start(o);
  ASSERT_TRUE(src.ok());
  for (int i = 0; i < 200 && (*src)->status().bytes < 400000; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const uint64_t before = (*src)->store()->count();
  EXPECT_GT(before, 0u);
  std::filesystem::resize_file(path, 1000);
  ASSERT_TRUE((*src)->wait_done(5000));
  std::vector<LiveMessage> seen;
  EXPECT_TRUE(HasMessage(**src, "shrank", &seen));
  EXPECT_EQ((*src)->store()->count(), before);
  EXPECT_EQ((*src)->status().state, LiveState::kFailed);
}

TEST(ReplayServerTest, ServedAndReceivedEventsAreTheSourcesForEveryFormat) {
  auto rec = Cold(test::RealData("evt3_sample.raw"));
  ASSERT_TRUE(rec);
  for (const char* fmt : {"aedat4", "evt2", "evt3"}) {
    SCOPED_TRACE(fmt);
    ServeOptions so;
    so.speed = 0;
    so.format = fmt;
    auto server = ReplayServer::Start(*rec, so);
    ASSERT_TRUE(server.ok()) << server.status().message();
    LiveOptions o;
    o.input = (*server)->url();
    o.reconnect = false;
    auto src = LiveSource::Start(o);
    ASSERT_TRUE(src.ok());
    ASSERT_TRUE((*src)->wait_done(20000));
    ASSERT_EQ((*src)->store()->count(), rec->events.size());
    EXPECT_TRUE(std::equal(rec->events.span().begin(), rec->events.span().end(), (*src)->store()->data()));
    const std::string out = test::ScratchDir("live_serve") + "/r.csv";
    auto n = WriteReceived(**src, out);
    ASSERT_TRUE(n.ok());
    EXPECT_EQ(*n, rec->events.size());
  }
}

TEST(NetTest, UrlsAreParsedAndBadOnesExplained) {
  auto a = ParseTcpUrl("tcp://127.0.0.1:7777");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 7777);
  auto b = ParseTcpUrl("tcp://[::1]:80/");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->host, "::1");
  EXPECT_FALSE(ParseTcpUrl("tcp://host").ok());
  EXPECT_FALSE(ParseTcpUrl("tcp://host:99999").ok());
  EXPECT_FALSE(ParseTcpUrl("udp://host:1").ok());
  // Nobody listening: a clear failure within the timeout.
  int port = 0;
  { auto l = ListenTcp("127.0.0.1", 0, &port); }
  auto c = ConnectTcp({"127.0.0.1", port}, 500);
  EXPECT_FALSE(c.ok());
}

}  // namespace
}  // namespace saccade::live
