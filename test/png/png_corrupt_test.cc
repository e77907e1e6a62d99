// png_codec.h on corrupt input: every defect gives one trailpatch::Error line naming the file and
// the problem, never a crash, an out-of-bounds access (run under ASan/valgrind) or a huge
// allocation.
#include <gtest/gtest.h>

#include <string>

#include "formats_test_util.h"
#include "png_test_util.h"
#include "test_util.h"
#include "trailpatch/codec/png_codec.h"

namespace trailpatch {
namespace {

using test::U8;

constexpr const char* kName = "corrupt/frame.png";

void DecodeBoth(const std::string& png, const PngDecodeOptions& o = {}) {
  (void)DecodePngDepth16(U8(png), png.size(), kName, o);
}

void DecodeRgb(const std::string& png) { (void)DecodePngRgb8(U8(png), png.size(), kName); }

#define EXPECT_PNG_ERROR(png, what) \
  EXPECT_ERROR_NAMES(DecodeBoth(png), std::string(kName) + ": cannot decode image: PNG ", what)

RawDepthImage Sample(int w, int h, uint64_t stream) {
  Rng rng(test::BaseSeed(), stream);
  return test::RealisticDepth(w, h, rng);
}

// A valid file with several chunk kinds: IHDR, tEXt, 4 IDATs, IEND.
std::string ValidMultiChunk(const RawDepthImage& d) {
  return test::BuildPng(d.width, d.height, 16, 0, test::DepthRows(d), {0, 1, 2, 3, 4}, 2,
                        {40, 7, 100}, test::Chunk("tEXt", std::string("k\0v", 3)));
}

TEST(PngCorrupt, TruncatedAtEveryChunkBoundaryAndInsideEveryChunk) {
  const RawDepthImage d = Sample(24, 16, 1);
  const std::string png = ValidMultiChunk(d);
  ASSERT_EQ(DecodePngDepth16(U8(png), png.size(), kName).data, d.data);
  std::vector<size_t> cuts = {0, 1, 7, 8};
  for (const test::ChunkPos& c : test::ListChunks(png))
    for (size_t k : {size_t(0), size_t(3), size_t(4), size_t(8), size_t(9), size_t(c.length + 8),
                     size_t(c.length + 11)})
      cuts.push_back(c.offset + k);
  for (size_t cut : cuts) {
    ASSERT_LT(cut, png.size());
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const std::string t = png.substr(0, cut);
    EXPECT_ERROR_NAMES(DecodeBoth(t), kName, "cannot decode image: PNG ");
  }
  // Cut exactly before IEND: no IEND chunk.
  EXPECT_PNG_ERROR(png.substr(0, png.size() - 12), "truncated: the file ends after");
  // Cut inside a chunk: its declared length runs past the end.
  EXPECT_PNG_ERROR(png.substr(0, test::ListChunks(png)[2].offset + 20), "declares 40 data bytes");
  EXPECT_PNG_ERROR(png.substr(0, 5), "signature missing");
}

TEST(PngCorrupt, TruncatedAtEveryByteOfASmallFileAndAtRandomPointsOfAFullFrame) {
  const std::string small = EncodePngDepth16(Sample(9, 5, 2));
  for (size_t cut = 0; cut < small.size(); ++cut) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    EXPECT_ERROR_NAMES(DecodeBoth(small.substr(0, cut)), kName, "cannot decode image: PNG ");
  }
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 3);
  const std::string full = EncodePngDepth16(Sample(640, 480, 4));
  for (int k = 0; k < 60; ++k) {
    const size_t cut = rng.Below(full.size());
    SCOPED_TRACE("cut at " + std::to_string(cut));
    EXPECT_ERROR_NAMES(DecodeBoth(full.substr(0, cut)), kName, "cannot decode image: PNG ");
  }
}

