// png_codec.h on valid input: bit-exact round trips, OpenCV (libpng) as the oracle both ways,
// the real TUM PNGs (known value ranges from their SOURCE.md), and image_codec.h's use of it.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <set>

#include "formats_test_util.h"
#include "png_test_util.h"
#include "test_util.h"
#include "trailpatch/codec/image_codec.h"
#include "trailpatch/codec/png_codec.h"
#include "trailpatch/sensor/pclzf.h"

namespace trailpatch {
namespace {

using test::RandomDepth;
using test::RandomRgb;
using test::RealisticDepth;
using test::U8;

const PngFilter kAllFilters[] = {PngFilter::kNone, PngFilter::kSub, PngFilter::kUp,
                                 PngFilter::kAverage, PngFilter::kPaeth};

RawDepthImage Decode(const std::string& png, const PngDecodeOptions& o = {}) {
  return DecodePngDepth16(U8(png), png.size(), "test.png", o);
}

RgbImage DecodeRgb(const std::string& png) { return DecodePngRgb8(U8(png), png.size(), "test.png"); }

cv::Mat CvDecode(const std::string& png, int flags) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1,
                              const_cast<char*>(png.data())),
                      flags);
}

RawDepthImage FromMat16(const cv::Mat& m) {
  EXPECT_EQ(m.type(), CV_16UC1);
  RawDepthImage d(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v)
    std::memcpy(&d.data[size_t(v) * m.cols], m.ptr<uint16_t>(v), m.cols * 2);
  return d;
}

RgbImage FromMatBgr(const cv::Mat& m) {
  EXPECT_EQ(m.type(), CV_8UC3);
  RgbImage out(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) {
      const cv::Vec3b p = m.at<cv::Vec3b>(v, u);
      out(u, v) = Rgb8{p[2], p[1], p[0]};
    }
  return out;
}

std::string CvEncode(const cv::Mat& m, const std::vector<int>& params) {
  std::vector<uint8_t> buf;
  EXPECT_TRUE(cv::imencode(".png", m, buf, params));
  return std::string(buf.begin(), buf.end());
}

cv::Mat ToMat(const RawDepthImage& d) {
  return cv::Mat(d.height, d.width, CV_16UC1, const_cast<uint16_t*>(d.data.data())).clone();
}

TEST(PngCodec, HeaderFieldsAndDerivedSizes) {
  Rng rng(test::BaseSeed(), 1);
  const std::string png = EncodePngDepth16(RealisticDepth(37, 11, rng));
  const PngHeader h = ParsePngHeader(U8(png), png.size(), "x.png");
  EXPECT_EQ(h.width, 37u);
  EXPECT_EQ(h.height, 11u);
  EXPECT_EQ(h.bit_depth, 16);
  EXPECT_EQ(h.color_type, PngColorType::kGrey);
  EXPECT_FALSE(h.interlaced);
  EXPECT_EQ(h.Channels(), 1);
  EXPECT_EQ(h.RowBytes(), 74u);
  EXPECT_EQ(h.FilterBpp(), 2);
  EXPECT_TRUE(PngDecodesAsDepth16(h));
  EXPECT_FALSE(PngDecodesAsRgb8(h));
  EXPECT_TRUE(HasPngSignature(U8(png), png.size()));
  EXPECT_FALSE(HasPngSignature(U8(png), 7));

  PngHeader rgb = h;
  rgb.bit_depth = 8;
  rgb.color_type = PngColorType::kRgb;
  EXPECT_EQ(rgb.RowBytes(), 111u);
  EXPECT_EQ(rgb.FilterBpp(), 3);
  EXPECT_TRUE(PngDecodesAsRgb8(rgb));
  PngHeader sub = h;
  sub.bit_depth = 2;
  sub.color_type = PngColorType::kPalette;
  EXPECT_EQ(sub.RowBytes(), 10u);  // ceil(37 * 2 / 8)
  EXPECT_EQ(sub.FilterBpp(), 1);
  EXPECT_FALSE(PngDecodesAsRgb8(sub));
  PngHeader il = h;
  il.interlaced = true;
  EXPECT_FALSE(PngDecodesAsDepth16(il));

  // The standard chunk layout: signature, IHDR, one IDAT, IEND.
  const auto chunks = test::ListChunks(png);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[0].type, "IHDR");
  EXPECT_EQ(chunks[1].type, "IDAT");
  EXPECT_EQ(chunks[2].type, "IEND");
  EXPECT_EQ(chunks[2].offset + 12, png.size());
}

