// Our PCD reader (no PCL: PCL is the test oracle): the header, the three DATA bodies and a
// whole-file read into reused per-thread memory.
#include "trailpatch/codec/pcd_codec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "trailpatch/codec/lzf.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

constexpr uint64_t kMaxPoints = uint64_t(1) << 31;  // Larger files are not point clouds we read.
constexpr int kMaxCount = 1 << 20;                  // Elements per field (PCL histograms ~300).

std::string Clip(std::string_view s) {
  std::string out(s.substr(0, 40));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) >= 127) c = '?';
  return out;
}

long long ParseCount(const std::string& tok, const std::string& name, long line,
                     const std::string& field, long long lo, long long hi) {
  long long v = 0;
  if (!ParseInt(tok, &v) || v < lo || v > hi)
    ThrowError(name, line, field,
               "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                   ", got '" + Clip(tok) + "'");
  return v;
}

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

}  // namespace

int PcdHeader::FieldIndex(const std::string& n) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

// Which header lines were given (a missing one is an error or takes its default at DATA).
struct PcdHeaderSeen {
  bool fields = false, size = false, type = false, count = false;
  bool width = false, height = false, points = false;
};

// The header's lines up to and including DATA, one branch per PCD keyword (PCL's
// pcd_io.cpp readHeader order). Long because each keyword's checks sit in its branch, next to
// the line that is being read, which is what the errors name.
void ParsePcdHeaderLines(std::string_view text, const std::string& name, PcdHeader* out,
                         PcdHeaderSeen* seen) {
  PcdHeader& h = *out;
  bool& have_fields = seen->fields;
  bool& have_size = seen->size;
  bool& have_type = seen->type;
  bool& have_count = seen->count;
  bool& have_width = seen->width;
  bool& have_height = seen->height;
  bool& have_points = seen->points;
  long line_no = 0;
  size_t pos = 0;
  for (;;) {
    if (pos >= text.size())
      ThrowError(name, line_no, "DATA", "truncated PCD header: no DATA line");
    size_t nl = text.find('\n', pos);
    const bool last = nl == std::string_view::npos;
    if (last) nl = text.size();
    const std::string_view line = Trim(text.substr(pos, nl - pos));
    ++line_no;
    pos = last ? text.size() : nl + 1;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> tok = SplitWhitespace(line);
    const std::string& key = tok[0];
    const size_t nargs = tok.size() - 1;
    auto need_fields = [&](const char* what) {
      if (!have_fields) ThrowError(name, line_no, what, "must come after FIELDS");
      if (nargs != h.fields.size())
        ThrowError(name, line_no, what,
                   "expected " + std::to_string(h.fields.size()) + " values (one per field), got " +
                       std::to_string(nargs));
    };
    if (key == "VERSION") {
      if (nargs != 1) ThrowError(name, line_no, key, "expected one value");
      h.version = tok[1];
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (have_fields) ThrowError(name, line_no, key, "FIELDS given twice");
      if (nargs == 0) ThrowError(name, line_no, key, "expected at least one field name");
      for (size_t i = 1; i < tok.size(); ++i) {
        PcdField f;
        f.name = tok[i];
        h.fields.push_back(f);
      }
      have_fields = true;
      h.fields_line = line_no;
    } else if (key == "SIZE") {
      need_fields("SIZE");
      for (size_t i = 0; i < nargs; ++i) {
        const long long s = ParseCount(tok[i + 1], name, line_no, "SIZE", 1, 8);
        if (s != 1 && s != 2 && s != 4 && s != 8)
          ThrowError(name, line_no, "SIZE", "field " + h.fields[i].name +
                                                ": expected 1, 2, 4 or 8 bytes, got " + tok[i + 1]);
        h.fields[i].size = static_cast<int>(s);
      }
      have_size = true;
      h.size_line = line_no;
    } else if (key == "TYPE") {
      need_fields("TYPE");
      for (size_t i = 0; i < nargs; ++i) {
        if (tok[i + 1].size() != 1 || std::string("FUI").find(tok[i + 1][0]) == std::string::npos)
          ThrowError(name, line_no, "TYPE", "field " + h.fields[i].name +
                                                ": expected F, U or I, got '" + Clip(tok[i + 1]) +
                                                "'");
        h.fields[i].type = tok[i + 1][0];
      }
      have_type = true;
      h.type_line = line_no;
    } else if (key == "COUNT") {
      need_fields("COUNT");
      for (size_t i = 0; i < nargs; ++i)
        h.fields[i].count = static_cast<int>(ParseCount(tok[i + 1], name, line_no, "COUNT", 1, kMaxCount));
      have_count = true;
      h.count_line = line_no;
    } else if (key == "WIDTH") {
      if (nargs != 1) ThrowError(name, line_no, key, "expected one value");
      h.width = static_cast<int>(ParseCount(tok[1], name, line_no, key, 0, (1LL << 31) - 1));
      have_width = true;
    } else if (key == "HEIGHT") {
      if (nargs != 1) ThrowError(name, line_no, key, "expected one value");
      h.height = static_cast<int>(ParseCount(tok[1], name, line_no, key, 0, (1LL << 31) - 1));
      have_height = true;
    } else if (key == "VIEWPOINT") {
      if (nargs != 7) ThrowError(name, line_no, key, "expected 7 values: tx ty tz qw qx qy qz");
      double v[7];
      for (int i = 0; i < 7; ++i)
        if (!ParseDouble(tok[i + 1], &v[i]) || !std::isfinite(v[i]))
          ThrowError(name, line_no, key, "expected a number, got '" + Clip(tok[i + 1]) + "'");
      h.viewpoint_origin = Eigen::Vector3d(v[0], v[1], v[2]);
      const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (!(q.norm() > 1e-9)) ThrowError(name, line_no, key, "zero quaternion");
      h.viewpoint_orientation = q.normalized();
    } else if (key == "POINTS") {
      if (nargs != 1) ThrowError(name, line_no, key, "expected one value");
      h.points = static_cast<uint64_t>(
          ParseCount(tok[1], name, line_no, key, 0, static_cast<long long>(kMaxPoints)));
      have_points = true;
    } else if (key == "DATA") {
      if (nargs != 1) ThrowError(name, line_no, key, "expected ascii, binary or binary_compressed");
      h.data = tok[1];
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        ThrowError(name, line_no, key,
                   "expected ascii, binary or binary_compressed, got '" + Clip(h.data) + "'");
      h.data_offset = pos;
      h.data_line = line_no;
      break;
    } else {
      ThrowError(name, line_no, "", "unknown PCD header line '" + Clip(line) + "'");
    }
  }
}

