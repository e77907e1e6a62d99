// Helpers for the PNG codec tests: test images, and an independent PNG builder written from the
// spec (PNG spec 9 filters, 8.2 Adam7, 5.3 chunks) with zlib, so that files with any filter per
// row, any IDAT split, interlacing or a deliberate defect can be made without png_codec.h.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/util/random.h"

namespace trailpatch::test {

inline std::string Be32(uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

inline uint32_t GetBe32(const std::string& s, size_t at) {
  const auto* p = reinterpret_cast<const uint8_t*>(s.data() + at);
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
}

// A chunk with its length and a correct (or, with bad_crc, a wrong) CRC.
inline std::string Chunk(const std::string& type, const std::string& data, bool bad_crc = false) {
  const std::string td = type + data;
  uint32_t crc = static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(td.data()), static_cast<uInt>(td.size())));
  if (bad_crc) crc ^= 0x00010000u;
  return Be32(static_cast<uint32_t>(data.size())) + td + Be32(crc);
}

inline const std::string kPngSignature = "\x89PNG\r\n\x1a\n";

inline std::string Ihdr(uint32_t w, uint32_t h, int bit_depth, int color_type, int interlace = 0,
                        int compression = 0, int filter_method = 0) {
  return Chunk("IHDR", Be32(w) + Be32(h) + char(bit_depth) + char(color_type) + char(compression) +
                           char(filter_method) + char(interlace));
}

inline std::string Zlib(const std::string& raw, int level = 6) {
  uLongf n = compressBound(static_cast<uLong>(raw.size()));
  std::string out(n, '\0');
  compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(raw.data()),
            static_cast<uLong>(raw.size()), level);
  out.resize(n);
  return out;
}

// PNG spec 9.4, by its definition.
inline int SpecPaeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  if (pb <= pc) return b;
  return c;
}

// Filters one row of `row_bytes` bytes with `filter` (0..4) against `prev` (empty: zeros).
inline std::string SpecFilterRow(int filter, const std::string& cur, const std::string& prev,
                                 int bpp) {
  std::string out(cur.size(), '\0');
  auto at = [](const std::string& s, long i) { return i < 0 || s.empty() ? 0 : int(uint8_t(s[i])); };
  for (long i = 0; i < long(cur.size()); ++i) {
    const int x = at(cur, i), a = at(cur, i - bpp), b = at(prev, i), c = at(prev, i - bpp);
    int pred = 0;
    if (filter == 1) pred = a;
    if (filter == 2) pred = b;
    if (filter == 3) pred = (a + b) / 2;
    if (filter == 4) pred = SpecPaeth(a, b, c);
    out[i] = char((x - pred) & 0xff);
  }
  return out;
}

// The unfiltered byte rows of an image: `rows[v]` is row v (big-endian samples).
inline std::vector<std::string> DepthRows(const RawDepthImage& d) {
  std::vector<std::string> rows(d.height);
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      rows[v] += char(d(u, v) >> 8);
      rows[v] += char(d(u, v) & 0xff);
    }
  return rows;
}

// Filtered scanlines (filter byte + data) for `rows`, row v using filters[v % filters.size()].
inline std::string FilteredScanlines(const std::vector<std::string>& rows,
                                     const std::vector<int>& filters, int bpp) {
  std::string out;
  for (size_t v = 0; v < rows.size(); ++v) {
    const int f = filters[v % filters.size()];
    out += char(f);
    out += SpecFilterRow(f, rows[v], v == 0 ? std::string() : rows[v - 1], bpp);
  }
  return out;
}

// IDAT chunks carrying `zdata`, cut at the given sizes (the rest in a last chunk).
inline std::string IdatChunks(const std::string& zdata, const std::vector<size_t>& sizes = {}) {
  std::string out;
  size_t at = 0;
  for (size_t n : sizes) {
    n = std::min(n, zdata.size() - at);
    out += Chunk("IDAT", zdata.substr(at, n));
    at += n;
  }
  if (at < zdata.size() || sizes.empty()) out += Chunk("IDAT", zdata.substr(at));
  return out;
}

inline std::string Iend() { return Chunk("IEND", ""); }

// A whole non-interlaced PNG from unfiltered rows.
inline std::string BuildPng(uint32_t w, uint32_t h, int bit_depth, int color_type,
                            const std::vector<std::string>& rows, const std::vector<int>& filters,
                            int bpp, const std::vector<size_t>& idat_sizes = {},
                            const std::string& before_idat = "", int level = 6) {
  return kPngSignature + Ihdr(w, h, bit_depth, color_type) + before_idat +
         IdatChunks(Zlib(FilteredScanlines(rows, filters, bpp), level), idat_sizes) + Iend();
}

inline std::string BuildDepthPng(const RawDepthImage& d, const std::vector<int>& filters,
                                 const std::vector<size_t>& idat_sizes = {}, int level = 6) {
  return BuildPng(d.width, d.height, 16, 0, DepthRows(d), filters, 2, idat_sizes, "", level);
}

