// The PNG decoder of png_codec.h: the IDAT zlib stream inflated a batch of rows at a time, the
// row filters undone (PNG spec 9) and the samples converted. Its chunk reader is png_chunks.cc.
#include "trailpatch/codec/png_codec.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "trailpatch/codec/png_chunk.h"
#include "trailpatch/codec/png_decode_internal.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using png_internal::CheckedImageData;
using png_internal::Fail;
using png_internal::ImageData;
using png_internal::kPngSignature;
using png_internal::Paeth;
using png_internal::ParseIhdr;
using png_internal::ReadU32;

static_assert(sizeof(Rgb8) == 3, "RgbImage rows are copied as packed R,G,B bytes");

// Streams the zlib data (RFC 1950) spread over the IDAT chunks through a raw inflate, a batch of
// rows at a time: the IDAT payloads are fed in place (never joined) and no image-sized scratch
// buffer is needed, so the only large allocation of a decode is the returned image. (On this
// project's VMs a fresh 600 kB buffer costs more in page faults than inflating into it.)
// The 2-byte zlib header is checked here, and the Adler-32 of the output (0.2 ms per 640x480
// depth frame, 8 % of bytes -> cloud) is computed only when asked for: the IDAT CRCs already
// cover every stored byte.
class IdatInflater {
 public:
  IdatInflater(const ImageData& img, size_t expected, const std::string& name,
               const PngDecodeOptions& options)
      : img_(img), expected_(expected), name_(name), adler_on_(options.verify_adler32) {
    std::memset(&zs_, 0, sizeof(zs_));
    // RFC 1950 2.2: CMF (method 8 = deflate, window 2^(CINFO+8) <= 32 kB), FLG (check bits, no
    // preset dictionary in PNG). The two bytes may sit in different IDAT chunks.
    uint8_t header[2];
    if (!TakeBytes(header, 2)) Fail(name_, "IDAT: the zlib stream is truncated (no header)");
    const unsigned cmf = header[0], flg = header[1];
    if ((cmf & 15) != 8 || (cmf >> 4) > 7)
      Fail(name_, "IDAT: not a deflate zlib stream (method " + std::to_string(cmf & 15) +
                      ", window 2^" + std::to_string((cmf >> 4) + 8) +
                      "; expected method 8, window <= 32 kB)");
    if (((cmf << 8) | flg) % 31 != 0) Fail(name_, "IDAT: zlib header check bits are wrong");
    if (flg & 0x20) Fail(name_, "IDAT: zlib stream asks for a preset dictionary (not allowed)");
    if (inflateInit2(&zs_, -15) != Z_OK) Fail(name_, "zlib inflateInit2 failed (out of memory?)");
    adler_ = static_cast<uint32_t>(adler32(0, Z_NULL, 0));
  }
  ~IdatInflater() { inflateEnd(&zs_); }
  IdatInflater(const IdatInflater&) = delete;
  IdatInflater& operator=(const IdatInflater&) = delete;

  // Fills out[0, n) (n < 2^32) with the next inflated bytes, or throws.
  void Read(uint8_t* out, size_t n) {
    zs_.next_out = out;
    zs_.avail_out = static_cast<uInt>(n);
    while (zs_.avail_out > 0) {
      if (!Step() && zs_.avail_out > 0)  // (The stream may end exactly at the last byte.)
        Fail(name_, "IDAT: the image data inflates to " + std::to_string(zs_.total_out) +
                        " bytes, fewer than the " + std::to_string(expected_) +
                        " the IHDR size needs");
    }
    if (adler_on_) adler_ = static_cast<uint32_t>(adler32(adler_, out, static_cast<uInt>(n)));
  }

