#include "trailpatch/report/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "trailpatch/report/figures.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

// Xlib last: it defines macros (Status, None, Success, Bool, ...) that clash with Eigen and VTK
// identifiers if they come after it.
#include <X11/Xlib.h>

namespace trailpatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An X display VTK's GLX render window uses instead of opening its own (vtkXOpenGLRenderWindow
// aborts the process when XOpenDisplay fails; opening it here first turns that into an Error).
class XDisplay {
 public:
  XDisplay() : display_(XOpenDisplay(nullptr)) {}
  ~XDisplay() {
    if (display_) XCloseDisplay(display_);
  }
  XDisplay(const XDisplay&) = delete;
  XDisplay& operator=(const XDisplay&) = delete;
  Display* get() const { return display_; }

 private:
  Display* display_;
};

std::string NoDisplayMessage() {
  const char* d = std::getenv("DISPLAY");
  return std::string("cannot open a display for VTK off-screen rendering (DISPLAY=") +
         (d && *d ? d : "unset") +
         "; this VTK has only the X11/GLX backend): run under xvfb-run -a";
}

// Collects VTK error events (vtkErrorMacro) from the objects it observes, so a failed OpenGL
// context or shader becomes a trailpatch::Error instead of a message on stderr and a blank PNG.
struct VtkErrors {
  std::string first;
  size_t count = 0;
  static void Callback(vtkObject* caller, unsigned long, void* client, void* call_data) {
    auto* self = static_cast<VtkErrors*>(client);
    if (self->count++ == 0) {
      self->first = std::string(caller ? caller->GetClassName() : "VTK") + ": " +
                    (call_data ? static_cast<const char*>(call_data) : "error");
    }
  }
};

// Component-wise median of the points (robust to a few far outliers, unlike the mean).
Eigen::Vector3d MedianPoint(std::vector<Eigen::Vector3f> pts) {
  Eigen::Vector3d m;
  for (int k = 0; k < 3; ++k) {
    auto mid = pts.begin() + pts.size() / 2;
    std::nth_element(pts.begin(), mid, pts.end(),
                     [k](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a[k] < b[k]; });
    m[k] = (*mid)[k];
  }
  return m;
}

// Percentile p in [0, 1] of a copy of the values (nth_element).
float PercentileOf(std::vector<float> v, double p) {
  auto it = v.begin() + static_cast<ptrdiff_t>(std::lround(p * double(v.size() - 1)));
  std::nth_element(v.begin(), it, v.end());
  return *it;
}

