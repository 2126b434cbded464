#include "engine/core/event_span.h"

#include <gtest/gtest.h>

#include <vector>

#include "engine/core/event_buffer.h"
#include "tests/support/generators.h"

namespace saccade {
namespace {

EventBuffer Buffer(std::vector<Event> ev) {
  auto r = EventBuffer::FromVector(std::move(ev));
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

// Reference slice by linear scan.
size_t CountIn(const std::vector<Event>& ev, int64_t t0, int64_t t1) {
  size_t n = 0;
  for (const auto& e : ev) n += (e.t_us >= t0 && e.t_us < t1);
  return n;
}

TEST(EventSpanTest, EmptyBufferSlicesToEmpty) {
  EventBuffer b;
  EXPECT_TRUE(b.span().empty());
  EXPECT_TRUE(b.slice(0, 100).empty());
  EXPECT_TRUE(b.time_range().empty());
  EXPECT_EQ(b.span().lower_bound(5), 0u);
}

TEST(EventSpanTest, SingleEvent) {
  EventBuffer b = Buffer({Event(1500, 3, 4, 1)});
  EXPECT_EQ(b.slice(1500, 1501).size(), 1u);
  EXPECT_EQ(b.slice(0, 1500).size(), 0u);     // end is exclusive
  EXPECT_EQ(b.slice(1501, 9999).size(), 0u);  // begins after the event
  EXPECT_EQ(b.slice(-100, 1e9).size(), 1u);
  EXPECT_EQ(b.time_range(), TimeRange(1500, 1501));
  EXPECT_EQ(b.slice(1500, 1501)[0].x, 3);
}

TEST(EventSpanTest, EqualTimestampsStayTogether) {
  std::vector<Event> ev;
  for (int i = 0; i < 10; ++i) ev.emplace_back(100, i, 0, 0);
  for (int i = 0; i < 5; ++i) ev.emplace_back(2000, i, 1, 1);
  for (int i = 0; i < 7; ++i) ev.emplace_back(2001, i, 2, 1);
  EventBuffer b = Buffer(ev);
  EXPECT_EQ(b.slice(100, 101).size(), 10u);
  EXPECT_EQ(b.slice(2000, 2001).size(), 5u);
  EXPECT_EQ(b.slice(2000, 2002).size(), 12u);
  EXPECT_EQ(b.slice(101, 2000).size(), 0u);
  EXPECT_EQ(b.slice(2000, 2001).front().y, 1);
}

TEST(EventSpanTest, T0EqualsT1AndReversedRangeAreEmpty) {
  EventBuffer b = Buffer(test::RandomEvents(1000, 64, 48, 0, 10000, 1));
  EXPECT_TRUE(b.slice(5000, 5000).empty());
  EXPECT_TRUE(b.slice(6000, 5000).empty());
  // An empty slice still sits at the right position.
  EXPECT_EQ(b.slice(5000, 5000).data(), b.span().data() + b.span().lower_bound(5000));
}

TEST(EventSpanTest, RangesOutsideTheRecording) {
  EventBuffer b = Buffer(test::RandomEvents(1000, 64, 48, 10000, 20000, 2));
  EXPECT_TRUE(b.slice(0, 10000).empty());
  EXPECT_TRUE(b.slice(20000, 30000).empty());
  EXPECT_TRUE(b.slice(-5'000'000'000LL, -1).empty());
  EXPECT_TRUE(b.slice(INT64_MAX - 10, INT64_MAX).empty());
  EXPECT_EQ(b.slice(INT64_MIN, INT64_MAX).size(), 1000u);
}

TEST(EventSpanTest, IndexedSliceMatchesLinearScan) {
  const auto ev = test::RandomEvents(20000, 640, 480, -3500, 96500, 3);
  EventBuffer b = Buffer(ev);
  ASSERT_TRUE(b.span().indexed());
  for (int64_t t0 = -5000; t0 < 100000; t0 += 977) {
    for (int64_t len : {0, 1, 999, 1000, 1001, 33333}) {
      const EventSpan s = b.slice(t0, t0 + len);
      ASSERT_EQ(s.size(), CountIn(ev, t0, t0 + len)) << "t0=" << t0 << " len=" << len;
      for (const Event& e : s) {
        ASSERT_GE(e.t_us, t0);
        ASSERT_LT(e.t_us, t0 + len);
      }
    }
  }
}

TEST(EventSpanTest, UnindexedSpanSlicesLikeIndexed) {
  const auto ev = test::RandomEvents(5000, 64, 48, 0, 50000, 4);
  EventBuffer b = Buffer(ev);
  const EventSpan plain(ev.data(), ev.size());
  ASSERT_FALSE(plain.indexed());
  for (int64_t t0 = 0; t0 < 50000; t0 += 1234) {
    EXPECT_EQ(plain.slice(t0, t0 + 3000).size(), b.slice(t0, t0 + 3000).size());
  }
}

TEST(EventSpanTest, SliceOfASliceStaysInsideItsParent) {
  const auto ev = test::RandomEvents(10000, 64, 48, 0, 100000, 5);
  EventBuffer b = Buffer(ev);
  const EventSpan mid = b.slice(30000, 60000);
  EXPECT_EQ(mid.slice(0, 1'000'000).size(), mid.size());
  EXPECT_EQ(mid.slice(40000, 50000).size(), CountIn(ev, 40000, 50000));
  EXPECT_TRUE(mid.slice(60000, 70000).empty());
  EXPECT_TRUE(mid.slice(20000, 30000).empty());
  const EventSpan inner = mid.subspan(10, 20);
  EXPECT_EQ(inner.size(), 20u);
  EXPECT_EQ(inner.slice(INT64_MIN, INT64_MAX).size(), 20u);
  EXPECT_EQ(inner.front(), mid[10]);
}

TEST(EventSpanTest, LastBeforeGivesTheMostRecentEvents) {
  std::vector<Event> ev;
  for (int i = 0; i < 100; ++i) ev.emplace_back(i * 10, 0, 0, 0);
  EventBuffer b = Buffer(ev);
  const EventSpan s = b.span().last_before(505, 20);  // events at t <= 500
  ASSERT_EQ(s.size(), 20u);
  EXPECT_EQ(s.back().t_us, 500);
  EXPECT_EQ(s.front().t_us, 310);
  EXPECT_EQ(b.span().last_before(25, 20).size(), 3u);
}

TEST(EventSpanTest, NegativeTimestampsUseFloorBins) {
  EventBuffer b = Buffer({Event(-2500, 0, 0, 0), Event(-1001, 0, 0, 0), Event(-1000, 0, 0, 0),
                          Event(-1, 0, 0, 0), Event(0, 0, 0, 0), Event(999, 0, 0, 0)});
  EXPECT_EQ(b.index().base_us, -3000);
  EXPECT_EQ(b.slice(-1000, 0).size(), 2u);
  EXPECT_EQ(b.slice(-1001, -1000).size(), 1u);
  EXPECT_EQ(b.slice(-3000, 1000).size(), 6u);
}

TEST(EventSpanTest, TimeRangeHelpers) {
  TimeRange a(0, 100), c(50, 150);
  EXPECT_TRUE(a.overlaps(c));
  EXPECT_EQ(a.intersect(c), TimeRange(50, 100));
  EXPECT_TRUE(a.intersect(TimeRange(200, 300)).empty());
  EXPECT_EQ(a.clamp(500), 99);
  EXPECT_EQ(a.clamp(-5), 0);
  EXPECT_EQ(a.duration_us(), 100);
  EXPECT_TRUE(a.contains(0));
  EXPECT_FALSE(a.contains(100));
}

}  // namespace
}  // namespace saccade