TEST(PngCorrupt, BadCrcInEveryCriticalChunk) {
  const RawDepthImage d = Sample(24, 16, 5);
  const std::string png = ValidMultiChunk(d);
  for (const test::ChunkPos& c : test::ListChunks(png)) {
    if (c.type == "tEXt") continue;  // Ancillary: skipped unchecked (see png_codec.h).
    std::string bad = png;
    bad[c.offset + 8 + c.length] ^= 0x80;  // First CRC byte.
    SCOPED_TRACE(c.type + " at " + std::to_string(c.offset));
    EXPECT_PNG_ERROR(bad, "chunk '" + c.type + "' at byte " + std::to_string(c.offset) +
                              ": CRC mismatch");
    // With CRCs off (fuzzing) the image still decodes, except IHDR whose CRC is always checked.
    if (c.type != "IHDR") {
      EXPECT_EQ(DecodePngDepth16(U8(bad), bad.size(), kName, {false, false}).data, d.data);
    } else {
      EXPECT_ERROR_NAMES(DecodeBoth(bad, {false, false}), kName, "CRC mismatch");
    }
  }
  // A flipped data byte (not the CRC) is found too.
  std::string bad = png;
  bad[test::ListChunks(png)[2].offset + 8 + 5] ^= 1;
  EXPECT_PNG_ERROR(bad, "CRC mismatch");
}

TEST(PngCorrupt, WrongIhdrSizeForTheImageData) {
  const RawDepthImage d = Sample(24, 16, 6);
  const std::string rows = test::FilteredScanlines(test::DepthRows(d), {2}, 2);
  auto with_size = [&](uint32_t w, uint32_t h) {
    return test::kPngSignature + test::Ihdr(w, h, 16, 0) + test::Chunk("IDAT", test::Zlib(rows)) +
           test::Iend();
  };
  ASSERT_EQ(DecodePngDepth16(U8(with_size(24, 16)), with_size(24, 16).size(), kName).data, d.data);
  EXPECT_PNG_ERROR(with_size(24, 17), "inflates to 784 bytes, fewer than the 833");
  EXPECT_PNG_ERROR(with_size(24, 15), "inflates to more than the 735 bytes");
  EXPECT_PNG_ERROR(with_size(25, 16), "fewer than the 816");
  // One pixel narrower: the inflated bytes still suffice, so the rows are misread; a filter byte
  // lands in data and is usually invalid, or the data runs long. Either way: an error.
  EXPECT_ERROR_NAMES(DecodeBoth(with_size(23, 16)), kName, "cannot decode image: PNG ");
}

TEST(PngCorrupt, HugeOrInvalidIhdrNeverAllocatesTheImage) {
  const std::string tiny_idat = test::Chunk("IDAT", test::Zlib(std::string(10, '\0')));
  auto file = [&](const std::string& ihdr) {
    return test::kPngSignature + ihdr + tiny_idat + test::Iend();
  };
  // 16384 x 16384 x 2 bytes = 512 MiB claimed by a 20-byte IDAT: rejected by the deflate bound
  // before any allocation.
  EXPECT_PNG_ERROR(file(test::Ihdr(16384, 16384, 16, 0)), "compressed bytes cannot hold a 16384x16384");
  EXPECT_PNG_ERROR(file(test::Ihdr(16385, 10, 16, 0)), "image size 16385x10 is outside 1..16384");
  EXPECT_PNG_ERROR(file(test::Ihdr(0xffffffffu, 0xffffffffu, 16, 0)), "is outside 1..16384");
  EXPECT_PNG_ERROR(file(test::Ihdr(0, 5, 16, 0)), "image size 0x5");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 7, 0)), "bit depth 7 with colour type 0");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 16, 3)), "bit depth 16 with colour type 3");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 8, 5)), "colour type 5");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 16, 0, 0, 1)), "compression method 1");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 16, 0, 0, 0, 1)), "filter method 1");
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 16, 0, 2)), "interlace method 2");
  // IHDR with a wrong length, or not first.
  EXPECT_PNG_ERROR(test::kPngSignature + test::Chunk("IHDR", std::string(12, '\1')) + test::Iend(),
                   "IHDR has 12 data bytes, expected 13");
  EXPECT_PNG_ERROR(test::kPngSignature + tiny_idat + test::Iend(), "first chunk is 'IDAT'");
  // Unsupported but valid headers are named as such.
  EXPECT_PNG_ERROR(file(test::Ihdr(5, 5, 8, 0)), "unsupported by this decoder: 8-bit colour type 0");
  EXPECT_ERROR_NAMES(DecodeRgb(file(test::Ihdr(5, 5, 16, 2))), kName,
                     "unsupported by this decoder: 16-bit colour type 2");
}

