#include "trailpatch/codec/point_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "trailpatch/codec/pcd_codec.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/csv.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Extension(const std::string& name) {
  const size_t slash = name.find_last_of('/');
  const size_t dot = name.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lower(name.substr(dot + 1));
}

// --- PCD ---------------------------------------------------------------------------------------

PointFile DecodePcdPoints(const std::string& bytes, const std::string& name) {
  const PcdCloud cloud =
      DecodePcd(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), name);
  PointFile out;
  out.format = "pcd";
  out.points.reserve(cloud.points.size());
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.allFinite()) {
      out.points.push_back(p.cast<double>());
    } else {
      ++out.skipped_invalid;
    }
  }
  return out;
}

// --- CSV ---------------------------------------------------------------------------------------

// One coordinate of a CSV row. False for a number that is not finite ("nan", "inf"): its row is
// skipped and counted, as PCD's NaN points are. Anything else is CsvTable::Number's error.
bool CsvCoordinate(const CsvTable& t, const CsvRow& row, int column, double* v) {
  if (ParseDouble(row.cells[column], v) && !std::isfinite(*v)) return false;
  *v = t.Number(row, column);
  return true;
}

PointFile DecodeCsvPoints(const std::string& bytes, const std::string& name) {
  const CsvTable t = CsvTable::Parse(bytes, name);
  const int cx = t.RequireColumn("x"), cy = t.RequireColumn("y"), cz = t.RequireColumn("z");
  PointFile out;
  out.format = "csv";
  out.points.reserve(t.rows().size());
  for (const CsvRow& row : t.rows()) {
    Eigen::Vector3d p;
    // Every cell is checked, so a bad one is an error even in a row with a nan.
    const bool fx = CsvCoordinate(t, row, cx, &p.x());
    const bool fy = CsvCoordinate(t, row, cy, &p.y());
    const bool fz = CsvCoordinate(t, row, cz, &p.z());
    if (fx && fy && fz) {
      out.points.push_back(p);
    } else {
      ++out.skipped_invalid;
    }
  }
  return out;
}

// --- PLY ---------------------------------------------------------------------------------------

enum class PlyFormat { kAscii, kLittle, kBig };

struct PlyProperty {
  std::string name;
  int size = 4;        // [bytes] of the scalar (of the items, for a list).
  char kind = 'f';     // 'f' float, 'i' signed, 'u' unsigned.
  bool list = false;
  int count_size = 1;  // [bytes] of a list's count.
  char count_kind = 'u';
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  long line = 0;  // Header line declaring it.
  std::vector<PlyProperty> properties;
};

bool PlyType(const std::string& t, int* size, char* kind) {
  static const struct {
    const char* name;
    int size;
    char kind;
  } kTypes[] = {{"char", 1, 'i'},    {"int8", 1, 'i'},    {"uchar", 1, 'u'},  {"uint8", 1, 'u'},
                {"short", 2, 'i'},   {"int16", 2, 'i'},   {"ushort", 2, 'u'}, {"uint16", 2, 'u'},
                {"int", 4, 'i'},     {"int32", 4, 'i'},   {"uint", 4, 'u'},   {"uint32", 4, 'u'},
                {"float", 4, 'f'},   {"float32", 4, 'f'}, {"double", 8, 'f'}, {"float64", 8, 'f'}};
  for (const auto& k : kTypes) {
    if (t == k.name) {
      *size = k.size;
      *kind = k.kind;
      return true;
    }
  }
  return false;
}

