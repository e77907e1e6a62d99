// The geometry of the 3D patch scene (scene_mesh.cc), shared with its VTK rendering in scene.cc;
// internal to the report module (VTK types stay inside it).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/report/scene.h"

class vtkCamera;
class vtkCellArray;
class vtkFloatArray;
class vtkPoints;
class vtkUnsignedCharArray;

namespace trailpatch {
namespace report_internal {


// Component-wise median of the points (robust to a few far outliers, unlike the mean).
Eigen::Vector3d MedianPoint(std::vector<Eigen::Vector3f> pts);

// Percentile p in [0, 1] of a copy of the values (nth_element).
float PercentileOf(std::vector<float> v, double p);

// The arrays one mesh of patch surfaces and one of their rims are appended to.
struct PatchMeshArrays {
  vtkPoints* points;
  vtkFloatArray* normals;
  vtkUnsignedCharArray* colours;
  vtkCellArray* triangles;
  vtkPoints* rim_points;
  vtkUnsignedCharArray* rim_colours;
  vtkCellArray* rims;
};

// The patch surface over a grid covering its boundary (polar for ellipses and circles, so the
// rim is smooth; rectangular for rectangles), as triangles with analytic normals (Eq. 1's
// gradient), and its rim as a closed polyline in a darker shade.
//
// Every vertex is moved toward the eye along its own viewing ray, which leaves its place in the
// picture unchanged and only wins the depth test against the cloud points the patch was fitted
// to: by offset_m plus 4 picture pixels' worth of depth at that distance, because a point sprite
// of a surface seen at a grazing angle covers a depth range of several pixel footprints.
void AppendPatchMesh(const Patch& patch, const Rgb8& colour, int grid, double offset_m, double pixel_per_m,
                     const Eigen::Vector3d& eye, const PatchMeshArrays& out);

// The vertical view angle [deg] that shows about 98% of the points: the 98th percentile of |tan|
// of their directions along the camera's right and up axes (the horizontal one divided by the
// aspect ratio), plus a 5% margin, within 10..120 deg. A subsample suffices for percentiles.
double FitViewAngleDeg(vtkCamera& camera, const std::vector<Eigen::Vector3f>& pts, const PatchSceneSpec& spec);

}  // namespace report_internal
}  // namespace trailpatch
