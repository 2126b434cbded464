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
