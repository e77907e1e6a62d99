#include <algorithm>
#include <cstdio>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/table/auto_table.h"
#include "trailpatch/table/auto_table_internal.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

using namespace table_internal;

namespace {

// Fills *a, a fresh AutoPatch (the caller's vector keeps its capacity frame after frame: a
// million-patch table is read without a copy or an allocation per patch).
void ReadPatch(const SqliteStatement& s, const FrameResult& r, AutoPatch* a) {
  a->frame = r.frame;
  const int64_t pixel = s.Int(1), codes = s.Int(2);
  a->pixel = {static_cast<float>((pixel & 65535) / 2.0), static_cast<float>((pixel >> 16) / 2.0)};
  PatchFit& fit = a->fit;
  fit.status = static_cast<FitStatus>(codes & 15);
  a->neighbourhood_points = static_cast<int>(s.Int(3));
  fit.iterations = static_cast<int>(s.Int(4));
  a->seed_don_deg = s.Real(5);
  a->seed_dong_deg = s.Real(6);
  if (s.Null(7)) return;
  Patch& q = fit.patch;
  q.surface = static_cast<SurfaceType>((codes >> 4) & 7);
  q.boundary = static_cast<BoundaryType>((codes >> 7) & 3);
  q.k = {s.Real(7), s.Real(8)};
  q.r = {s.Real(9), s.Real(10), s.Real(11)};
  q.c = {s.Real(12), s.Real(13), s.Real(14)};
  q.d = {s.Real(15), s.Real(16)};
  fit.residual_rms_m = s.Real(17);
  fit.coverage_good_cells = static_cast<int>(s.Int(18));
  fit.coverage_cells = static_cast<int>(s.Int(19));
  fit.coverage =
      fit.coverage_cells > 0 ? static_cast<double>(fit.coverage_good_cells) / fit.coverage_cells : 0.0;
  if (FitHasPatch(fit.status) && r.gravity_in_cam.allFinite())
    a->patch_dong_deg = AngleDeg(q.Normal(), -r.gravity_in_cam);
}

FrameResult ReadFrame(const SqliteStatement& f) {
  FrameResult r;
  r.frame = static_cast<size_t>(f.Int(0));
  r.timestamp_s = f.Real(1);
  r.processed = f.Int(2) != 0;
  r.skip_reason = f.Text(3);
  r.gravity_source = GravitySourceFromString(f.Text(4), "", "frames.gravity_source");
  if (r.processed) {
    r.gravity_in_cam = {f.Real(5), f.Real(6), f.Real(7)};
    r.fixation_point = {f.Real(8), f.Real(9), f.Real(10)};
    r.counts.valid_points = static_cast<int>(f.Int(11));
    r.counts.roi_seeds = static_cast<int>(f.Int(12));
    r.counts.no_normal = static_cast<int>(f.Int(13));
    r.counts.removed_don = static_cast<int>(f.Int(14));
    r.counts.removed_dong = static_cast<int>(f.Int(15));
    r.counts.kept = static_cast<int>(f.Int(16));
    r.subsampled_out = static_cast<int>(f.Int(17));
    r.no_neighbourhood = static_cast<int>(f.Int(18));
  }
  return r;
}

constexpr const char* kPatchColumns =
    "SELECT rowid, pixel, codes, neighbourhood_points, iterations, don_deg, dong_deg, kx, ky, rx,"
    " ry, rz, center_x, center_y, center_z, dx, dy, residual_rms_m, coverage_good,"
    " coverage_cells FROM patches";

int IndexBitsOf(SqliteDb* db) {
  const auto bits = Meta(db, "patch_index_bits");
  if (!bits || bits->empty() || bits->find_first_not_of("0123456789") != std::string::npos)
    ThrowError(db->path(), 0, "meta.patch_index_bits", "expected an integer");
  return std::stoi(*bits);
}

}  // namespace

std::optional<FrameResult> ReadAutoTableFrame(const std::string& path, size_t frame) {
  auto db = OpenForRead(path);
  const int bits = IndexBitsOf(db.get());
  SqliteStatement f = db->Prepare("SELECT * FROM frames WHERE frame = ?1");
  f.Bind(1, static_cast<int64_t>(frame));
  if (!f.Step()) return std::nullopt;
  FrameResult r = ReadFrame(f);
  SqliteStatement p = db->Prepare(std::string(kPatchColumns) + " WHERE rowid >= ?1 AND rowid < ?2 ORDER BY rowid");
  p.Bind(1, static_cast<int64_t>(frame << bits));
  p.Bind(2, static_cast<int64_t>((frame + 1) << bits));
  while (p.Step()) ReadPatch(p, r, &r.patches.emplace_back());
  return r;
}

std::vector<std::pair<size_t, size_t>> ReadAutoTablePatchCounts(const std::string& path) {
  auto db = OpenForRead(path);
  std::vector<std::pair<size_t, size_t>> counts;
  SqliteStatement s = db->Prepare("SELECT frame, coalesce(fitted, 0) FROM frames ORDER BY frame");
  while (s.Step()) counts.emplace_back(static_cast<size_t>(s.Int(0)), static_cast<size_t>(s.Int(1)));
  return counts;
}

