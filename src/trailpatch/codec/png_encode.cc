// The PNG encoder of png_codec.h: one filter for every row, zlib at the chosen level and
// strategy, IHDR + one IDAT + IEND (PNG spec 9 and 10).
#include <zlib.h>

#include <cstring>
#include <memory>
#include <vector>

#include "trailpatch/codec/png_chunk.h"
#include "trailpatch/codec/png_codec.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

int ZlibStrategy(PngZlibStrategy s) {
  switch (s) {
    case PngZlibStrategy::kFiltered: return Z_FILTERED;
    case PngZlibStrategy::kHuffmanOnly: return Z_HUFFMAN_ONLY;
    case PngZlibStrategy::kRle: return Z_RLE;
    case PngZlibStrategy::kFixed: return Z_FIXED;
    case PngZlibStrategy::kDefault: break;
  }
  return Z_DEFAULT_STRATEGY;
}

// out[i] = cur[i] - predictor, for one row (PNG spec 9.2).
template <int kBpp>
void FilterRow(PngFilter filter, const uint8_t* cur, const uint8_t* prev, size_t n, uint8_t* out) {
  switch (filter) {
    case PngFilter::kNone:
      std::memcpy(out, cur, n);
      return;
    case PngFilter::kSub:
      for (size_t i = 0; i < kBpp; ++i) out[i] = cur[i];
      for (size_t i = kBpp; i < n; ++i) out[i] = static_cast<uint8_t>(cur[i] - cur[i - kBpp]);
      return;
    case PngFilter::kUp:
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(cur[i] - prev[i]);
      return;
    case PngFilter::kAverage:
      for (size_t i = 0; i < kBpp; ++i) out[i] = static_cast<uint8_t>(cur[i] - (prev[i] >> 1));
      for (size_t i = kBpp; i < n; ++i)
        out[i] = static_cast<uint8_t>(cur[i] - ((cur[i - kBpp] + prev[i]) >> 1));
      return;
    case PngFilter::kPaeth:
      for (size_t i = 0; i < kBpp; ++i) out[i] = static_cast<uint8_t>(cur[i] - prev[i]);
      for (size_t i = kBpp; i < n; ++i)
        out[i] = static_cast<uint8_t>(
            cur[i] - png_internal::Paeth(cur[i - kBpp], prev[i], prev[i - kBpp]));
      return;
  }
}

void CheckEncodable(const std::string& name, int width, int height, size_t pixels,
                    const PngEncodeOptions& options, const char* what) {
  ThrowIfInvalid(options, "PNG encoder options", name);
  if (width <= 0 || height <= 0 || uint32_t(width) > kPngMaxDimension ||
      uint32_t(height) > kPngMaxDimension)
    ThrowError(name, std::string("cannot encode a ") + std::to_string(width) + "x" +
                       std::to_string(height) + " " + what + " as PNG (1.." +
                       std::to_string(kPngMaxDimension) + " per side)");
  if (pixels != size_t(width) * size_t(height))
    ThrowError(name, std::string("cannot encode ") + what + ": " + std::to_string(pixels) +
                       " pixels for a " + std::to_string(width) + "x" + std::to_string(height) +
                       " image");
}

void AppendChunk(const char* type, const uint8_t* data, size_t n, std::string* out) {
  png_internal::PutU32(static_cast<uint32_t>(n), out);
  const size_t type_at = out->size();
  out->append(type, 4);
  out->append(reinterpret_cast<const char*>(data), n);
  const uint32_t crc =
      png_internal::Crc32(static_cast<uint32_t>(crc32(0, Z_NULL, 0)),
            reinterpret_cast<const uint8_t*>(out->data() + type_at), 4 + n);
  png_internal::PutU32(crc, out);
}