// The patch surface over a grid covering its boundary (polar for ellipses and circles, so the
// rim is smooth; rectangular for rectangles), as triangles with analytic normals (Eq. 1's
// gradient). Appends to the given arrays.
//
// Every vertex is moved toward the eye along its own viewing ray, which leaves its place in the
// picture unchanged and only wins the depth test against the cloud points the patch was fitted
// to: by offset_m plus 4 picture pixels' worth of depth at that distance, because a point sprite
// of a surface seen at a grazing angle covers a depth range of several pixel footprints.
void AppendPatchMesh(const Patch& patch, const Rgb8& colour, int grid, double offset_m,
                     double pixel_per_m, const Eigen::Vector3d& eye, vtkPoints* points, vtkFloatArray* normals,
                     vtkUnsignedCharArray* colours, vtkCellArray* triangles, vtkPoints* rim_points,
                     vtkUnsignedCharArray* rim_colours, vtkCellArray* rims) {
  const Eigen::Matrix3d R = patch.Rotation();
  const double kx = patch.k.x(), ky = patch.k.y();
  const vtkIdType base = points->GetNumberOfPoints();
  auto toward_eye = [&](const Eigen::Vector3d& p, double scale) -> Eigen::Vector3d {
    const Eigen::Vector3d ray = eye - p;
    const double dist = ray.norm();
    if (dist <= 1e-9) return Eigen::Vector3d::Zero();
    const double shift = std::min(scale * (offset_m + 4.0 * pixel_per_m * dist), 0.5 * dist);
    return shift / dist * ray;
  };
  auto add = [&](const Eigen::Vector2d& u) {
    const Eigen::Vector3d local(u.x(), u.y(), 0.5 * (kx * u.x() * u.x() + ky * u.y() * u.y()));
    Eigen::Vector3d p = R * local + patch.c;
    p += toward_eye(p, 1.0);
    const Eigen::Vector3d n = R * Eigen::Vector3d(-kx * u.x(), -ky * u.y(), 1.0).normalized();
    points->InsertNextPoint(p.x(), p.y(), p.z());
    const float nf[3] = {float(n.x()), float(n.y()), float(n.z())};
    normals->InsertNextTypedTuple(nf);
    const unsigned char c[3] = {colour.r, colour.g, colour.b};
    colours->InsertNextTypedTuple(c);
  };
  auto tri = [&](vtkIdType a, vtkIdType b, vtkIdType c) {
    const vtkIdType ids[3] = {base + a, base + b, base + c};
    triangles->InsertNextCell(3, ids);
  };
  const double dx = patch.d.x(), dy = patch.d.y();
  int rim_count = 0;  // Points of the boundary polyline: the mesh's outer vertices.
  if (patch.boundary == BoundaryType::kRectangle) {
    const int n = grid;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) add({dx * (2.0 * i / n - 1.0), dy * (2.0 * j / n - 1.0)});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const vtkIdType a = j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
        tri(a, b, d);
        tri(a, d, c);
      }
    rim_count = 4 * n;
  } else {
    // Ellipse / circle: u = (dx rho cos t, dy rho sin t), rings rho = r / nr.
    const int nr = std::max(2, grid / 2), na = std::max(16, 2 * grid);
    add({0.0, 0.0});
    for (int r = 1; r <= nr; ++r)
      for (int a = 0; a < na; ++a) {
        const double t = 2.0 * kPi * a / na, rho = double(r) / nr;
        add({dx * rho * std::cos(t), dy * rho * std::sin(t)});
      }
    auto ring = [na](int r, int a) -> vtkIdType { return 1 + (r - 1) * na + (a % na); };
    for (int a = 0; a < na; ++a) tri(0, ring(1, a), ring(1, a + 1));
    for (int r = 1; r < nr; ++r)
      for (int a = 0; a < na; ++a) {
        tri(ring(r, a), ring(r + 1, a), ring(r + 1, a + 1));
        tri(ring(r, a), ring(r + 1, a + 1), ring(r, a + 1));
      }
    rim_count = na;
  }
  // The rim: a closed polyline in a darker shade, a little further toward the eye so it draws
  // over the surface's edge.
  const vtkIdType rim_base = rim_points->GetNumberOfPoints();
  const unsigned char dark[3] = {static_cast<unsigned char>(colour.r * 0.55),
                                 static_cast<unsigned char>(colour.g * 0.55),
                                 static_cast<unsigned char>(colour.b * 0.55)};
  const std::vector<Eigen::Vector3d> rim = PatchBoundary(patch, rim_count);
  for (Eigen::Vector3d p : rim) {
    p += toward_eye(p, 1.5);
    rim_points->InsertNextPoint(p.x(), p.y(), p.z());
    rim_colours->InsertNextTypedTuple(dark);
  }
  std::vector<vtkIdType> ids(rim.size() + 1);
  for (size_t i = 0; i < rim.size(); ++i) ids[i] = rim_base + vtkIdType(i);
  ids.back() = rim_base;
  rims->InsertNextCell(vtkIdType(ids.size()), ids.data());
}

