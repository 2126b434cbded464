// HDF5 layouts written here with the HDF5 C API as the datasets' own tools
// write them (DSEC with Blosc-zstd, M3ED with LZF), and the failure modes.
#include <gtest/gtest.h>
#include <hdf5.h>

#include "engine/io/hdf5_util.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

using h5::Handle;

// Writes a 1-D dataset with an optional filter (id 0 = none).
template <class T>
void Dataset(hid_t loc, const char* name, hid_t type, const std::vector<T>& v, H5Z_filter_t filter = 0,
             std::vector<unsigned> cd = {}, unsigned flags = H5Z_FLAG_MANDATORY) {
  const hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (filter) {
    const hsize_t chunk = std::min<hsize_t>(n, 4096);
    H5Pset_chunk(dcpl.get(), 1, &chunk);
    ASSERT_GE(H5Pset_filter(dcpl.get(), filter, flags, cd.size(), cd.data()), 0) << "filter " << filter;
  }
  Handle ds(H5Dcreate2(loc, name, type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  ASSERT_TRUE(ds.valid()) << name;
  ASSERT_GE(H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
}

struct Columns {
  std::vector<int64_t> t;
  std::vector<uint16_t> x, y;
  std::vector<uint8_t> p;
};

Columns Split(const std::vector<Event>& ev, int64_t minus) {
  Columns c;
  for (const auto& e : ev) {
    c.t.push_back(e.t_us - minus);
    c.x.push_back(e.x);
    c.y.push_back(e.y);
    c.p.push_back(static_cast<uint8_t>(e.polarity));
  }
  return c;
}

TEST(Hdf5Test, DsecLayoutWithBloscZstdAndTimeOffset) {
  ASSERT_GT(H5Zfilter_avail(32001), 0) << "Blosc plugin missing: scripts/setup-deps installs it";
  const auto ev = test::RandomEvents(50000, 640, 480, 1'600'000'000'000, 1'600'000'050'000, 5);
  const int64_t offset = 1'600'000'000'000;
  const Columns c = Split(ev, offset);
  const std::string path = test::ScratchDir("") + "/events.h5";
  {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Handle g(H5Gcreate2(f.get(), "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    // Blosc cd_values: four slots the filter fills itself, then level 5, shuffle, compressor 5 = zstd.
    const std::vector<unsigned> blosc = {0, 0, 0, 0, 5, 1, 5};
    Dataset(g.get(), "t", H5T_NATIVE_INT64, c.t, 32001, blosc);
    Dataset(g.get(), "x", H5T_NATIVE_UINT16, c.x, 32001, blosc);
    Dataset(g.get(), "y", H5T_NATIVE_UINT16, c.y, 32001, blosc);
    Dataset(g.get(), "p", H5T_NATIVE_UINT8, c.p, 32001, blosc);
    Dataset(f.get(), "t_offset", H5T_NATIVE_INT64, std::vector<int64_t>{offset});
  }
  auto r = test::OpenOrDie(path);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "hdf5-dsec");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
}

// Found while fuzzing: /t_offset and the width / height attributes are read into
// one number, so a longer dataset or array attribute must be refused, not read.
TEST(Hdf5Test, TimeOffsetAndSizeAttributesMustBeSingleNumbers) {
  const std::string path = test::ScratchDir("") + "/two_offsets.h5";
  {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Handle g(H5Gcreate2(f.get(), "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    Dataset(g.get(), "t", H5T_NATIVE_INT64, std::vector<int64_t>{1, 2});
    Dataset(g.get(), "x", H5T_NATIVE_UINT16, std::vector<uint16_t>{1, 2});
    Dataset(g.get(), "y", H5T_NATIVE_UINT16, std::vector<uint16_t>{1, 2});
    Dataset(g.get(), "p", H5T_NATIVE_UINT8, std::vector<uint8_t>{1, 0});
    Dataset(f.get(), "t_offset", H5T_NATIVE_INT64, std::vector<int64_t>{10, 20, 30, 40});
  }
  const Status st = test::OpenError(path);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("/t_offset holds 4 values, not one"), std::string::npos) << st.message();
}

TEST(Hdf5Test, M3edLayoutWithLzf) {
  h5::SilenceErrors();  // registers the engine's LZF filter, as the reader does
  ASSERT_GT(H5Zfilter_avail(32000), 0);
  const auto ev = test::RandomEvents(20000, 1280, 720, 0, 100000, 6);
  const Columns c = Split(ev, 0);
  std::vector<int8_t> p(c.p.begin(), c.p.end());
  const std::string path = test::ScratchDir("") + "/m3ed.h5";
  {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Handle g1(H5Gcreate2(f.get(), "/prophesee", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    Handle g(H5Gcreate2(f.get(), "/prophesee/left", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    // h5py registers LZF as optional: incompressible chunks are stored raw.
    Dataset(g.get(), "t", H5T_NATIVE_INT64, c.t, 32000, {}, H5Z_FLAG_OPTIONAL);
    Dataset(g.get(), "x", H5T_NATIVE_UINT16, c.x, 32000, {}, H5Z_FLAG_OPTIONAL);
    Dataset(g.get(), "y", H5T_NATIVE_UINT16, c.y, 32000, {}, H5Z_FLAG_OPTIONAL);
    Dataset(g.get(), "p", H5T_NATIVE_INT8, p, 32000, {}, H5Z_FLAG_OPTIONAL);
  }
  auto r = test::OpenOrDie(path);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "hdf5-m3ed");
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
}

TEST(Hdf5Test, ProphesseEcfFileNamesTheMissingCodec) {
  ASSERT_LE(H5Zfilter_avail(36559), 0);
  struct Cd {
    uint16_t x, y;
    int16_t p;
    int64_t t;
  };
  const std::string path = test::ScratchDir("") + "/cd.hdf5";
  {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Handle g(H5Gcreate2(f.get(), "/CD", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    Handle type(H5Tcreate(H5T_COMPOUND, sizeof(Cd)));
    H5Tinsert(type.get(), "x", HOFFSET(Cd, x), H5T_NATIVE_UINT16);
    H5Tinsert(type.get(), "y", HOFFSET(Cd, y), H5T_NATIVE_UINT16);
    H5Tinsert(type.get(), "p", HOFFSET(Cd, p), H5T_NATIVE_INT16);
    H5Tinsert(type.get(), "t", HOFFSET(Cd, t), H5T_NATIVE_INT64);
    std::vector<Cd> rows = {{1, 2, 1, 10}, {3, 4, 0, 20}};
    // As OpenEB does: the ECF filter is registered as optional, so a file can be made without the codec.
    Dataset(g.get(), "events", type.get(), rows, 36559, {}, H5Z_FLAG_OPTIONAL);
  }
  const Status st = test::OpenError(path);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kUnsupported);
  EXPECT_NE(st.message().find("ECF filter missing"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("/CD/events"), std::string::npos) << st.message();
}

TEST(Hdf5Test, MissingDatasetsAndUnknownLayoutsAreNamed) {
  const std::string path = test::ScratchDir("") + "/partial.h5";
  {
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Handle g(H5Gcreate2(f.get(), "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    Dataset(g.get(), "t", H5T_NATIVE_INT64, std::vector<int64_t>{1, 2});
    Dataset(g.get(), "x", H5T_NATIVE_UINT16, std::vector<uint16_t>{1, 2});
    Dataset(g.get(), "p", H5T_NATIVE_UINT8, std::vector<uint8_t>{1, 0});
  }
  const Status st = test::OpenError(path);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("/events/y"), std::string::npos) << st.message();

  const std::string other = test::ScratchDir("other") + "/other.h5";
  {
    Handle f(H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    Dataset(f.get(), "data", H5T_NATIVE_INT64, std::vector<int64_t>{1});
  }
  const Status none = test::OpenError(other);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("known event layouts"), std::string::npos) << none.message();

  const std::string garbage = test::ScratchDir("garbage") + "/g.h5";
  test::WriteFile(garbage, std::string("\x89HDF\r\n\x1a\n", 8) + std::string(100, 'z'));
  const Status g = test::OpenError(garbage);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.message().find("not a readable HDF5 file"), std::string::npos) << g.message();
}

}  // namespace
}  // namespace saccade::io
