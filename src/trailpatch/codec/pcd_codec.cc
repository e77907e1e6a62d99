// Our PCD reader (no PCL: PCL is the test oracle): the three DATA bodies and a whole-file
// read into reused per-thread memory.
// The header is parsed in pcd_header.cc.
#include "trailpatch/codec/pcd_codec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "trailpatch/codec/lzf.h"
#include "trailpatch/codec/pcd_internal.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using pcd_internal::Clip;

// strtof accepts "nan", "inf" and subnormals (std::from_chars reports the latter out of range).
bool ParseFloatToken(std::string_view tok, float* out) {
  if (tok.empty() || tok.size() > 63) return false;
  char buf[64];
  tok.copy(buf, tok.size());
  buf[tok.size()] = '\0';
  char* end = nullptr;
  *out = std::strtof(buf, &end);
  return end == buf + tok.size();
}

bool ParseUintToken(std::string_view tok, uint64_t* out) {
  if (tok.empty() || tok.size() > 20) return false;
  uint64_t v = 0;
  for (char c : tok) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<uint64_t>(c - '0');
  }
  *out = v;
  return true;
}

template <typename T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

float LoadCoordinate(const uint8_t* p, int size) {
  return size == 8 ? static_cast<float>(Load<double>(p)) : Load<float>(p);
}

Rgb8 UnpackRgb(uint32_t packed) {
  return Rgb8{static_cast<uint8_t>((packed >> 16) & 0xff), static_cast<uint8_t>((packed >> 8) & 0xff),
              static_cast<uint8_t>(packed & 0xff)};
}

// Per-thread memory reused from call to call: a fresh multi-megabyte buffer costs a page fault
// per 4 KiB, a third of the PCD read time in bench_decode. Buffers over kKeepBytes are freed
// after use, so one huge (or corrupt) file does not pin memory.
class ScratchBuffer {
 public:
  static constexpr size_t kKeepBytes = size_t(64) << 20;
  uint8_t* Get(size_t n) {
    if (n > capacity_ || !data_) {
      data_.reset(new uint8_t[n > 0 ? n : 1]);
      capacity_ = n;
    }
    return data_.get();
  }
  // Frees an oversized buffer at scope exit (also when an Error is thrown).
  struct Trim {
    explicit Trim(ScratchBuffer* b) : b(b) {}
    ~Trim() {
      if (b->capacity_ > kKeepBytes) {
        b->data_.reset();
        b->capacity_ = 0;
      }
    }
    ScratchBuffer* b;
  };

 private:
  std::unique_ptr<uint8_t[]> data_;
  size_t capacity_ = 0;
};

// The fields a cloud is made of: x, y, z (float, one element) and the optional packed colour.
struct PcdLayout {
  int coord[3] = {-1, -1, -1};  // Field index of x, y, z.
  int rgb = -1;                 // Field index of rgb / rgba, -1 without colour.
  const PcdField* fx = nullptr;
  const PcdField* fy = nullptr;
  const PcdField* fz = nullptr;
  const PcdField* frgb = nullptr;
};

PcdLayout CheckPcdFields(const PcdHeader& h, const std::string& name) {
  PcdLayout l;
  const char* const kXyz[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    l.coord[k] = h.FieldIndex(kXyz[k]);
    if (l.coord[k] < 0)
      ThrowError(name, h.fields_line, "FIELDS",
                 std::string("missing field ") + kXyz[k] + " (need x y z)");
    const PcdField& f = h.fields[l.coord[k]];
    if (f.type != 'F' || f.count != 1)
      ThrowError(name, f.type != 'F' ? h.type_line : h.count_line, f.name,
                 "expected a float field (TYPE F, COUNT 1)");
  }
  l.rgb = h.FieldIndex("rgb");
  if (l.rgb < 0) l.rgb = h.FieldIndex("rgba");
  if (l.rgb >= 0 && (h.fields[l.rgb].size != 4 || h.fields[l.rgb].count != 1))
    ThrowError(name, h.fields[l.rgb].size != 4 ? h.size_line : h.count_line, h.fields[l.rgb].name,
               "expected SIZE 4 and COUNT 1 (packed colour)");
  l.fx = &h.fields[l.coord[0]];
  l.fy = &h.fields[l.coord[1]];
  l.fz = &h.fields[l.coord[2]];
  l.frgb = l.rgb >= 0 ? &h.fields[l.rgb] : nullptr;
  return l;
}