// The vertical view angle [deg] that shows about 98% of the points: the 98th percentile of |tan|
// of their directions along the camera's right and up axes (the horizontal one divided by the
// aspect ratio), plus a 5% margin, within 10..120 deg. A subsample suffices for percentiles.
double FitViewAngleDeg(vtkCamera& camera, const std::vector<Eigen::Vector3f>& pts,
                       const PatchSceneSpec& spec) {
  double p[3], f[3], u[3];
  camera.GetPosition(p);
  camera.GetDirectionOfProjection(f);
  camera.GetViewUp(u);
  const Eigen::Vector3d eye(p[0], p[1], p[2]), fwd(f[0], f[1], f[2]), up(u[0], u[1], u[2]);
  const Eigen::Vector3d right = fwd.cross(up).normalized();
  const double aspect = double(spec.width_px) / spec.height_px;
  std::vector<float> tx, ty;
  const size_t step = std::max<size_t>(1, pts.size() / 20000);
  for (size_t i = 0; i < pts.size(); i += step) {
    const Eigen::Vector3d d = pts[i].cast<double>() - eye;
    const double z = d.dot(fwd);
    if (z <= 1e-3) continue;  // Behind the camera: cannot be fitted by an angle.
    tx.push_back(float(std::abs(d.dot(right) / z) / aspect));
    ty.push_back(float(std::abs(d.dot(up) / z)));
  }
  if (tx.empty()) return 50.0;
  const double t = 1.05 * std::max(PercentileOf(tx, 0.98), PercentileOf(ty, 0.98));
  return std::clamp(2.0 * std::atan(t) * 180.0 / kPi, 10.0, 120.0);
}

void DrawLegend(cv::Mat& img, const PatchSceneSpec& spec, const PatchSceneInfo& info) {
  const double s = std::clamp(std::min(img.cols / 1024.0, img.rows / 768.0), 0.5, 3.0);
  const double scale = 0.55 * s;
  const int thick = std::max(1, int(std::lround(s)));
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  int baseline = 0;
  const int th = cv::getTextSize("0Xg", font, scale, thick, &baseline).height;
  const cv::Scalar ink(35, 35, 35);  // Channels are R, G, B throughout.
  if (!spec.title.empty())
    cv::putText(img, spec.title, cv::Point(int(12 * s), int(12 * s) + th), font, scale * 1.2, ink,
                std::max(1, int(std::lround(1.5 * s))), cv::LINE_AA);
  if (!spec.legend) return;
  struct Entry {
    Rgb8 colour;
    std::string text;
  };
  std::vector<Entry> entries = {
      {kSceneValid, "valid (" + std::to_string(info.valid) + ")"},
      {kSceneCurvature, "rejected: curvature (" + std::to_string(info.rejected_curvature) + ")"},
      {kSceneResidual, "rejected: residual (" + std::to_string(info.rejected_residual) + ")"},
      {kSceneCoverage, "rejected: coverage (" + std::to_string(info.rejected_coverage) + ")"}};
  if (info.other > 0) entries.push_back({kSceneOther, "other (" + std::to_string(info.other) + ")"});
  const int sq = int(std::lround(16 * s)), pad = int(std::lround(8 * s));
  const int row_h = std::max(sq, th) + int(std::lround(6 * s));
  int text_w = 0;
  for (const Entry& e : entries)
    text_w = std::max(text_w, cv::getTextSize(e.text, font, scale, thick, &baseline).width);
  const int box_w = pad + sq + pad + text_w + pad, box_h = pad + int(entries.size()) * row_h;
  cv::Rect box(pad, img.rows - pad - box_h, box_w, box_h);
  box &= cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat roi = img(box);
  cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), cv::Scalar(255, 255, 255)), 0.85, 0.0,
                  roi);
  cv::rectangle(img, box, cv::Scalar(170, 170, 170), 1, cv::LINE_8);
  for (size_t k = 0; k < entries.size(); ++k) {
    const int y = box.y + pad + int(k) * row_h;
    const cv::Rect r(box.x + pad, y, sq, sq);
    cv::rectangle(img, r, cv::Scalar(entries[k].colour.r, entries[k].colour.g, entries[k].colour.b),
                  cv::FILLED, cv::LINE_8);
    cv::putText(img, entries[k].text, cv::Point(r.x + sq + pad, y + sq / 2 + th / 2), font, scale,
                ink, thick, cv::LINE_AA);
  }
}

}  // namespace

