// Patch serialisation: JSON (every field named, units in the README) and the paper's compact
// 32-byte form (Sec. II: "Using 4-byte floats for the parameters requires 32 bytes per patch";
// footnote 3: the boundary parameters are fixed, so they are not stored).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

// {"surface", "boundary", "k": [kx, ky], "kmin", "kmax", "r": [3], "center": [3],
//  "normal": [3], "d": [dx, dy]}. kmin, kmax and normal are derived (for readers of the file).
Json PatchToJson(const Patch& patch);
// Reads the fields PatchToJson writes; the derived ones are accepted and ignored. Throws Error
// naming the file and field on a missing, mistyped, non-finite or unknown field.
Patch PatchFromJson(const JsonReader& j);

// A fit result (`trailpatch fit --json`): {"status" (FitStatusName), the PatchToJson fields,
//  "num_points", "iterations", "solver_exit" (SolverExitName), "residual_rms_m",
//  "algebraic_rms_m", "coverage", "coverage_good_cells", "coverage_cells",
//  "center_on_centroid_line"}; with `with_covariance`
// also "covariance" (8x8 rows over kx, ky, rx, ry, rz, cx, cy, cz [1/m, rad, m]),
// "covariance_rank" and "normal_covariance" (3x3 [rad^2]), zeros when has_covariance is false.
// A failed fit keeps every key (its patch fields are the zeros of PatchFit).
Json PatchFitToJson(const PatchFit& fit, bool with_covariance);

// 8 little-endian IEEE float32 values: kx, ky, rx, ry, rz, cx, cy, cz.
using PackedPatch = std::array<uint8_t, 32>;
PackedPatch PackPatch(const Patch& patch);
// The boundary half-sizes are the fixed ones of the application; the surface type comes back
// from the curvatures (ClassifySurface with `curvature_tolerance_per_m`) and the boundary type
// from the surface type. Throws Error (naming `source` and the field) for a non-finite value.
Patch UnpackPatch(const PackedPatch& bytes, const Eigen::Vector2d& d,
                  double curvature_tolerance_per_m, const std::string& source = "packed patch");

}  // namespace trailpatch
