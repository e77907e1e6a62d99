// The decoder's chunk reader (png_chunks.cc) as png_codec.cc, which inflates and unfilters the
// image data, uses it: the IHDR parse and the checked list of IDAT payloads (PNG spec 5, 11.2).
// Internal to codec/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "trailpatch/codec/png_codec.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace png_internal {

[[noreturn]] inline void Fail(const std::string& name, const std::string& what) {
  ThrowError(name, "cannot decode image: PNG " + what);
}

// One chunk inside the buffer (length already checked against the bytes left).
struct Chunk {
  size_t offset = 0;  // Of the length field, from the start of the file.
  const uint8_t* type = nullptr;
  const uint8_t* data = nullptr;
  uint32_t length = 0;
  uint32_t stored_crc = 0;
};

// The compressed image data of a PNG: every IDAT payload, in order.
struct ImageData {
  std::vector<Chunk> idat;
  uint64_t total_bytes = 0;
};

// The signature and the IHDR chunk (checked: size, legal bit depth, methods).
PngHeader ParseIhdr(const uint8_t* data, size_t size, const std::string& name);

// The chunks of a decodable image, checked, before anything image-sized is allocated.
ImageData CheckedImageData(const uint8_t* data, size_t size, const std::string& name,
                           const PngHeader& h, const PngDecodeOptions& options);

}  // namespace png_internal
}  // namespace trailpatch
