// PNG / TIFF codecs (png_codec.h for the PNGs it reads, OpenCV imgcodecs for the rest; plain
// images outside). Every reader checks the bit depth, channel count and, when given, the
// expected size, and throws Error naming the file.
#pragma once

#include <string>

#include "trailpatch/codec/image.h"

namespace trailpatch {

// 16-bit single-channel PNG or TIFF. expected_width/height <= 0: any size.
RawDepthImage ReadDepth16(const std::string& path, int expected_width = 0, int expected_height = 0);
// 8-bit colour (or grey) PNG / TIFF / JPEG as RGB.
RgbImage ReadRgb8(const std::string& path, int expected_width = 0, int expected_height = 0);

// Atomic writers (png_codec.h defaults: lossless, and fast to decode).
void WriteDepth16Png(const std::string& path, const RawDepthImage& depth);
void WriteRgb8Png(const std::string& path, const RgbImage& rgb);

}  // namespace trailpatch
