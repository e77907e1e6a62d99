// The byte-level pieces the decoder (png_chunks.cc, png_codec.cc) and the encoder (png_encode.cc)
// share: the signature, big-endian words, the chunk CRC (PNG spec 5) and the Paeth predictor
// (9.4). Internal to codec/.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <string>

namespace trailpatch {
namespace png_internal {

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// PNG spec 5.3: a chunk length is at most 2^31 - 1.
constexpr uint32_t kMaxChunkLength = 0x7fffffffu;

// PNG spec 9.4 PaethPredictor with p = a + b - c, written without data-dependent branches
// (random residuals mispredict them half the time): |p-a| = |b-c| does not depend on the left
// pixel a, which is the loop-carried value.
inline uint8_t Paeth(int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  const int b_or_c = pb <= pc ? b : c;
  return static_cast<uint8_t>(pa <= std::min(pb, pc) ? a : b_or_c);
}


inline uint32_t ReadU32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

inline void PutU32(uint32_t v, std::string* out) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  out->append(b, 4);
}

// zlib's crc32 takes uInt lengths: feed it in pieces so any size_t works.
inline uint32_t Crc32(uint32_t crc, const uint8_t* p, size_t n) {
  while (n > 0) {
    const uInt k = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    crc = static_cast<uint32_t>(crc32(crc, p, k));
    p += k;
    n -= k;
  }
  return crc;
}

}  // namespace png_internal
}  // namespace trailpatch
