#include "trailpatch/codec/png_codec.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "trailpatch/codec/png_chunk.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using png_internal::Crc32;
using png_internal::kMaxChunkLength;
using png_internal::kPngSignature;
using png_internal::Paeth;
using png_internal::ReadU32;

static_assert(sizeof(Rgb8) == 3, "RgbImage rows are copied as packed R,G,B bytes");

// Deflate's best case: a 258-byte match whose length and distance codes are 1 bit each, i.e.
// 1032 output bytes per input byte. No valid stream inflates further.
constexpr uint64_t kMaxDeflateRatio = 1032;

[[noreturn]] void Fail(const std::string& name, const std::string& what) {
  ThrowError(name, "cannot decode image: PNG " + what);
}

std::string ChunkName(const uint8_t* type) {
  std::string s;
  for (int k = 0; k < 4; ++k) {
    const uint8_t c = type[k];
    if (c >= 0x20 && c < 0x7f) {
      s += static_cast<char>(c);
    } else {
      static const char* kHex = "0123456789abcdef";
      s += "\\x";
      s += kHex[c >> 4];
      s += kHex[c & 15];
    }
  }
  return s;
}

bool IsLetter(uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

bool TypeIs(const uint8_t* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

// One chunk inside the buffer (length already checked against the bytes left).
struct Chunk {
  size_t offset = 0;  // Of the length field, from the start of the file.
  const uint8_t* type = nullptr;
  const uint8_t* data = nullptr;
  uint32_t length = 0;
  uint32_t stored_crc = 0;
};

Chunk ReadChunk(const uint8_t* file, size_t size, size_t pos, const std::string& name) {
  if (size - pos < 12) {
    if (pos == size) Fail(name, "truncated: the file ends after " + std::to_string(size) +
                                    " bytes without an IEND chunk");
    Fail(name, "truncated: incomplete chunk header at byte " + std::to_string(pos) + " (" +
                   std::to_string(size - pos) + " bytes left, a chunk needs at least 12)");
  }
  Chunk c;
  c.offset = pos;
  c.length = ReadU32(file + pos);
  c.type = file + pos + 4;
  const std::string where = "chunk '" + ChunkName(c.type) + "' at byte " + std::to_string(pos);
  for (int k = 0; k < 4; ++k)
    if (!IsLetter(c.type[k])) Fail(name, where + ": invalid chunk type (expected 4 ASCII letters)");
  if (c.length > kMaxChunkLength)
    Fail(name, where + ": length " + std::to_string(c.length) + " exceeds the PNG limit 2^31-1");
  if (c.length > size - pos - 12)
    Fail(name, "truncated: " + where + " declares " + std::to_string(c.length) +
                   " data bytes + CRC, only " + std::to_string(size - pos - 8) + " bytes remain");
  c.data = file + pos + 8;
  c.stored_crc = ReadU32(c.data + c.length);
  return c;
}

void CheckCrc(const Chunk& c, const std::string& name) {
  const uint32_t crc = Crc32(static_cast<uint32_t>(crc32(0, Z_NULL, 0)), c.type, 4u + c.length);
  if (crc != c.stored_crc) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "(stored 0x%08x, computed 0x%08x)", c.stored_crc, crc);
    Fail(name, "chunk '" + ChunkName(c.type) + "' at byte " + std::to_string(c.offset) +
                   ": CRC mismatch " + buf);
  }
}

// PNG spec 11.2.2, table 11.1: allowed bit depths per colour type.
bool LegalBitDepth(int color_type, int bit_depth) {
  switch (color_type) {
    case 0: return bit_depth == 1 || bit_depth == 2 || bit_depth == 4 || bit_depth == 8 ||
                   bit_depth == 16;
    case 3: return bit_depth == 1 || bit_depth == 2 || bit_depth == 4 || bit_depth == 8;
    case 2: case 4: case 6: return bit_depth == 8 || bit_depth == 16;
    default: return false;
  }
}