TEST(PngCodec, RoundTripRandomDepthEveryFilterLevelAndStrategy) {
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 2);
  const std::pair<int, int> sizes[] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {7, 3}, {33, 17}, {130, 64}};
  for (const auto& [w, h] : sizes) {
    const RawDepthImage d = RandomDepth(w, h, rng);
    for (PngFilter f : kAllFilters)
      for (int level : {0, 1, 3, 9})
        for (PngZlibStrategy s : {PngZlibStrategy::kDefault, PngZlibStrategy::kFiltered,
                                  PngZlibStrategy::kHuffmanOnly, PngZlibStrategy::kRle,
                                  PngZlibStrategy::kFixed}) {
          const std::string png = EncodePngDepth16(d, {f, level, s});
          const RawDepthImage back = Decode(png, {true, true});
          ASSERT_EQ(back.width, w);
          ASSERT_EQ(back.height, h);
          ASSERT_EQ(back.data, d.data) << w << "x" << h << " filter " << int(f) << " level "
                                       << level << " strategy " << int(s);
          // Every row carries the requested filter type.
          const std::vector<int> fb = test::FilterBytes(png, 1 + 2 * size_t(w), h);
          ASSERT_EQ(fb, std::vector<int>(h, int(f)));
        }
  }
}

TEST(PngCodec, RoundTripRealisticDepthWithHolesIsExactAndReadByOpenCv) {
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  for (int k = 0; k < 4; ++k) {
    Rng rng(seed, 100 + k);
    const RawDepthImage d = RealisticDepth(k == 0 ? 640 : 64 + 37 * k, k == 0 ? 480 : 48 + 5 * k, rng);
    ASSERT_GT(std::count(d.data.begin(), d.data.end(), 0), 0);
    for (PngFilter f : kAllFilters)
      for (int level : {1, 3, 6}) {
        const std::string png = EncodePngDepth16(d, {f, level, PngZlibStrategy::kDefault});
        ASSERT_EQ(Decode(png).data, d.data) << "filter " << int(f) << " level " << level;
        // OpenCV (libpng) reads our files: the oracle for the encoder.
        const cv::Mat m = CvDecode(png, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
        ASSERT_FALSE(m.empty());
        ASSERT_EQ(FromMat16(m).data, d.data) << "filter " << int(f) << " level " << level;
      }
  }
}

TEST(PngCodec, EncodingIsDeterministic) {
  Rng rng(test::BaseSeed(), 3);
  const RawDepthImage d = RealisticDepth(160, 120, rng);
  EXPECT_EQ(EncodePngDepth16(d), EncodePngDepth16(d));
  const RgbImage c = RandomRgb(50, 40, rng, true);
  EXPECT_EQ(EncodePngRgb8(c), EncodePngRgb8(c));
}

TEST(PngCodec, FilesWrittenByOpenCvAtEveryLevelAndStrategyDecodeLikeOpenCv) {
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 4);
  const RawDepthImage images[] = {RealisticDepth(200, 150, rng), RandomDepth(61, 23, rng),
                                  RealisticDepth(320, 240, rng)};
  const int strategies[] = {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_FILTERED,
                            cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY, cv::IMWRITE_PNG_STRATEGY_RLE,
                            cv::IMWRITE_PNG_STRATEGY_FIXED};
  std::set<int> filters_seen;
  int files = 0;
  for (const RawDepthImage& d : images) {
    const cv::Mat m = ToMat(d);
    std::vector<std::vector<int>> params = {{}};  // OpenCV's default: filter Sub, level 1.
    for (int level = 0; level <= 9; ++level)
      for (int s : strategies)
        params.push_back({cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, s});
    for (const auto& p : params) {
      const std::string png = CvEncode(m, p);
      const RawDepthImage ref = FromMat16(CvDecode(png, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE));
      ASSERT_EQ(ref.data, d.data);
      ASSERT_EQ(Decode(png, {true, true}).data, ref.data)
          << "params " << (p.empty() ? -1 : p[1]) << "/" << (p.empty() ? -1 : p[3]);
      for (int f : test::FilterBytes(png, 1 + 2 * size_t(d.width), d.height)) filters_seen.insert(f);
      ++files;
    }
  }
  EXPECT_EQ(files, 3 * 51);
  // libpng's adaptive filtering used every filter type somewhere: all five were checked.
  EXPECT_EQ(filters_seen, (std::set<int>{0, 1, 2, 3, 4}));
}

