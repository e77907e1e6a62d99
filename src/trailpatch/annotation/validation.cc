#include "trailpatch/annotation/validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

std::string Px(const Eigen::Vector2d& p) {
  return "(" + FormatDouble(p.x()) + ", " + FormatDouble(p.y()) + ")";
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

bool PixelInside(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.y() >= -0.5 && p.x() < width - 0.5 && p.y() < height - 0.5;
}

// `only_earlier`: report a duplicate pair once, on the later id (file validation); the annotator
// wants it on both.
void CheckFootstep(const Footstep& f, const std::vector<Footstep>& all, const Recording& recording,
                   const DepthImage* depth, const AnnotationValidationOptions& o, bool only_earlier,
                   std::vector<ValidationMessage>* out) {
  auto add = [&](ValidationSeverity s, const std::string& field, const std::string& text) {
    out->push_back({s, f.id, field, text});
  };
  const long long n = static_cast<long long>(recording.size());
  const bool frame_ok = f.frame >= 0 && f.frame < n;
  if (!frame_ok)
    add(ValidationSeverity::kError, "frame",
        "frame " + std::to_string(f.frame) + " does not exist (the recording has " +
            std::to_string(n) + " frames, 0.." + std::to_string(n - 1) + ")");
  const int w = recording.intrinsics().width, h = recording.intrinsics().height;
  const bool inside = PixelInside(f.pixel, w, h);
  if (!inside)
    add(ValidationSeverity::kError, "pixel",
        Px(f.pixel) + " is outside the " + std::to_string(w) + "x" + std::to_string(h) +
            " image (expected -0.5 <= u < " + FormatDouble(w - 0.5) + " and -0.5 <= v < " +
            FormatDouble(h - 0.5) + ")");
  for (const Footstep& g : all) {
    if (g.id == f.id || g.frame != f.frame) continue;
    if (only_earlier && g.id > f.id) continue;
    const double d = (g.pixel - f.pixel).norm();
    if (!(d <= o.duplicate_radius_px)) continue;
    const bool same = g.subject == f.subject && g.pass == f.pass;
    add(same ? ValidationSeverity::kError : ValidationSeverity::kWarning, "pixel",
        "duplicate: " + Fixed(d, 1) + " px from footstep " + std::to_string(g.id) +
            " on the same frame" +
            (same ? " with the same subject and pass" : " (different subject or pass)"));
  }
  if (frame_ok) {
    const double t = recording.entry(static_cast<size_t>(f.frame)).timestamp_s;
    if (!(std::abs(t - f.timestamp_s) <= o.timestamp_tolerance_s))
      add(ValidationSeverity::kWarning, "timestamp",
          FormatDouble(f.timestamp_s) + " s differs from frame " + std::to_string(f.frame) +
              "'s timestamp " + FormatDouble(t) + " s");
  }
  if (f.foot == Foot::kUnknown) add(ValidationSeverity::kWarning, "foot", "unknown (expected left or right)");
  if (depth && !depth->empty() && inside) {
    // The pixel whose square holds the point (centres at integers: floor(x + 0.5)).
    const int u = static_cast<int>(std::floor(f.pixel.x() + 0.5));
    const int v = static_cast<int>(std::floor(f.pixel.y() + 0.5));
    const int r = o.depth_window_radius_px;
    int valid = 0, total = 0;
    for (int y = v - r; y <= v + r; ++y)
      for (int x = u - r; x <= u + r; ++x) {
        if (!depth->Contains(x, y)) continue;
        ++total;
        valid += std::isfinite((*depth)(x, y)) && (*depth)(x, y) > 0;
      }
    const bool centre = depth->Contains(u, v) && std::isfinite((*depth)(u, v));
    const double fraction = total > 0 ? static_cast<double>(valid) / total : 0.0;
    if (!centre || fraction < o.min_valid_depth_fraction)
      add(ValidationSeverity::kWarning, "depth",
          std::string(centre ? "" : "no valid depth at the pixel; ") + std::to_string(valid) +
              " of " + std::to_string(total) + " pixels within " + std::to_string(r) +
              " px have valid depth");
  }
}

void Count(AnnotationValidationReport* r) {
  r->errors = r->warnings = 0;
  for (const auto& m : r->messages) (m.severity == ValidationSeverity::kError ? r->errors : r->warnings)++;
}

}  // namespace

