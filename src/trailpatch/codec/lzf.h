// LZF decompression (Marc Lehmann's liblzf stream format), the compressor inside PCL's PCLZF
// images and PCD `binary_compressed` bodies. The paper's recordings were "saved in lossless
// PCLZF format" (Sec. IV-A), so this is the first step of every frame: it is a hot path.
//
// Contract: never reads outside [in, in + in_size) nor writes outside [out, out + out_capacity),
// whatever the input. A stream is a sequence of
//   000LLLLL                      literal run of L+1 bytes that follow;
//   LLLooooo oooooooo             back-reference: copy L+2 bytes from `distance` = o+1 back
//   111ooooo LLLLLLLL oooooooo    (long form: 7+L+2 bytes);
// a reference before the start of the output, a run past either end or a truncated control
// sequence is an error. Dependencies: none (C++17).
#pragma once

#include <cstddef>
#include <cstdint>

namespace trailpatch {

enum class LzfStatus {
  kOk,
  kTruncatedInput,    // A control byte promises more input than there is.
  kOutputOverflow,    // The stream would write past out_capacity.
  kBadBackReference,  // A back-reference points before the start of the output.
};
const char* ToString(LzfStatus s);

struct LzfResult {
  LzfStatus status = LzfStatus::kOk;
  size_t bytes_written = 0;  // Output bytes produced (valid prefix when status != kOk).
  size_t input_offset = 0;   // Where decoding stopped (the offending control byte on error).
  bool ok() const { return status == LzfStatus::kOk; }
};

// Decompresses the whole of `in` into `out`. Callers that know the exact size (PCLZF, PCD)
// must also check bytes_written == expected. Bytes of `out` past bytes_written may have been
// overwritten (wide copies), never bytes past out_capacity.
LzfResult LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_capacity);

// The most output an LZF stream of `in_size` bytes can produce: a 3-byte long back-reference
// yields 7 + 255 + 2 = 264 bytes. Readers reject headers that claim more before allocating.
constexpr uint64_t LzfMaxDecompressedSize(uint64_t in_size) { return in_size * 88 + 64; }

}  // namespace trailpatch