// One binary scalar at p (bounds checked by the caller) as a double.
double ReadScalar(const uint8_t* p, int size, char kind, bool big_endian) {
  uint8_t b[8];
  for (int i = 0; i < size; ++i) b[i] = p[big_endian ? size - 1 - i : i];
  uint64_t u = 0;
  for (int i = 0; i < size; ++i) u |= static_cast<uint64_t>(b[i]) << (8 * i);
  if (kind == 'f') {
    if (size == 4) {
      const uint32_t u32 = static_cast<uint32_t>(u);
      float f;
      std::memcpy(&f, &u32, 4);
      return f;
    }
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  if (kind == 'u') return static_cast<double>(u);
  const int shift = 64 - 8 * size;  // Sign-extend.
  return static_cast<double>(static_cast<int64_t>(u << shift) >> shift);
}

// The header's lines, then the body, read line by line (ascii) or from `pos` (binary).
struct PlyReader {
  const std::string& bytes;
  size_t pos = 0;
  long line_no = 0;
  bool NextLine(std::string* line) {
    if (pos >= bytes.size()) return false;
    size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos) nl = bytes.size();
    *line = bytes.substr(pos, nl - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = std::min(bytes.size(), nl + 1);
    ++line_no;
    return true;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  int vertex = -1;              // Index of the vertex element.
  int xyz[3] = {-1, -1, -1};    // Index of its x, y, z properties.
};

const char* const kPlyAxes[3] = {"x", "y", "z"};

// Header: text lines up to "end_header", and the vertex element's x, y, z.
PlyHeader ParsePlyHeader(PlyReader* r, const std::string& name) {
  auto next_line = [r](std::string* l) { return r->NextLine(l); };
  const long& line_no = r->line_no;
  PlyHeader h;
  PlyFormat& format = h.format;
  std::vector<PlyElement>& elements = h.elements;
  std::string line;
  if (!next_line(&line) || line != "ply") ThrowError(name, 1, "", "expected 'ply' as the first line");
  bool have_format = false, have_end = false;
  while (next_line(&line)) {
    const std::vector<std::string> w = SplitWhitespace(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      have_end = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0")
        ThrowError(name, line_no, "format", "expected 'format ascii|binary_little_endian|"
                                            "binary_big_endian 1.0'");
      if (w[1] == "ascii") format = PlyFormat::kAscii;
      else if (w[1] == "binary_little_endian") format = PlyFormat::kLittle;
      else if (w[1] == "binary_big_endian") format = PlyFormat::kBig;
      else
        ThrowError(name, line_no, "format",
                   "expected ascii, binary_little_endian or binary_big_endian, got '" + w[1] + "'");
      have_format = true;
    } else if (w[0] == "element") {
      long long count = -1;
      if (w.size() != 3 || !ParseInt(w[2], &count) || count < 0)
        ThrowError(name, line_no, "element", "expected 'element NAME COUNT' with COUNT >= 0");
      elements.push_back({w[1], static_cast<uint64_t>(count), line_no, {}});
    } else if (w[0] == "property") {
      if (elements.empty())
        ThrowError(name, line_no, "property", "expected an 'element' line before it");
      PlyProperty p;
      bool good = false;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        p.name = w[4];
        good = PlyType(w[2], &p.count_size, &p.count_kind) && p.count_kind != 'f' &&
               PlyType(w[3], &p.size, &p.kind);
      } else if (w.size() == 3) {
        p.name = w[2];
        good = PlyType(w[1], &p.size, &p.kind);
      }
      if (!good)
        ThrowError(name, line_no, "property",
                   "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME' with "
                   "PLY scalar types, got '" + line + "'");
      elements.back().properties.push_back(p);
    } else {
      ThrowError(name, line_no, w[0], "unknown header keyword (expected format, element, property, "
                                      "comment, obj_info or end_header)");
    }
  }
  if (!have_format) ThrowError(name, line_no, "format", "missing 'format' line in the header");
  if (!have_end) ThrowError(name, line_no, "end_header", "header ends without 'end_header'");
  int& vertex = h.vertex;
  for (size_t e = 0; e < elements.size(); ++e)
    if (elements[e].name == "vertex") vertex = static_cast<int>(e);
  if (vertex < 0) ThrowError(name, line_no, "vertex", "missing 'element vertex N' in the header");
  int* xyz = h.xyz;
  const char* const* axes = kPlyAxes;
  for (size_t i = 0; i < elements[vertex].properties.size(); ++i) {
    const PlyProperty& p = elements[vertex].properties[i];
    for (int a = 0; a < 3; ++a) {
      if (p.name != axes[a]) continue;
      if (p.list)
        ThrowError(name, elements[vertex].line, std::string("vertex.") + axes[a],
                   "expected a scalar property, got a list");
      xyz[a] = static_cast<int>(i);
    }
  }
  for (int a = 0; a < 3; ++a)
    if (xyz[a] < 0)
      ThrowError(name, elements[vertex].line, std::string("vertex.") + axes[a],
                 "missing property (expected x, y and z on the vertex element)");

  return h;
}

// Ascii body: one line per element instance, up to the vertex element.
void DecodePlyAscii(PlyReader* r, const PlyHeader& h, const std::string& name, PointFile* points) {
  auto next_line = [r](std::string* l) { return r->NextLine(l); };
  const long& line_no = r->line_no;
  const int vertex = h.vertex;
  const int* xyz = h.xyz;
  const char* const* axes = kPlyAxes;
  const std::vector<PlyElement>& elements = h.elements;
  PointFile& out = *points;
  std::string line;
  double v[3];
  for (size_t e = 0; e <= static_cast<size_t>(vertex); ++e) {
    const PlyElement& el = elements[e];
    for (uint64_t i = 0; i < el.count; ++i) {
      const std::string what = el.name + " " + std::to_string(i);
      if (!next_line(&line))
        ThrowError(name, line_no + 1, what, "unexpected end of file: expected " +
                                                std::to_string(el.count) + " " + el.name + " lines");
      const std::vector<std::string> w = SplitWhitespace(line);
      size_t t = 0;
      for (size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& p = el.properties[k];
        long long items = 1;
        if (p.list) {
          if (t >= w.size() || !ParseInt(w[t], &items) || items < 0)
            ThrowError(name, line_no, el.name + "." + p.name, "expected a list count");
          ++t;
        }
        for (long long j = 0; j < items; ++j, ++t) {
          if (t >= w.size())
            ThrowError(name, line_no, el.name + "." + p.name,
                       "expected " + std::to_string(el.properties.size()) +
                           " properties on the line, the line ends early");
          if (e != static_cast<size_t>(vertex)) continue;
          for (int a = 0; a < 3; ++a) {
            if (static_cast<int>(k) != xyz[a]) continue;
            if (!ParseDouble(w[t], &v[a]) || !std::isfinite(v[a]))
              ThrowError(name, line_no, std::string("vertex.") + axes[a],
                         "expected a finite number, got '" + w[t] + "'");
          }
        }
      }
      if (e == static_cast<size_t>(vertex)) out.points.push_back({v[0], v[1], v[2]});
    }
  }
}

// Binary body: records of scalars (and lists: a count, then items), up to the vertex element.
void DecodePlyBinary(PlyReader* r, const PlyHeader& h, const std::string& name,
                     PointFile* points) {
  const std::string& bytes = r->bytes;
  size_t& pos = r->pos;
  const PlyFormat format = h.format;
  const int vertex = h.vertex;
  const int* xyz = h.xyz;
  const char* const* axes = kPlyAxes;
  const std::vector<PlyElement>& elements = h.elements;
  PointFile& out = *points;
  double v[3];
  const bool big = format == PlyFormat::kBig;
  const uint8_t* data = reinterpret_cast<const uint8_t*>(bytes.data());
  for (size_t e = 0; e <= static_cast<size_t>(vertex); ++e) {
    const PlyElement& el = elements[e];
    for (uint64_t i = 0; i < el.count; ++i) {
      for (size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& p = el.properties[k];
        auto need = [&](uint64_t count) {
          if (count > bytes.size() - pos)
            ThrowError(name, 0, el.name + " " + std::to_string(i) + "." + p.name,
                       "unexpected end of file: expected " + std::to_string(el.count) + " " +
                           el.name + " records");
        };
        uint64_t items = 1;
        if (p.list) {
          need(p.count_size);
          const double c = ReadScalar(data + pos, p.count_size, p.count_kind, big);
          pos += p.count_size;
          if (!(c >= 0.0))
            ThrowError(name, 0, el.name + " " + std::to_string(i) + "." + p.name,
                       "expected a list count >= 0");
          items = static_cast<uint64_t>(c);
        }
        need(items * static_cast<uint64_t>(p.size));
        if (e == static_cast<size_t>(vertex)) {
          for (int a = 0; a < 3; ++a) {
            if (static_cast<int>(k) != xyz[a]) continue;
            v[a] = ReadScalar(data + pos, p.size, p.kind, big);
            if (!std::isfinite(v[a]))
              ThrowError(name, 0, "vertex " + std::to_string(i) + "." + axes[a],
                         "expected a finite number");
          }
        }
        pos += items * p.size;
      }
      if (e == static_cast<size_t>(vertex)) out.points.push_back({v[0], v[1], v[2]});
    }
  }
}

PointFile DecodePlyPoints(const std::string& bytes, const std::string& name) {
  PlyReader r{bytes};
  const PlyHeader h = ParsePlyHeader(&r, name);
  PointFile out;
  out.format = "ply";
  const PlyElement& vertex = h.elements[h.vertex];
  const uint64_t n = vertex.count;
  // Each vertex needs at least one byte (binary) or two characters (ascii): refuse a count the
  // file cannot hold before reserving memory for it.
  if (n > bytes.size() - r.pos)
    ThrowError(name, vertex.line, "vertex",
               "element count " + std::to_string(n) + " exceeds what the file holds");
  out.points.reserve(static_cast<size_t>(n));
  if (h.format == PlyFormat::kAscii) {
    DecodePlyAscii(&r, h, name, &out);
  } else {
    DecodePlyBinary(&r, h, name, &out);
  }
  return out;
}

}  // namespace

PointFile DecodePointFile(const std::string& bytes, const std::string& name) {
  const std::string ext = Extension(name);
  if (ext == "pcd") return DecodePcdPoints(bytes, name);
  if (ext == "ply") return DecodePlyPoints(bytes, name);
  if (ext == "csv") return DecodeCsvPoints(bytes, name);
  ThrowError(name, "unknown point file extension '" + ext + "': expected .pcd, .ply or .csv");
}

PointFile ReadPointFile(const std::string& path) {
  return DecodePointFile(ReadFileToString(path), path);
}

}  // namespace trailpatch
