// LZF decoder: known answers, PCL's compressor as the oracle (round trip), and every way a
// stream can be bad, with guard bytes proving nothing is written out of bounds.
#include <gtest/gtest.h>
#include <pcl/io/lzf.h>

#include <vector>

#include "formats_test_util.h"
#include "trailpatch/codec/lzf.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

std::vector<uint8_t> Bytes(std::initializer_list<int> v) {
  std::vector<uint8_t> out;
  for (int x : v) out.push_back(static_cast<uint8_t>(x));
  return out;
}

TEST(Lzf, KnownAnswerLiteralAndBackReferences) {
  // "ab" literal, then 7 bytes from distance 2 (short form: (7-2)<<5, offset byte 1), then
  // 12 bytes from distance 1 (long form: 7<<5, extra length 12-2-7 = 3, offset byte 0).
  const std::vector<uint8_t> in = Bytes({0x01, 'a', 'b', 0xA0, 0x01, 0xE0, 0x03, 0x00});
  std::vector<uint8_t> out(21);
  const LzfResult r = LzfDecompress(in.data(), in.size(), out.data(), out.size());
  ASSERT_TRUE(r.ok()) << ToString(r.status);
  EXPECT_EQ(r.bytes_written, 21u);
  EXPECT_EQ(std::string(out.begin(), out.end()), "ababababa" + std::string(12, 'a'));
}

TEST(Lzf, EmptyStreamIsEmptyOutput) {
  uint8_t out[4];
  const LzfResult r = LzfDecompress(nullptr, 0, out, sizeof(out));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.bytes_written, 0u);
}

// Random buffers with runs, repeats at all distances and noise, compressed by PCL's lzfCompress
// (liblzf): our decoder must give them back exactly.
TEST(Lzf, RoundTripThroughPclCompressor) {
  const uint64_t seed = test::BaseSeed();
  Rng rng(seed, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const size_t n = 1 + rng.Below(trial < 250 ? 4096 : 200000);
    std::vector<uint8_t> raw(n);
    size_t i = 0;
    while (i < n) {
      const uint64_t kind = rng.Below(4);
      const size_t len = std::min<size_t>(n - i, 1 + rng.Below(300));
      if (kind == 0 || i == 0) {  // Noise.
        for (size_t k = 0; k < len; ++k) raw[i + k] = static_cast<uint8_t>(rng.Below(256));
      } else if (kind == 1) {  // Run of one byte.
        const uint8_t b = static_cast<uint8_t>(rng.Below(256));
        for (size_t k = 0; k < len; ++k) raw[i + k] = b;
      } else {  // Repeat from some distance back (overlapping when dist < len).
        const size_t dist = 1 + rng.Below(std::min<size_t>(i, kind == 2 ? 16 : 8191));
        for (size_t k = 0; k < len; ++k) raw[i + k] = raw[i + k - dist];
      }
      i += len;
    }
    std::vector<uint8_t> packed(n + n / 16 + 64);
    const unsigned c = pcl::lzfCompress(raw.data(), static_cast<unsigned>(n), packed.data(),
                                        static_cast<unsigned>(packed.size()));
    ASSERT_GT(c, 0u) << "seed " << seed << " trial " << trial;
    // Guard bytes after the exact-size output must stay untouched.
    std::vector<uint8_t> out(n + 64, 0xA5);
    const LzfResult r = LzfDecompress(packed.data(), c, out.data(), n);
    ASSERT_TRUE(r.ok()) << ToString(r.status) << " seed " << seed << " trial " << trial;
    ASSERT_EQ(r.bytes_written, n) << "seed " << seed << " trial " << trial;
    ASSERT_TRUE(std::equal(raw.begin(), raw.end(), out.begin())) << "seed " << seed << " trial " << trial;
    for (size_t k = n; k < out.size(); ++k) ASSERT_EQ(out[k], 0xA5) << "seed " << seed;
    EXPECT_LE(n, LzfMaxDecompressedSize(c));
    // Same bytes as PCL's own decompressor.
    std::vector<uint8_t> pcl_out(n);
    ASSERT_EQ(pcl::lzfDecompress(packed.data(), c, pcl_out.data(), static_cast<unsigned>(n)), n);
    ASSERT_EQ(pcl_out, std::vector<uint8_t>(out.begin(), out.begin() + n));
  }
}

