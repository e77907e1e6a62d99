#include "columns.h"

#include <pybind11/numpy.h>
#include <simdjson.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string_view>
#include <map>
#include <vector>

#include "trailpatch/table/auto_table.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace py = pybind11;
namespace dom = simdjson::dom;

namespace trailpatch::python {
namespace {

constexpr int64_t kExactInt = int64_t{1} << 53;  // Integers a double holds exactly.

// One field of the row objects, or (kObject / kArray) the fields under it.
struct Slot {
  enum Kind { kUnset, kNumber, kString, kBool, kObject, kArray };
  std::string name;
  Kind kind = kUnset;
  size_t rows = 0;  // Values stored (missing ones included) in the leaf vectors.
  bool missing = false;
  bool all_int = true;
  std::vector<double> numbers;  // Integers too: exact below 2^53 (all_int is false above).
  std::vector<int32_t> string_ids;  // -1: missing.
  std::vector<std::string> distinct;
  std::map<std::string, int32_t, std::less<>> ids;
  int32_t last_id = -1;
  std::vector<int8_t> bools;  // -1: missing.
  std::vector<std::string> keys;  // Children's keys (kObject) in first-seen order.
  std::vector<std::unique_ptr<Slot>> children;
  size_t hint = 0;  // Rows list their keys in the same order: where the next key likely is.
  size_t expected_rows = 0;  // Leaf vectors reserve this much (no regrowth, fewer page faults).

  Slot* Child(std::string_view key) {
    for (size_t k = 0; k < keys.size(); ++k) {
      const size_t i = (hint + k) % keys.size();
      if (keys[i] == key) {
        hint = i + 1;
        return children[i].get();
      }
    }
    keys.emplace_back(key);
    children.push_back(std::make_unique<Slot>());
    children.back()->name = name.empty() ? std::string(key) : name + "_" + std::string(key);
    children.back()->expected_rows = expected_rows;
    hint = keys.size();
    return children.back().get();
  }
  // The id of a string value: few distinct ones (statuses, surface types), so the last one hit
  // and a scan come first; a map for columns with many.
  int32_t StringId(std::string_view v) {
    if (last_id >= 0 && distinct[last_id] == v) return last_id;
    if (distinct.size() < 16) {
      for (size_t i = 0; i < distinct.size(); ++i)
        if (distinct[i] == v) return last_id = static_cast<int32_t>(i);
    } else if (const auto it = ids.find(v); it != ids.end()) {
      return last_id = it->second;
    }
    last_id = static_cast<int32_t>(distinct.size());
    distinct.emplace_back(v);
    ids.emplace(std::string(v), last_id);
    return last_id;
  }
  Slot* Element(size_t i, size_t n) {
    while (children.size() <= i) {
      static const char* kXyz[3] = {"x", "y", "z"};
      const size_t k = children.size();
      children.push_back(std::make_unique<Slot>());
      children.back()->name = name + "_" + (n <= 3 ? kXyz[k] : std::to_string(k).c_str());
      children.back()->expected_rows = expected_rows;
    }
    return children[i].get();
  }
  // Missing values up to `row` (exclusive).
  void PadTo(size_t row) {
    if (rows >= row) return;
    missing = true;
    const size_t n = row - rows;
    if (kind == kNumber) {
      numbers.insert(numbers.end(), n, std::numeric_limits<double>::quiet_NaN());
    } else if (kind == kString) {
      string_ids.insert(string_ids.end(), n, -1);
    } else if (kind == kBool) {
      bools.insert(bools.end(), n, -1);
    }
    rows = row;
  }
};

class TableBuilder {
 public:
  TableBuilder(std::string source, size_t expected_rows) : source_(std::move(source)) {
    root_.kind = Slot::kObject;
    root_.expected_rows = expected_rows;
  }

  void AddRow(dom::element row) {
    if (row.type() != dom::element_type::OBJECT)
      ThrowError(source_, 0, "patches[" + std::to_string(rows_) + "]", "expected an object");
    Visit(&root_, row);
    ++rows_;
  }
  size_t rows() const { return rows_; }

  py::dict ToPython() {
    py::dict out;
    Emit(root_, &out);
    return out;
  }

 private:
  void SetKind(Slot* s, Slot::Kind kind) {
    if (s->kind == kind) return;
    if (s->kind != Slot::kUnset)
      ThrowError(source_, 0, s->name.empty() ? "patches" : s->name,
                 "mixed value types across patches; a table column needs one");
    s->kind = kind;
    if (kind == Slot::kNumber) s->numbers.reserve(s->expected_rows);
    if (kind == Slot::kString) s->string_ids.reserve(s->expected_rows);
    if (kind == Slot::kBool) s->bools.reserve(s->expected_rows);
    s->PadTo(rows_);
  }

