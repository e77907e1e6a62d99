#include "columns.h"

#include <pybind11/numpy.h>
#include <simdjson.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace py = pybind11;
namespace dom = simdjson::dom;

namespace trailpatch::python {
namespace {

// One field of the row objects, or (kObject / kArray) the fields under it.
struct Slot {
  enum Kind { kUnset, kNumber, kString, kBool, kObject, kArray };
  std::string name;
  Kind kind = kUnset;
  size_t rows = 0;  // Values stored (missing ones included) in the leaf vectors.
  bool missing = false;
  bool all_int = true;
  std::vector<double> numbers;
  std::vector<int64_t> integers;  // Exact, while all_int.
  std::vector<int32_t> string_ids;  // -1: missing.
  std::vector<std::string> distinct;
  std::unordered_map<std::string, int32_t> ids;
  std::vector<int8_t> bools;  // -1: missing.
  std::vector<std::string> keys;  // Children's keys (kObject) in first-seen order.
  std::vector<std::unique_ptr<Slot>> children;
  size_t hint = 0;  // Rows list their keys in the same order: where the next key likely is.

  Slot* Child(std::string_view key, const std::string& child_name) {
    for (size_t k = 0; k < keys.size(); ++k) {
      const size_t i = (hint + k) % keys.size();
      if (keys[i] == key) {
        hint = i + 1;
        return children[i].get();
      }
    }
    keys.emplace_back(key);
    children.push_back(std::make_unique<Slot>());
    children.back()->name = child_name;
    hint = keys.size();
    return children.back().get();
  }
  Slot* Element(size_t i, size_t n) {
    while (children.size() <= i) {
      static const char* kXyz[3] = {"x", "y", "z"};
      const size_t k = children.size();
      children.push_back(std::make_unique<Slot>());
      children.back()->name = name + "_" + (n <= 3 ? kXyz[k] : std::to_string(k).c_str());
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
      integers.insert(integers.end(), n, 0);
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
  explicit TableBuilder(std::string source) : source_(std::move(source)) { root_.kind = Slot::kObject; }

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
    s->PadTo(rows_);
  }

  void Visit(Slot* s, dom::element e) {
    switch (e.type()) {
      case dom::element_type::OBJECT: {
        SetKind(s, Slot::kObject);
        for (dom::key_value_pair kv : dom::object(e)) {
          const std::string child_name =
              s->name.empty() ? std::string(kv.key) : s->name + "_" + std::string(kv.key);
          Visit(s->Child(kv.key, child_name), kv.value);
        }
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
          s->integers.push_back(0);
        } else {
          const int64_t v = e.type() == dom::element_type::INT64 ? int64_t(e)
                                                                  : static_cast<int64_t>(uint64_t(e));
          s->numbers.push_back(static_cast<double>(v));
          s->integers.push_back(v);
        }
        ++s->rows;
        return;
      }
      case dom::element_type::STRING: {
        SetKind(s, Slot::kString);
        s->PadTo(rows_);
        const std::string_view v(e);
        auto it = s->ids.find(std::string(v));
        if (it == s->ids.end()) {
          it = s->ids.emplace(std::string(v), static_cast<int32_t>(s->distinct.size())).first;
          s->distinct.emplace_back(v);
        }
        s->string_ids.push_back(it->second);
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
      (*out)[name] = s.all_int && !s.missing ? Adopt(std::move(s.integers)) : Adopt(std::move(s.numbers));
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

}  // namespace

py::dict ReadPatchTable(const std::string& path) {
  std::unique_ptr<TableBuilder> table;
  {
    py::gil_scoped_release release;
    dom::parser parser;
    dom::element doc;
    if (const auto e = parser.load(path).get(doc)) InvalidJson(path, e);
    std::string_view tool;
    if (doc.type() != dom::element_type::OBJECT || doc["tool"].get(tool))
      ThrowError(path, 0, "tool", "expected the output of `trailpatch auto` or `trailpatch human`");
    table = std::make_unique<TableBuilder>(path);
    if (tool == "trailpatch auto") {
      dom::array frames;
      if (doc["frames"].get(frames)) ThrowError(path, 0, "frames", "expected an array");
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
  TableBuilder table(source);
  dom::element patches;
  if (doc["patches"].get(patches)) ThrowError(source, 0, "patches", "missing required field");
  AddPatches(patches, source, "patches", &table);
  return table.ToPython();
}

}  // namespace trailpatch::python