  // After the last Read: the deflate data must end here, followed by exactly the 4-byte Adler-32.
  void Finish() {
    if (!ended_) {
      uint8_t extra;
      zs_.next_out = &extra;
      zs_.avail_out = 1;
      while (Step()) {
        if (zs_.avail_out == 0)
          Fail(name_, "IDAT: the image data inflates to more than the " +
                          std::to_string(expected_) + " bytes the IHDR size needs");
      }
      if (zs_.avail_out == 0)
        Fail(name_, "IDAT: the image data inflates to more than the " + std::to_string(expected_) +
                        " bytes the IHDR size needs");
    }
    uint64_t unused = zs_.avail_in;
    for (size_t c = chunk_ + 1; c < img_.idat.size(); ++c) unused += img_.idat[c].length;
    if (unused < 4)
      Fail(name_, "IDAT: the zlib stream is truncated (" + std::to_string(unused) +
                      " of the 4 Adler-32 bytes after the deflate data)");
    if (unused > 4)
      Fail(name_, "IDAT: " + std::to_string(unused - 4) + " bytes after the end of the zlib stream");
    uint8_t trailer[4];
    TakeBytes(trailer, 4);
    const uint32_t stored = ReadU32(trailer);
    if (adler_on_ && stored != adler_) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "(stored 0x%08x, computed 0x%08x)", stored, adler_);
      Fail(name_, std::string("IDAT: Adler-32 of the inflated data mismatch ") + buf);
    }
  }

 private:
  // Points zs_.next_in at the next non-empty IDAT payload; false when there is none.
  bool NextInput() {
    while (zs_.avail_in == 0) {
      if (started_ && chunk_ + 1 >= img_.idat.size()) return false;
      if (started_) ++chunk_;
      started_ = true;
      zs_.next_in = const_cast<Bytef*>(img_.idat[chunk_].data);
      zs_.avail_in = img_.idat[chunk_].length;  // <= 2^31 - 1.
    }
    return true;
  }

  bool TakeBytes(uint8_t* out, size_t n) {
    for (size_t k = 0; k < n; ++k) {
      if (!NextInput()) return false;
      out[k] = *zs_.next_in++;
      --zs_.avail_in;
    }
    return true;
  }

  // One inflate call. True: progress, and the stream has not ended; false: the deflate data
  // ended (ended_ is set). Throws on corrupt or truncated data.
  bool Step() {
    if (ended_) return false;
    if (zs_.avail_in == 0 && !NextInput())
      Fail(name_, "IDAT: the zlib stream is truncated (" + std::to_string(zs_.total_out) + " of " +
                      std::to_string(expected_) + " bytes inflated)");
    const int ret = inflate(&zs_, Z_NO_FLUSH);
    if (ret == Z_STREAM_END) {
      ended_ = true;
      return false;
    }
    if (ret == Z_OK) return true;
    // Z_BUF_ERROR: no progress. With output room left that means the input ran out, which the
    // next Step handles (next chunk, or truncated); anything else would loop, so stop.
    if (ret == Z_BUF_ERROR && zs_.avail_in == 0 && zs_.avail_out > 0) return true;
    if (ret == Z_MEM_ERROR) Fail(name_, "IDAT: out of memory while inflating");
    Fail(name_, std::string("IDAT: corrupt deflate data (") + (zs_.msg ? zs_.msg : "error") +
                    ") after " + std::to_string(zs_.total_out) + " inflated bytes");
  }

  const ImageData& img_;
  const size_t expected_;
  const std::string& name_;
  const bool adler_on_;
  z_stream zs_;
  size_t chunk_ = 0;
  bool started_ = false, ended_ = false;
  uint32_t adler_ = 1;
};

// --- Row filters (PNG spec 9) ------------------------------------------------------------------
// Unfiltering is in place; `prev` is the previous, already unfiltered row (zeros for row 0).
// The Sub/Average/Paeth recurrences keep the running left pixel in registers (one chain per byte
// of the pixel) so the loop never waits on a store it has just made.