std::string ValidationMessage::ToString(const std::string& file) const {
  std::string s = severity == ValidationSeverity::kError ? "error: " : "warning: ";
  if (!file.empty()) s += file + ": ";
  if (footstep_id > 0) s += "footstep " + std::to_string(footstep_id) + ": ";
  if (!field.empty()) s += field + ": ";
  return s + text;
}

bool AnnotationValidationOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(duplicate_radius_px >= 0)) return fail("duplicate_radius_px must be >= 0");
  if (depth_window_radius_px < 0 || depth_window_radius_px > 50)
    return fail("depth_window_radius_px must be in [0, 50]");
  if (!(min_valid_depth_fraction >= 0 && min_valid_depth_fraction <= 1))
    return fail("min_valid_depth_fraction must be in [0, 1]");
  if (!(timestamp_tolerance_s >= 0)) return fail("timestamp_tolerance_s must be >= 0");
  return true;
}

std::vector<int> AnnotationValidationReport::FootstepsWithErrors() const {
  std::vector<int> ids;
  for (const auto& m : messages)
    if (m.severity == ValidationSeverity::kError && m.footstep_id > 0) ids.push_back(m.footstep_id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

std::vector<ValidationMessage> ValidateFootstep(const Footstep& footstep,
                                                const std::vector<Footstep>& all,
                                                const Recording& recording,
                                                const DepthImage* depth,
                                                const AnnotationValidationOptions& options) {
  std::vector<ValidationMessage> out;
  CheckFootstep(footstep, all, recording, depth, options, false, &out);
  return out;
}

AnnotationValidationReport ValidateAnnotations(const AnnotationFile& a, const Recording& recording,
                                     const AnnotationValidationOptions& options) {
  AnnotationValidationReport report;
  const std::string hash = RecordingContentHash(recording);
  if (hash != a.recording.content_hash)
    report.messages.push_back(
        {options.hash_mismatch_is_error ? ValidationSeverity::kError : ValidationSeverity::kWarning, 0, "recording",
         "content hash " + a.recording.content_hash + " does not match the recording " +
             recording.path() + " (" + hash + "): the footsteps may belong to another recording" +
             (options.hash_mismatch_is_error ? " (--force to accept)" : "")});

  // Decode each annotated frame once; frames are independent so they decode in parallel, and
  // results are stored by index so the messages do not depend on the thread count.
  std::vector<long long> frames;
  for (const auto& f : a.footsteps)
    if (f.frame >= 0 && f.frame < static_cast<long long>(recording.size())) frames.push_back(f.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  std::vector<FrameReadResult> decoded(options.check_depth ? frames.size() : 0);
  if (options.check_depth)
    ParallelFor(frames.size(), options.threads,
                [&](size_t i) { decoded[i] = recording.TryRead(static_cast<size_t>(frames[i])); });
  auto depth_of = [&](long long frame) -> const FrameReadResult* {
    if (!options.check_depth) return nullptr;
    const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
    if (it == frames.end() || *it != frame) return nullptr;
    return &decoded[static_cast<size_t>(it - frames.begin())];
  };

  for (const Footstep& f : a.footsteps) {
    const FrameReadResult* r = depth_of(f.frame);
    if (r && !r->ok)
      report.messages.push_back({ValidationSeverity::kWarning, f.id, "frame",
                                 "frame " + std::to_string(f.frame) +
                                     " could not be read, depth not checked: " + r->error});
    CheckFootstep(f, a.footsteps, recording, r && r->ok ? &r->frame.depth_m : nullptr, options,
                  true, &report.messages);
  }
  std::stable_sort(report.messages.begin(), report.messages.end(),
                   [](const ValidationMessage& x, const ValidationMessage& y) {
                     return x.footstep_id < y.footstep_id;
                   });
  Count(&report);
  return report;
}

}  // namespace trailpatch