TEST(PngCodec, EightBitFilesFromOpenCvDecodeLikeImreadColor) {
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 5);
  std::set<int> filters_seen;
  for (int channels : {1, 3, 4}) {
    for (bool smooth : {true, false}) {
      cv::Mat m(45, 71, CV_8UC(channels));
      for (int v = 0; v < m.rows; ++v)
        for (int u = 0; u < m.cols * channels; ++u)
          m.ptr<uint8_t>(v)[u] = smooth ? uint8_t((u * 7 + v * 3 + rng.Below(3)) & 0xff)
                                        : uint8_t(rng.Below(256));
      for (int level : {-1, 0, 1, 4, 9}) {
        const std::string png =
            CvEncode(m, level < 0 ? std::vector<int>{}
                                  : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, level});
        const RgbImage ref = FromMatBgr(CvDecode(png, cv::IMREAD_COLOR));
        const RgbImage ours = DecodeRgb(png);
        ASSERT_EQ(ours.width, ref.width);
        ASSERT_TRUE(ours.data == ref.data) << channels << " channels, level " << level;
        for (int f : test::FilterBytes(png, 1 + size_t(m.cols) * channels, m.rows))
          filters_seen.insert(f);
      }
    }
  }
  EXPECT_EQ(filters_seen, (std::set<int>{0, 1, 2, 3, 4}));
}

TEST(PngCodec, GreyAlphaAndEveryFilterPerRowFromTheSpecBuilder) {
  // Files OpenCV cannot write: grey+alpha 8-bit, and rows cycling through all five filters with
  // the IDAT cut into 1-byte, empty and uneven chunks.
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 6);
  const std::vector<int> cycle = {0, 1, 2, 3, 4, 4, 3, 2, 1};
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 1 + int(rng.Below(40)), h = 1 + int(rng.Below(30));
    const RawDepthImage d = trial % 2 ? RandomDepth(w, h, rng) : RealisticDepth(w, h, rng);
    const std::vector<size_t> split = {1, 0, 3, size_t(rng.Below(50)), 2};
    const std::string png = test::BuildDepthPng(d, cycle, split);
    ASSERT_EQ(Decode(png, {true, true}).data, d.data) << "trial " << trial;
    ASSERT_EQ(FromMat16(CvDecode(png, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE)).data, d.data);

    // Grey + alpha: the grey sample is replicated, alpha dropped (as IMREAD_COLOR does).
    std::vector<std::string> rows(h);
    RgbImage want(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const uint8_t g = uint8_t(rng.Below(256)), a = uint8_t(rng.Below(256));
        rows[v] += char(g);
        rows[v] += char(a);
        want(u, v) = Rgb8{g, g, g};
      }
    const std::string ga = test::BuildPng(w, h, 8, 4, rows, cycle, 2, split);
    ASSERT_TRUE(DecodeRgb(ga).data == want.data) << "trial " << trial;
    ASSERT_TRUE(FromMatBgr(CvDecode(ga, cv::IMREAD_COLOR)).data == want.data);
  }
}