// Adam7 (PNG spec 8.2), filter None in every pass: the reference interlaced file.
inline std::string BuildInterlacedDepthPng(const RawDepthImage& d) {
  static const int kX0[7] = {0, 4, 0, 2, 0, 1, 0}, kY0[7] = {0, 0, 4, 0, 2, 0, 1},
                   kDx[7] = {8, 8, 4, 4, 2, 2, 1}, kDy[7] = {8, 8, 8, 4, 4, 2, 2};
  std::string raw;
  for (int p = 0; p < 7; ++p) {
    if (kX0[p] >= d.width) continue;
    for (int v = kY0[p]; v < d.height; v += kDy[p]) {
      raw += '\0';
      for (int u = kX0[p]; u < d.width; u += kDx[p]) {
        raw += char(d(u, v) >> 8);
        raw += char(d(u, v) & 0xff);
      }
    }
  }
  return kPngSignature + Ihdr(d.width, d.height, 16, 0, 1) + Chunk("IDAT", Zlib(raw)) + Iend();
}

// Uniform random 16-bit samples.
inline RawDepthImage RandomDepth(int w, int h, Rng& rng) {
  RawDepthImage d(w, h);
  for (uint16_t& x : d.data) x = static_cast<uint16_t>(rng.Below(65536));
  return d;
}

// A Kinect-like frame [mm]: a tilted floor with rocks, quantized in steps that grow with range,
// sensor noise, and holes (0) in blobs and at the borders.
inline RawDepthImage RealisticDepth(int w, int h, Rng& rng) {
  RawDepthImage d(w, h);
  const double cx = rng.Uniform(0.3, 0.7) * w, cy = rng.Uniform(0.3, 0.7) * h;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double z = 900.0 + 2.5 * v + 150.0 * std::exp(-((u - cx) * (u - cx) + (v - cy) * (v - cy)) /
                                                        (0.02 * w * w + 1.0));
      const double step = 1.0 + z * z * 2.85e-6;  // Kinect-v1-like depth resolution [mm].
      const double noisy = z + rng.Normal(0.0, 0.5 * step);
      d(u, v) = static_cast<uint16_t>(std::lround(std::round(noisy / step) * step));
    }
  // Holes: a few blobs plus a left border band, like shadowed regions.
  const int blobs = 1 + static_cast<int>(rng.Below(6));
  for (int b = 0; b < blobs; ++b) {
    const int bu = static_cast<int>(rng.Below(w)), bv = static_cast<int>(rng.Below(h));
    const int r = 1 + static_cast<int>(rng.Below(std::max(1, w / 8)));
    for (int v = std::max(0, bv - r); v < std::min(h, bv + r); ++v)
      for (int u = std::max(0, bu - r); u < std::min(w, bu + r); ++u) d(u, v) = 0;
  }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < std::min(w, 8); ++u) d(u, v) = 0;
  return d;
}

inline RgbImage RandomRgb(int w, int h, Rng& rng, bool smooth) {
  RgbImage img(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (smooth) {
        img(u, v) = Rgb8{uint8_t((u * 3 + v) & 0xff), uint8_t((v * 2) & 0xff),
                         uint8_t((u + rng.Below(4)) & 0xff)};
      } else {
        img(u, v) = Rgb8{uint8_t(rng.Below(256)), uint8_t(rng.Below(256)), uint8_t(rng.Below(256))};
      }
    }
  return img;
}

// The offsets of every chunk (its length field) in a PNG, and their types.
struct ChunkPos {
  size_t offset;
  std::string type;
  uint32_t length;
};
inline std::vector<ChunkPos> ListChunks(const std::string& png) {
  std::vector<ChunkPos> out;
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const uint32_t n = GetBe32(png, at);
    out.push_back({at, png.substr(at + 4, 4), n});
    if (n > png.size() - at - 12) break;
    at += 12 + n;
  }
  return out;
}

// The filter type byte of every row (inflating the IDAT data with zlib).
inline std::vector<int> FilterBytes(const std::string& png, size_t stride, size_t rows) {
  std::string z;
  for (const ChunkPos& c : ListChunks(png))
    if (c.type == "IDAT") z += png.substr(c.offset + 8, c.length);
  std::string raw(stride * rows, '\0');
  uLongf n = static_cast<uLongf>(raw.size());
  uncompress(reinterpret_cast<Bytef*>(raw.data()), &n, reinterpret_cast<const Bytef*>(z.data()),
             static_cast<uLong>(z.size()));
  std::vector<int> f;
  for (size_t v = 0; v < rows && v * stride < n; ++v) f.push_back(uint8_t(raw[v * stride]));
  return f;
}

// Re-computes the CRC of the chunk at `offset` (after a deliberate edit of its data).
inline void FixCrc(std::string* png, size_t offset) {
  const uint32_t n = GetBe32(*png, offset);
  const uint32_t crc = static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(png->data() + offset + 4), 4 + n));
  png->replace(offset + 8 + n, 4, Be32(crc));
}

}  // namespace trailpatch::test
