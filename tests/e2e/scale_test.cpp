// A recording beyond 4 GiB and 300 M events, written here (EVT 3.0, 84 minutes:
// timestamps past 2^32 us and about 300 wraps of EVT3's 24-bit time) and deleted
// afterwards: it opens into a 4.8 GB native cache, slices at its start, middle and
// end with exact counts, renders, converts (engine and CLI), re-opens from the
// cache, and the process's memory stays bounded.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "engine/io/open.h"
#include "engine/io/writers.h"
#include "engine/repr/event_frame.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;

// Events come in groups of 12 neighbours on one row at one time (EVT3 vectors):
// group g at t = 200 g us.
constexpr int64_t kGroups = 25'100'000;  // 301.2 M events, 5020 s
constexpr int64_t kGroupStepUs = 200;
constexpr int kPerGroup = 12;
constexpr int kWidth = 1280, kHeight = 720;

Event GroupEvent(int64_t g, int k) {
  const auto y = static_cast<uint16_t>((g * 7919) % kHeight);
  const auto x = static_cast<uint16_t>((g * 104729) % (kWidth - kPerGroup) + k);
  return Event(g * kGroupStepUs, x, y, static_cast<int8_t>(g & 1));
}

// Events in [t0, t1) by construction.
uint64_t ExpectedCount(int64_t t0, int64_t t1) {
  const auto first = [](int64_t t) { return std::clamp<int64_t>((t + kGroupStepUs - 1) / kGroupStepUs, 0, kGroups); };
  return static_cast<uint64_t>(first(t1) - first(t0)) * kPerGroup;
}

// Removes the folder (gigabytes) however the test ends.
struct Cleanup {
  std::string dir;
  ~Cleanup() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

std::string WriteBigRaw(const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  f << "% evt 3.0\n% format EVT3;height=720;width=1280\n% end\n";
  constexpr int64_t kChunk = 200'000;
  std::vector<Event> ev;
  std::vector<uint8_t> words;
  test::Evt3Encoder encoder;
  for (int64_t g0 = 0; g0 < kGroups; g0 += kChunk) {
    ev.clear();
    for (int64_t g = g0; g < std::min(kGroups, g0 + kChunk); ++g)
      for (int k = 0; k < kPerGroup; ++k) ev.push_back(GroupEvent(g, k));
    words.clear();
    encoder.append(ev, {}, &words);
    f.write(reinterpret_cast<const char*>(words.data()), static_cast<std::streamsize>(words.size()));
  }
  f.close();
  return f ? "" : "writing " + path + " failed";
}

long PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

TEST(ScaleTest, FourGigabytesAndThreeHundredMillionEvents) {
  const std::string dir = test::ScratchDir("");
  Cleanup cleanup{dir};
  const std::string raw = dir + "/big.raw";
  ASSERT_EQ(WriteBigRaw(raw), "");
  const uint64_t n = kGroups * kPerGroup;
  const int64_t t_last = (kGroups - 1) * kGroupStepUs;
  ASSERT_GT(t_last, int64_t{1} << 32);

  io::OpenOptions opts;
  opts.cache_dir = dir + "/cache";
  auto rec = io::OpenRecording(raw, opts);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  const io::Recording& r = **rec;
  EXPECT_FALSE(r.from_cache);  // decoded into a new cache, then mapped
  ASSERT_TRUE(r.events.is_mapped());
  EXPECT_EQ(r.info.event_count, n);
  EXPECT_EQ(r.events.size(), n);
  EXPECT_EQ(r.info.on_events, static_cast<uint64_t>(kGroups / 2) * kPerGroup);
  EXPECT_EQ(r.info.t_first_us, 0);
  EXPECT_EQ(r.info.t_last_us, t_last);
  EXPECT_GT(fs::file_size(r.cache_path), uint64_t{4} << 30);

  // Slices of one second at the start, in the middle and at the end (past 2^32 us).
  for (const int64_t t0 : {int64_t{0}, t_last / 2 + 37, t_last - 999'999}) {
    const EventSpan s = r.events.slice(t0, t0 + 1'000'000);
    ASSERT_EQ(s.size(), ExpectedCount(t0, t0 + 1'000'000)) << "slice at " << t0;
    ASSERT_GT(s.size(), 0u);
    const int64_t g = (t0 + kGroupStepUs - 1) / kGroupStepUs;
    EXPECT_EQ(s[0], GroupEvent(g, 0)) << "slice at " << t0;
    EXPECT_EQ(s[s.size() - 1].t_us, std::min(t_last, (t0 + 999'999) / kGroupStepUs * kGroupStepUs));
  }

  // Renders: every event of the last second lands in the count map.
  const EventSpan last = r.events.slice(t_last - 999'999, t_last + 1);
  const cv::Mat counts = repr::CountMap(last, kWidth, kHeight);
  EXPECT_EQ(static_cast<uint64_t>(cv::sum(counts)[0]), last.size());

  // Converts: the last second to EVT 2.0, read back event for event.
  const std::string cut = dir + "/end.raw";
  ASSERT_TRUE(io::WriteByExtension(cut, io::SliceForWriting(r, t_last - 999'999, t_last + 1)).ok());
  io::OpenOptions direct;
  direct.use_cache = false;
  auto back = io::OpenRecording(cut, direct);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ((*back)->events.size(), last.size());
  EXPECT_EQ((*back)->events.span()[0], last[0]);
  EXPECT_EQ((*back)->events.span()[last.size() - 1], last[last.size() - 1]);

  // The CLI on the same file: info from the cache, and a cut in the middle.
  const std::string cli = std::string(SACCADE_CLI_PATH) + " ";
  const std::string csv = dir + "/mid.csv";
  const int64_t mid = t_last / 2;
  const std::string cmd = cli + "convert " + raw + " " + csv + " --cache-dir " + opts.cache_dir + " --from " +
                          std::to_string(mid) + " --to " + std::to_string(mid + 20'000) + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(csv);
  std::string line;
  uint64_t lines = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] >= '0' && line[0] <= '9') ++lines;
  EXPECT_EQ(lines, ExpectedCount(mid, mid + 20'000));

  rec->reset();
  auto again = io::OpenRecording(raw, opts);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE((*again)->from_cache);
  EXPECT_EQ((*again)->events.size(), n);

  // Decoding streams into the cache, and only the pages looked at get mapped.
  const long rss = PeakRssMb();
  std::printf("peak RSS %ld MB for %llu events, cache %.2f GB\n", rss, static_cast<unsigned long long>(n),
              static_cast<double>(fs::file_size((*again)->cache_path)) / 1e9);
  EXPECT_LT(rss, 1024);
}

}  // namespace
}  // namespace saccade