Rgb8 SceneStatusColour(const std::string& status) {
  if (status == kSceneStatusValid) return kSceneValid;
  if (status == kSceneStatusCurvature) return kSceneCurvature;
  if (status == kSceneStatusResidual) return kSceneResidual;
  if (status == kSceneStatusCoverage) return kSceneCoverage;
  return kSceneOther;
}

bool PatchSceneSpec::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto range = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (cloud.width <= 0 || cloud.height <= 0 ||
      cloud.points.size() != size_t(cloud.width) * size_t(cloud.height))
    return fail("cloud: expected width x height points, got " + std::to_string(cloud.width) + "x" +
                std::to_string(cloud.height) + " with " + std::to_string(cloud.points.size()));
  if (!rgb.empty() && (rgb.width != cloud.width || rgb.height != cloud.height ||
                       rgb.data.size() != size_t(rgb.width) * size_t(rgb.height)))
    return fail("rgb: expected empty or " + std::to_string(cloud.width) + "x" +
                std::to_string(cloud.height) + " like the cloud, got " + std::to_string(rgb.width) +
                "x" + std::to_string(rgb.height));
  if (width_px < 160 || width_px > 4096 || height_px < 160 || height_px > 4096)
    return fail("width_px x height_px: expected 160..4096 each, got " + std::to_string(width_px) +
                "x" + std::to_string(height_px));
  if (!range(pullback_m, 0, 100)) return fail("pullback_m: expected 0..100, got " + FormatDouble(pullback_m));
  if (!range(raise_m, 0, 100)) return fail("raise_m: expected 0..100, got " + FormatDouble(raise_m));
  if (!range(azimuth_deg, -180, 180))
    return fail("azimuth_deg: expected -180..180, got " + FormatDouble(azimuth_deg));
  if (!range(elevation_deg, -80, 80))
    return fail("elevation_deg: expected -80..80, got " + FormatDouble(elevation_deg));
  if (!up_in_cam.allFinite() || up_in_cam.norm() < 1e-9)
    return fail("up_in_cam: expected a finite non-zero vector");
  if (!(view_angle_deg == 0 || range(view_angle_deg, 10, 120)))
    return fail("view_angle_deg: expected 0 (fit) or 10..120, got " + FormatDouble(view_angle_deg));
  if (point_size_px < 1 || point_size_px > 10)
    return fail("point_size_px: expected 1..10, got " + std::to_string(point_size_px));
  if (stride < 1 || stride > 16) return fail("stride: expected 1..16, got " + std::to_string(stride));
  if (!range(patch_offset_m, 0, 0.05))
    return fail("patch_offset_m: expected 0..0.05, got " + FormatDouble(patch_offset_m));
  if (patch_grid < 4 || patch_grid > 200)
    return fail("patch_grid: expected 4..200, got " + std::to_string(patch_grid));
  for (size_t i = 0; i < patches.size(); ++i) {
    std::string w;
    if (!patches[i].patch.Check(&w))
      return fail("patches[" + std::to_string(i) + "].patch: " + w);
  }
  return true;
}

bool SceneRenderingAvailable(std::string* why) {
  XDisplay display;
  if (display.get()) return true;
  if (why) *why = NoDisplayMessage();
  return false;
}

