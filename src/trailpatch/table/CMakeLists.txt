# Patch tables (issue 17): `auto`'s output as an SQLite file written frame by frame, readable
# while partial, resumable after a kill. Above pipeline and io; below study.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
trailpatch_add_library(trailpatch_table
  SRCS
    auto_table.cc
    auto_table_read.cc
    sqlite_db.cc
  PUBLIC_DEPS trailpatch_io trailpatch_pipeline trailpatch_util
  PRIVATE_DEPS PkgConfig::SQLITE3)
