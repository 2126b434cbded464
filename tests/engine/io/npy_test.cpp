#include "engine/io/npy.h"

#include <gtest/gtest.h>

#include <cstring>

#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

template <class T>
void Append(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

TEST(NpyTest, StructuredArrayWithOtherDtypesAndFieldOrder) {
  // Fields in a different order, u4 time, u2 coordinates, i1 polarity of -1/1.
  std::string s = FormatNpyHeader({{"x", "<u2"}, {"p", "|i1"}, {"y", "<u2"}, {"ts", "<u4"}}, 3);
  const struct { uint16_t x; int8_t p; uint16_t y; uint32_t t; } rows[] = {{1, 1, 2, 10}, {3, -1, 4, 20}, {5, 1, 6, 20}};
  for (const auto& r : rows) {
    Append(&s, r.x);
    Append(&s, r.p);
    Append(&s, r.y);
    Append(&s, r.t);
  }
  auto r = test::OpenOrDie(test::WriteScratchFile("s.npy", s));
  ASSERT_TRUE(r);
  const std::vector<Event> want = {Event(10, 1, 2, 1), Event(20, 3, 4, 0), Event(20, 5, 6, 1)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
}

TEST(NpyTest, PlainFloatArrayInSecondsWithColumns) {
  // Rewrite as a plain (2, 4) float64 array.
  const std::string plain = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 4), }";
  std::string hdr = plain + std::string((64 - (10 + plain.size() + 1) % 64) % 64, ' ') + "\n";
  std::string s = "\x93NUMPY";
  s += '\x01';
  s += '\x00';
  s += static_cast<char>(hdr.size() & 0xFF);
  s += static_cast<char>(hdr.size() >> 8);
  s += hdr;
  for (double v : {12.0, 7.0, 1.0, 0.5, 13.0, 8.0, 0.0, 0.75}) Append(&s, v);  // x, y, p, t
  ReadOptions o;
  o.columns = "x,y,p,t";
  auto r = test::OpenOrDie(test::WriteScratchFile("f.npy", s), o);
  ASSERT_TRUE(r);
  const std::vector<Event> want = {Event(500000, 12, 7, 1), Event(750000, 13, 8, 0)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
}

TEST(NpyTest, HeaderErrorsAreClear) {
  auto bad_magic = ParseNpyHeader(reinterpret_cast<const uint8_t*>("NOTNUMPYxxxxxxxx"), 16);
  ASSERT_FALSE(bad_magic.ok());
  EXPECT_NE(bad_magic.status().message().find("magic"), std::string::npos);

  std::string s = FormatNpyHeader({{"t", "<i8"}, {"x", "<i2"}, {"y", "<i2"}, {"p", "|u1"}}, 1000);
  Append(&s, int64_t{1});  // far fewer bytes than 1000 records
  const Status trunc = test::OpenError(test::WriteScratchFile("t.npy", s));
  ASSERT_FALSE(trunc.ok());
  EXPECT_NE(trunc.message().find("truncated"), std::string::npos) << trunc.message();

  std::string big = FormatNpyHeader({{"t", ">i8"}}, 0);
  auto be = ParseNpyHeader(reinterpret_cast<const uint8_t*>(big.data()), big.size());
  ASSERT_FALSE(be.ok());
  EXPECT_NE(be.status().message().find("big-endian"), std::string::npos);

  std::string nofields = FormatNpyHeader({{"a", "<i8"}, {"b", "<i8"}}, 0);
  const Status missing = test::OpenError(test::WriteScratchFile("m.npy", nofields));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("t, x, y and p"), std::string::npos) << missing.message();
}

}  // namespace
}  // namespace saccade::io