TEST(PngCodec, AncillaryChunksAreSkippedEvenWithABadCrc) {
  Rng rng(test::BaseSeed(), 7);
  const RawDepthImage d = RealisticDepth(20, 10, rng);
  const std::string extra = test::Chunk("tEXt", std::string("Comment\0hi", 10)) +
                            test::Chunk("gAMA", test::Be32(45455), /*bad_crc=*/true);
  const std::string png = test::BuildPng(20, 10, 16, 0, test::DepthRows(d), {2}, 2, {}, extra);
  EXPECT_EQ(Decode(png).data, d.data);
}

TEST(PngCodec, RgbRoundTripAndOpenCvReadsIt) {
  Rng rng(test::BaseSeed(), 8);
  for (bool smooth : {true, false}) {
    const RgbImage img = RandomRgb(77, 31, rng, smooth);
    for (PngFilter f : kAllFilters) {
      const std::string png = EncodePngRgb8(img, {f, 1, PngZlibStrategy::kDefault});
      EXPECT_TRUE(DecodeRgb(png).data == img.data) << int(f);
      EXPECT_TRUE(FromMatBgr(CvDecode(png, cv::IMREAD_COLOR)).data == img.data) << int(f);
    }
  }
}

TEST(PngCodec, RealTumDepthPngsMatchOpenCvAndTheirKnownRanges) {
  const std::string dir = test::RequireShared("tum-fr2-desk-pair/ch7");
  // tum-fr2-desk-pair/SOURCE.md (checked there with Pillow + numpy): raw range and valid share.
  const struct {
    const char* file;
    uint16_t lo, hi;
    double valid;
  } known[] = {{"1_depth.png", 4847, 42819, 0.667}, {"2_depth.png", 4949, 52492, 0.656}};
  for (const auto& k : known) {
    const std::string path = dir + "/" + k.file;
    const std::string bytes = test::ReadBytes(path);
    const RawDepthImage ours = DecodePngDepth16(U8(bytes), bytes.size(), path);
    const RawDepthImage ref =
        FromMat16(CvDecode(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE));
    ASSERT_EQ(ours.width, 640);
    ASSERT_EQ(ours.height, 480);
    EXPECT_EQ(ours.data, ref.data) << k.file;
    uint16_t lo = 65535, hi = 0;
    size_t valid = 0;
    for (uint16_t x : ours.data)
      if (x != 0) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
        ++valid;
      }
    EXPECT_EQ(lo, k.lo) << k.file;
    EXPECT_EQ(hi, k.hi) << k.file;
    EXPECT_NEAR(double(valid) / ours.size(), k.valid, 0.0005) << k.file;
    // ReadDepth16 (our codec inside) gives the same, and so does ReadPngDepth16.
    EXPECT_EQ(ReadDepth16(path, 640, 480).data, ref.data);
    EXPECT_EQ(ReadPngDepth16(path).data, ref.data);
    // Our re-encoding of the real frame is exact and smaller than the original.
    const std::string again = EncodePngDepth16(ours);
    EXPECT_EQ(Decode(again).data, ref.data);
    EXPECT_LT(again.size(), bytes.size()) << k.file;
  }
  for (const char* file : {"1.png", "2.png"}) {
    const std::string path = dir + "/" + file;
    const std::string bytes = test::ReadBytes(path);
    const RgbImage ref = FromMatBgr(CvDecode(bytes, cv::IMREAD_COLOR));
    EXPECT_TRUE(DecodePngRgb8(U8(bytes), bytes.size(), path).data == ref.data) << file;
    EXPECT_TRUE(ReadRgb8(path, 640, 480).data == ref.data) << file;
  }
}

TEST(PngCodec, RealKinectFrameRoundTripsThroughTheImageCodec) {
  const std::string dir = test::GrabberDir("pclzf");
  for (const char* stamp : test::kGrabberStamps) {
    const std::string path = dir + "/frame_" + stamp + "_depth.pclzf";
    const std::string bytes = test::ReadBytes(path);
    const RawDepthImage raw = DecodePclzfDepth(U8(bytes), bytes.size(), path);
    const std::string out = test::ScratchDir("png_kinect_roundtrip") + "/depth.png";
    WriteDepth16Png(out, raw);
    EXPECT_EQ(ReadDepth16(out, 640, 480).data, raw.data) << stamp;
    EXPECT_EQ(FromMat16(cv::imread(out, cv::IMREAD_ANYDEPTH)).data, raw.data) << stamp;
    // Smaller than what OpenCV wrote at level 1 before png_codec.h.
    const std::string cv1 = CvEncode(ToMat(raw), {cv::IMWRITE_PNG_COMPRESSION, 1});
    EXPECT_LT(std::filesystem::file_size(out), cv1.size()) << stamp;
  }
}