// After DATA: the lines that must have been given, the defaults of those that may be left
// out, POINTS against WIDTH x HEIGHT, and each field's offset in a point record.
void FinishPcdHeader(const PcdHeaderSeen& seen, const std::string& name, PcdHeader* out) {
  PcdHeader& h = *out;
  const bool have_fields = seen.fields, have_size = seen.size, have_type = seen.type;
  const bool have_width = seen.width, have_height = seen.height, have_points = seen.points;
  if (!have_fields) ThrowError(name, h.data_line, "FIELDS", "missing FIELDS line before DATA");
  if (!have_size) ThrowError(name, h.data_line, "SIZE", "missing SIZE line before DATA");
  if (!have_type) ThrowError(name, h.data_line, "TYPE", "missing TYPE line before DATA");
  // COUNT defaults to 1 per field (seen.count is not needed).
  if (!have_width && !have_points)
    ThrowError(name, h.data_line, "WIDTH", "missing WIDTH (and POINTS) before DATA");
  if (!have_width) h.width = static_cast<int>(std::min<uint64_t>(h.points, (1u << 31) - 1));
  if (!have_height) h.height = 1;
  const uint64_t wh = uint64_t(h.width) * uint64_t(h.height);
  if (!have_points) h.points = wh;
  if (h.points != wh)
    ThrowError(name, h.data_line, "POINTS",
               std::to_string(h.points) + " points, but WIDTH x HEIGHT = " + std::to_string(h.width) +
                   " x " + std::to_string(h.height) + " = " + std::to_string(wh));
  if (h.points > kMaxPoints) ThrowError(name, h.data_line, "POINTS", "too many points");
  for (PcdField& f : h.fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      ThrowError(name, h.size_line, "SIZE", "field " + f.name + ": a float must have SIZE 4 or 8");
    f.offset = h.point_size;
    h.point_size += static_cast<size_t>(f.size) * static_cast<size_t>(f.count);
  }
}

}  // namespace

PcdHeader ParsePcdHeader(const uint8_t* data, size_t size, const std::string& name) {
  PcdHeader h;
  PcdHeaderSeen seen;
  ParsePcdHeaderLines(std::string_view(reinterpret_cast<const char*>(data), size), name, &h,
                      &seen);
  FinishPcdHeader(seen, name, &h);
  return h;
}

namespace {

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
