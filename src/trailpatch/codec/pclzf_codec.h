// PCLZF images: the lossless format of PCL's ImageGrabber / pcl_openni_image, in which the
// paper's trail recordings were saved (Sec. IV-A, "saved in lossless PCLZF format").
//
// Layout (little endian, checked on PCL's test frames):
//   "PCLZF" | uint32 width | uint32 height | char[16] type, space padded ("depth16", "rgb24")
//   | uint32 compressed_size | uint32 uncompressed_size | LZF stream (compressed_size bytes).
// depth16: row-major uint16 [raw units, mm for a Kinect], 0 = invalid.
// rgb24:   PLANAR: all R bytes, then all G, then all B (not interleaved).
//
// Every decoder takes a byte buffer and a `name` used in errors, so it can be fuzzed; every
// problem is a trailpatch::Error naming `name` (never a crash, never an allocation larger than
// the LZF stream can produce).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"

namespace trailpatch {

constexpr size_t kPclzfHeaderSize = 37;  // [bytes] 5 + 4 + 4 + 16 + 4 + 4

struct PclzfHeader {
  uint32_t width = 0;              // [px]
  uint32_t height = 0;             // [px]
  std::string type;                // Image type with the padding removed: "depth16", "rgb24".
  uint32_t compressed_size = 0;    // [bytes] Length of the LZF stream after the header.
  uint32_t uncompressed_size = 0;  // [bytes]
};

// Parses and checks the header: magic, a known type, width/height in 1..16384, total size ==
// 37 + compressed_size, uncompressed_size == width * height * bytes per pixel.
PclzfHeader ParsePclzfHeader(const uint8_t* data, size_t size, const std::string& name);

// Decoded payload of any supported type (the fuzz entry point; the typed decoders below are
// what readers use).
struct PclzfImage {
  PclzfHeader header;
  std::vector<uint8_t> bytes;  // uncompressed_size bytes, as stored (depth16 LE, rgb24 planar).
};
PclzfImage DecodePclzf(const uint8_t* data, size_t size, const std::string& name);

// Typed decoders. expected_width/height > 0: the image must have that size.
RawDepthImage DecodePclzfDepth(const uint8_t* data, size_t size, const std::string& name,
                               int expected_width = 0, int expected_height = 0);
RgbImage DecodePclzfRgb(const uint8_t* data, size_t size, const std::string& name,
                        int expected_width = 0, int expected_height = 0);
RawDepthImage ReadPclzfDepth(const std::string& path, int expected_width = 0,
                             int expected_height = 0);
RgbImage ReadPclzfRgb(const std::string& path, int expected_width = 0, int expected_height = 0);

}  // namespace trailpatch
