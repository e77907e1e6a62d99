// Errors for bad files and bad options (STYLE.md: "an exception carrying the path, the line or
// field, and what was expected; caught once at the CLI, printed as one clear line").
#pragma once

#include <stdexcept>
#include <string>

namespace trailpatch {

// A user-facing error: its what() is one line, "FILE:LINE: FIELD: problem" with the parts that
// are known. Never thrown for a fit that did not converge (those are results, see patch/).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Builds "file:line: field: what" leaving out the parts that are empty / line <= 0.
std::string FormatLocation(const std::string& file, long line, const std::string& field,
                           const std::string& what);

[[noreturn]] void ThrowError(const std::string& file, long line, const std::string& field,
                             const std::string& what);
[[noreturn]] inline void ThrowError(const std::string& file, const std::string& what) {
  ThrowError(file, 0, "", what);
}

// The one way options are refused: throws Error "[file: ][what: ]<why Check failed>" when
// `options.Check(&why)` is false (`what` names the options, e.g. "pipeline options").
template <class Options>
void ThrowIfInvalid(const Options& options, const std::string& what, const std::string& file = "") {
  std::string why;
  if (!options.Check(&why)) ThrowError(file, 0, what, why);
}

}  // namespace trailpatch
