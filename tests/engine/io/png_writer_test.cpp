#include "engine/io/png_writer.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> Slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

uint32_t U32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

struct Chunk {
  std::string type;
  std::vector<uint8_t> data;
};

// The file's chunks, each CRC checked with zlib's crc32.
std::vector<Chunk> Chunks(const std::vector<uint8_t>& f) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<Chunk> out;
  EXPECT_GE(f.size(), 8u);
  EXPECT_TRUE(std::equal(sig, sig + 8, f.begin()));
  size_t at = 8;
  while (at + 12 <= f.size()) {
    const uint32_t n = U32(&f[at]);
    EXPECT_LE(at + 12 + n, f.size());
    if (at + 12 + n > f.size()) break;
    const uint32_t crc = static_cast<uint32_t>(crc32(0, &f[at + 4], 4 + n));
    EXPECT_EQ(U32(&f[at + 8 + n]), crc) << "chunk at byte " << at;
    out.push_back({std::string(reinterpret_cast<const char*>(&f[at + 4]), 4),
                   std::vector<uint8_t>(f.begin() + static_cast<std::ptrdiff_t>(at + 8),
                                        f.begin() + static_cast<std::ptrdiff_t>(at + 8 + n))});
    at += 12 + n;
  }
  EXPECT_EQ(at, f.size()) << "bytes after the last chunk";
  return out;
}

cv::Mat Random(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  cv::theRNG().state = seed;
  if (CV_MAT_DEPTH(type) == CV_16U)
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(65536));
  else
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(256));
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(PngWriterTest, EveryTypeDecodesToTheSamePixels) {
  const std::string dir = test::ScratchDir("");
  int k = 0;
  for (bool literals_only : {false, true})
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1})
      for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 7), cv::Size(13, 1), cv::Size(37, 29),
                                  cv::Size(640, 481)}) {
        // Half noise, half smooth ramps (which the matcher finds), to exercise both kinds of block.
        cv::Mat m = Random(size.height, size.width, type, 7u + static_cast<unsigned>(k));
        for (int y = m.rows / 2; y < m.rows; ++y)
          for (int x = 0; x < m.cols * m.channels(); ++x) {
            if (m.depth() == CV_16U)
              m.ptr<uint16_t>(y)[x] = static_cast<uint16_t>(x * 3 + y);
            else
              m.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(x + y);
          }
        const std::string p = dir + "/img" + std::to_string(k++) + ".png";
        PngOptions o;
        o.literals_only = literals_only;
        ASSERT_TRUE(WritePng(p, m, o).ok()) << p;
        const cv::Mat back = cv::imread(p, cv::IMREAD_UNCHANGED);
        EXPECT_TRUE(Same(m, back))
            << "type " << type << " size " << size << " literals only " << literals_only;
      }
}

TEST(PngWriterTest, TheFileIsSignatureIhdrIdatChunksAndIend) {
  for (bool literals_only : {false, true}) {
    SCOPED_TRACE(literals_only ? "literals only" : "ISA-L");
    const std::string p = test::ScratchDir("") + "/big.png";
    // 1.2 MB of noise: more than one IDAT chunk and more than one band of rows.
    const cv::Mat m = Random(400, 1000, CV_8UC3, 3u);
    PngOptions o;
    o.literals_only = literals_only;
    ASSERT_TRUE(WritePng(p, m, o).ok());
    const std::vector<Chunk> c = Chunks(Slurp(p));
    ASSERT_GE(c.size(), 4u);
    EXPECT_EQ(c.front().type, "IHDR");
    ASSERT_EQ(c.front().data.size(), 13u);
    EXPECT_EQ(U32(&c.front().data[0]), 1000u);
    EXPECT_EQ(U32(&c.front().data[4]), 400u);
    EXPECT_EQ(c.front().data[8], 8);   // bit depth
    EXPECT_EQ(c.front().data[9], 2);   // RGB
    EXPECT_EQ(c.front().data[12], 0);  // not interlaced
    EXPECT_EQ(c.back().type, "IEND");
    EXPECT_TRUE(c.back().data.empty());
    // The IDATs' concatenation is one zlib stream of the filtered rows: 1 + 3000 bytes each.
    std::vector<uint8_t> z;
    size_t idats = 0;
    for (size_t i = 1; i + 1 < c.size(); ++i) {
      EXPECT_EQ(c[i].type, "IDAT");
      EXPECT_LE(c[i].data.size(), size_t{1} << 20);
      z.insert(z.end(), c[i].data.begin(), c[i].data.end());
      ++idats;
    }
    EXPECT_GE(idats, 2u);
    std::vector<uint8_t> raw(400 * 3001 + 1);
    uLongf n = raw.size();
    ASSERT_EQ(uncompress(raw.data(), &n, z.data(), z.size()), Z_OK);
    EXPECT_EQ(n, 400u * 3001u);
    // Row 1, byte 0: the "up" filter, then R of pixel 0 less the R above it.
    EXPECT_EQ(raw[3001], 2);
    EXPECT_EQ(raw[3002], static_cast<uint8_t>(m.at<cv::Vec3b>(1, 0)[2] - m.at<cv::Vec3b>(0, 0)[2]));
    EXPECT_EQ(raw[1], m.at<cv::Vec3b>(0, 0)[2]);  // the first row less zeros
  }
}

