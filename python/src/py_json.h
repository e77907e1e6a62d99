// nlohmann::json <-> Python objects, for the dicts the module returns (`info()`, `to_dict()`)
// and the keyword arguments it reads through the library's own JSON readers (so options
// from Python are validated by the same code, with the same messages, as a config file).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "trailpatch/util/json_io.h"

namespace trailpatch::python {

pybind11::object ToPython(const Json& j);
// Throws Error naming `field` for an object that has no JSON form. NumPy scalars and arrays
// become numbers and lists.
Json ToJson(pybind11::handle o, const std::string& field);

}  // namespace trailpatch::python
