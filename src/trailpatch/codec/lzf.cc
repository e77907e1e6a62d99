#include "trailpatch/codec/lzf.h"

#include <cstring>

namespace trailpatch {

const char* ToString(LzfStatus s) {
  switch (s) {
    case LzfStatus::kOk:
      return "ok";
    case LzfStatus::kTruncatedInput:
      return "truncated LZF stream";
    case LzfStatus::kOutputOverflow:
      return "LZF stream decodes to more bytes than expected";
    case LzfStatus::kBadBackReference:
      return "LZF back-reference before the start of the output";
  }
  return "unknown LZF status";
}

namespace {

// Wide copies may write up to this many bytes past the run they copy (still inside `out`); they
// are only used while that much output space is left, so the contract above holds.
constexpr size_t kSlack = 32;

inline LzfResult Fail(LzfStatus s, const uint8_t* in, const uint8_t* ctrl, const uint8_t* out,
                      const uint8_t* op) {
  LzfResult r;
  r.status = s;
  r.bytes_written = static_cast<size_t>(op - out);
  r.input_offset = static_cast<size_t>(ctrl - in);
  return r;
}

}  // namespace

// Long on purpose: one loop over control bytes with the literal run, the short and the long
// back-reference and their wide-copy fast paths inline. It is the hot path of every PCLZF and
// PCD frame (bench_decode lzf_stream); helpers called per control byte cost measurable time.
LzfResult LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_capacity) {
  const uint8_t* ip = in;
  const uint8_t* const in_end = in + in_size;
  uint8_t* op = out;
  uint8_t* const out_end = out + out_capacity;

  while (ip < in_end) {
    const uint8_t* const ctrl_pos = ip;
    const unsigned ctrl = *ip++;
    if (ctrl < 32) {
      // Literal run of ctrl + 1 bytes.
      const size_t len = ctrl + 1;
      const size_t in_left = static_cast<size_t>(in_end - ip);
      const size_t out_left = static_cast<size_t>(out_end - op);
      if (in_left < len) return Fail(LzfStatus::kTruncatedInput, in, ctrl_pos, out, op);
      if (out_left < len) return Fail(LzfStatus::kOutputOverflow, in, ctrl_pos, out, op);
      if (in_left >= kSlack && out_left >= kSlack) {
        std::memcpy(op, ip, kSlack);  // Fixed size: two vector moves, no call.
      } else {
        std::memcpy(op, ip, len);
      }
      op += len;
      ip += len;
      continue;
    }

    // Back-reference.
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_end) return Fail(LzfStatus::kTruncatedInput, in, ctrl_pos, out, op);
      len += *ip++;
    }
    if (ip >= in_end) return Fail(LzfStatus::kTruncatedInput, in, ctrl_pos, out, op);
    const size_t dist = ((static_cast<size_t>(ctrl) & 0x1f) << 8) + *ip++ + 1;
    len += 2;
    if (dist > static_cast<size_t>(op - out))
      return Fail(LzfStatus::kBadBackReference, in, ctrl_pos, out, op);
    const size_t out_left = static_cast<size_t>(out_end - op);
    if (out_left < len) return Fail(LzfStatus::kOutputOverflow, in, ctrl_pos, out, op);

    const uint8_t* ref = op - dist;
    if (out_left >= len + 2 * kSlack) {
      // Fast path, far from the end of the output: fixed-size 16-byte moves that may run past
      // the reference (overwritten later, still inside `out`).
      uint8_t* dst = op;
      uint8_t* const dst_end = op + len;
      if (dist < 16) {
        // Short period (runs of equal depth: dist 2 for one uint16): replicate the pattern,
        // doubling the copy distance, until chunks of 16 no longer overlap their source. Each
        // step stores 16 bytes of which the first (dst - ref) are final.
        do {
          uint8_t chunk[16];
          std::memcpy(chunk, ref, 16);
          std::memcpy(dst, chunk, 16);
          dst += dst - ref;
        } while (dst - ref < 16);
      }
      // dst - ref is a multiple of dist and >= 16: each chunk reads only final bytes.
      while (dst < dst_end) {
        std::memcpy(dst, ref, 16);
        dst += 16;
        ref += 16;
      }
    } else if (dist == 1) {
      std::memset(op, *ref, len);
    } else if (dist >= len) {
      std::memcpy(op, ref, len);
    } else {
      // Overlapping copy of a short period: copy whole periods (each non-overlapping).
      size_t left = len;
      uint8_t* dst = op;
      while (left > 0) {
        const size_t n = left < dist ? left : dist;
        std::memcpy(dst, dst - dist, n);
        dst += n;
        left -= n;
      }
    }
    op += len;
  }

  LzfResult r;
  r.bytes_written = static_cast<size_t>(op - out);
  r.input_offset = in_size;
  return r;
}

}  // namespace trailpatch