  void Visit(Slot* s, dom::element e) {
    switch (e.type()) {
      case dom::element_type::OBJECT: {
        SetKind(s, Slot::kObject);
        for (dom::key_value_pair kv : dom::object(e)) Visit(s->Child(kv.key), kv.value);
        return;
      }
      case dom::element_type::ARRAY: {
        SetKind(s, Slot::kArray);
        const dom::array a(e);
        const size_t n = a.size();
        size_t i = 0;
        for (dom::element v : a) Visit(s->Element(i++, n), v);
        return;
      }
      case dom::element_type::INT64:
      case dom::element_type::UINT64:
      case dom::element_type::DOUBLE: {
        SetKind(s, Slot::kNumber);
        s->PadTo(rows_);
        if (e.type() == dom::element_type::DOUBLE) {
          s->all_int = false;
          s->numbers.push_back(double(e));
        } else {
          const int64_t v = e.type() == dom::element_type::INT64 ? int64_t(e)
                                                                  : static_cast<int64_t>(uint64_t(e));
          s->numbers.push_back(static_cast<double>(v));
          if (v > kExactInt || v < -kExactInt) s->all_int = false;
        }
        ++s->rows;
        return;
      }
      case dom::element_type::STRING: {
        SetKind(s, Slot::kString);
        s->PadTo(rows_);
        s->string_ids.push_back(s->StringId(std::string_view(e)));
        ++s->rows;
        return;
      }
      case dom::element_type::BOOL: {
        SetKind(s, Slot::kBool);
        s->PadTo(rows_);
        s->bools.push_back(bool(e) ? 1 : 0);
        ++s->rows;
        return;
      }
      case dom::element_type::NULL_VALUE: return;  // Missing.
    }
  }

  // The vector's buffer handed to NumPy without a copy.
  template <typename T>
  static py::array Adopt(std::vector<T>&& v) {
    auto* owned = new std::vector<T>(std::move(v));
    py::capsule free(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(py::ssize_t(owned->size()), owned->data(), free);
  }

  void Emit(Slot& s, py::dict* out) {
    if (s.kind == Slot::kObject || s.kind == Slot::kArray) {
      for (auto& c : s.children) Emit(*c, out);
      return;
    }
    s.PadTo(rows_);
    const py::str name(s.name);
    if (s.kind == Slot::kNumber) {
      if (s.all_int && !s.missing) {
        py::array_t<int64_t> a{py::ssize_t(rows_)};
        int64_t* o = a.mutable_data();
        for (size_t i = 0; i < rows_; ++i) o[i] = static_cast<int64_t>(s.numbers[i]);
        (*out)[name] = a;
      } else {
        (*out)[name] = Adopt(std::move(s.numbers));
      }
    } else if (s.kind == Slot::kString) {
      std::vector<py::str> values(s.distinct.begin(), s.distinct.end());
      py::array a(py::dtype("O"), std::vector<py::ssize_t>{py::ssize_t(rows_)});  // NULL cells.
      PyObject** cells = reinterpret_cast<PyObject**>(a.mutable_data());
      for (size_t i = 0; i < rows_; ++i) {
        PyObject* v = s.string_ids[i] < 0 ? Py_None : values[s.string_ids[i]].ptr();
        Py_INCREF(v);
        Py_XDECREF(cells[i]);
        cells[i] = v;
      }
      (*out)[name] = a;
    } else if (s.kind == Slot::kBool) {
      if (!s.missing) {
        py::array_t<bool> a{py::ssize_t(rows_)};
        for (size_t i = 0; i < rows_; ++i) a.mutable_at(i) = s.bools[i] != 0;
        (*out)[name] = a;
      } else {
        py::list l(rows_);
        for (size_t i = 0; i < rows_; ++i)
          l[i] = s.bools[i] < 0 ? py::object(py::none()) : py::object(py::bool_(s.bools[i] != 0));
        (*out)[name] = py::array(l);
      }
    }
  }

  std::string source_;
  Slot root_;
  size_t rows_ = 0;
};

[[noreturn]] void InvalidJson(const std::string& path, simdjson::error_code e) {
  // The CLI's message (a missing file; a syntax error with its line) when its reader agrees.
  ReadJsonFile(path);
  ThrowError(path, 0, "", std::string("cannot parse: ") + simdjson::error_message(e));
}

void AddPatches(dom::element patches, const std::string& source, const std::string& field,
                TableBuilder* table) {
  if (patches.type() != dom::element_type::ARRAY) ThrowError(source, 0, field, "expected an array");
  for (dom::element p : dom::array(patches)) table->AddRow(p);
}

// The parser's tape, kept per thread for the next call: on a VM, faulting in fresh pages for a
// 36 MB output costs several times the parse itself (measured: a first parse 0.8 s, the next
// ones 0.07 s), so a loop over outputs reuses it. It holds about 2x the largest file parsed on
// the thread.
thread_local dom::parser tls_parser;

// The file's bytes, mapped from the page cache rather than copied into fresh memory, with
// simdjson's padding: readable bytes past the end (the rest of the last page when there is
// room, else a padded copy).
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) return;
    struct stat st;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
      size_ = static_cast<size_t>(st.st_size);
      const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
      const size_t tail = size_ % page;
      if (size_ > 0 && tail != 0 && page - tail >= simdjson::SIMDJSON_PADDING) {
        void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (m != MAP_FAILED) {
          map_ = static_cast<const char*>(m);
          ::madvise(m, size_, MADV_SEQUENTIAL | MADV_WILLNEED);
        }
      }
      if (!map_) {
        copy_.resize(size_ + simdjson::SIMDJSON_PADDING);
        ok_ = ::pread(fd, copy_.data(), size_, 0) == static_cast<ssize_t>(size_);
      } else {
        ok_ = true;
      }
    }
    ::close(fd);
  }
  ~FileBytes() {
    if (map_) ::munmap(const_cast<char*>(map_), size_);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  bool ok() const { return ok_; }
  const char* data() const { return map_ ? map_ : copy_.data(); }
  size_t size() const { return size_; }

 private:
  bool ok_ = false;
  size_t size_ = 0;
  const char* map_ = nullptr;
  std::vector<char> copy_;
};

