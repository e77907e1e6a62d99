// Our PCD reader's header parser (pcd_codec.h, ParsePcdHeader): the lines up to DATA, each
// keyword checked where it is read, then the defaults, POINTS against WIDTH x HEIGHT and the
// field offsets. The DATA bodies are decoded in pcd_codec.cc.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "trailpatch/codec/pcd_codec.h"
#include "trailpatch/codec/pcd_internal.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

int PcdHeader::FieldIndex(const std::string& n) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

using pcd_internal::Clip;

constexpr uint64_t kMaxPoints = uint64_t(1) << 31;  // Larger files are not point clouds we read.
constexpr int kMaxCount = 1 << 20;                  // Elements per field (PCL histograms ~300).

long long ParseCount(const std::string& tok, const std::string& name, long line,
                     const std::string& field, long long lo, long long hi) {
  long long v = 0;
  if (!ParseInt(tok, &v) || v < lo || v > hi)
    ThrowError(name, line, field,
               "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                   ", got '" + Clip(tok) + "'");
  return v;
}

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

}  // namespace trailpatch
