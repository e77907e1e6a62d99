// A PNG codec written directly on zlib, for the depth frames of trailpatch recordings.
//
// Why: Step 1 of the paper receives a 640x480 depth image Z per frame, and the foundation issue
// asks for "one 640x480 frame from bytes to a metric organized cloud in <= 2 ms on one core".
// OpenCV's PNG path (libpng: adaptive filters incl. Paeth, inflate, 16-bit byte swap, copies)
// costs 3-4 ms per depth PNG; this codec decodes our files in about a third of that (numbers
// below and in bench/sensor/decode_benchmark.cc).
//
// Contract.
// - Decoder: any valid non-interlaced PNG (PNG spec, ISO/IEC 15948) of
//     * 16-bit greyscale                      -> DecodePngDepth16 (big-endian samples to host order);
//     * 8-bit greyscale, grey+alpha, RGB, RGBA -> DecodePngRgb8 (grey replicated, alpha dropped,
//       exactly what cv::imdecode(IMREAD_COLOR) returns).
//   All five row filters (None, Sub, Up, Average, Paeth); ancillary chunks are skipped (their
//   CRCs are not checked, as libpng discards a bad one with a warning). Interlaced (Adam7),
//   palette, sub-byte and other bit-depth/colour combinations are "unsupported": they get an
//   Error saying so, and image_codec.cc hands them to OpenCV instead (PngDecodesAsDepth16 /
//   PngDecodesAsRgb8 tell in advance).
// - Corrupt input never crashes and never reads or writes out of bounds. Checked: the signature;
//   every chunk length against the bytes left; the CRC of IHDR always, of IDAT/PLTE/IEND unless
//   PngDecodeOptions::verify_crc is off (the fuzzer turns it off to reach the inflate and filter
//   code); IHDR fields (dimensions 1..kPngMaxDimension, legal bit depth for the colour type,
//   methods 0); IDAT chunks present and consecutive; no unknown critical chunk; IEND present.
//   Before anything is allocated the image size is bounded by the IDAT bytes: deflate cannot
//   compress better than 1032:1 (258-byte matches coded in 2 bits), so a header claiming more
//   than 1032 x the IDAT bytes is rejected, and the allocation stays proportional to the file.
//   The inflated size must equal height x (1 + row bytes) exactly (too short, too long, trailing
//   bytes after the zlib stream are all errors); filter bytes must be 0..4. Every Error is one
//   line "NAME: cannot decode image: PNG ...", naming the problem (and the chunk's byte offset
//   or the row where there is one).
// - Encoder: a standard PNG (signature, IHDR, one IDAT, IEND, correct CRCs); libpng (through
//   OpenCV) reads every file the tests write, and pngfix finds nothing to fix. One filter for
//   every row and zlib at a low level (PngEncodeOptions).
//
// Encoder defaults for depth: filter None, zlib level 4. Measured on three 640x480 depth frames
// (real Kinect floor, pcl-testdata grabber_sequences 142255.814212; real TUM fr2 1_depth.png;
// a `trailpatch synth` rocks frame), CPU ms, best of 5 encodes / 25 decodes (bytes ->
// RawDepthImage) with the allocator's trimming off, on the project's loaded 2-core VM:
//     filter  level | Kinect kB enc  dec | TUM kB  enc  dec | synth kB  enc  dec
//     None      1   |     95.6 3.4 1.15  |   91.9  3.5 1.05 |   142.6  5.2 1.45
//     None      2   |     90.4 4.1 1.04  |   86.9  4.0 0.99 |   139.6  7.0 1.29
//     None      3   |     84.0 6.8 0.93  |   81.8  6.2 0.94 |   131.8 13.1 1.24
//     None      4 * |     69.9 5.4 1.01  |   69.1  5.6 1.21 |   116.6 10.6 1.24
//     None      6   |     63.4 14.6 0.80 |   64.3 14.6 1.03 |   114.8 41.0 1.24
//     Sub       1   |     93.0 3.6 1.32  |  102.6  4.0 1.39 |   150.9  5.3 1.67
//     Sub       3   |     77.9 7.2 1.02  |   90.5  7.3 1.22 |   136.3 13.1 1.39
//     Up        1   |     98.5 4.0 1.24  |  110.0  4.3 1.29 |   172.4  5.6 1.69
//     Up        3   |     86.7 10.0 0.95 |  100.0  8.1 1.10 |   158.3 13.5 1.30
//     Average   1   |    119.8 4.5 1.67  |  142.9  4.8 1.72 |   202.0  5.7 2.13
//     Paeth     1   |     96.8 4.7 2.48  |  107.0  5.2 2.52 |   169.1  6.9 3.42
//     stored (level 0): 615 kB, decode 0.17 ms.
//   For comparison: OpenCV's cv::imwrite level 1 (libpng adaptive filters; what
//   WriteDepth16Png did before) writes 95.8 kB for the Kinect frame in 8 ms, and TUM's own file
//   is 122.8 kB. Decoding is ~85 % inflate, whose cost follows the number of deflate symbols:
//   depth sensors quantize, so rows hold runs of equal 16-bit values and zero holes that deflate
//   matches as they are, while every filter turns them into small noisy residuals. None is
//   therefore both the smallest and the fastest at each level; level 4 (lazy matching) is 27 %
//   smaller than level 1 at ~1.6x the encode time and decodes as fast as level 3 (bench_decode's
//   png16_variant/* re-measure this; the benchmark's figures are the ones to quote).
//
// Why it is kept (issue 15: only while bench_decode shows it beats libpng and OpenCV in the
// same run). 16-bit depth decode, bytes -> RawDepthImage, CPU medians of 5 repetitions in one
// bench_decode run (2026-12-18, 2-core VM under load ~15, so wall times are not comparable):
//     file                              | ours    | libpng direct | cv::imdecode
//     cv::imwrite level 1 (adaptive)    | 2.15 ms | 3.22 ms       | 3.32 ms
//     WriteDepth16Png defaults          | 1.06 ms | 1.54 ms       | 1.59 ms
//   (png16_decode_opencv_file/*, png16_decode_ours_file/*; a second run: 2.13 / 3.22 / 3.27.)
//   Ours is ~1.5x faster than both on either file: it inflates a batch of rows at a time
//   straight from the IDAT payloads, skips the Adler-32 the chunk CRCs already cover and
//   unfilters branch-free; cv::imdecode adds a Mat and a copy on top of libpng.
//   Re-run those cases before changing this; if libpng or OpenCV catches up, drop this codec.
//
// Dependencies: zlib only (inflate/deflate/crc32); no libpng, no OpenCV.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "trailpatch/codec/image.h"

