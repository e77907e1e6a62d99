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
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "trailpatch/report/figures.h"
#include "trailpatch/report/scene_internal.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

// Xlib last: it defines macros (Status, None, Success, Bool, ...) that clash with Eigen and VTK
// identifiers if they come after it.
#include <X11/Xlib.h>

namespace trailpatch {
namespace {

using report_internal::PatchMeshArrays;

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
      {SceneStatusColour(FitStatus::kOk), "valid (" + std::to_string(info.valid) + ")"},
      {SceneStatusColour(FitStatus::kRejectedCurvature),
       "rejected: curvature (" + std::to_string(info.rejected_curvature) + ")"},
      {SceneStatusColour(FitStatus::kRejectedResidual),
       "rejected: residual (" + std::to_string(info.rejected_residual) + ")"},
      {SceneStatusColour(FitStatus::kRejectedCoverage),
       "rejected: coverage (" + std::to_string(info.rejected_coverage) + ")"}};
  if (info.other > 0)
    entries.push_back({SceneStatusColour(FitStatus::kTooFewPoints), "other (" + std::to_string(info.other) + ")"});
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

Rgb8 SceneStatusColour(FitStatus status) {
  const StatusColour c = ColourOfStatus(status);
  return {c.r, c.g, c.b};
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

namespace {

// The cloud: finite points after the stride, coloured by the registered RGB or grey by depth.
void SceneCloud(const PatchSceneSpec& spec, std::vector<Eigen::Vector3f>* pts_out, std::vector<Rgb8>* cols_out) {
  std::vector<Eigen::Vector3f>& pts = *pts_out;
  std::vector<Rgb8>& cols = *cols_out;
  pts.reserve(spec.cloud.points.size() / (spec.stride * spec.stride) + 1);
  for (int v = 0; v < spec.cloud.height; v += spec.stride)
    for (int u = 0; u < spec.cloud.width; u += spec.stride) {
      const Eigen::Vector3f& p = spec.cloud.at(u, v);
      if (!p.allFinite()) continue;
      pts.push_back(p);
      if (!spec.rgb.empty()) cols.push_back(spec.rgb(u, v));
    }
  if (!spec.rgb.empty() || pts.empty()) return;
  // Near points dark, far ones fading toward the white background (aerial perspective), over
  // the 2nd..98th depth percentiles so a few far returns do not wash everything out.
  std::vector<float> z(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) z[i] = pts[i].z();
  const float z0 = report_internal::PercentileOf(z, 0.02);
  const float z1 = std::max(report_internal::PercentileOf(z, 0.98), z0 + 1e-3f);
  cols.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const double t = std::clamp((pts[i].z() - z0) / double(z1 - z0), 0.0, 1.0);
    const auto g = static_cast<uint8_t>(std::lround(60 + 140 * t));
    cols[i] = Rgb8{g, g, g};
  }
}

// What the camera looks at: the cloud's median point, else the patches' mean centre.
Eigen::Vector3d SceneFocalPoint(const PatchSceneSpec& spec, const std::vector<Eigen::Vector3f>& pts) {
  if (!pts.empty()) return report_internal::MedianPoint(pts);
  if (spec.patches.empty()) return Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d focal = Eigen::Vector3d::Zero();
  for (const ScenePatch& p : spec.patches) focal += p.patch.c;
  return focal / double(spec.patches.size());
}

// Camera (see PatchSceneSpec): from eye0, behind and above the depth camera, toward the focal
// point, then turned by the spec's azimuth and elevation; the view angle fitted when asked.
void PlaceCamera(const PatchSceneSpec& spec, const Eigen::Vector3d& eye0, const Eigen::Vector3d& focal,
                 const Eigen::Vector3d& up, const std::vector<Eigen::Vector3f>& pts, vtkCamera* camera,
                 PatchSceneInfo* info) {
  camera->SetPosition(eye0.x(), eye0.y(), eye0.z());
  camera->SetFocalPoint(focal.x(), focal.y(), focal.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  camera->Azimuth(spec.azimuth_deg);
  camera->Elevation(spec.elevation_deg);
  camera->OrthogonalizeViewUp();
  info->view_angle_deg =
      spec.view_angle_deg > 0 ? spec.view_angle_deg : report_internal::FitViewAngleDeg(*camera, pts, spec);
  camera->SetViewAngle(info->view_angle_deg);
  double p[3];
  camera->GetPosition(p);
  info->camera_position = Eigen::Vector3d(p[0], p[1], p[2]);
  info->focal_point = focal;
}

// A mapper of `poly` drawing its own RGB colours, reporting errors to `on_error`.
vtkSmartPointer<vtkPolyDataMapper> DirectColourMapper(vtkPolyData* poly, vtkCallbackCommand* on_error) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  mapper->AddObserver(vtkCommand::ErrorEvent, on_error);
  return mapper.Get();
}

// Cloud actor: unlit points in their own colours.
vtkSmartPointer<vtkActor> CloudActor(const std::vector<Eigen::Vector3f>& pts, const std::vector<Rgb8>& cols,
                                     int point_size_px, vtkCallbackCommand* on_error) {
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
  vtkNew<vtkActor> cloud_actor;
  cloud_actor->SetMapper(DirectColourMapper(cloud_poly, on_error));
  cloud_actor->GetProperty()->SetPointSize(float(point_size_px));
  cloud_actor->GetProperty()->LightingOff();
  return cloud_actor.Get();
}

// Patch actors: one mesh of all surfaces (lit, so curvature reads as shading; lighting scales
// the intensity only, keeping each status' hue) and one of their rims (unlit lines). Counts the
// statuses into *info. Adds nothing when there are no patches.
void AddPatchActors(const PatchSceneSpec& spec, const Eigen::Vector3d& eye, double pixel_per_m,
                    vtkCallbackCommand* on_error, vtkRenderer* renderer, PatchSceneInfo* info) {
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
  const PatchMeshArrays arrays{mesh_points, mesh_normals, mesh_colours, mesh_tris, rim_points, rim_colours, rim_lines};
  for (const ScenePatch& sp : spec.patches) {
    const Rgb8 colour = SceneStatusColour(sp.status);
    switch (sp.status) {
      case FitStatus::kOk: ++info->valid; break;
      case FitStatus::kRejectedCurvature: ++info->rejected_curvature; break;
      case FitStatus::kRejectedResidual: ++info->rejected_residual; break;
      case FitStatus::kRejectedCoverage: ++info->rejected_coverage; break;
      default: ++info->other; break;
    }
    report_internal::AppendPatchMesh(sp.patch, colour, spec.patch_grid, spec.patch_offset_m, pixel_per_m, eye,
                                     arrays);
  }
  info->patches = spec.patches.size();
  if (spec.patches.empty()) return;
  vtkNew<vtkPolyData> mesh_poly;
  mesh_poly->SetPoints(mesh_points);
  mesh_poly->SetPolys(mesh_tris);
  mesh_poly->GetPointData()->SetNormals(mesh_normals);
  mesh_poly->GetPointData()->SetScalars(mesh_colours);
  vtkSmartPointer<vtkPolyDataMapper> mesh_mapper = DirectColourMapper(mesh_poly, on_error);
  // Pull the surfaces toward the viewer in depth too (beyond the geometric offset above).
  mesh_mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(-2, -4);
  vtkNew<vtkActor> mesh_actor;
  mesh_actor->SetMapper(mesh_mapper);
  mesh_actor->GetProperty()->SetAmbient(0.55);
  mesh_actor->GetProperty()->SetDiffuse(0.5);
  mesh_actor->GetProperty()->SetSpecular(0.0);
  vtkNew<vtkPolyData> rim_poly;
  rim_poly->SetPoints(rim_points);
  rim_poly->SetLines(rim_lines);
  rim_poly->GetPointData()->SetScalars(rim_colours);
  vtkSmartPointer<vtkPolyDataMapper> rim_mapper = DirectColourMapper(rim_poly, on_error);
  rim_mapper->SetRelativeCoincidentTopologyLineOffsetParameters(-2, -6);
  vtkNew<vtkActor> rim_actor;
  rim_actor->SetMapper(rim_mapper);
  rim_actor->GetProperty()->LightingOff();
  rim_actor->GetProperty()->SetLineWidth(2.0f);
  renderer->AddActor(mesh_actor);
  renderer->AddActor(rim_actor);
}

// Renders off-screen on `display` and reads the frame back, top row first (VTK's image origin
// is bottom-left; ours is top-left). Throws Error when VTK reported an error or the image is
// not what was asked for.
cv::Mat RenderOffScreen(const PatchSceneSpec& spec, Display* display, vtkRenderer* renderer,
                        vtkCallbackCommand* on_error, const VtkErrors& errors) {
  vtkNew<vtkRenderWindow> window;
  window->AddObserver(vtkCommand::ErrorEvent, on_error);
  window->SetDisplayId(display);  // Ours (see XDisplay); VTK does not close it.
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
  cv::Mat img(spec.height_px, spec.width_px, CV_8UC3);
  const auto* src = static_cast<const unsigned char*>(shot->GetScalarPointer());
  for (int v = 0; v < spec.height_px; ++v)
    std::copy_n(src + size_t(spec.height_px - 1 - v) * spec.width_px * 3, size_t(spec.width_px) * 3,
                img.ptr<unsigned char>(v));
  return img;
}

}  // namespace

RgbImage RenderPatchScene(const PatchSceneSpec& spec, PatchSceneInfo* info_out) {
  ThrowIfInvalid(spec, "patch scene");
  PatchSceneInfo info;
  std::vector<Eigen::Vector3f> pts;
  std::vector<Rgb8> cols;
  SceneCloud(spec, &pts, &cols);
  info.points = pts.size();

  // Camera (see PatchSceneSpec): from behind and above the depth camera toward the cloud's
  // median point.
  const Eigen::Vector3d up = spec.up_in_cam.normalized();
  const Eigen::Vector3d focal = SceneFocalPoint(spec, pts);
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
  PlaceCamera(spec, eye0, focal, up, pts, renderer->GetActiveCamera(), &info);
  // The default light kit's headlight keeps the patches' shading independent of the pose.
  renderer->SetAutomaticLightCreation(true);
  renderer->SetTwoSidedLighting(true);
  // Size of one picture pixel at unit distance [m/m]: the patch offset grows with it (below).
  const double pixel_per_m =
      2.0 * std::tan(info.view_angle_deg * kPi / 360.0) / double(spec.height_px);

  if (!pts.empty()) renderer->AddActor(CloudActor(pts, cols, spec.point_size_px, on_error));
  AddPatchActors(spec, info.camera_position, pixel_per_m, on_error, renderer, &info);
  renderer->ResetCameraClippingRange();

  cv::Mat img = RenderOffScreen(spec, display.get(), renderer, on_error, errors);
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
