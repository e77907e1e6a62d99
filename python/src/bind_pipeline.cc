// The automatic salient-patch pipeline (paper Sec. III) on one frame, its options, and the
// patch tables of its outputs.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>

#include "bindings.h"
#include "columns.h"
#include "py_json.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/pipeline/pipeline.h"
#include "trailpatch/util/error.h"

namespace py = pybind11;

namespace trailpatch::python {
namespace {

// Where errors in options given from Python say they came from (a config file names itself).
constexpr const char* kSource = "PipelineOptions";

void Update(PipelineOptions* o, const py::dict& fields) {
  const Json j = ToJson(fields, "");
  o->UpdateFromJson(JsonReader(j, kSource));
}

// Sets one config key: on a copy, so a bad value raises the config's message and leaves the
// options unchanged.
void SetField(PipelineOptions* o, const char* key, py::handle value) {
  PipelineOptions copy = *o;
  py::dict d;
  d[key] = value;
  Update(&copy, d);
  *o = std::move(copy);
}

// An attribute read from the struct and written through the config reader.
template <typename Get>
void Field(py::class_<PipelineOptions>& c, const char* name, Get get, const std::string& doc) {
  c.def_property(
      name, get, [name](PipelineOptions& o, py::object v) { SetField(&o, name, v); },
      doc.c_str());
}

void CheckOrThrow(const PipelineOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw Error("pipeline options: " + why);  // As `trailpatch auto` says it.
}

void BindOptions(py::module_& m) {
  py::class_<PipelineOptions> c(m, "PipelineOptions", R"doc(
Every parameter of the automatic pipeline (pipeline/options.h). PipelineOptions(profile=
"accurate", **fields) starts from a profile ('accurate' or 'paper') and applies fields with the
keys of a pipeline config JSON (nested sections as dicts, e.g. fit={"center": "ray"}), through
the same reader, checks and messages as `trailpatch auto --config`. to_dict() is the resolved
config `auto` writes into its output; from_json(path) reads a config file.)doc");
  c.def(py::init([](const std::string& profile, py::kwargs fields) {
          // The profile through the reader too, so a bad name gets the config's message.
          Json j = ToJson(fields, "");
          j["profile"] = profile;
          PipelineOptions o;
          o.UpdateFromJson(JsonReader(j, kSource));
          return o;
        }),
        py::arg("profile") = "accurate")
      .def_static("from_json", &PipelineOptions::FromJsonFile, py::arg("path"),
                  "Reads a pipeline config (unknown keys are errors), as --config does.")
      .def("to_dict", [](const PipelineOptions& o) { return ToPython(o.ToJson()); },
           "Every resolved value, as `auto` writes it under \"options\".")
      .def(
          "update",
          [](PipelineOptions& o, py::kwargs fields) {
            PipelineOptions copy = o;  // Unchanged when a field is bad.
            Update(&copy, fields);
            o = std::move(copy);
          },
          "Overrides fields (config keys) in place; a 'profile' key first resets to that profile.")
      .def(
          "apply_thresholds",
          [](PipelineOptions& o, const std::string& path) {
            ApplyThresholds(ThresholdsFile::Read(path).values, &o);
          },
          py::arg("path"),
          "Applies a thresholds file from `trailpatch thresholds` (phi_d, phi_g, kappa), as "
          "`auto --thresholds` does.")
      .def("check", &CheckOrThrow, "Raises trailpatch.Error naming the first invalid field.")
      .def_readonly("profile", &PipelineOptions::profile,
                    "accurate or paper: the profile the options started from (update(profile=...) "
                    "resets to another).")
      .def_readwrite("fit", &PipelineOptions::fit,
                     "The step-12 FitOptions (a reference: options.fit.center = 'ray' changes "
                     "these options; checked by check() and process_frame).")
      .def("__repr__", [](const PipelineOptions& o) {
        return "trailpatch.PipelineOptions(**" + o.ToJson().dump() + ")";
      });
  Field(c, "max_seeds", [](const PipelineOptions& o) { return o.max_seeds; }, "n_s, step 10.");
  Field(c, "seed", [](const PipelineOptions& o) { return o.seed; }, "Random seed of steps 10-11.");
  Field(c, "patch_smoothing_px", [](const PipelineOptions& o) { return o.patch_smoothing_px; },
        "[px] Smoothing of the step-11 points (0: none, the paper).");
  Field(c, "patch_cloud", [](const PipelineOptions& o) { return PatchCloudName(o.patch_cloud); },
        "filtered or raw: the depth steps 11-15 read.");
  Field(c, "don_max_deg", [](const PipelineOptions& o) { return o.saliency.don_max_deg; },
        "[deg] phi_d, step 8.");
  Field(c, "dong_max_deg", [](const PipelineOptions& o) { return o.saliency.dong_max_deg; },
        "[deg] phi_g, step 9.");
  // The config's other sections: a dict copy on read; a dict of fields to override on write.
  for (const char* section :
       {"bilateral", "downsample", "fixation", "normals", "neighbourhood", "validation"})
    Field(c, section, [section](const PipelineOptions& o) { return ToPython(o.ToJson()[section]); },
          std::string("The config's \"") + section +
              "\" object as a dict (a copy: assign a dict of fields to change them).");
}

void BindFrameResult(py::module_& m) {
  py::class_<FrameResult>(m, "FrameResult", R"doc(
The pipeline on one frame: seed counts per step, stage timings and every fitted patch.
to_dict() is the frame's object in `trailpatch auto`'s output; patches_table() its patches as
columns, exactly as read_auto() gives them for that output.)doc")
      .def_readonly("frame", &FrameResult::frame, "The frame's index in its recording.")
      .def_readonly("timestamp_s", &FrameResult::timestamp_s, "Depth timestamp [s].")
      .def_readonly("processed", &FrameResult::processed,
                    "False when the frame has no gravity (skip_reason says why).")
      .def_readonly("skip_reason", &FrameResult::skip_reason, "Why not processed ('' when it was).")
      .def_readonly("gravity", &FrameResult::gravity_in_cam, "Unit gravity in the camera frame.")
      .def_property_readonly(
          "gravity_source", [](const FrameResult& r) { return ToString(r.gravity_source); },
          "imu_orientation, imu_filter, accelerometer, ground_plane or none.")
      .def_readonly("fixation_point", &FrameResult::fixation_point, "[m] Step 5.")
      .def_property_readonly(
          "seeds",
          [](const FrameResult& r) -> py::object {
            return r.processed ? ToPython(SeedCountsToJson(r)) : py::object(py::none());
          },
          "The seeds' fates per step (valid_points_D, in_roi, removed_don, ..., valid), as "
          "`auto` writes them; None when not processed.")
      .def_property_readonly(
          "timings", [](const FrameResult& r) { return ToPython(TimingsToJson(r.timings)); },
          "Wall-clock ms of stage1, stage2_3, stage4 and total; warmup is true on the first "
          "frame a thread ran (its buffers were allocated then).")
      .def_property_readonly(
          "patches",
          [](const FrameResult& r) {
            py::list out;
            for (const auto& p : r.patches) out.append(ToPython(AutoPatchToJson(p)));
            return out;
          },
          "Each fitted patch as the dict `auto` writes (seed raster order).")
      .def("__len__", [](const FrameResult& r) { return r.patches.size(); })
      .def("to_dict", [](const FrameResult& r) { return ToPython(FrameResultToJson(r)); },
           "The frame's object in `auto`'s output (timings are not in it).")
      .def(
          "patches_table",
          [](const FrameResult& r) {
            // The very JSON `auto` writes, so the columns equal read_auto()'s bit for bit.
            Json j = {{"patches", FrameResultToJson(r).value("patches", Json::array())}};
            return PatchTableFromJsonText(j.dump(), "frame " + std::to_string(r.frame));
          },
          "The patches as a dict of NumPy columns (pandas.DataFrame(res.patches_table())); the "
          "columns read_auto() documents.");
}

// The vectors of frames and options from Python, as `trailpatch auto` takes them.
AutoRunOptions RunAutoOptions(const Recording& rec, std::optional<PipelineOptions> options,
                              std::optional<std::vector<long long>> frames, int threads,
                              std::optional<std::string> thresholds) {
  AutoRunOptions o;
  if (options) o.pipeline = *options;
  if (thresholds) o.thresholds = ThresholdsFile::Read(*thresholds);
  if (frames) {
    for (long long i : *frames) {
      if (i < 0 || i >= static_cast<long long>(rec.size()))
        ThrowError("run_auto", 0, "frames",
                   "frame " + std::to_string(i) + " out of range: the recording has " +
                       std::to_string(rec.size()) + " frames");
      o.frames.push_back(static_cast<size_t>(i));
    }
    std::sort(o.frames.begin(), o.frames.end());
    o.frames.erase(std::unique(o.frames.begin(), o.frames.end()), o.frames.end());
    if (o.frames.empty()) ThrowError("run_auto", 0, "frames", "expected at least one frame");
  }
  o.threads = threads;
  o.progress = false;
  o.version = TRAILPATCH_VERSION;
  return o;
}

}  // namespace

void BindPipeline(py::module_& m) {
  BindOptions(m);
  BindFrameResult(m);
  m.def(
      "process_frame",
      [](const Frame& frame, std::optional<PipelineOptions> options) {
        const PipelineOptions o = options ? *options : PipelineOptions();
        CheckOrThrow(o);
        py::gil_scoped_release release;
        return ProcessFrame(frame, o);
      },
      py::arg("frame"), py::arg("options") = py::none(),
      R"doc(Runs the automatic salient-patch pipeline (paper Sec. III, steps 1-15) on one Frame
with PipelineOptions (default: the accurate profile). Deterministic for a seed: the same
patches as `trailpatch auto` on that frame. Releases the GIL (threads run frames in parallel).)doc");

  m.def(
      "run_auto",
      [](const Recording& rec, std::optional<PipelineOptions> options,
         std::optional<std::vector<long long>> frames, int threads,
         std::optional<std::string> thresholds) {
        const AutoRunOptions o = RunAutoOptions(rec, options, frames, threads, thresholds);
        AutoRun r;
        {
          py::gil_scoped_release release;
          r = RunAuto(rec, o);
        }
        return py::make_tuple(ToPython(AutoRunToJson(r)), ToPython(AutoRunTimingsToJson(r)));
      },
      py::arg("recording"), py::arg("options") = py::none(), py::arg("frames") = py::none(),
      py::arg("threads") = 0, py::arg("thresholds") = py::none(),
      R"doc(`trailpatch auto` on a Recording, in C++ on `threads` threads (0 = all cores): returns
(output, timings), the two dicts the CLI writes to P.json and P.timings.json. frames: indices
to process (default all); thresholds: a `trailpatch thresholds` file (--thresholds).)doc");

  m.def("read_auto", &ReadPatchTable, py::arg("path"), R"doc(
The patches of a `trailpatch auto` (every frame's, in frame order; P.json or the P.sqlite
table, same columns and bit-equal numbers) or `trailpatch human` output as a dict of NumPy
columns, read in C++ (no json.load): pandas.DataFrame(tp.read_auto(p)).
Columns: each patch field; arrays split as name_x, name_y[, name_z] (pixel_x, center_z, ...);
int64 for integer fields, float64 with NaN where a patch lacks the field (failed fits), str
objects for names. Raises trailpatch.Error for another file or invalid JSON.)doc");
}

}  // namespace trailpatch::python