// DATA binary: point records one after the other.
void DecodeBinaryBody(const PcdHeader& h, const PcdLayout& l, const uint8_t* body,
                      size_t body_size, const std::string& name, PcdCloud* out) {
  PcdCloud& c = *out;
  const size_t n = static_cast<size_t>(h.points);
  const PcdField *fx = l.fx, *fy = l.fy, *fz = l.fz, *frgb = l.frgb;
  const uint64_t need = uint64_t(n) * h.point_size;
  if (body_size < need)
    ThrowError(name, h.data_line, "DATA",
               "truncated binary point data: " + std::to_string(body_size) + " bytes, " +
                   std::to_string(n) + " points of " + std::to_string(h.point_size) +
                   " bytes need " + std::to_string(need));
  c.points.resize(n);
  if (c.has_rgb) c.rgb.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = body + i * h.point_size;
    c.points[i] = Eigen::Vector3f(LoadCoordinate(p + fx->offset, fx->size),
                                  LoadCoordinate(p + fy->offset, fy->size),
                                  LoadCoordinate(p + fz->offset, fz->size));
    if (frgb) c.rgb[i] = UnpackRgb(Load<uint32_t>(p + frgb->offset));
  }
}

// DATA binary_compressed: two sizes, then an LZF stream of the fields one after the other.
void DecodeCompressedBody(const PcdHeader& h, const PcdLayout& l, const uint8_t* body,
                          size_t body_size, const std::string& name, PcdCloud* out) {
  PcdCloud& c = *out;
  const size_t n = static_cast<size_t>(h.points);
  const PcdField *fx = l.fx, *fy = l.fy, *fz = l.fz, *frgb = l.frgb;
  if (body_size < 8)
    ThrowError(name, h.data_line, "DATA", "truncated: binary_compressed data needs 8 size bytes");
  const uint32_t compressed = Load<uint32_t>(body);
  const uint32_t uncompressed = Load<uint32_t>(body + 4);
  const uint64_t need = uint64_t(n) * h.point_size;
  if (uint64_t(compressed) > body_size - 8)
    ThrowError(name, h.data_line, "DATA",
               "truncated: " + std::to_string(body_size - 8) + " compressed bytes, header says " +
                   std::to_string(compressed));
  if (uncompressed != need)
    ThrowError(name, h.data_line, "DATA",
               "size mismatch: uncompressed size " + std::to_string(uncompressed) + ", " +
                   std::to_string(n) + " points of " + std::to_string(h.point_size) +
                   " bytes need " + std::to_string(need));
  if (uncompressed > LzfMaxDecompressedSize(compressed))
    ThrowError(name, h.data_line, "DATA",
               "corrupt sizes: " + std::to_string(compressed) +
                   " compressed bytes cannot hold " + std::to_string(uncompressed));
  // Not value-initialized: the LZF stream fills every byte or the read fails.
  thread_local ScratchBuffer lzf_output;
  const ScratchBuffer::Trim trim(&lzf_output);
  uint8_t* const raw = lzf_output.Get(uncompressed);
  if (uncompressed > 0) {
    const LzfResult r = LzfDecompress(body + 8, compressed, raw, uncompressed);
    if (!r.ok())
      ThrowError(name, h.data_line, "DATA",
                 std::string("corrupt compressed data: ") + ToString(r.status) + " at byte " +
                     std::to_string(h.data_offset + 8 + r.input_offset));
    if (r.bytes_written != uncompressed)
      ThrowError(name, h.data_line, "DATA",
                 "corrupt compressed data: decodes to " + std::to_string(r.bytes_written) +
                     " bytes, header says " + std::to_string(uncompressed));
  }
  // Fields are stored one after the other: field f starts at n * offset_f.
  c.points.resize(n);
  const uint8_t* px = raw + n * fx->offset;
  const uint8_t* py = raw + n * fy->offset;
  const uint8_t* pz = raw + n * fz->offset;
  if (fx->size == 4 && fy->size == 4 && fz->size == 4) {
    for (size_t i = 0; i < n; ++i)
      c.points[i] = Eigen::Vector3f(Load<float>(px + 4 * i), Load<float>(py + 4 * i),
                                    Load<float>(pz + 4 * i));
  } else {
    for (size_t i = 0; i < n; ++i)
      c.points[i] = Eigen::Vector3f(LoadCoordinate(px + fx->size * i, fx->size),
                                    LoadCoordinate(py + fy->size * i, fy->size),
                                    LoadCoordinate(pz + fz->size * i, fz->size));
  }
  if (frgb) {
    c.rgb.resize(n);
    const uint8_t* pc = raw + n * frgb->offset;
    for (size_t i = 0; i < n; ++i) c.rgb[i] = UnpackRgb(Load<uint32_t>(pc + 4 * i));
  }
}

