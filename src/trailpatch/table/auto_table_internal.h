// Helpers the table's writer (auto_table.cc) and reader (auto_table_read.cc) share: the meta
// table, the JSON texts it holds, opening for reading. Internal to the table module.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/table/sqlite_db.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch::table_internal {

constexpr int kFitStatuses = 9, kSurfaces = 5, kBoundaries = 3;

// meta's texts: the input identity and thresholds as P.json has them, the requested frames as
// ranges ("0-299,400").
std::string InputJson(const AutoRunInput& in);
std::string ThresholdsJson(const AutoRun& run);
std::string FrameRanges(const std::vector<size_t>& frames);

void SetMeta(SqliteDb* db, const std::string& key, const std::string& value);
std::optional<std::string> Meta(SqliteDb* db, const std::string& key);
Json MetaJson(SqliteDb* db, const std::string& key);  // Parsed; throws naming meta.KEY.
// Opens an auto table for reading (a cut-off last transaction is rolled back); throws one line
// naming the file for anything else.
std::unique_ptr<SqliteDb> OpenForRead(const std::string& path);

}  // namespace trailpatch::table_internal
