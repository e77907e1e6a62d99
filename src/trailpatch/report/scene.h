// A 3D picture of one depth frame with its patches drawn on the point cloud, like the patch
// figures of the paper (Figs. 2, 3, 5) and the slides ("Context in Surface Fitting"): valid
// patches red, patches rejected by the curvature check (step 13) yellow, by the residual check
// (step 14) purple, by the coverage check (step 15) green.
//
// Rendering is VTK 9 off-screen (kept inside scene*.cc). Debian 12's libvtk9.1 is built with the
// X11/GLX OpenGL2 backend only (no EGL, no OSMesa: vtkRenderingOpenGLConfigure.h), so even an
// off-screen render window needs an X display; headless machines run the report under
// `xvfb-run -a` (Mesa's llvmpipe renders there). Without a display WritePatchScene throws
// Error("cannot open a display for VTK off-screen rendering ...") instead of letting VTK abort.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/patch/status.h"
#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch {

constexpr Rgb8 kSceneBackground{255, 255, 255};
// A status's colour (patch/status.h ColourOfStatus: the slides'). Tests look for these hues.
Rgb8 SceneStatusColour(FitStatus status);

struct ScenePatch {
  Patch patch;  // World frame = the cloud's camera optical frame [m].
  // Valid or rejected by steps 13-15 (a failed fit has no patch to draw; any other is grey).
  FitStatus status = FitStatus::kOk;
};

struct PatchSceneSpec {
  OrganizedCloud cloud;              // Camera optical frame [m] (x right, y down, z forward).
  RgbImage rgb;                      // Optional; same size as the cloud when given (registered).
  std::vector<ScenePatch> patches;
  std::string title;                 // Optional caption drawn top-left (e.g. recording, frame).

  int width_px = 1024;               // [px] Picture size, 160..4096.
  int height_px = 768;               // [px]
  // Camera: the depth camera's own viewpoint moved `pullback_m` back along -z and `raise_m` up
  // (along up_in_cam), looking at the median of the cloud's points; then turned around that
  // point by azimuth_deg (about up) and elevation_deg, e.g. azimuth 35 for a 3/4 view.
  double pullback_m = 0.3;           // [m] 0..100.
  double raise_m = 0.3;              // [m] 0..100.
  double azimuth_deg = 0.0;          // [deg] in [-180, 180].
  double elevation_deg = 0.0;        // [deg] in [-80, 80].
  // Direction of "up" in the camera frame: -y (the image's up) by default; pass -gravity_in_cam
  // to level the picture with the IMU.
  Eigen::Vector3d up_in_cam = Eigen::Vector3d(0, -1, 0);
  // [deg] Vertical field of view, 10..120; 0 = fit: the narrowest angle showing about 98% of the
  // cloud's points (98th percentile of |tan| of their directions per axis) with a 5% margin.
  double view_angle_deg = 0.0;
  int point_size_px = 2;             // [px] Of every cloud point, 1..10.
  int stride = 1;                    // Draw every stride-th pixel in u and v, 1..16.
  // Patch surfaces are moved toward the render camera along each vertex's viewing ray (so their
  // outline in the picture does not change) by this plus 4 pixel footprints at their distance,
  // and drawn with a polygon offset, so the cloud points they were fitted to do not poke through.
  double patch_offset_m = 0.002;     // [m] 0..0.05.
  int patch_grid = 16;               // Grid cells across a patch's boundary, 4..200.
  bool legend = true;                // Status colours with counts, bottom-left.

  // `why` names the field ("patches[3].patch.d", "rgb") when false.
  bool Check(std::string* why = nullptr) const;
};

// What was drawn, as data.
struct PatchSceneInfo {
  size_t points = 0;               // Cloud points drawn (finite, after the stride).
  size_t patches = 0;              // Patches drawn.
  size_t valid = 0, rejected_curvature = 0, rejected_residual = 0, rejected_coverage = 0,
         other = 0;                // Patches per status.
  Eigen::Vector3d camera_position = Eigen::Vector3d::Zero();  // [m] Camera frame of the cloud.
  Eigen::Vector3d focal_point = Eigen::Vector3d::Zero();      // [m]
  double view_angle_deg = 0;       // [deg] Vertical field of view used (fitted when spec's is 0).
};

// Renders the scene. Throws Error for a bad spec (naming the field), when no display can be
// opened, or when VTK reports an error while rendering.
RgbImage RenderPatchScene(const PatchSceneSpec& spec, PatchSceneInfo* info = nullptr);
// Renders and writes `png_path` (must end in ".png") atomically.
PatchSceneInfo WritePatchScene(const std::string& png_path, const PatchSceneSpec& spec);

// True when an X display can be opened ($DISPLAY set and the server answering): what VTK's
// OpenGL2 backend needs here. `why` says what failed when false.
bool SceneRenderingAvailable(std::string* why = nullptr);

}  // namespace trailpatch
