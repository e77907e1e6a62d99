// Patch tables: an array of JSON objects (the patches of an `auto` or `human` output) as one
// NumPy column per leaf field, read with simdjson and no Python object per value.
// Naming: a nested object's field is "parent_child"; an array of up to three values is split
// into "name_x", "name_y", "name_z" (longer ones "name_0", "name_1", ...): pixel -> pixel_x,
// pixel_y; center -> center_x, center_y, center_z. Columns are in first-seen order.
// Types: numbers are int64 when every row has an integer, float64 otherwise, NaN where a row
// lacks the field (a failed fit has no kmin); strings are object arrays of str (None where
// missing); booleans are bool (object with None where missing).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace trailpatch::python {

// `trailpatch auto` (every frame's patches, in frame order) or `trailpatch human` output
// (its patches). Throws Error naming the file for anything else or invalid JSON.
pybind11::dict ReadPatchTable(const std::string& path);
// A `trailpatch auto` table (P.sqlite): the same columns, straight from its rows
// (table_columns.cc).
pybind11::dict ReadAutoTableColumns(const std::string& path);
// The "patches" array of one JSON document in memory (`source` names it in errors).
pybind11::dict PatchTableFromJsonText(const std::string& text, const std::string& source);

}  // namespace trailpatch::python