RgbImage RenderPatchScene(const PatchSceneSpec& spec, PatchSceneInfo* info_out) {
  std::string why;
  if (!spec.Check(&why)) ThrowError("", 0, "patch scene", why);
  PatchSceneInfo info;

  // The cloud: finite points after the stride, coloured by the registered RGB or grey by depth.
  std::vector<Eigen::Vector3f> pts;
  std::vector<Rgb8> cols;
  pts.reserve(spec.cloud.points.size() / (spec.stride * spec.stride) + 1);
  for (int v = 0; v < spec.cloud.height; v += spec.stride)
    for (int u = 0; u < spec.cloud.width; u += spec.stride) {
      const Eigen::Vector3f& p = spec.cloud.at(u, v);
      if (!p.allFinite()) continue;
      pts.push_back(p);
      if (!spec.rgb.empty()) cols.push_back(spec.rgb(u, v));
    }
  info.points = pts.size();
  if (spec.rgb.empty() && !pts.empty()) {
    // Near points dark, far ones fading toward the white background (aerial perspective), over
    // the 2nd..98th depth percentiles so a few far returns do not wash everything out.
    std::vector<float> z(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) z[i] = pts[i].z();
    const float z0 = PercentileOf(z, 0.02), z1 = std::max(PercentileOf(z, 0.98), z0 + 1e-3f);
    cols.resize(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      const double t = std::clamp((pts[i].z() - z0) / double(z1 - z0), 0.0, 1.0);
      const auto g = static_cast<uint8_t>(std::lround(60 + 140 * t));
      cols[i] = Rgb8{g, g, g};
    }
  }

  // Camera (see PatchSceneSpec): from behind and above the depth camera toward the cloud's
  // median point.
  const Eigen::Vector3d up = spec.up_in_cam.normalized();
  Eigen::Vector3d focal;
  if (!pts.empty()) {
    focal = MedianPoint(pts);
  } else if (!spec.patches.empty()) {
    focal = Eigen::Vector3d::Zero();
    for (const ScenePatch& p : spec.patches) focal += p.patch.c;
    focal /= double(spec.patches.size());
  } else {
    focal = Eigen::Vector3d(0, 0, 1);
  }
  const Eigen::Vector3d eye0 = -spec.pullback_m * Eigen::Vector3d::UnitZ() + spec.raise_m * up;
  if ((focal - eye0).norm() < 1e-6 || (focal - eye0).normalized().cross(up).norm() < 1e-3)
    ThrowError("", 0, "patch scene", "up_in_cam: parallel to the viewing direction");

  // A display first: VTK's GLX window would abort the process without one.
  XDisplay display;
  if (!display.get()) throw Error(NoDisplayMessage());

  VtkErrors errors;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetCallback(&VtkErrors::Callback);
  on_error->SetClientData(&errors);

  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(kSceneBackground.r / 255.0, kSceneBackground.g / 255.0,
                          kSceneBackground.b / 255.0);
  renderer->AddObserver(vtkCommand::ErrorEvent, on_error);

  // Camera first: the patch surfaces are moved toward its final position.
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetPosition(eye0.x(), eye0.y(), eye0.z());
  camera->SetFocalPoint(focal.x(), focal.y(), focal.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  camera->Azimuth(spec.azimuth_deg);
  camera->Elevation(spec.elevation_deg);
  camera->OrthogonalizeViewUp();
  info.view_angle_deg = spec.view_angle_deg > 0 ? spec.view_angle_deg : FitViewAngleDeg(*camera, pts, spec);
  camera->SetViewAngle(info.view_angle_deg);
  // The default light kit's headlight keeps the patches' shading independent of the pose.
  renderer->SetAutomaticLightCreation(true);
  renderer->SetTwoSidedLighting(true);
  {
    double p[3];
    camera->GetPosition(p);
    info.camera_position = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  info.focal_point = focal;
  const Eigen::Vector3d eye = info.camera_position;
  // Size of one picture pixel at unit distance [m/m]: the patch offset grows with it (below).
  const double pixel_per_m =
      2.0 * std::tan(info.view_angle_deg * kPi / 360.0) / double(spec.height_px);

  // Cloud actor: unlit points in their own colours.
  vtkNew<vtkPoints> cloud_points;
  cloud_points->SetDataTypeToFloat();
  cloud_points->SetNumberOfPoints(vtkIdType(pts.size()));
  vtkNew<vtkUnsignedCharArray> cloud_colours;
  cloud_colours->SetNumberOfComponents(3);
  cloud_colours->SetNumberOfTuples(vtkIdType(pts.size()));
  vtkNew<vtkCellArray> cloud_verts;
  cloud_verts->AllocateExact(vtkIdType(pts.size()), vtkIdType(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    cloud_points->SetPoint(vtkIdType(i), pts[i].x(), pts[i].y(), pts[i].z());
    const unsigned char c[3] = {cols[i].r, cols[i].g, cols[i].b};
    cloud_colours->SetTypedTuple(vtkIdType(i), c);
    const vtkIdType id = vtkIdType(i);
    cloud_verts->InsertNextCell(1, &id);
  }
  vtkNew<vtkPolyData> cloud_poly;
  cloud_poly->SetPoints(cloud_points);
  cloud_poly->SetVerts(cloud_verts);
  cloud_poly->GetPointData()->SetScalars(cloud_colours);
  vtkNew<vtkPolyDataMapper> cloud_mapper;
  cloud_mapper->SetInputData(cloud_poly);
  cloud_mapper->SetColorModeToDirectScalars();
  cloud_mapper->ScalarVisibilityOn();
  cloud_mapper->AddObserver(vtkCommand::ErrorEvent, on_error);
  vtkNew<vtkActor> cloud_actor;
  cloud_actor->SetMapper(cloud_mapper);
  cloud_actor->GetProperty()->SetPointSize(float(spec.point_size_px));
  cloud_actor->GetProperty()->LightingOff();
  if (!pts.empty()) renderer->AddActor(cloud_actor);

  // Patch actors: one mesh of all surfaces (lit, so curvature reads as shading; lighting scales
  // the intensity only, keeping each status' hue) and one of their rims (unlit lines).
  vtkNew<vtkPoints> mesh_points;
  vtkNew<vtkFloatArray> mesh_normals;
  mesh_normals->SetNumberOfComponents(3);
  vtkNew<vtkUnsignedCharArray> mesh_colours;
  mesh_colours->SetNumberOfComponents(3);
  vtkNew<vtkCellArray> mesh_tris;
  vtkNew<vtkPoints> rim_points;
  vtkNew<vtkUnsignedCharArray> rim_colours;
  rim_colours->SetNumberOfComponents(3);
  vtkNew<vtkCellArray> rim_lines;
  for (const ScenePatch& sp : spec.patches) {
    const Rgb8 colour = SceneStatusColour(sp.status);
    if (sp.status == kSceneStatusValid) ++info.valid;
    else if (sp.status == kSceneStatusCurvature) ++info.rejected_curvature;
    else if (sp.status == kSceneStatusResidual) ++info.rejected_residual;
    else if (sp.status == kSceneStatusCoverage) ++info.rejected_coverage;
    else ++info.other;
    AppendPatchMesh(sp.patch, colour, spec.patch_grid, spec.patch_offset_m, pixel_per_m, eye, mesh_points,
                    mesh_normals, mesh_colours, mesh_tris, rim_points, rim_colours, rim_lines);
  }
  info.patches = spec.patches.size();
  vtkNew<vtkPolyData> mesh_poly;
  mesh_poly->SetPoints(mesh_points);
  mesh_poly->SetPolys(mesh_tris);
  mesh_poly->GetPointData()->SetNormals(mesh_normals);
  mesh_poly->GetPointData()->SetScalars(mesh_colours);
  vtkNew<vtkPolyDataMapper> mesh_mapper;
  mesh_mapper->SetInputData(mesh_poly);
  mesh_mapper->SetColorModeToDirectScalars();
  mesh_mapper->ScalarVisibilityOn();
  // Pull the surfaces toward the viewer in depth too (beyond the geometric offset above).
  mesh_mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(-2, -4);
  mesh_mapper->AddObserver(vtkCommand::ErrorEvent, on_error);
  vtkNew<vtkActor> mesh_actor;
  mesh_actor->SetMapper(mesh_mapper);
  mesh_actor->GetProperty()->SetAmbient(0.55);
  mesh_actor->GetProperty()->SetDiffuse(0.5);
  mesh_actor->GetProperty()->SetSpecular(0.0);
  vtkNew<vtkPolyData> rim_poly;
  rim_poly->SetPoints(rim_points);
  rim_poly->SetLines(rim_lines);
  rim_poly->GetPointData()->SetScalars(rim_colours);
  vtkNew<vtkPolyDataMapper> rim_mapper;
  rim_mapper->SetInputData(rim_poly);
  rim_mapper->SetColorModeToDirectScalars();
  rim_mapper->ScalarVisibilityOn();
  rim_mapper->SetRelativeCoincidentTopologyLineOffsetParameters(-2, -6);
  rim_mapper->AddObserver(vtkCommand::ErrorEvent, on_error);
  vtkNew<vtkActor> rim_actor;
  rim_actor->SetMapper(rim_mapper);
  rim_actor->GetProperty()->LightingOff();
  rim_actor->GetProperty()->SetLineWidth(2.0f);
  if (!spec.patches.empty()) {
    renderer->AddActor(mesh_actor);
    renderer->AddActor(rim_actor);
  }

  renderer->ResetCameraClippingRange();

  vtkNew<vtkRenderWindow> window;
  window->AddObserver(vtkCommand::ErrorEvent, on_error);
  window->SetDisplayId(display.get());  // Ours (see XDisplay); VTK does not close it.
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // Exact colours at patch edges, and the same pixels every run.
  window->SetSize(spec.width_px, spec.height_px);
  window->AddRenderer(renderer);
  window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->AddObserver(vtkCommand::ErrorEvent, on_error);
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();  // Off-screen: the frame is in the back buffer.
  grab->ShouldRerenderOff();   // It was just rendered; a second Render() would double the cost.
  grab->Update();
  vtkImageData* shot = grab->GetOutput();
  int dims[3] = {0, 0, 0};
  if (shot) shot->GetDimensions(dims);
  if (errors.count > 0)
    throw Error("VTK off-screen rendering failed (" + std::to_string(errors.count) +
                " error(s)), first: " + errors.first);
  if (!shot || dims[0] != spec.width_px || dims[1] != spec.height_px ||
      shot->GetNumberOfScalarComponents() != 3 || shot->GetScalarType() != VTK_UNSIGNED_CHAR)
    throw Error("VTK off-screen rendering failed: the captured image is " + std::to_string(dims[0]) +
                "x" + std::to_string(dims[1]) + ", expected " + std::to_string(spec.width_px) + "x" +
                std::to_string(spec.height_px) + " RGB");

  // VTK's image origin is bottom-left; ours is top-left.
  cv::Mat img(spec.height_px, spec.width_px, CV_8UC3);
  const auto* src = static_cast<const unsigned char*>(shot->GetScalarPointer());
  for (int v = 0; v < spec.height_px; ++v)
    std::copy_n(src + size_t(spec.height_px - 1 - v) * spec.width_px * 3, size_t(spec.width_px) * 3,
                img.ptr<unsigned char>(v));
  DrawLegend(img, spec, info);

  RgbImage out(spec.width_px, spec.height_px);
  for (int v = 0; v < spec.height_px; ++v)
    std::copy_n(img.ptr<unsigned char>(v), size_t(spec.width_px) * 3,
                reinterpret_cast<unsigned char*>(&out(0, v)));
  if (info_out) *info_out = info;
  return out;
}

PatchSceneInfo WritePatchScene(const std::string& png_path, const PatchSceneSpec& spec) {
  if (!EndsWith(png_path, ".png")) ThrowError(png_path, "figure path: expected a name ending in .png");
  PatchSceneInfo info;
  RgbImage img;
  try {
    img = RenderPatchScene(spec, &info);
  } catch (const Error& e) {
    ThrowError(png_path, e.what());
  }
  WriteFigurePng(png_path, img);
  return info;
}

}  // namespace trailpatch