TEST(Lzf, TruncatedLiteralRun) {
  const std::vector<uint8_t> in = Bytes({0x05, 1, 2, 3});  // Promises 6 bytes, has 3.
  std::vector<uint8_t> out(16);
  const LzfResult r = LzfDecompress(in.data(), in.size(), out.data(), out.size());
  EXPECT_EQ(r.status, LzfStatus::kTruncatedInput);
  EXPECT_EQ(r.input_offset, 0u);
  EXPECT_EQ(r.bytes_written, 0u);
}

TEST(Lzf, TruncatedBackReference) {
  for (const auto& in : {Bytes({0x00, 7, 0x20}), Bytes({0x00, 7, 0xE0}), Bytes({0x00, 7, 0xE0, 4})}) {
    std::vector<uint8_t> out(300);
    const LzfResult r = LzfDecompress(in.data(), in.size(), out.data(), out.size());
    EXPECT_EQ(r.status, LzfStatus::kTruncatedInput);
    EXPECT_EQ(r.input_offset, 2u);
    EXPECT_EQ(r.bytes_written, 1u);
  }
}

TEST(Lzf, BackReferenceBeforeStart) {
  // One literal byte, then a reference 2 back.
  const std::vector<uint8_t> in = Bytes({0x00, 7, 0x20, 0x01});
  std::vector<uint8_t> out(16);
  const LzfResult r = LzfDecompress(in.data(), in.size(), out.data(), out.size());
  EXPECT_EQ(r.status, LzfStatus::kBadBackReference);
  EXPECT_EQ(r.input_offset, 2u);
  // A reference as the very first thing.
  const std::vector<uint8_t> first = Bytes({0x20, 0x00});
  EXPECT_EQ(LzfDecompress(first.data(), first.size(), out.data(), out.size()).status,
            LzfStatus::kBadBackReference);
}

TEST(Lzf, OutputOverflowWritesNothingPastCapacity) {
  // 32-byte literal into a 31-byte buffer, and a 264-byte run into 100 bytes.
  std::vector<uint8_t> lit(33, 9);
  lit[0] = 31;
  std::vector<uint8_t> out(31 + 64, 0xA5);
  LzfResult r = LzfDecompress(lit.data(), lit.size(), out.data(), 31);
  EXPECT_EQ(r.status, LzfStatus::kOutputOverflow);
  for (size_t k = 0; k < out.size(); ++k) ASSERT_EQ(out[k], 0xA5) << k;

  const std::vector<uint8_t> run = Bytes({0x00, 7, 0xE0, 0xFF, 0x00});
  std::vector<uint8_t> out2(100 + 64, 0xA5);
  r = LzfDecompress(run.data(), run.size(), out2.data(), 100);
  EXPECT_EQ(r.status, LzfStatus::kOutputOverflow);
  EXPECT_EQ(r.bytes_written, 1u);
  for (size_t k = 100; k < out2.size(); ++k) ASSERT_EQ(out2[k], 0xA5) << k;
}

// Every prefix of a real stream is either an error or a shorter valid output, never a crash,
// and a corrupted byte anywhere is caught or decodes to exactly the capacity at most.
TEST(Lzf, PrefixesAndBitFlipsOfARealStreamAreSafe) {
  Rng rng(test::BaseSeed(), 2);
  std::vector<uint8_t> raw(20000);
  for (size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<uint8_t>((i / 37) % 11 + rng.Below(2));
  std::vector<uint8_t> packed(raw.size() * 2);
  const unsigned c = pcl::lzfCompress(raw.data(), static_cast<unsigned>(raw.size()), packed.data(),
                                      static_cast<unsigned>(packed.size()));
  ASSERT_GT(c, 0u);
  std::vector<uint8_t> out(raw.size() + 64);
  for (unsigned len = 0; len < c; len += 1 + len / 50) {
    std::fill(out.begin(), out.end(), 0xA5);
    const LzfResult r = LzfDecompress(packed.data(), len, out.data(), raw.size());
    if (r.ok()) {
      EXPECT_LT(r.bytes_written, raw.size());
    }
    for (size_t k = raw.size(); k < out.size(); ++k) ASSERT_EQ(out[k], 0xA5);
  }
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> bad(packed.begin(), packed.begin() + c);
    bad[rng.Below(c)] ^= static_cast<uint8_t>(1u << rng.Below(8));
    std::fill(out.begin(), out.end(), 0xA5);
    const LzfResult r = LzfDecompress(bad.data(), bad.size(), out.data(), raw.size());
    EXPECT_LE(r.bytes_written, raw.size());
    for (size_t k = raw.size(); k < out.size(); ++k) ASSERT_EQ(out[k], 0xA5) << "trial " << trial;
  }
}

}  // namespace
}  // namespace trailpatch