template <int kBpp>
void UnfilterRow(int filter, uint8_t* row, const uint8_t* prev, size_t n) {
  switch (filter) {
    case 0:
      return;
    case 1: {  // Sub: Raw(x) = Sub(x) + Raw(x - bpp).
      uint8_t a[kBpp];
      for (int k = 0; k < kBpp; ++k) a[k] = row[k];
      for (size_t i = kBpp; i < n; i += kBpp)
        for (int k = 0; k < kBpp; ++k) row[i + k] = a[k] = static_cast<uint8_t>(a[k] + row[i + k]);
      return;
    }
    case 2:  // Up: Raw(x) = Up(x) + Prior(x). Vectorized by the compiler.
      for (size_t i = 0; i < n; ++i) row[i] = static_cast<uint8_t>(row[i] + prev[i]);
      return;
    case 3: {  // Average: Raw(x) = Average(x) + floor((Raw(x - bpp) + Prior(x)) / 2).
      uint8_t a[kBpp];
      for (int k = 0; k < kBpp; ++k) a[k] = row[k] = static_cast<uint8_t>(row[k] + (prev[k] >> 1));
      for (size_t i = kBpp; i < n; i += kBpp)
        for (int k = 0; k < kBpp; ++k)
          row[i + k] = a[k] = static_cast<uint8_t>(row[i + k] + ((a[k] + prev[i + k]) >> 1));
      return;
    }
    case 4: {  // Paeth: Raw(x) = Paeth(x) + PaethPredictor(Raw(x-bpp), Prior(x), Prior(x-bpp)).
      uint8_t a[kBpp];
      for (int k = 0; k < kBpp; ++k) a[k] = row[k] = static_cast<uint8_t>(row[k] + prev[k]);
      for (size_t i = kBpp; i < n; i += kBpp)
        for (int k = 0; k < kBpp; ++k)
          row[i + k] = a[k] =
              static_cast<uint8_t>(row[i + k] + Paeth(a[k], prev[i + k], prev[i + k - kBpp]));
      return;
    }
  }
}

// The decoders read 8-bit grey / grey+alpha / RGB / RGBA and 16-bit grey: bpp 1..4.
void Unfilter(int bpp, int filter, uint8_t* row, const uint8_t* prev, size_t n) {
  switch (bpp) {
    case 1: return UnfilterRow<1>(filter, row, prev, n);
    case 2: return UnfilterRow<2>(filter, row, prev, n);
    case 3: return UnfilterRow<3>(filter, row, prev, n);
    default: return UnfilterRow<4>(filter, row, prev, n);
  }
}

// Inflates and unfilters the image, handing every finished row to `emit(v, row)` while it is
// still in cache.
template <typename Emit>
void DecodeRows(const ImageData& img, const std::string& name, const PngHeader& h,
                const PngDecodeOptions& options, Emit&& emit) {
  const size_t row_bytes = h.RowBytes();
  const size_t stride = row_bytes + 1;
  const size_t expected = stride * h.height;
  IdatInflater inflater(img, expected, name, options);
  // Batches of rows of about 64 kB: they stay in L2 between inflate, unfilter and emit, and each
  // inflate call costs zlib one <= 32 kB window copy. Not value-initialized: inflate writes
  // every byte that is read afterwards.
  const size_t batch_rows = std::max<size_t>(1, std::min<size_t>(h.height, (64u << 10) / stride));
  std::unique_ptr<uint8_t[]> batch(new uint8_t[batch_rows * stride]);
  std::vector<uint8_t> prev_row(row_bytes, 0);  // Row 0 is filtered against zeros.
  const int bpp = h.FilterBpp();
  for (uint32_t v0 = 0; v0 < h.height; v0 += static_cast<uint32_t>(batch_rows)) {
    const size_t n = std::min<size_t>(batch_rows, h.height - v0);
    inflater.Read(batch.get(), n * stride);
    const uint8_t* prev = prev_row.data();
    for (size_t r = 0; r < n; ++r) {
      uint8_t* line = batch.get() + r * stride;
      const int filter = line[0];
      if (filter > 4)
        Fail(name, "row " + std::to_string(v0 + r) + ": invalid filter type " +
                       std::to_string(filter) + " (expected 0..4)");
      Unfilter(bpp, filter, line + 1, prev, row_bytes);
      emit(static_cast<uint32_t>(v0 + r), static_cast<const uint8_t*>(line + 1));
      prev = line + 1;
    }
    std::memcpy(prev_row.data(), prev, row_bytes);
  }
  inflater.Finish();
}

PngHeader HeaderFor(const std::string& name, bool supported, const PngHeader& h,
                    const char* wanted) {
  if (!supported)
    Fail(name, std::string("unsupported by this decoder: ") + std::to_string(h.bit_depth) +
                   "-bit colour type " + std::to_string(int(h.color_type)) +
                   (h.interlaced ? ", interlaced" : "") + " (reads " + wanted + ")");
  return h;
}

}  // namespace

