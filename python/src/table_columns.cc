// read_auto on a P.sqlite table: the columns read_auto gives for P.json (columns.h), built
// straight from the table's rows in C++ (no Python object per value), numbers bit-equal to the
// JSON's (the table reader recomputes normal, kmin, kmax and the patch DoNG as `auto` does).
#include <pybind11/numpy.h>
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "columns.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/patch/status.h"
#include "trailpatch/table/auto_table.h"
#include "trailpatch/util/parallel.h"

namespace py = pybind11;

namespace trailpatch::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A vector whose resize leaves new elements uninitialised (the columns are written in full:
// zeroing 240 MB for a million patches was a sixth of the read) and whose large buffers ask for
// transparent huge pages (faulting in 4 KB pages one by one was another sixth).
template <typename T>
struct NoInit : std::allocator<T> {
  static constexpr size_t kHuge = size_t{1} << 21;
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return std::allocator<T>::allocate(n);
    const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, rounded);
    if (!p) throw std::bad_alloc();
    ::madvise(p, rounded, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHuge) std::allocator<T>::deallocate(p, n);
    else std::free(p);
  }
  template <typename U>
  struct rebind {
    using other = NoInit<U>;
  };
  NoInit() = default;
  template <typename U>
  NoInit(const NoInit<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept { ::new (static_cast<void*>(p)) U; }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) { ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...); }
};
template <typename T>
using Column = std::vector<T, NoInit<T>>;

// The columns in P.json's key order (sorted, arrays split), sized once and filled by row index
// (threads fill disjoint row ranges).
struct Columns {
  Column<double> center[3], coverage, d[2], don, dong, k[2], kmax, kmin, normal[3],
      patch_dong, pixel[2], r[3], residual;
  Column<int64_t> frame, iterations, points;
  Column<const char*> boundary, fit_status, status, surface;  // nullptr: missing.

  // Sized, not zeroed: every row is written (default-init allocator below).
  void Resize(size_t n) {
    for (auto* v : {&center[0], &center[1], &center[2], &coverage, &d[0], &d[1], &don, &dong, &k[0],
                    &k[1], &kmax, &kmin, &normal[0], &normal[1], &normal[2], &patch_dong, &pixel[0],
                    &pixel[1], &r[0], &r[1], &r[2], &residual})
      v->resize(n);
    for (auto* v : {&frame, &iterations, &points}) v->resize(n);
    for (auto* v : {&boundary, &fit_status, &status, &surface}) v->resize(n);
  }

  void Set(size_t row, const AutoPatch& a) {
    const PatchFit& f = a.fit;
    const bool has = FitHasPatch(f.status);
    const Patch& p = f.patch;
    const Eigen::Vector3d n = has ? p.Normal() : Eigen::Vector3d::Constant(kNaN);
    for (int i = 0; i < 3; ++i) {
      center[i][row] = has ? p.c[i] : kNaN;
      normal[i][row] = n[i];
      r[i][row] = has ? p.r[i] : kNaN;
    }
    for (int i = 0; i < 2; ++i) {
      d[i][row] = has ? p.d[i] : kNaN;
      k[i][row] = has ? p.k[i] : kNaN;
    }
    pixel[0][row] = a.pixel.x();
    pixel[1][row] = a.pixel.y();
    coverage[row] = has ? f.coverage : kNaN;
    don[row] = a.seed_don_deg;
    dong[row] = a.seed_dong_deg;
    kmax[row] = has ? p.kmax() : kNaN;
    kmin[row] = has ? p.kmin() : kNaN;
    patch_dong[row] = has ? a.patch_dong_deg : kNaN;
    residual[row] = has ? f.residual_rms_m : kNaN;
    frame[row] = static_cast<int64_t>(a.frame);
    iterations[row] = f.iterations;
    points[row] = a.neighbourhood_points;
    boundary[row] = has ? BoundaryTypeName(p.boundary) : nullptr;
    surface[row] = has ? SurfaceTypeName(p.surface) : nullptr;
    fit_status[row] = FitStatusName(f.status);
    status[row] = VerdictName(f.status);
  }
};

template <typename T>
py::array Adopt(Column<T>&& v) {
  auto* owned = new Column<T>(std::move(v));
  py::capsule free(owned, [](void* p) { delete static_cast<Column<T>*>(p); });
  return py::array_t<T>(py::ssize_t(owned->size()), owned->data(), free);
}

