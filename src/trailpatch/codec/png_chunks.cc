// The chunk reader of the PNG decoder (png_decode_internal.h): chunk headers and CRCs, IHDR, the
// chunk order up to IEND and the IDAT payloads, all checked before anything image-sized is
// allocated. The image data itself is inflated and unfiltered in png_codec.cc.
#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "trailpatch/codec/png_chunk.h"
#include "trailpatch/codec/png_decode_internal.h"

namespace trailpatch {
namespace png_internal {
namespace {

// Deflate's best case: a 258-byte match whose length and distance codes are 1 bit each, i.e.
// 1032 output bytes per input byte. No valid stream inflates further.
constexpr uint64_t kMaxDeflateRatio = 1032;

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace png_internal
}  // namespace trailpatch