// `make_row(v, bytes)` writes the unfiltered bytes of row v (big-endian samples).
template <int kBpp, typename MakeRow>
std::string Encode(const std::string& name, uint32_t width, uint32_t height, PngColorType type, int bit_depth,
                   const PngEncodeOptions& options, MakeRow&& make_row) {
  PngHeader h;
  h.width = width;
  h.height = height;
  h.bit_depth = bit_depth;
  h.color_type = type;
  const size_t row_bytes = h.RowBytes(), stride = row_bytes + 1;
  const size_t filtered_size = stride * height;
  std::unique_ptr<uint8_t[]> filtered(new uint8_t[filtered_size]);
  std::vector<uint8_t> rows(2 * row_bytes, 0);  // Current and previous unfiltered row (0: zeros).
  uint8_t* cur = rows.data();
  uint8_t* prev = rows.data() + row_bytes;
  for (uint32_t v = 0; v < height; ++v) {
    make_row(v, cur);
    uint8_t* line = filtered.get() + size_t(v) * stride;
    line[0] = static_cast<uint8_t>(options.filter);
    FilterRow<kBpp>(options.filter, cur, prev, row_bytes, line + 1);
    std::swap(cur, prev);
  }

  z_stream zs;
  std::memset(&zs, 0, sizeof(zs));
  if (deflateInit2(&zs, options.zlib_level, Z_DEFLATED, 15, 8, ZlibStrategy(options.strategy)) !=
      Z_OK)
    ThrowError(name, "PNG encoder: zlib deflateInit2 failed");
  struct End {
    z_stream* s;
    ~End() { deflateEnd(s); }
  } end{&zs};
  const uLong bound = deflateBound(&zs, static_cast<uLong>(filtered_size));
  std::unique_ptr<uint8_t[]> compressed(new uint8_t[bound]);
  zs.next_in = filtered.get();
  zs.avail_in = static_cast<uInt>(filtered_size);  // <= 16384 * (1 + 16384 * 8) < 2^32.
  zs.next_out = compressed.get();
  zs.avail_out = static_cast<uInt>(bound);
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) ThrowError(name, "PNG encoder: zlib deflate failed");
  const size_t compressed_size = zs.total_out;

  std::string out;
  constexpr uint32_t kMaxChunk = png_internal::kMaxChunkLength;
  out.reserve(8 + 25 + compressed_size + 12 * (1 + compressed_size / kMaxChunk) + 12);
  out.append(reinterpret_cast<const char*>(png_internal::kPngSignature), 8);
  uint8_t ihdr[13];
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<uint8_t>(width >> (24 - 8 * k));
    ihdr[4 + k] = static_cast<uint8_t>(height >> (24 - 8 * k));
  }
  ihdr[8] = static_cast<uint8_t>(bit_depth);
  ihdr[9] = static_cast<uint8_t>(type);
  ihdr[10] = ihdr[11] = ihdr[12] = 0;  // deflate, adaptive filtering method 0, no interlace.
  AppendChunk("IHDR", ihdr, 13, &out);
  // One IDAT (split only past the 2^31-1 chunk limit): the decoder then inflates in place.
  // (A zlib stream is never empty: 2 header + 4 Adler-32 bytes at least.)
  for (size_t at = 0; at < compressed_size; at += kMaxChunk)
    AppendChunk("IDAT", compressed.get() + at, std::min<size_t>(kMaxChunk, compressed_size - at),
                &out);
  AppendChunk("IEND", nullptr, 0, &out);
  return out;
}

std::string EncodeDepth16Named(const RawDepthImage& depth, const PngEncodeOptions& options,
                               const std::string& name) {
  CheckEncodable(name, depth.width, depth.height, depth.size(), options, "depth image");
  const size_t w = size_t(depth.width);
  return Encode<2>(name, uint32_t(depth.width), uint32_t(depth.height), PngColorType::kGrey, 16,
                   options, [&](uint32_t v, uint8_t* bytes) {
                     const uint16_t* src = depth.data.data() + size_t(v) * w;
                     for (size_t u = 0; u < w; ++u) {
                       bytes[2 * u] = static_cast<uint8_t>(src[u] >> 8);
                       bytes[2 * u + 1] = static_cast<uint8_t>(src[u] & 0xff);
                     }
                   });
}

std::string EncodeRgb8Named(const RgbImage& rgb, const PngEncodeOptions& options,
                            const std::string& name) {
  CheckEncodable(name, rgb.width, rgb.height, rgb.size(), options, "colour image");
  const size_t w = size_t(rgb.width);
  return Encode<3>(name, uint32_t(rgb.width), uint32_t(rgb.height), PngColorType::kRgb, 8,
                   options, [&](uint32_t v, uint8_t* bytes) {
                     std::memcpy(bytes, static_cast<const void*>(rgb.data.data() + size_t(v) * w),
                                 3 * w);
                   });
}

}  // namespace

bool PngEncodeOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (static_cast<int>(filter) > 4) return fail("filter: expected 0..4 (None..Paeth)");
  if (zlib_level < 0 || zlib_level > 9)
    return fail("zlib_level: expected 0..9, got " + std::to_string(zlib_level));
  if (static_cast<int>(strategy) > static_cast<int>(PngZlibStrategy::kFixed))
    return fail("strategy: not a zlib strategy");
  return true;
}

std::string EncodePngDepth16(const RawDepthImage& depth, const PngEncodeOptions& options) {
  return EncodeDepth16Named(depth, options, "");
}

std::string EncodePngRgb8(const RgbImage& rgb, const PngEncodeOptions& options) {
  return EncodeRgb8Named(rgb, options, "");
}

void WritePngDepth16(const std::string& path, const RawDepthImage& depth,
                     const PngEncodeOptions& options) {
  const std::string png = EncodeDepth16Named(depth, options, path);
  WriteFileAtomic(path, png);
}

void WritePngRgb8(const std::string& path, const RgbImage& rgb, const PngEncodeOptions& options) {
  const std::string png = EncodeRgb8Named(rgb, options, path);
  WriteFileAtomic(path, png);
}

}  // namespace trailpatch