PngHeader ParseIhdr(const uint8_t* data, size_t size, const std::string& name) {
  if (size < 8 || std::memcmp(data, kPngSignature, 8) != 0)
    Fail(name, "signature missing (not a PNG file)");
  const Chunk c = ReadChunk(data, size, 8, name);
  if (!TypeIs(c.type, "IHDR"))
    Fail(name, "first chunk is '" + ChunkName(c.type) + "', expected IHDR (PNG spec 5.6)");
  if (c.length != 13)
    Fail(name, "IHDR has " + std::to_string(c.length) + " data bytes, expected 13");
  CheckCrc(c, name);
  const uint8_t* p = c.data;
  PngHeader h;
  h.width = ReadU32(p);
  h.height = ReadU32(p + 4);
  const int bit_depth = p[8], color_type = p[9], compression = p[10], filter = p[11],
            interlace = p[12];
  if (h.width == 0 || h.height == 0 || h.width > kPngMaxDimension || h.height > kPngMaxDimension)
    Fail(name, "IHDR: image size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                   " is outside 1.." + std::to_string(kPngMaxDimension) + " per side");
  if (!LegalBitDepth(color_type, bit_depth))
    Fail(name, "IHDR: bit depth " + std::to_string(bit_depth) + " with colour type " +
                   std::to_string(color_type) + " is not a legal PNG combination");
  if (compression != 0)
    Fail(name, "IHDR: compression method " + std::to_string(compression) + ", expected 0");
  if (filter != 0) Fail(name, "IHDR: filter method " + std::to_string(filter) + ", expected 0");
  if (interlace > 1)
    Fail(name, "IHDR: interlace method " + std::to_string(interlace) + ", expected 0 or 1");
  h.bit_depth = bit_depth;
  h.color_type = static_cast<PngColorType>(color_type);
  h.interlaced = interlace == 1;
  return h;
}

// The compressed image data of a PNG: every IDAT payload, in order.
struct ImageData {
  std::vector<Chunk> idat;
  uint64_t total_bytes = 0;
};

// Walks every chunk after IHDR up to IEND (PNG spec 5.6 ordering for what we rely on).
ImageData CollectImageData(const uint8_t* data, size_t size, const std::string& name,
                           const PngDecodeOptions& options) {
  ImageData out;
  size_t pos = 8 + 25;  // Signature, IHDR (already checked).
  bool idat_ended = false, seen_plte = false;
  for (;;) {
    const Chunk c = ReadChunk(data, size, pos, name);
    const std::string where = "chunk '" + ChunkName(c.type) + "' at byte " + std::to_string(pos);
    const bool critical = (c.type[0] & 0x20) == 0;  // Upper-case first letter (spec 5.4).
    pos += 12 + size_t(c.length);
    if (TypeIs(c.type, "IDAT")) {
      if (idat_ended) Fail(name, where + ": IDAT chunks are not consecutive (PNG spec 5.6)");
      if (options.verify_crc) CheckCrc(c, name);
      out.idat.push_back(c);
      out.total_bytes += c.length;
      continue;
    }
    if (!out.idat.empty()) idat_ended = true;
    if (TypeIs(c.type, "IEND")) {
      if (options.verify_crc) CheckCrc(c, name);
      if (c.length != 0) Fail(name, where + ": IEND must be empty, has " +
                                        std::to_string(c.length) + " bytes");
      break;  // Bytes after IEND are ignored, as libpng does.
    }
    if (TypeIs(c.type, "IHDR")) Fail(name, where + ": a second IHDR");
    if (TypeIs(c.type, "PLTE")) {
      if (seen_plte) Fail(name, where + ": a second PLTE");
      if (!out.idat.empty()) Fail(name, where + ": PLTE after the image data (PNG spec 5.6)");
      if (options.verify_crc) CheckCrc(c, name);
      if (c.length == 0 || c.length % 3 != 0 || c.length > 3 * 256)
        Fail(name, where + ": PLTE has " + std::to_string(c.length) +
                       " bytes, expected 3 x (1..256)");
      seen_plte = true;
      continue;
    }
    if (critical)
      Fail(name, where + ": unknown critical chunk (a decoder must not ignore it, PNG spec 5.4)");
    // Ancillary chunk (tEXt, gAMA, pHYs, sBIT, ...): the samples are what we return, untouched,
    // as OpenCV does.
  }
  if (out.idat.empty()) Fail(name, "no IDAT chunk (no image data)");
  return out;
}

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

// The chunks of a decodable image, checked, before anything image-sized is allocated.
ImageData CheckedImageData(const uint8_t* data, size_t size, const std::string& name,
                           const PngHeader& h, const PngDecodeOptions& options) {
  ImageData img = CollectImageData(data, size, name, options);
  const uint64_t expected = uint64_t(h.RowBytes() + 1) * h.height;
  if (expected > kMaxDeflateRatio * img.total_bytes)
    Fail(name, "IDAT: " + std::to_string(img.total_bytes) + " compressed bytes cannot hold a " +
                   std::to_string(h.width) + "x" + std::to_string(h.height) + " image (" +
                   std::to_string(expected) + " bytes; deflate inflates at most 1032:1)");
  return img;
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
