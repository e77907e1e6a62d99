// Options the annotation commands share (annotate, import-cvat, import-csv,
// validate-annotations): who annotated, the pass of new footsteps and how to validate them.
#pragma once

#include <cstdlib>
#include <string>

#include "trailpatch/annotation/validation.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/error.h"

namespace trailpatch {

// --annotator, else $USER, else "unknown".
inline std::string AnnotatorFrom(const ArgParser& a) {
  const std::string given = a.Get("annotator");
  if (!given.empty()) return given;
  return std::getenv("USER") ? std::getenv("USER") : "unknown";
}

// --pass: a footstep's walk along the trail (annotation.h: pass >= 0).
inline int PassFrom(const ArgParser& a) {
  const long long p = a.GetInt("pass");
  if (p < 0 || p > 1000000) ThrowError("", 0, "--pass", "expected 0 .. 1000000");
  return static_cast<int>(p);
}

// --no-depth and --threads: whether (and on how many threads) frames are decoded to check the
// depth around each footstep. Each command says in its help when it decodes them.
inline void AddValidationOptions(ArgParser* a, const char* no_depth_help, const char* threads_help) {
  a->AddFlag("no-depth", no_depth_help);
  a->AddOption("threads", threads_help, "0");
}

inline AnnotationValidationOptions ValidationOptionsFrom(const ArgParser& a) {
  AnnotationValidationOptions vo;
  vo.check_depth = !a.Flag("no-depth");
  vo.threads = static_cast<int>(a.GetInt("threads"));
  return vo;
}

}  // namespace trailpatch