// An object array of str (one Python object per distinct name), None where missing.
py::array Strings(const Column<const char*>& v) {
  py::array a(py::dtype("O"), std::vector<py::ssize_t>{py::ssize_t(v.size())});
  PyObject** cells = reinterpret_cast<PyObject**>(a.mutable_data());
  std::vector<std::pair<const char*, py::str>> distinct;
  for (size_t i = 0; i < v.size(); ++i) {
    PyObject* o = Py_None;
    if (v[i]) {
      size_t j = 0;
      while (j < distinct.size() && distinct[j].first != v[i]) ++j;
      if (j == distinct.size()) distinct.emplace_back(v[i], py::str(v[i]));
      o = distinct[j].second.ptr();
    }
    Py_INCREF(o);
    Py_XDECREF(cells[i]);
    cells[i] = o;
  }
  return a;
}

}  // namespace

py::dict ReadAutoTableColumns(const std::string& path) {
  Columns c;
  {
    py::gil_scoped_release release;
    // The frames split into pieces of about equal patch counts, one connection and thread each:
    // a million patches are 2x faster on two cores (the row decoding and the page faults of the
    // fresh columns both divide).
    const auto counts = ReadAutoTablePatchCounts(path);
    size_t total = 0;
    for (const auto& [f, n] : counts) total += n;
    c.Resize(total);
    const int pieces = std::min<int>(ResolveThreads(0), 4);
    std::vector<AutoTableFrames> ranges;
    std::vector<size_t> offsets;
    size_t row = 0, next = 0;
    for (int k = 0; k < pieces && next < counts.size(); ++k) {
      const size_t goal = total * static_cast<size_t>(k + 1) / static_cast<size_t>(pieces);
      const size_t first = next;
      offsets.push_back(row);
      while (next < counts.size() && (row < goal || k == pieces - 1)) row += counts[next++].second;
      ranges.push_back({counts[first].first, next < counts.size() ? counts[next].first : SIZE_MAX});
    }
    ParallelFor(ranges.size(), pieces, [&](size_t k) {
      size_t at = offsets[k];
      ReadAutoTablePatches(path, [&](const FrameResult&, const AutoPatch& a) { c.Set(at++, a); },
                           /*warn=*/k == 0, ranges[k]);
    });
  }
  py::dict out;
  const char* xyz[] = {"_x", "_y", "_z"};
  out["boundary"] = Strings(c.boundary);
  for (int i = 0; i < 3; ++i) out[py::str(std::string("center") + xyz[i])] = Adopt(std::move(c.center[i]));
  out["coverage"] = Adopt(std::move(c.coverage));
  for (int i = 0; i < 2; ++i) out[py::str(std::string("d") + xyz[i])] = Adopt(std::move(c.d[i]));
  out["don_deg"] = Adopt(std::move(c.don));
  out["dong_deg"] = Adopt(std::move(c.dong));
  out["fit_status"] = Strings(c.fit_status);
  out["frame"] = Adopt(std::move(c.frame));
  out["iterations"] = Adopt(std::move(c.iterations));
  for (int i = 0; i < 2; ++i) out[py::str(std::string("k") + xyz[i])] = Adopt(std::move(c.k[i]));
  out["kmax"] = Adopt(std::move(c.kmax));
  out["kmin"] = Adopt(std::move(c.kmin));
  out["neighbourhood_points"] = Adopt(std::move(c.points));
  for (int i = 0; i < 3; ++i) out[py::str(std::string("normal") + xyz[i])] = Adopt(std::move(c.normal[i]));
  out["patch_dong_deg"] = Adopt(std::move(c.patch_dong));
  for (int i = 0; i < 2; ++i) out[py::str(std::string("pixel") + xyz[i])] = Adopt(std::move(c.pixel[i]));
  for (int i = 0; i < 3; ++i) out[py::str(std::string("r") + xyz[i])] = Adopt(std::move(c.r[i]));
  out["residual_rms_m"] = Adopt(std::move(c.residual));
  out["status"] = Strings(c.status);
  out["surface"] = Strings(c.surface);
  return out;
}

}  // namespace trailpatch::python