// DATA ascii: one point per line, `count` tokens per field, in field order.
void DecodeAsciiBody(const PcdHeader& h, const PcdLayout& l, const uint8_t* body,
                     size_t body_size, const std::string& name, PcdCloud* out) {
  PcdCloud& c = *out;
  const size_t n = static_cast<size_t>(h.points);
  const int* coord = l.coord;
  const int rgb = l.rgb;
  size_t tokens_per_point = 0;
  for (const PcdField& f : h.fields) tokens_per_point += static_cast<size_t>(f.count);
  // Each point needs at least one byte per token: check before reserving.
  if (n > 0 && body_size / 2 + 1 < n)
    ThrowError(name, h.data_line, "DATA",
               "truncated ascii data: " + std::to_string(body_size) + " bytes cannot hold " +
                   std::to_string(n) + " points");
  c.points.reserve(n);
  if (c.has_rgb) c.rgb.reserve(n);
  const std::string_view text(reinterpret_cast<const char*>(body), body_size);
  std::vector<std::string_view> tok;
  tok.reserve(tokens_per_point);
  size_t pos = 0;
  long line_no = h.data_line;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    tok.clear();
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      if (j > i) tok.push_back(line.substr(i, j - i));
      i = j;
    }
    if (tok.empty()) continue;
    if (c.points.size() == n)
      ThrowError(name, line_no, "DATA", "more point lines than POINTS " + std::to_string(n));
    if (tok.size() != tokens_per_point)
      ThrowError(name, line_no, "DATA",
                 "expected " + std::to_string(tokens_per_point) + " values, got " +
                     std::to_string(tok.size()));
    float xyz[3] = {0, 0, 0};
    // Token index of each field = sum of the counts before it.
    size_t ti = 0;
    Rgb8 colour;
    for (size_t f = 0; f < h.fields.size(); ++f) {
      const int fi = static_cast<int>(f);
      for (int k = 0; k < 3; ++k) {
        if (fi != coord[k]) continue;
        if (!ParseFloatToken(tok[ti], &xyz[k]))
          ThrowError(name, line_no, h.fields[f].name,
                     "expected a number, got '" + Clip(tok[ti]) + "'");
      }
      if (fi == rgb) {
        uint64_t u = 0;
        float fv = 0;
        uint32_t packed = 0;
        if (ParseUintToken(tok[ti], &u) && u <= 0xffffffffull) {
          packed = static_cast<uint32_t>(u);  // PCL >= 1.7 writes packed colours as integers.
        } else if (h.fields[f].type == 'F' && ParseFloatToken(tok[ti], &fv)) {
          std::memcpy(&packed, &fv, 4);  // Older files: the float whose bits are the colour.
        } else {
          ThrowError(name, line_no, h.fields[f].name,
                     "expected a packed colour, got '" + Clip(tok[ti]) + "'");
        }
        colour = UnpackRgb(packed);
      }
      ti += static_cast<size_t>(h.fields[f].count);
    }
    c.points.emplace_back(xyz[0], xyz[1], xyz[2]);
    if (c.has_rgb) c.rgb.push_back(colour);
  }
  if (c.points.size() != n)
    ThrowError(name, line_no, "DATA",
               "truncated ascii data: " + std::to_string(c.points.size()) + " point lines, POINTS " +
                   std::to_string(n));
}

}  // namespace

