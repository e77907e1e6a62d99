// What pcd_header.cc (the header parser) and pcd_codec.cc (the DATA decoders) share. Internal
// to codec/.
#pragma once

#include <string>
#include <string_view>

namespace trailpatch {
namespace pcd_internal {

// A token or line for an error message: at most 40 characters, non-printable ones as '?'.
inline std::string Clip(std::string_view s) {
  std::string out(s.substr(0, 40));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) >= 127) c = '?';
  return out;
}

}  // namespace pcd_internal
}  // namespace trailpatch
