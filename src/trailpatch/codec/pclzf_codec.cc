// PCLZF images (codec/pclzf_codec.h): header, LZF payload and the typed depth16 / rgb24 decoders.
#include "trailpatch/codec/pclzf_codec.h"

#include <cstring>

#include "trailpatch/codec/lzf.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

constexpr uint32_t kMaxSide = 16384;  // [px] Same bound as Intrinsics::Check.

uint32_t LoadU32Le(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

// Printable copy of untrusted bytes for an error message.
std::string Printable(const uint8_t* p, size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) s += (p[i] >= 32 && p[i] < 127) ? static_cast<char>(p[i]) : '?';
  return s;
}

int BytesPerPixel(const std::string& type) {
  if (type == "depth16") return 2;
  if (type == "rgb24") return 3;
  return 0;
}

void CheckExpectedSize(const PclzfHeader& h, const std::string& name, int w, int h_expected) {
  if ((w > 0 && h.width != static_cast<uint32_t>(w)) ||
      (h_expected > 0 && h.height != static_cast<uint32_t>(h_expected)))
    ThrowError(name, "image is " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                         ", expected " + std::to_string(w) + "x" + std::to_string(h_expected));
}

// Decompresses the stream after the header into `out` (exactly uncompressed_size bytes).
void DecompressPayload(const uint8_t* data, const PclzfHeader& h, const std::string& name,
                       uint8_t* out) {
  const LzfResult r =
      LzfDecompress(data + kPclzfHeaderSize, h.compressed_size, out, h.uncompressed_size);
  if (!r.ok())
    ThrowError(name, std::string("corrupt image data: ") + ToString(r.status) + " at byte " +
                         std::to_string(kPclzfHeaderSize + r.input_offset));
  if (r.bytes_written != h.uncompressed_size)
    ThrowError(name, "corrupt image data: LZF stream decodes to " +
                         std::to_string(r.bytes_written) + " bytes, header says " +
                         std::to_string(h.uncompressed_size));
}

const uint8_t* Bytes(const std::string& s) { return reinterpret_cast<const uint8_t*>(s.data()); }

}  // namespace

PclzfHeader ParsePclzfHeader(const uint8_t* data, size_t size, const std::string& name) {
  if (size < kPclzfHeaderSize)
    ThrowError(name, "truncated PCLZF file: " + std::to_string(size) +
                         " bytes, the header alone is 37");
  if (std::memcmp(data, "PCLZF", 5) != 0)
    ThrowError(name, "not a PCLZF file: starts with '" + Printable(data, 5) +
                         "', expected 'PCLZF'");
  PclzfHeader h;
  h.width = LoadU32Le(data + 5);
  h.height = LoadU32Le(data + 9);
  size_t type_len = 16;
  while (type_len > 0 && (data[13 + type_len - 1] == ' ' || data[13 + type_len - 1] == '\0'))
    --type_len;
  h.type = Printable(data + 13, type_len);
  h.compressed_size = LoadU32Le(data + 29);
  h.uncompressed_size = LoadU32Le(data + 33);

  const int bpp = BytesPerPixel(h.type);
  if (bpp == 0)
    ThrowError(name, 0, "type", "unsupported PCLZF image type '" + h.type +
                                    "' (supported: depth16, rgb24)");
  if (h.width == 0 || h.height == 0 || h.width > kMaxSide || h.height > kMaxSide)
    ThrowError(name, 0, "width/height", "image size " + std::to_string(h.width) + "x" +
                                            std::to_string(h.height) + " is not in 1..16384");
  const uint64_t expected_file = kPclzfHeaderSize + uint64_t(h.compressed_size);
  if (size != expected_file)
    ThrowError(name, 0, "compressed_size",
               (size < expected_file ? "truncated PCLZF file: " : "size mismatch: ") +
                   std::to_string(size) + " bytes, header says 37 + " +
                   std::to_string(h.compressed_size) + " = " + std::to_string(expected_file));
  const uint64_t expected_raw = uint64_t(h.width) * h.height * bpp;
  if (h.uncompressed_size != expected_raw)
    ThrowError(name, 0, "uncompressed_size",
               "size mismatch: " + std::to_string(h.uncompressed_size) + " bytes, a " +
                   std::to_string(h.width) + "x" + std::to_string(h.height) + " " + h.type +
                   " image has " + std::to_string(expected_raw));
  // Reject before allocating: no LZF stream of this length can produce that much.
  if (h.uncompressed_size > LzfMaxDecompressedSize(h.compressed_size))
    ThrowError(name, 0, "compressed_size",
               "corrupt header: " + std::to_string(h.compressed_size) +
                   " compressed bytes cannot hold a " + std::to_string(h.uncompressed_size) +
                   "-byte image");
  return h;
}

namespace {

// The header of an image that must be of `type` ("expected " + article + " " + type + " image")
// and, when expected_width/height > 0, of that size.
PclzfHeader ParseTypedHeader(const uint8_t* data, size_t size, const std::string& name,
                             const std::string& type, const std::string& article,
                             int expected_width, int expected_height) {
  const PclzfHeader h = ParsePclzfHeader(data, size, name);
  if (h.type != type)
    ThrowError(name, 0, "type",
               "expected " + article + " " + type + " image, got '" + h.type + "'");
  CheckExpectedSize(h, name, expected_width, expected_height);
  return h;
}

}  // namespace

PclzfImage DecodePclzf(const uint8_t* data, size_t size, const std::string& name) {
  PclzfImage img;
  img.header = ParsePclzfHeader(data, size, name);
  img.bytes.resize(img.header.uncompressed_size);
  DecompressPayload(data, img.header, name, img.bytes.data());
  return img;
}

RawDepthImage DecodePclzfDepth(const uint8_t* data, size_t size, const std::string& name,
                               int expected_width, int expected_height) {
  const PclzfHeader h =
      ParseTypedHeader(data, size, name, "depth16", "a", expected_width, expected_height);
  RawDepthImage out(static_cast<int>(h.width), static_cast<int>(h.height));
  // Decompress straight into the image: the stream is uint16 little endian.
  DecompressPayload(data, h, name, reinterpret_cast<uint8_t*>(out.data.data()));
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  for (uint16_t& v : out.data) v = static_cast<uint16_t>((v >> 8) | (v << 8));
#endif
  return out;
}

RgbImage DecodePclzfRgb(const uint8_t* data, size_t size, const std::string& name,
                        int expected_width, int expected_height) {
  const PclzfHeader h =
      ParseTypedHeader(data, size, name, "rgb24", "an", expected_width, expected_height);
  std::vector<uint8_t> planar(h.uncompressed_size);
  DecompressPayload(data, h, name, planar.data());
  RgbImage out(static_cast<int>(h.width), static_cast<int>(h.height));
  const size_t n = out.size();
  const uint8_t* r = planar.data();
  const uint8_t* g = r + n;
  const uint8_t* b = g + n;
  for (size_t i = 0; i < n; ++i) out.data[i] = Rgb8{r[i], g[i], b[i]};
  return out;
}

RawDepthImage ReadPclzfDepth(const std::string& path, int w, int h) {
  const std::string bytes = ReadFileToString(path);
  return DecodePclzfDepth(Bytes(bytes), bytes.size(), path, w, h);
}

RgbImage ReadPclzfRgb(const std::string& path, int w, int h) {
  const std::string bytes = ReadFileToString(path);
  return DecodePclzfRgb(Bytes(bytes), bytes.size(), path, w, h);
}


}  // namespace trailpatch