void DecodePcd(const uint8_t* data, size_t size, const std::string& name, PcdCloud* out) {
  const PcdHeader h = ParsePcdHeader(data, size, name);
  const PcdLayout layout = CheckPcdFields(h, name);
  PcdCloud& c = *out;
  c.points.clear();
  c.rgb.clear();
  c.width = h.width;
  c.height = h.height;
  c.organized = h.height > 1;
  c.viewpoint_origin = h.viewpoint_origin;
  c.viewpoint_orientation = h.viewpoint_orientation;
  c.has_rgb = layout.rgb >= 0;
  const uint8_t* body = data + h.data_offset;
  const size_t body_size = size - h.data_offset;
  if (h.data == "binary") {
    DecodeBinaryBody(h, layout, body, body_size, name, out);
  } else if (h.data == "binary_compressed") {
    DecodeCompressedBody(h, layout, body, body_size, name, out);
  } else {
    DecodeAsciiBody(h, layout, body, body_size, name, out);
  }
}

namespace {

// Reads the whole file into `scratch` with one exact-size read (ReadFileToString grows a
// stringstream and copies; PCDs are megabytes). Falls back to ReadFileToString for anything
// that is not a seekable regular file. Returns the size.
size_t ReadWholeFile(const std::string& path, ScratchBuffer* scratch) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  auto fallback = [&]() {
    const std::string bytes = ReadFileToString(path);  // Names the file and the reason.
    std::memcpy(scratch->Get(bytes.size()), bytes.data(), bytes.size());
    return bytes.size();
  };
  if (!f) return fallback();
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  if (std::fseek(f, 0, SEEK_END) != 0) return fallback();
  const long size = std::ftell(f);
  if (size < 0 || std::fseek(f, 0, SEEK_SET) != 0) return fallback();
  const size_t n = static_cast<size_t>(size);
  if (n > 0 && std::fread(scratch->Get(n), 1, n, f) != n)
    ThrowError(path, "read error (file changed while reading?)");
  return n;
}

}  // namespace

PcdCloud DecodePcd(const uint8_t* data, size_t size, const std::string& name) {
  PcdCloud c;
  DecodePcd(data, size, name, &c);
  return c;
}

void ReadPcd(const std::string& path, PcdCloud* out) {
  thread_local ScratchBuffer file_bytes;
  const ScratchBuffer::Trim trim(&file_bytes);
  const size_t n = ReadWholeFile(path, &file_bytes);
  DecodePcd(file_bytes.Get(n), n, path, out);
}

PcdCloud ReadPcd(const std::string& path) {
  PcdCloud c;
  ReadPcd(path, &c);
  return c;
}

DepthImage PcdDepth(const PcdCloud& cloud) {
  DepthImage d(cloud.width, cloud.height);
  for (size_t i = 0; i < cloud.points.size() && i < d.size(); ++i) {
    const float z = cloud.points[i].z();
    d.data[i] = (std::isfinite(z) && z > 0) ? z : kInvalidDepth;
  }
  return d;
}

RgbImage PcdRgb(const PcdCloud& cloud) {
  if (!cloud.has_rgb) return RgbImage();
  RgbImage out(cloud.width, cloud.height);
  std::copy(cloud.rgb.begin(), cloud.rgb.begin() + std::min(cloud.rgb.size(), out.size()),
            out.data.begin());
  return out;
}

}  // namespace trailpatch
