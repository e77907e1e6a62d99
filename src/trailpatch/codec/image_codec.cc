#include "trailpatch/codec/image_codec.h"

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trailpatch/codec/png_codec.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const uint8_t* U8(const std::string& s) { return reinterpret_cast<const uint8_t*>(s.data()); }

// OpenCV reads what our PNG decoder does not (TIFF, JPEG, interlaced / palette / other-depth
// PNGs) and, so that nothing it read before becomes unreadable, also a PNG our stricter decoder
// rejected (libpng lets a few defects pass with a warning). If OpenCV fails too, the error is
// our decoder's, which says what is wrong (`png_error`).
cv::Mat ReadMat(const std::string& path, const std::string& bytes, int flags,
                const std::string& png_error) {
  if (bytes.empty()) ThrowError(path, "empty image file");
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                               const_cast<char*>(bytes.data())),
                       flags);
  } catch (const cv::Exception& e) {
    if (!png_error.empty()) throw Error(png_error);
    ThrowError(path, std::string("cannot decode image: ") + e.what());
  }
  if (img.empty()) {
    if (!png_error.empty()) throw Error(png_error);
    ThrowError(path, "cannot decode image (corrupt or unsupported format)");
  }
  return img;
}

void CheckSize(const std::string& path, int cols, int rows, int w, int h) {
  if ((w > 0 && cols != w) || (h > 0 && rows != h))
    ThrowError(path, "image is " + std::to_string(cols) + "x" + std::to_string(rows) +
                         ", expected " + std::to_string(w) + "x" + std::to_string(h));
}

// Runs our PNG decoder when the bytes are a PNG it reads: true and *out set on success; false
// with *error set (a corrupt PNG) or empty (not a PNG / a kind it does not read).
template <typename ImageT, typename Supports, typename Decode>
bool TryOurPng(const std::string& path, const std::string& bytes, Supports supports,
               Decode decode, ImageT* out, std::string* error) {
  if (!HasPngSignature(U8(bytes), bytes.size())) return false;
  try {
    if (!supports(ParsePngHeader(U8(bytes), bytes.size(), path))) return false;
    *out = decode(U8(bytes), bytes.size(), path, PngDecodeOptions{});
    return true;
  } catch (const Error& e) {
    *error = e.what();
    return false;
  }
}

}  // namespace

RawDepthImage ReadDepth16(const std::string& path, int w, int h) {
  const std::string bytes = ReadFileToString(path);  // Names the file when it is missing.
  RawDepthImage out;
  std::string png_error;
  // The canonical recording format's depth (and TUM's): png_codec.h, several times faster.
  if (TryOurPng(path, bytes, PngDecodesAsDepth16, DecodePngDepth16, &out, &png_error)) {
    CheckSize(path, out.width, out.height, w, h);
    return out;
  }
  const cv::Mat img = ReadMat(path, bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, png_error);
  if (img.type() != CV_16UC1)
    ThrowError(path, "expected a 16-bit single-channel depth image, got OpenCV type " +
                         std::to_string(img.type()) + (img.depth() == CV_8U ? " (8-bit)" : ""));
  CheckSize(path, img.cols, img.rows, w, h);
  out = RawDepthImage(img.cols, img.rows);
  for (int v = 0; v < img.rows; ++v)
    std::memcpy(&out.data[size_t(v) * img.cols], img.ptr<uint16_t>(v), img.cols * sizeof(uint16_t));
  return out;
}

RgbImage ReadRgb8(const std::string& path, int w, int h) {
  const std::string bytes = ReadFileToString(path);
  RgbImage out;
  std::string png_error;
  if (TryOurPng(path, bytes, PngDecodesAsRgb8, DecodePngRgb8, &out, &png_error)) {
    CheckSize(path, out.width, out.height, w, h);
    return out;
  }
  const cv::Mat img = ReadMat(path, bytes, cv::IMREAD_COLOR, png_error);
  if (img.type() != CV_8UC3) ThrowError(path, "expected an 8-bit colour image");
  CheckSize(path, img.cols, img.rows, w, h);
  out = RgbImage(img.cols, img.rows);
  for (int v = 0; v < img.rows; ++v) {
    const uint8_t* p = img.ptr<uint8_t>(v);
    for (int u = 0; u < img.cols; ++u) out(u, v) = Rgb8{p[3 * u + 2], p[3 * u + 1], p[3 * u]};
  }
  return out;
}

// png_codec.h: depth with filter None at zlib level 4, colour Sub at level 1 (measurements
// there); standard PNGs any reader opens.
void WriteDepth16Png(const std::string& path, const RawDepthImage& depth) {
  WritePngDepth16(path, depth);
}

void WriteRgb8Png(const std::string& path, const RgbImage& rgb) { WritePngRgb8(path, rgb); }

}  // namespace trailpatch
