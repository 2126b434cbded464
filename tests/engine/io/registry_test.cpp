#include "engine/io/reader.h"

#include <gtest/gtest.h>

#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

TEST(RegistryTest, ContentWinsOverTheExtension) {
  const std::string dir = test::ScratchDir("");
  // A RAW recording saved with a misleading name.
  const std::string p = dir + "/really_raw.csv";
  test::WriteFile(p, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2({Event(7, 1, 2, 1)})));
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt2");
}

// Untrusted sizes: a header or data claiming a sensor larger than any Saccade
// takes is refused before a view sizes an image from it.
TEST(RegistryTest, SensorsLargerThanTheLimitAreRefused) {
  const std::string dir = test::ScratchDir("");
  test::WriteFile(dir + "/huge.raw", test::RawFile({"evt 2.0", "geometry 60000x60000"}, test::EncodeEvt2({Event(7, 1, 2, 1)})));
  const Status header = test::OpenError(dir + "/huge.raw");
  ASSERT_FALSE(header.ok());
  EXPECT_EQ(header.code(), StatusCode::kBadInput);
  EXPECT_NE(header.message().find("declares a 60000x60000 sensor; Saccade takes sensors up to 8192x8192"),
            std::string::npos) << header.message();

  test::WriteFile(dir + "/far.csv", "t,x,y,p\n1,2,3,1\n2,40000,5,0\n");
  const Status data = test::OpenError(dir + "/far.csv");
  ASSERT_FALSE(data.ok());
  EXPECT_NE(data.message().find("events reach (40000, 5), beyond the largest sensor"), std::string::npos)
      << data.message();

  ReadOptions o;
  EXPECT_FALSE(o.set_size("9000x100").ok());
  EXPECT_TRUE(o.set_size("8192x8192").ok());

  test::WriteFile(dir + "/edge.raw", test::RawFile({"evt 2.0", "geometry 8192x64"}, test::EncodeEvt2({Event(7, 8191, 63, 1)})));
  auto edge = test::OpenOrDie(dir + "/edge.raw");
  ASSERT_TRUE(edge);
  EXPECT_EQ(edge->info.width, 8192);
}

TEST(RegistryTest, UnknownContentSaysWhatItFound) {
  const std::string p = test::ScratchDir("") + "/blob.bin";
  test::WriteFile(p, std::string("\x01\x02\x03\x04\xff\xfe\x00\x00garbage", 15));
  const Status st = test::OpenError(p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("cannot tell the format"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("01 02 03 04"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("--format"), std::string::npos);
}

TEST(RegistryTest, MissingEmptyFolderAndBadFormatName) {
  const std::string dir = test::ScratchDir("");
  EXPECT_EQ(test::OpenError(dir + "/nope.raw").code(), StatusCode::kNotFound);
  test::WriteFile(dir + "/empty.raw", "");
  const Status empty = test::OpenError(dir + "/empty.raw");
  EXPECT_NE(empty.message().find("empty"), std::string::npos) << empty.message();
  const Status folder = test::OpenError(dir);
  EXPECT_NE(folder.message().find("folder"), std::string::npos) << folder.message();
  ReadOptions o;
  o.format = "mp3";
  const Status bad = test::OpenError(dir + "/empty.raw", o);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("evt3"), std::string::npos) << bad.message();
}

TEST(RegistryTest, ExtensionsAndFormatsAreListed) {
  EXPECT_EQ(LowerExtension("/a/b/REC.RAW"), ".raw");
  EXPECT_EQ(LowerExtension("/a.b/noext"), "");
  std::vector<std::string> names;
  for (const auto& f : ReaderFormats()) names.push_back(f.name);
  for (const char* want : {"raw", "dat", "aedat4", "hdf5", "csv", "npy", "sxc"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
}

}  // namespace
}  // namespace saccade::io