TEST(PngCodec, ImageCodecFallsBackToOpenCvForWhatPngCodecDoesNotRead) {
  const std::string dir = test::ScratchDir("png_fallback");
  Rng rng(test::BaseSeed(), 9);
  const RawDepthImage d = RealisticDepth(35, 21, rng);

  // Interlaced: png_codec declines with a clear error, ReadDepth16 reads it through OpenCV.
  const std::string interlaced = test::BuildInterlacedDepthPng(d);
  EXPECT_ERROR_NAMES(Decode(interlaced), "test.png", "unsupported by this decoder");
  ASSERT_EQ(FromMat16(CvDecode(interlaced, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE)).data, d.data);
  test::WriteBytes(dir + "/interlaced.png", interlaced);
  EXPECT_EQ(ReadDepth16(dir + "/interlaced.png", 35, 21).data, d.data);

  // Palette 8-bit colour: ReadRgb8 through OpenCV.
  std::string plte;
  for (int k = 0; k < 4; ++k) plte += {char(60 * k), char(255 - 60 * k), char(17 * k)};
  std::vector<std::string> rows(3, std::string("\x00\x01\x02\x03\x01", 5));
  const std::string pal =
      test::BuildPng(5, 3, 8, 3, rows, {0}, 1, {}, test::Chunk("PLTE", plte));
  EXPECT_ERROR_NAMES(DecodeRgb(pal), "test.png", "unsupported by this decoder");
  test::WriteBytes(dir + "/palette.png", pal);
  const RgbImage p = ReadRgb8(dir + "/palette.png");
  EXPECT_TRUE(p(1, 2) == (Rgb8{60, 195, 17})) << int(p(1, 2).r) << " " << int(p(1, 2).g);

  // An 8-bit grey PNG is not depth: the same error as before png_codec.h.
  const cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(9));
  test::WriteBytes(dir + "/grey8.png", CvEncode(grey, {}));
  EXPECT_ERROR_NAMES(ReadDepth16(dir + "/grey8.png"), dir + "/grey8.png", "16-bit");

  // A defect libpng lets pass (bytes after the zlib stream): png_codec rejects it, ReadDepth16
  // still reads it as before through OpenCV.
  const std::string z = test::Zlib(test::FilteredScanlines(test::DepthRows(d), {1}, 2)) + "xyz";
  const std::string trailing =
      test::kPngSignature + test::Ihdr(35, 21, 16, 0) + test::Chunk("IDAT", z) + test::Iend();
  EXPECT_ERROR_NAMES(Decode(trailing), "test.png", "3 bytes after the end of the zlib stream");
  test::WriteBytes(dir + "/trailing.png", trailing);
  EXPECT_EQ(ReadDepth16(dir + "/trailing.png").data, d.data);

  // A PNG both reject: the error is png_codec's, naming the file and the problem.
  std::string bad = EncodePngDepth16(d);
  bad[8 + 8 + 3] ^= 1;  // Width in IHDR, CRC now wrong.
  test::WriteBytes(dir + "/bad.png", bad);
  EXPECT_ERROR_NAMES(ReadDepth16(dir + "/bad.png"), dir + "/bad.png",
                     "cannot decode image: PNG chunk 'IHDR' at byte 8: CRC mismatch");
  EXPECT_ERROR_NAMES(ReadRgb8(dir + "/bad.png"), dir + "/bad.png", "CRC mismatch");

  // Wrong size from our decoder: the same message as from OpenCV's.
  WriteDepth16Png(dir + "/small.png", d);
  EXPECT_ERROR_NAMES(ReadDepth16(dir + "/small.png", 640, 480), dir + "/small.png",
                     "image is 35x21, expected 640x480");
  const RgbImage c = RandomRgb(9, 4, rng, false);
  WriteRgb8Png(dir + "/c.png", c);
  EXPECT_TRUE(ReadRgb8(dir + "/c.png").data == c.data);
  EXPECT_ERROR_NAMES(ReadRgb8(dir + "/c.png", 10, 4), dir + "/c.png", "image is 9x4, expected 10x4");
}