TEST(PngCorrupt, BadFilterByte) {
  const RawDepthImage d = Sample(10, 6, 7);
  for (int bad : {5, 6, 127, 255}) {
    std::string rows = test::FilteredScanlines(test::DepthRows(d), {1}, 2);
    rows[3 * 21] = char(bad);  // Row 3's filter byte.
    const std::string png = test::kPngSignature + test::Ihdr(10, 6, 16, 0) +
                            test::Chunk("IDAT", test::Zlib(rows)) + test::Iend();
    EXPECT_PNG_ERROR(png, "row 3: invalid filter type " + std::to_string(bad) + " (expected 0..4)");
  }
}

TEST(PngCorrupt, ShortLongAndMalformedZlibData) {
  const RawDepthImage d = Sample(10, 6, 8);
  const std::string rows = test::FilteredScanlines(test::DepthRows(d), {2}, 2);
  auto with_idat = [&](const std::string& z) {
    return test::kPngSignature + test::Ihdr(10, 6, 16, 0) + test::Chunk("IDAT", z) + test::Iend();
  };
  const std::string z = test::Zlib(rows);
  EXPECT_PNG_ERROR(with_idat(test::Zlib(rows.substr(0, 100))), "inflates to 100 bytes, fewer than the 126");
  EXPECT_PNG_ERROR(with_idat(test::Zlib(rows + "abc")), "inflates to more than the 126 bytes");
  EXPECT_PNG_ERROR(with_idat(z + "x"), "1 bytes after the end of the zlib stream");
  EXPECT_PNG_ERROR(with_idat(z.substr(0, z.size() - 2)), "2 of the 4 Adler-32 bytes");
  EXPECT_PNG_ERROR(with_idat(z.substr(0, z.size() / 2)), "the zlib stream is truncated");
  EXPECT_PNG_ERROR(with_idat(""), "compressed bytes cannot hold");
  EXPECT_PNG_ERROR(with_idat(std::string("\x78", 1)), "the zlib stream is truncated (no header)");
  // Header defects (RFC 1950): method, window, check bits, preset dictionary.
  std::string m = z;
  m[0] = 0x77;  // Method 7.
  EXPECT_PNG_ERROR(with_idat(m), "not a deflate zlib stream (method 7");
  m = z;
  m[0] = char(0x88);  // Window 2^16.
  EXPECT_PNG_ERROR(with_idat(m), "window 2^16");
  m = z;
  m[1] = char(m[1] ^ 1);
  EXPECT_PNG_ERROR(with_idat(m), "zlib header check bits are wrong");
  m = z;
  m[1] = char(0xbb);  // 0x78bb: FDICT set, check bits right ((0x78 << 8 | 0xbb) % 31 == 0).
  EXPECT_PNG_ERROR(with_idat(m), "preset dictionary");
  // Corrupt deflate data: an invalid block type.
  m = z;
  m[2] = char(0x07);  // BFINAL 1, BTYPE 11 (reserved).
  EXPECT_PNG_ERROR(with_idat(m), "corrupt deflate data (invalid block type)");
  // The zlib header split over two IDAT chunks, and empty IDATs, are fine.
  const std::string split = test::kPngSignature + test::Ihdr(10, 6, 16, 0) +
                            test::Chunk("IDAT", "") + test::Chunk("IDAT", z.substr(0, 1)) +
                            test::Chunk("IDAT", z.substr(1, z.size() - 3)) +
                            test::Chunk("IDAT", "") + test::Chunk("IDAT", z.substr(z.size() - 2)) +
                            test::Iend();
  EXPECT_EQ(DecodePngDepth16(U8(split), split.size(), kName, {true, true}).data, d.data);
}