size_t CountPatches(dom::array frames) {
  size_t n = 0;
  dom::array patches;
  for (dom::element f : frames)
    if (!f["patches"].get(patches)) n += patches.size();
  return n;
}

}  // namespace

py::dict ReadPatchTable(const std::string& path) {
  if (IsTableFile(path)) return ReadAutoTableColumns(path);
  std::unique_ptr<TableBuilder> table;
  {
    py::gil_scoped_release release;
    const FileBytes bytes(path);
    if (!bytes.ok()) InvalidJson(path, simdjson::IO_ERROR);
    dom::element doc;
    if (const auto e = tls_parser.parse(bytes.data(), bytes.size(), false).get(doc))
      InvalidJson(path, e);
    std::string_view tool;
    if (doc.type() != dom::element_type::OBJECT || doc["tool"].get(tool))
      ThrowError(path, 0, "tool", "expected the output of `trailpatch auto` or `trailpatch human`");
    if (tool == "trailpatch auto") {
      dom::array frames;
      if (doc["frames"].get(frames)) ThrowError(path, 0, "frames", "expected an array");
      table = std::make_unique<TableBuilder>(path, CountPatches(frames));
      size_t i = 0;
      for (dom::element f : frames) {
        dom::element patches;
        if (!f["patches"].get(patches))
          AddPatches(patches, path, "frames[" + std::to_string(i) + "].patches", table.get());
        ++i;
      }
    } else if (tool == "trailpatch human") {
      dom::element patches;
      if (doc["patches"].get(patches)) ThrowError(path, 0, "patches", "missing required field");
      table = std::make_unique<TableBuilder>(
          path, patches.type() == dom::element_type::ARRAY ? dom::array(patches).size() : 0);
      AddPatches(patches, path, "patches", table.get());
    } else {
      ThrowError(path, 0, "tool",
                 "expected trailpatch auto or trailpatch human, got '" + std::string(tool) + "'");
    }
  }
  return table->ToPython();
}

py::dict PatchTableFromJsonText(const std::string& text, const std::string& source) {
  dom::parser parser;
  dom::element doc;
  if (const auto e = parser.parse(simdjson::padded_string(text)).get(doc))
    ThrowError(source, 0, "", std::string("invalid JSON: ") + simdjson::error_message(e));
  TableBuilder table(source, 0);
  dom::element patches;
  if (doc["patches"].get(patches)) ThrowError(source, 0, "patches", "missing required field");
  AddPatches(patches, source, "patches", &table);
  return table.ToPython();
}

}  // namespace trailpatch::python
