// The option tables (util/option_table.h) of the fit (Step 12) and of the validation (Steps
// 13-15): every field's JSON name, unit and valid range, once. FitOptions::Check and
// ValidationOptions::Check test these ranges (and the few relations between fields); configs
// and outputs read and write the fields through them (pipeline/options.cc, patch/serialize.cc).
#pragma once

#include "trailpatch/patch/fit.h"
#include "trailpatch/util/option_table.h"

namespace trailpatch {

inline constexpr int kMaxCoverageCellsPerAxis = 32;  // Step 15's grid, per axis.

const OptionTableOf<FitOptions>& FitOptionsTable();
const OptionTableOf<ValidationOptions>& ValidationOptionsTable();

}  // namespace trailpatch