TEST(PngWriterTest, LiteralsOnlyIsSmallerForNoisyFramesAndLargerForFlatOnes) {
  const std::string dir = test::ScratchDir("");
  // A frame with sensor noise (a smooth ramp plus noise of 3 levels) and a flat one.
  cv::Mat noisy(480, 640, CV_8UC3), flat(480, 640, CV_8UC3, cv::Scalar(40, 90, 200));
  cv::randn(noisy, cv::Scalar::all(0), cv::Scalar::all(3));
  for (int y = 0; y < noisy.rows; ++y)
    for (int x = 0; x < noisy.cols * 3; ++x)
      noisy.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(noisy.ptr<uint8_t>(y)[x] + 60 + x / 20);
  PngOptions literals;
  literals.literals_only = true;
  for (const auto& [name, image] :
       {std::pair<std::string, cv::Mat>{"noisy", noisy}, {"flat", flat}}) {
    ASSERT_TRUE(WritePng(dir + "/" + name + "_match.png", image).ok());
    ASSERT_TRUE(WritePng(dir + "/" + name + "_literals.png", image, literals).ok());
    EXPECT_TRUE(Same(cv::imread(dir + "/" + name + "_literals.png", cv::IMREAD_UNCHANGED), image))
        << name;
  }
  const auto size = [&](const std::string& f) {
    return static_cast<double>(fs::file_size(dir + "/" + f));
  };
  EXPECT_LT(size("noisy_literals.png"), size("noisy_match.png"));
  EXPECT_GT(size("flat_literals.png"), 3 * size("flat_match.png"));
}

TEST(PngWriterTest, PastThePageCacheTheBytesAreTheSame) {
  const std::string dir = test::ScratchDir("");
  const cv::Mat m = Random(300, 517, CV_8UC3, 5u);
  PngOptions direct;
  direct.past_page_cache = true;
  ASSERT_TRUE(WritePng(dir + "/a.png", m).ok());
  ASSERT_TRUE(WritePng(dir + "/b.png", m, direct).ok());
  EXPECT_EQ(Slurp(dir + "/a.png"), Slurp(dir + "/b.png"));
}

TEST(PngWriterTest, BadImagesAndFoldersAreRefusedWithTheirReasonAndLeaveNoFile) {
  const std::string dir = test::ScratchDir("");
  const Status f32 = WritePng(dir + "/f.png", cv::Mat(4, 4, CV_32FC1, cv::Scalar(0.5)));
  EXPECT_EQ(f32.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(f32.message().find(dir + "/f.png"), std::string::npos) << f32.message();
  EXPECT_NE(f32.message().find("8-bit grey, BGR, BGRA or 16-bit grey"), std::string::npos) << f32.message();
  const Status empty = WritePng(dir + "/e.png", cv::Mat());
  EXPECT_EQ(empty.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty.message().find("empty"), std::string::npos) << empty.message();
  const Status nowhere = WritePng(dir + "/no/such/folder/x.png", cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
  EXPECT_EQ(nowhere.code(), StatusCode::kIoError);
  EXPECT_NE(nowhere.message().find("no/such/folder"), std::string::npos) << nowhere.message();
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 0u);
}

}  // namespace
}  // namespace saccade::io