int PngHeader::Channels() const {
  switch (color_type) {
    case PngColorType::kRgb: return 3;
    case PngColorType::kGreyAlpha: return 2;
    case PngColorType::kRgba: return 4;
    case PngColorType::kGrey:
    case PngColorType::kPalette: break;
  }
  return 1;
}

size_t PngHeader::RowBytes() const {
  return (size_t(width) * Channels() * bit_depth + 7) / 8;
}

int PngHeader::FilterBpp() const { return std::max(1, Channels() * bit_depth / 8); }

bool HasPngSignature(const uint8_t* data, size_t size) {
  return size >= 8 && std::memcmp(data, kPngSignature, 8) == 0;
}

PngHeader ParsePngHeader(const uint8_t* data, size_t size, const std::string& name) {
  return ParseIhdr(data, size, name);
}

bool PngDecodesAsDepth16(const PngHeader& h) {
  return !h.interlaced && h.bit_depth == 16 && h.color_type == PngColorType::kGrey;
}

bool PngDecodesAsRgb8(const PngHeader& h) {
  return !h.interlaced && h.bit_depth == 8 && h.color_type != PngColorType::kPalette;
}

RawDepthImage DecodePngDepth16(const uint8_t* data, size_t size, const std::string& name,
                               const PngDecodeOptions& options) {
  const PngHeader p = ParseIhdr(data, size, name);
  const PngHeader h = HeaderFor(name, PngDecodesAsDepth16(p), p, "16-bit greyscale");
  const ImageData img = CheckedImageData(data, size, name, h, options);
  RawDepthImage out(static_cast<int>(h.width), static_cast<int>(h.height));
  const size_t w = h.width;
  DecodeRows(img, name, h, options, [&](uint32_t v, const uint8_t* row) {
    uint16_t* dst = out.data.data() + size_t(v) * w;
    // Big-endian samples (PNG spec 7.1) to host order; a byte-shuffle loop once vectorized.
    for (size_t u = 0; u < w; ++u)
      dst[u] = static_cast<uint16_t>((uint16_t(row[2 * u]) << 8) | row[2 * u + 1]);
  });
  return out;
}

RgbImage DecodePngRgb8(const uint8_t* data, size_t size, const std::string& name,
                       const PngDecodeOptions& options) {
  const PngHeader p = ParseIhdr(data, size, name);
  const PngHeader h =
      HeaderFor(name, PngDecodesAsRgb8(p), p, "8-bit greyscale, grey+alpha, RGB or RGBA");
  const ImageData img = CheckedImageData(data, size, name, h, options);
  RgbImage out(static_cast<int>(h.width), static_cast<int>(h.height));
  const size_t w = h.width;
  const PngColorType type = h.color_type;
  DecodeRows(img, name, h, options, [&](uint32_t v, const uint8_t* row) {
    Rgb8* dst = out.data.data() + size_t(v) * w;
    switch (type) {
      case PngColorType::kRgb:
        std::memcpy(static_cast<void*>(dst), row, 3 * w);
        break;
      case PngColorType::kRgba:  // Alpha dropped (not composited), as OpenCV's IMREAD_COLOR.
        for (size_t u = 0; u < w; ++u) dst[u] = Rgb8{row[4 * u], row[4 * u + 1], row[4 * u + 2]};
        break;
      case PngColorType::kGreyAlpha:
        for (size_t u = 0; u < w; ++u) dst[u] = Rgb8{row[2 * u], row[2 * u], row[2 * u]};
        break;
      default:  // Grey.
        for (size_t u = 0; u < w; ++u) dst[u] = Rgb8{row[u], row[u], row[u]};
        break;
    }
  });
  return out;
}

RawDepthImage ReadPngDepth16(const std::string& path, const PngDecodeOptions& options) {
  const std::string bytes = ReadFileToString(path);
  return DecodePngDepth16(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), path,
                          options);
}

RgbImage ReadPngRgb8(const std::string& path, const PngDecodeOptions& options) {
  const std::string bytes = ReadFileToString(path);
  return DecodePngRgb8(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), path, options);
}

}  // namespace trailpatch
