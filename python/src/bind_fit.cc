// The patch fit (paper Sec. II, Steps 1-12) and its validation (Steps 13-15) on N x 3 points.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <vector>

#include "bindings.h"
#include "py_json.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/io/patch_json.h"
#include "trailpatch/patch/fit_option_tables.h"
#include "trailpatch/util/option_json.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/util/error.h"

namespace py = pybind11;

namespace trailpatch::python {
namespace {

using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

CenterMode CenterFromName(const std::string& where, const std::string& name) {
  CenterMode mode;
  if (!ParseCenterMode(name, &mode))
    ThrowError(where, 0, "center", "expected auto, free, centroid_line or ray, got '" + name + "'");
  return mode;
}

FitOptions FitOptionsFromDict(const py::dict& fields) {
  FitOptions o;
  const Json j = ToJson(fields, "");
  UpdateOptionsFromJson(JsonReader(j, "FitOptions"), FitOptionsTable(), &o);
  return o;
}

void CheckOrThrow(const FitOptions& o, const std::string& where) {
  ThrowIfInvalid(o, "options", where);
}

void BindKinectNoiseModel(py::module_& m) {
  py::class_<KinectNoiseModel>(m, "KinectNoiseModel",
                               "Kinect point covariances (weighted fit, covariance): axial "
                               "sigma = axial_base_m + axial_quadratic_per_m (z - axial_offset_m)^2, "
                               "lateral sigma = lateral_px z / focal_px.")
      .def(py::init<>())
      .def_readwrite("axial_base_m", &KinectNoiseModel::axial_base_m,
                     "[m] Axial sigma at axial_offset_m.")
      .def_readwrite("axial_quadratic_per_m", &KinectNoiseModel::axial_quadratic_per_m,
                     "[1/m] Axial sigma growth with (z - axial_offset_m)^2.")
      .def_readwrite("axial_offset_m", &KinectNoiseModel::axial_offset_m,
                     "[m] Depth of the smallest axial sigma.")
      .def_readwrite("lateral_px", &KinectNoiseModel::lateral_px,
                     "[px] Lateral sigma.")
      .def_readwrite("focal_px", &KinectNoiseModel::focal_px,
                     "[px] Focal length turning lateral_px into metres.");
}

// One chained class definition with a documented attribute per FitOptions field (23 of them):
// long, but a flat list.
void BindFitOptions(py::module_& m) {
  py::class_<FitOptions>(m, "FitOptions", R"doc(
Every option of the patch fit (patch/fit.h documents each field, its unit and default).
FitOptions(**fields) takes the keys of a pipeline config's "fit" object (to_dict() gives them)
and validates them as the config reader does; FitOptions.accurate() is the accurate profile's
fit; every field is also an attribute. check() raises trailpatch.Error for invalid values.)doc")
      .def(py::init([](py::kwargs fields) { return FitOptionsFromDict(fields); }))
      .def_static("accurate", &AccurateFitOptions,
                  "The accurate profile's fit: vertex on the ray, quartic jet, 3 cm kernel.")
      .def_static(
          "from_json",
          [](const std::string& path) {
            const Json j = ReadJsonFile(path);
            const JsonReader r(j, path);
            FitOptions o;
            UpdateOptionsFromJson(r, FitOptionsTable(), &o);
            std::string why;
            if (!o.Check(&why)) r.Fail(why);
            return o;
          },
          py::arg("path"), "Reads a JSON object with the keys of a pipeline config's \"fit\".")
      .def("to_dict", [](const FitOptions& o) { return ToPython(OptionsToJson(o, FitOptionsTable())); },
           "The fields a config's \"fit\" object holds, as a dict.")
      .def(
          "check", [](const FitOptions& o) { CheckOrThrow(o, "FitOptions"); },
          "Raises trailpatch.Error naming the first invalid field.")
      .def_readwrite("curvature_tolerance_per_m", &FitOptions::curvature_tolerance_per_m,
                     "[1/m] Step 6 surface type tolerance (plane / cylindric below it).")
      .def_readwrite("boundary_probability", &FitOptions::boundary_probability,
                     "Step 7: probability the bounds contain (0.95).")
      .def_readwrite("viewpoint", &FitOptions::viewpoint,
                     "[m] Sensor position in the points' frame (the normal faces it).")
      .def_property(
          "center", [](const FitOptions& o) { return std::string(CenterModeName(o.center)); },
          [](FitOptions& o, const std::string& name) { o.center = CenterFromName("FitOptions", name); },
          "Vertex model: auto, free, centroid_line or ray.")
      .def_readwrite("max_center_offset_ratio", &FitOptions::max_center_offset_ratio,
                     "[1] center 'auto': free vertex offset limit, in units of rho.")
      .def_readwrite("free_center_min_f", &FitOptions::free_center_min_f,
                     "[1] center 'auto': F statistic the free vertex must reach.")
      .def_readwrite("ray_kernel_m", &FitOptions::ray_kernel_m,
                     "[m] center 'ray': Gaussian weight about the vertex guess (0: unweighted).")
      .def_readwrite("surface_order", &FitOptions::surface_order,
                     "2 (the paraboloid, LM) or 3, 4 (a jet; center 'ray' only).")
      .def_readwrite("robust_c", &FitOptions::robust_c,
                     "[1] surface_order 3, 4: Tukey constant of the second jet's robust weights, "
                     "in robust sigmas of the first jet's residuals (0: off; accurate: 3).")
      .def_readwrite("max_iterations", &FitOptions::max_iterations,
                     "LM iterations per solve (centroid-line model).")
      .def_readwrite("max_free_iterations", &FitOptions::max_free_iterations,
                     "LM iterations of the free refinement.")
      .def_readwrite("step_tolerance", &FitOptions::step_tolerance,
                     "[1] Stop: scaled step (rho of vertex travel, rad).")
      .def_readwrite("cost_tolerance", &FitOptions::cost_tolerance,
                     "[1] Stop: relative cost decrease of an accepted step.")
      .def_readwrite("gradient_tolerance", &FitOptions::gradient_tolerance,
                     "[1] Stop: Newton decrement relative to the cost.")
      .def_readwrite("weighted", &FitOptions::weighted,
                     "IROS 2011 weighted fit with the noise model.")
      .def_readwrite("compute_covariance", &FitOptions::compute_covariance,
                     "Step 10: the covariance of (k, r, c).")
      .def_readwrite("noise", &FitOptions::noise,
                     "KinectNoiseModel: point covariances for weighted / covariance.")
      .def_readwrite("min_extent_m", &FitOptions::min_extent_m,
                     "[m] Degenerate (coincident) below this RMS spread.")
      .def_readwrite("min_aspect", &FitOptions::min_aspect,
                     "[1] Degenerate (collinear) below this in-plane aspect ratio.")
      .def_readwrite("depth_jump_min_gap_m", &FitOptions::depth_jump_min_gap_m,
                     "[m] Step 3: smallest depth gap that is a jump.")
      .def_readwrite("depth_jump_gap_fraction", &FitOptions::depth_jump_gap_fraction,
                     "[1] Step 3: a jump is also this fraction of the depth range.")
      .def_readwrite("depth_jump_min_side_points", &FitOptions::depth_jump_min_side_points,
                     "Step 3: points needed on each side of a gap.")
      .def_readwrite("coverage_cells_per_axis", &FitOptions::coverage_cells_per_axis,
                     "Step 9: coverage grid cells per axis.")
      .def_readwrite("coverage_min_points_per_cell", &FitOptions::coverage_min_points_per_cell,
                     "Step 9: points that make a cell good.")
      .def("__repr__", [](const FitOptions& o) {
        return "trailpatch.FitOptions(**" + OptionsToJson(o, FitOptionsTable()).dump() + ")";
      });
}

void BindPatchFit(py::module_& m) {
  py::class_<PatchFit>(m, "PatchFit", R"doc(
A fitted patch and how the fit went. status is 'ok', a failure (too_few_points, degenerate,
depth_jump, not_converged, ...) or a validation rejection; the patch fields are zeros when the
fit failed. Curvatures use the paper's sign (bowl positive). to_dict() is `trailpatch fit --json`.)doc")
      .def_property_readonly(
          "status", [](const PatchFit& f) { return FitStatusName(f.status); },
          "ok, too_few_points, non_finite_input, degenerate, depth_jump, not_converged, or a "
          "validation rejection: rejected_curvature, rejected_residual, rejected_coverage.")
      .def_property_readonly("ok", &PatchFit::ok, "status == 'ok'.")
      .def_property_readonly("kmin", [](const PatchFit& f) { return f.patch.kmin(); }, "[1/m]")
      .def_property_readonly("kmax", [](const PatchFit& f) { return f.patch.kmax(); }, "[1/m]")
      .def_property_readonly("k", [](const PatchFit& f) -> Eigen::Vector2d { return f.patch.k; },
                             "[1/m] Principal curvatures (kx, ky) of the local frame's axes.")
      .def_property_readonly("normal", [](const PatchFit& f) { return f.patch.Normal(); },
                             "Unit normal (local z), facing the viewpoint.")
      .def_property_readonly("center", [](const PatchFit& f) -> Eigen::Vector3d { return f.patch.c; },
                             "[m] Vertex.")
      .def_property_readonly("r", [](const PatchFit& f) -> Eigen::Vector3d { return f.patch.r; },
                             "[rad] Rotation vector of world_from_local.")
      .def_property_readonly("rotation", [](const PatchFit& f) { return f.patch.Rotation(); },
                             "3 x 3 world_from_local rotation.")
      .def_property_readonly("d", [](const PatchFit& f) -> Eigen::Vector2d { return f.patch.d; },
                             "[m] Boundary half-sizes (dx, dy).")
      .def_property_readonly(
          "surface", [](const PatchFit& f) { return SurfaceTypeName(f.patch.surface); },
          "elliptic, hyperbolic, cylindric, circular or plane (Step 6).")
      .def_property_readonly(
          "boundary", [](const PatchFit& f) { return BoundaryTypeName(f.patch.boundary); },
          "ellipse, circle or rectangle (Step 7).")
      .def_readonly("residual_rms_m", &PatchFit::residual_rms_m, "[m] Euclidean RMS (Step 14).")
      .def_readonly("algebraic_rms_m", &PatchFit::algebraic_rms_m,
                     "[m] RMS of the algebraic residuals (unweighted).")
      .def_readonly("coverage", &PatchFit::coverage, "Good / counted cells (Step 15).")
      .def_readonly("coverage_good_cells", &PatchFit::coverage_good_cells,
                     "Step 15: cells with enough points.")
      .def_readonly("coverage_cells", &PatchFit::coverage_cells,
                     "Step 15: cells counted (inside the boundary).")
      .def_readonly("num_points", &PatchFit::num_points,
                     "Points the fit used.")
      .def_readonly("iterations", &PatchFit::iterations,
                     "LM iterations over all solves (0 for a jet).")
      .def_property_readonly(
          "solver_exit", [](const PatchFit& f) { return SolverExitName(f.solver_exit); },
          "Why the LM solve the fit kept stopped: converged_step, converged_gradient, "
          "converged_cost, converged_exact, stalled (converged), max_iterations, non_finite, or "
          "none when no LM ran (a jet, or a failure before the solve).")
      .def_readonly("center_on_centroid_line", &PatchFit::center_on_centroid_line,
                     "The vertex stayed on the centroid line.")
      .def_property_readonly(
          "covariance",
          [](const PatchFit& f) -> std::optional<Eigen::Matrix<double, 8, 8>> {
            if (!f.has_covariance) return std::nullopt;
            return f.covariance;
          },
          "8 x 8 covariance of (kx, ky, rx, ry, rz, cx, cy, cz) [1/m, rad, m], or None when not "
          "computed (covariance=True).")
      .def_readonly("covariance_rank", &PatchFit::covariance_rank,
                     "Rank of covariance (0 when not computed).")
      .def_property_readonly(
          "normal_covariance",
          [](const PatchFit& f) -> std::optional<Eigen::Matrix3d> {
            if (!f.has_covariance) return std::nullopt;
            return f.NormalCovariance();
          },
          "3 x 3 covariance of the normal [rad^2], or None.")
      .def(
          "to_dict",
          [](const PatchFit& f) { return ToPython(PatchFitToJson(f, f.has_covariance)); },
          "The fields `trailpatch fit --json` prints (with the covariance when computed).")
      .def("__repr__", [](const PatchFit& f) {
        return std::string("<trailpatch.PatchFit ") + FitStatusName(f.status) + " " +
               SurfaceTypeName(f.patch.surface) + " kmin " + std::to_string(f.patch.kmin()) +
               " kmax " + std::to_string(f.patch.kmax()) + ">";
      });
}

// fit_patch(points, ...): the options as `trailpatch fit` reads them, then FitPatch without the
// GIL.
PatchFit FitPatchFromPython(const PointArray& points, std::optional<std::string> center,
                            std::optional<FitOptions> options,
                            std::optional<Eigen::Vector3d> anchor, bool validate,
                            std::optional<bool> covariance, std::optional<py::dict> validation) {
  if (points.ndim() != 2 || points.shape(1) != 3)
    ThrowError("fit_patch", 0, "points",
               "expected an N x 3 array, got " + std::to_string(points.ndim()) +
                   " dimensions" +
                   (points.ndim() >= 2 ? " of shape (" + std::to_string(points.shape(0)) +
                                             ", " + std::to_string(points.shape(1)) + ")"
                                       : std::string()));
  FitOptions o = options ? *options : FitOptions();
  if (center) o.center = CenterFromName("fit_patch", *center);
  if (covariance) o.compute_covariance = *covariance;
  if (anchor && o.center != CenterMode::kRay)
    ThrowError("fit_patch", 0, "anchor", "only with center='ray'");
  CheckOrThrow(o, "fit_patch");
  ValidationOptions v;
  if (validation) {
    // Read as a pipeline config's "validation" object (same keys, checks and messages).
    PipelineOptions p;
    p.UpdateFromJson(JsonReader(Json{{"validation", ToJson(*validation, "validation")}},
                                "fit_patch"));
    v = p.validation;
  }
  // Eigen::Vector3d is three packed doubles: a C-contiguous N x 3 float64 array is read
  // in place.
  const auto* p = reinterpret_cast<const Eigen::Vector3d*>(points.data());
  const size_t n = static_cast<size_t>(points.shape(0));
  const Eigen::Vector3d* a = anchor ? &*anchor : nullptr;
  py::gil_scoped_release release;
  return validate ? FitAndValidatePatch(p, n, o, v, nullptr, a)
                  : FitPatch(p, n, o, nullptr, a);
}

// bench/python: the same FitPatch timed in C++, no binding in the loop, in the same process.
double TimeFitPatch(const PointArray& points, int calls, int repeats) {
  if (points.ndim() != 2 || points.shape(1) != 3 || calls < 1 || repeats < 1)
    ThrowError("_time_fit_patch", "expected N x 3 points, calls >= 1, repeats >= 1");
  const auto* p = reinterpret_cast<const Eigen::Vector3d*>(points.data());
  const size_t n = static_cast<size_t>(points.shape(0));
  const FitOptions o;
  std::vector<double> per_call_s;
  py::gil_scoped_release release;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0;
    for (int c = 0; c < calls; ++c) sink += FitPatch(p, n, o).patch.k.x();
    const auto t1 = std::chrono::steady_clock::now();
    if (sink == 12345.678) per_call_s.push_back(0);  // Keeps the fits from being elided.
    per_call_s.push_back(std::chrono::duration<double>(t1 - t0).count() / calls);
  }
  std::sort(per_call_s.begin(), per_call_s.end());
  return per_call_s[per_call_s.size() / 2];
}

}  // namespace

void BindFit(py::module_& m) {
  BindKinectNoiseModel(m);
  BindFitOptions(m);
  BindPatchFit(m);
  m.def("fit_patch", &FitPatchFromPython, py::arg("points"), py::arg("center") = py::none(),
        py::arg("options") = py::none(), py::arg("anchor") = py::none(),
        py::arg("validate") = true, py::arg("covariance") = py::none(),
        py::arg("validation") = py::none(),
        R"doc(Fits a curved contact patch (paper Sec. II) to N x 3 points [m] given in the sensor's
frame, as `trailpatch fit` does: Steps 1-12, then the validation of Steps 13-15 unless
validate=False (thresholds: the defaults, or `validation`, a dict with the keys of a pipeline
config's "validation": min_curvature_per_m, max_curvature_per_m, max_residual_rms_m,
check_coverage, min_coverage). center ('auto', 'free', 'centroid_line', 'ray') and
covariance override `options` (a FitOptions; default FitOptions()); anchor: a point of the ray
the vertex lies on with center='ray'. A float64 C-contiguous array is read without a copy.
Returns a PatchFit; a failed fit is a status, not an exception.)doc");

  m.def("_time_fit_patch", &TimeFitPatch, py::arg("points"), py::arg("calls"), py::arg("repeats"),
        "Median over `repeats` of the per-call seconds of `calls` C++ FitPatch calls (default "
        "options, no validation) on `points`: the binding-free reference of bench/python.");
}

}  // namespace trailpatch::python