TEST(PngCorrupt, ChunkStructureDefects) {
  const RawDepthImage d = Sample(10, 6, 9);
  const std::string ihdr = test::Ihdr(10, 6, 16, 0);
  const std::string z = test::Zlib(test::FilteredScanlines(test::DepthRows(d), {0}, 2));
  const std::string idat1 = test::Chunk("IDAT", z.substr(0, 10)),
                    idat2 = test::Chunk("IDAT", z.substr(10));
  const std::string sig = test::kPngSignature, iend = test::Iend();
  EXPECT_PNG_ERROR(sig + ihdr + idat1 + test::Chunk("tEXt", "a") + idat2 + iend,
                   "IDAT chunks are not consecutive");
  EXPECT_PNG_ERROR(sig + ihdr + test::Chunk("ABCD", "x") + idat1 + idat2 + iend,
                   "chunk 'ABCD' at byte 33: unknown critical chunk");
  EXPECT_PNG_ERROR(sig + ihdr + test::Chunk("ab1d", "x") + idat1 + idat2 + iend,
                   "chunk 'ab1d' at byte 33: invalid chunk type");
  EXPECT_PNG_ERROR(sig + ihdr + ihdr + idat1 + idat2 + iend, "a second IHDR");
  EXPECT_PNG_ERROR(sig + ihdr + iend, "no IDAT chunk");
  EXPECT_PNG_ERROR(sig + ihdr + idat1 + idat2 + test::Chunk("IEND", "x"), "IEND must be empty");
  EXPECT_PNG_ERROR(sig + ihdr + idat1 + idat2 + test::Chunk("PLTE", "abc") + iend,
                   "PLTE after the image data");
  EXPECT_PNG_ERROR(sig + ihdr + test::Chunk("PLTE", "ab") + idat1 + idat2 + iend,
                   "PLTE has 2 bytes");
  // A length above 2^31 - 1.
  std::string huge = sig + ihdr + idat1 + idat2 + iend;
  huge.replace(33, 4, test::Be32(0x80000000u));
  EXPECT_PNG_ERROR(huge, "length 2147483648 exceeds the PNG limit");
  // A length just past the end.
  std::string past = sig + ihdr + idat1 + idat2 + iend;
  past.replace(33, 4, test::Be32(0x7fffffffu));
  EXPECT_PNG_ERROR(past, "declares 2147483647 data bytes");
  // Bytes after IEND are ignored (as libpng does).
  const std::string ok = sig + ihdr + idat1 + idat2 + iend + "trailing junk";
  EXPECT_EQ(DecodePngDepth16(U8(ok), ok.size(), kName).data, d.data);
}

TEST(PngCorrupt, RandomMutationsGiveAnErrorOrACorrectlySizedImage) {
  // With CRCs off, as the fuzzer runs: byte flips land in the zlib and filter data too.
  const uint64_t seed = test::BaseSeed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed, 10);
  const RawDepthImage d = Sample(16, 12, 11);
  const std::string png = ValidMultiChunk(d);
  int errors = 0, decoded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string m = png;
    const int flips = 1 + int(rng.Below(4));
    for (int k = 0; k < flips; ++k) m[rng.Below(m.size())] = char(rng.Below(256));
    for (bool adler : {false, true}) {
      try {
        const RawDepthImage out = DecodePngDepth16(U8(m), m.size(), kName, {false, adler});
        ASSERT_EQ(out.size(), size_t(out.width) * out.height);
        ++decoded;
      } catch (const Error& e) {
        ASSERT_NE(std::string(e.what()).find(kName), std::string::npos) << e.what();
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(decoded, 0);
}

}  // namespace
}  // namespace trailpatch