namespace {
AutoTable ReadTable(const std::string& path, const std::function<void(const FrameResult&)>& frame,
                    const AutoTablePatchFn& patch, bool warn, const AutoTableFrames& range);
}  // namespace

AutoTable ReadAutoTable(const std::string& path, const std::function<void(const FrameResult&)>& frame,
                        bool warn, const AutoTableFrames& range) {
  return ReadTable(path, frame, nullptr, warn, range);
}

AutoTable ReadAutoTableHeader(const std::string& path) {
  return ReadTable(path, nullptr, nullptr, false, AutoTableFrames{0, 0});
}

AutoTable ReadAutoTablePatches(const std::string& path, const AutoTablePatchFn& patch, bool warn,
                               const AutoTableFrames& range) {
  return ReadTable(path, nullptr, patch, warn, range);
}

namespace {

// Both readers: frame by frame (each with its patches), or patch by patch through one reused
// AutoPatch (no allocation or zeroing per patch: the way through a million-patch table).
AutoTable ReadTable(const std::string& path, const std::function<void(const FrameResult&)>& frame,
                    const AutoTablePatchFn& patch, bool warn, const AutoTableFrames& range) {
  auto db = OpenForRead(path);
  AutoTable t;
  AutoRun& run = t.run;
  const auto version = Meta(db.get(), "version");
  run.version = version.value_or("");
  const Json input = MetaJson(db.get(), "input");
  const JsonReader in(input, path + " meta.input");
  run.input = {in["recording"].String(), in["format"].String(), in["content_hash"].String(),
               static_cast<size_t>(in["frames_in_recording"].Integer())};
  const Json options = MetaJson(db.get(), "options");
  run.options.UpdateFromJson(JsonReader(options, path + " meta.options"));
  const Json thresholds = MetaJson(db.get(), "thresholds");
  if (!thresholds.is_null()) run.thresholds = ThresholdsFile::FromJson(JsonReader(thresholds, path + " meta.thresholds"));
  const int bits = IndexBitsOf(db.get());
  const auto requested = Meta(db.get(), "frames_requested").value_or("");
  t.complete = Meta(db.get(), "complete").has_value();

  AutoRunSummary& s = run.summary;
  {
    SqliteStatement b = db->Prepare("SELECT frame, error FROM bad_frames ORDER BY frame");
    while (b.Step()) run.bad_frames.push_back({static_cast<size_t>(b.Int(0)), b.Text(1)});
  }
  SqliteStatement f = db->Prepare("SELECT * FROM frames WHERE frame >= ?1 AND frame < ?2 ORDER BY frame");
  f.Bind(1, static_cast<int64_t>(range.first));
  f.Bind(2, static_cast<int64_t>(std::min<size_t>(range.end, size_t{1} << 40)));
  SqliteStatement p = db->Prepare(std::string(kPatchColumns) + " WHERE rowid >= ?1 AND rowid < ?2 ORDER BY rowid");
  p.Bind(1, static_cast<int64_t>(std::min<size_t>(range.first, size_t{1} << 40) << bits));
  p.Bind(2, static_cast<int64_t>(std::min<size_t>(range.end, size_t{1} << 40) << bits));
  bool more_patches = p.Step();
  size_t frames = 0;
  std::vector<AutoPatch> buffer;
  AutoPatch scratch;
  while (f.Step()) {
    FrameResult r = ReadFrame(f);
    r.patches.swap(buffer);
    r.patches.clear();
    while (more_patches && static_cast<size_t>(p.Int(0) >> bits) < r.frame) more_patches = p.Step();
    while (more_patches && static_cast<size_t>(p.Int(0) >> bits) == r.frame) {
      if (patch) {
        scratch.fit.patch = Patch();
        scratch.fit.residual_rms_m = scratch.fit.coverage = scratch.patch_dong_deg = 0;
        ReadPatch(p, r, &scratch);
        s.Add(scratch.fit.status);
        patch(r, scratch);
      } else {
        ReadPatch(p, r, &r.patches.emplace_back());
      }
      more_patches = p.Step();
    }
    ++frames;
    if (r.processed) {
      ++s.frames_processed;
      for (const auto& a : r.patches) s.Add(a.fit.status);
    } else {
      ++s.frames_without_gravity;
    }
    if (frame) frame(r);
    buffer.swap(r.patches);
  }
  s.bad_frames = run.bad_frames.size();
  t.frames_done = frames + run.bad_frames.size();
  // frames_requested: the count of the ranges.
  size_t n = 0;
  for (const std::string& part : Split(requested, ',')) {
    if (part.empty()) continue;
    const size_t dash = part.find('-');
    n += dash == std::string::npos ? 1 : std::stoul(part.substr(dash + 1)) - std::stoul(part.substr(0, dash)) + 1;
  }
  s.frames_requested = n;
  if (!t.complete && warn)
    std::fprintf(stderr, "warning: %s: the run did not finish: it holds %zu of %zu requested frames "
                 "(continue it with trailpatch auto ... --resume)\n", path.c_str(), t.frames_done, n);
  return t;
}

}  // namespace
}  // namespace trailpatch