namespace trailpatch {

// PNG spec 11.2.2 (IHDR colour type).
enum class PngColorType : uint8_t { kGrey = 0, kRgb = 2, kPalette = 3, kGreyAlpha = 4, kRgba = 6 };

// PNG spec 9.2 (filter type byte in front of every row).
enum class PngFilter : uint8_t { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };

// zlib deflate strategies (zlib.h Z_DEFAULT_STRATEGY ... Z_FIXED).
enum class PngZlibStrategy : uint8_t { kDefault, kFiltered, kHuffmanOnly, kRle, kFixed };

// Largest width or height either side accepts [px]. A sanity cap against corrupt headers, far
// above any depth sensor (libpng's own default limit is 1,000,000).
constexpr uint32_t kPngMaxDimension = 16384;

// The fields of IHDR (PNG spec 11.2.2).
struct PngHeader {
  uint32_t width = 0;   // [px], 1..kPngMaxDimension.
  uint32_t height = 0;  // [px], 1..kPngMaxDimension.
  int bit_depth = 0;    // [bits per sample] 1, 2, 4, 8 or 16.
  PngColorType color_type = PngColorType::kGrey;
  bool interlaced = false;  // Adam7.

  int Channels() const;      // Samples per pixel: 1 (grey, palette), 2, 3 or 4.
  size_t RowBytes() const;   // Bytes of one unfiltered row, without its filter byte.
  int FilterBpp() const;     // The filters' "bpp": bytes per complete pixel, at least 1.
};

struct PngDecodeOptions {
  // Verify the CRC of IDAT, PLTE and IEND too (IHDR's is always verified). Off only for fuzzing.
  bool verify_crc = true;
  // Verify the zlib stream's Adler-32 of the inflated data. Off by default: it costs 0.2 ms per
  // 640x480 depth frame (8 % of bytes -> cloud) and the IDAT CRC-32s already cover every stored
  // byte (libpng offers the same trade-off as its option PNG_IGNORE_ADLER32).
  bool verify_adler32 = false;
};

struct PngEncodeOptions {
  // Defaults: depth (see the measurements at the top). Colour: Rgb8() below.
  PngFilter filter = PngFilter::kNone;  // The filter of every row.
  int zlib_level = 4;                   // deflate level 0 (stored) .. 9.
  PngZlibStrategy strategy = PngZlibStrategy::kDefault;

  static PngEncodeOptions Depth16() { return {}; }
  // Camera colour is noisy: Sub (libpng's and OpenCV's default choice) at level 1 gives 590 kB
  // for TUM's 640x480 1.png (None 784 kB, Paeth 558 kB but 2x slower to decode; level 4 -5 %
  // for +65 % encode time); decoding is ~90 % inflate whatever the filter.
  static PngEncodeOptions Rgb8() { return {PngFilter::kSub, 1, PngZlibStrategy::kDefault}; }

  bool Check(std::string* why) const;
};

// The 8 signature bytes (PNG spec 5.2) are at the start of data.
bool HasPngSignature(const uint8_t* data, size_t size);

// Signature and IHDR only (CRC and fields checked). Throws Error naming `name`.
PngHeader ParsePngHeader(const uint8_t* data, size_t size, const std::string& name);

// What the decoders below read; anything else is a valid PNG to hand to another decoder.
bool PngDecodesAsDepth16(const PngHeader& header);  // 16-bit grey, not interlaced.
bool PngDecodesAsRgb8(const PngHeader& header);     // 8-bit grey / grey+alpha / RGB / RGBA.

// Whole-buffer decoders. Throw Error naming `name` on corrupt or unsupported input.
RawDepthImage DecodePngDepth16(const uint8_t* data, size_t size, const std::string& name,
                               const PngDecodeOptions& options = {});
RgbImage DecodePngRgb8(const uint8_t* data, size_t size, const std::string& name,
                       const PngDecodeOptions& options = {});

// Encoders: the PNG file as bytes. Throw Error on an empty/oversized image or bad options.
std::string EncodePngDepth16(const RawDepthImage& depth,
                             const PngEncodeOptions& options = PngEncodeOptions::Depth16());
std::string EncodePngRgb8(const RgbImage& rgb,
                          const PngEncodeOptions& options = PngEncodeOptions::Rgb8());

// File versions: the readers name the path in every error, the writers are atomic
// (util/atomic_file.h).
RawDepthImage ReadPngDepth16(const std::string& path, const PngDecodeOptions& options = {});
RgbImage ReadPngRgb8(const std::string& path, const PngDecodeOptions& options = {});
void WritePngDepth16(const std::string& path, const RawDepthImage& depth,
                     const PngEncodeOptions& options = PngEncodeOptions::Depth16());
void WritePngRgb8(const std::string& path, const RgbImage& rgb,
                  const PngEncodeOptions& options = PngEncodeOptions::Rgb8());

}  // namespace trailpatch
