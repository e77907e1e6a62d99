// trailpatch fit --points FILE [--json] [--covariance]: one curved contact patch (Step 12, then
// the validation of Steps 13-15) fitted to the points of a .pcd, .ply or .csv file given in the
// sensor's frame, so the normal faces the frame's origin. Exit status 0 when the patch is ok, 1
// when the fit ran but its status is a failure or a rejection (the status says which), 2 for bad
// input or options.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "commands.h"
#include "trailpatch/codec/point_file.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/io/patch_json.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

// --center, --anchor, --surface-order, --robust and the rest: the FitOptions of the command line,
// with the combinations fit.h does not define refused (each naming its option). `anchor` is set
// when --anchor is given.
FitOptions FitOptionsFrom(const ArgParser& args, std::optional<Eigen::Vector3d>* anchor) {
  FitOptions options;
  options.compute_covariance = args.Flag("covariance");
  options.weighted = args.Flag("weighted");
  if (!ParseCenterMode(args.Get("center"), &options.center))
    ThrowError("trailpatch fit", 0, "--center",
               "expected auto, free, centroid_line or ray, got '" + args.Get("center") + "'");
  if (args.Has("anchor")) {
    if (options.center != CenterMode::kRay)
      ThrowError("trailpatch fit", 0, "--anchor", "only with --center ray");
    const std::vector<std::string> xyz = Split(args.Get("anchor"), ',');
    bool ok = xyz.size() == 3;
    Eigen::Vector3d& p = anchor->emplace(Eigen::Vector3d::Zero());
    for (int i = 0; ok && i < 3; ++i) ok = ParseDouble(Trim(xyz[i]), &p[i]) && std::isfinite(p[i]);
    if (!ok)
      ThrowError("trailpatch fit", 0, "--anchor",
                 "expected three finite numbers X,Y,Z, got '" + args.Get("anchor") + "'");
  }
  options.curvature_tolerance_per_m = args.GetDouble("curvature-tolerance");
  options.ray_kernel_m = args.GetDouble("ray-kernel");
  const double order = args.GetDouble("surface-order");
  if (!(order == 2 || order == 3 || order == 4))
    ThrowError("trailpatch fit", 0, "--surface-order", "expected 2, 3 or 4, got '" +
                                                           args.Get("surface-order") + "'");
  options.surface_order = static_cast<int>(order);
  if (options.surface_order > 2 && options.center != CenterMode::kRay)
    ThrowError("trailpatch fit", 0, "--surface-order", "3 and 4 only with --center ray");
  options.robust_c = args.GetDouble("robust");
  if (options.robust_c != 0.0 && options.surface_order == 2)
    ThrowError("trailpatch fit", 0, "--robust", "only with --surface-order 3 or 4");
  std::string why;
  if (!options.Check(&why)) ThrowError("trailpatch fit", 0, "options", why);
  return options;
}

// The text form of the fit (without --json): one line per quantity, with units.
void PrintFit(const std::string& path, const PointFile& file, const FitOptions& options,
              const PatchFit& fit) {
  const Patch& p = fit.patch;
  const Eigen::Vector3d n = p.Normal();
  std::printf("points      %s (%s, %zu points, %zu invalid skipped)\n", path.c_str(),
              file.format.c_str(), file.points.size(), file.skipped_invalid);
  if (options.surface_order > 2 && fit.iterations == 0)
    std::printf("status      %s (order-%d jet, no LM)\n", FitStatusName(fit.status),
                options.surface_order);
  else
    std::printf("status      %s (%d LM iterations)\n", FitStatusName(fit.status), fit.iterations);
  std::printf("surface     %s, boundary %s\n", SurfaceTypeName(p.surface), BoundaryTypeName(p.boundary));
  std::printf("k           %.6g %.6g 1/m (kmin %.6g, kmax %.6g)\n", p.k.x(), p.k.y(), p.kmin(), p.kmax());
  std::printf("r           %.9g %.9g %.9g rad\n", p.r.x(), p.r.y(), p.r.z());
  std::printf("center      %.9g %.9g %.9g m\n", p.c.x(), p.c.y(), p.c.z());
  std::printf("normal      %.9g %.9g %.9g\n", n.x(), n.y(), n.z());
  std::printf("d           %.6g %.6g m\n", p.d.x(), p.d.y());
  std::printf("residual    %.6g m RMS (Euclidean), %.6g m (algebraic)\n", fit.residual_rms_m,
              fit.algebraic_rms_m);
  std::printf("coverage    %.3f (%d of %d cells)\n", fit.coverage, fit.coverage_good_cells,
              fit.coverage_cells);
  if (fit.has_covariance) {
    static const char* kNames[8] = {"kx", "ky", "rx", "ry", "rz", "cx", "cy", "cz"};
    std::printf("sd          ");
    for (int i = 0; i < 8; ++i)
      std::printf("%s %.3g%s", kNames[i], std::sqrt(fit.covariance(i, i)), i < 7 ? ", " : "");
    std::printf(" (rank %d)\n", fit.covariance_rank);
  }
}

}  // namespace

int RunFit(int argc, char** argv) {
  ArgParser args("fit", "--points FILE [--json] [--covariance]");
  args.AddRequired("points", "point file: .pcd, .ply or .csv (header x,y,z; extra columns ignored)");
  args.AddFlag("json", "print one JSON object");
  args.AddFlag("covariance", "also compute the covariance of (k, r, c) (Kinect noise model)");
  args.AddFlag("weighted", "IROS 2011 weighted fit with the Kinect noise model");
  args.AddOption("center", "vertex model: auto, free, centroid_line or ray", "auto");
  args.AddOption("anchor", "X,Y,Z [m]: a point of the ray the vertex lies on with --center ray "
                 "(e.g. the footstep's point; default: the ray through the centroid)");
  args.AddOption("surface-order", "with --center ray: 2 (the paraboloid, LM) or the jet's order 3 "
                 "or 4 (the accurate profile's: 4)", "2");
  args.AddOption("ray-kernel", "with --center ray: Gaussian kernel about the vertex [m] (0: none; "
                 "the accurate profile's: 0.03)", "0");
  args.AddOption("robust", "with --surface-order 3 or 4: Tukey constant c of the second jet's robust "
                 "weights, in robust sigmas of the first jet's residuals (0: off; the accurate "
                 "profile's: 3)", "0");
  args.AddOption("curvature-tolerance", "surface type tolerance [1/m]", "0.1");
  args.AddFlag("no-validation", "report the fit's status without Steps 13-15");
  if (!args.Parse(argc, argv)) return 0;

  std::optional<Eigen::Vector3d> anchor;
  const FitOptions options = FitOptionsFrom(args, &anchor);
  const Eigen::Vector3d* anchor_ptr = anchor ? &*anchor : nullptr;

  const std::string path = args.Get("points");
  const PointFile file = ReadPointFile(path);
  const PatchFit fit =
      args.Flag("no-validation")
          ? FitPatch(file.points.data(), file.points.size(), options, nullptr, anchor_ptr)
          : FitAndValidatePatch(file.points.data(), file.points.size(), options, ValidationOptions(),
                                nullptr, anchor_ptr);

  if (args.Flag("json")) {
    Json j = PatchFitToJson(fit, options.compute_covariance);
    j["points_file"] = path;
    j["format"] = file.format;
    j["skipped_invalid_points"] = file.skipped_invalid;
    std::cout << DumpJson(j);
    return fit.ok() ? 0 : 1;
  }
  PrintFit(path, file, options, fit);
  return fit.ok() ? 0 : 1;
}

}  // namespace trailpatch