TEST(PngCodec, EncoderOptionsAndBadImages) {
  std::string why;
  EXPECT_TRUE(PngEncodeOptions{}.Check(&why));
  EXPECT_FALSE((PngEncodeOptions{PngFilter::kUp, 10, PngZlibStrategy::kDefault}.Check(&why)));
  EXPECT_NE(why.find("zlib_level: expected 0..9, got 10"), std::string::npos) << why;
  EXPECT_FALSE((PngEncodeOptions{PngFilter(5), 1, PngZlibStrategy::kDefault}.Check(&why)));
  EXPECT_NE(why.find("filter"), std::string::npos) << why;
  EXPECT_FALSE((PngEncodeOptions{PngFilter::kUp, 1, PngZlibStrategy(9)}.Check(&why)));
  EXPECT_NE(why.find("strategy"), std::string::npos) << why;

  const std::string dir = test::ScratchDir("png_encoder_errors");
  EXPECT_ERROR_NAMES(WritePngDepth16(dir + "/a.png", RawDepthImage(4, 4), {PngFilter::kUp, -1,
                                                                          PngZlibStrategy::kDefault}),
                     dir + "/a.png", "zlib_level");
  EXPECT_ERROR_NAMES(WriteDepth16Png(dir + "/e.png", RawDepthImage()), dir + "/e.png",
                     "cannot encode a 0x0 depth image");
  EXPECT_ERROR_NAMES(EncodePngDepth16(RawDepthImage(16385, 1)), "", "1..16384 per side");
  RawDepthImage broken(4, 4);
  broken.data.resize(15);
  EXPECT_ERROR_NAMES(EncodePngDepth16(broken), "", "15 pixels for a 4x4 image");
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.png"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/e.png"));
}

TEST(PngCodec, Adler32IsCheckedOnlyWhenAsked) {
  Rng rng(test::BaseSeed(), 10);
  const RawDepthImage d = RealisticDepth(30, 20, rng);
  std::string png = EncodePngDepth16(d);
  const auto chunks = test::ListChunks(png);
  const size_t idat = chunks[1].offset;
  const size_t last = idat + 8 + chunks[1].length - 1;  // Last Adler-32 byte.
  png[last] ^= 0x40;
  test::FixCrc(&png, idat);
  EXPECT_EQ(Decode(png).data, d.data);
  EXPECT_ERROR_NAMES(Decode(png, {true, true}), "test.png", "Adler-32 of the inflated data mismatch");
}

TEST(PngCodec, FileVersionsNameThePath) {
  const std::string dir = test::ScratchDir("png_files");
  EXPECT_ERROR_NAMES(ReadPngDepth16(dir + "/missing.png"), dir + "/missing.png", "");
  Rng rng(test::BaseSeed(), 11);
  const RawDepthImage d = RealisticDepth(12, 7, rng);
  WritePngDepth16(dir + "/d.png", d);
  EXPECT_EQ(ReadPngDepth16(dir + "/d.png").data, d.data);
  EXPECT_ERROR_NAMES(ReadPngRgb8(dir + "/d.png"), dir + "/d.png", "unsupported by this decoder");
  const RgbImage c = RandomRgb(5, 6, rng, true);
  WritePngRgb8(dir + "/c.png", c);
  EXPECT_TRUE(ReadPngRgb8(dir + "/c.png").data == c.data);
  EXPECT_ERROR_NAMES(ReadPngDepth16(dir + "/c.png"), dir + "/c.png", "unsupported by this decoder");
}

}  // namespace
}  // namespace trailpatch
