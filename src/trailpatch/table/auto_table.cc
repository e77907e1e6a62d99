#include "trailpatch/table/auto_table.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/table/auto_table_internal.h"
#include "trailpatch/table/sqlite_db.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace table_internal {

std::string InputJson(const AutoRunInput& in) {
  return DumpJson(Json{{"recording", in.recording},
                       {"format", in.format},
                       {"content_hash", in.content_hash},
                       {"frames_in_recording", in.frames_in_recording}});
}
std::string ThresholdsJson(const AutoRun& run) {
  return DumpJson(run.thresholds ? run.thresholds->ToJson() : Json(nullptr));
}
// The requested frames as ranges ("0-299,400"): short for any recording length.
std::string FrameRanges(const std::vector<size_t>& f) {
  std::string s;
  for (size_t i = 0; i < f.size();) {
    size_t j = i;
    while (j + 1 < f.size() && f[j + 1] == f[j] + 1) ++j;
    if (!s.empty()) s += ',';
    s += std::to_string(f[i]);
    if (j > i) s += '-' + std::to_string(f[j]);
    i = j + 1;
  }
  return s;
}

void SetMeta(SqliteDb* db, const std::string& key, const std::string& value) {
  SqliteStatement s = db->Prepare("INSERT OR REPLACE INTO meta VALUES (?1, ?2)");
  s.Bind(1, key);
  s.Bind(2, value);
  s.Run();
}

std::optional<std::string> Meta(SqliteDb* db, const std::string& key) {
  SqliteStatement s = db->Prepare("SELECT value FROM meta WHERE key = ?1");
  s.Bind(1, key);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

// Opens a table for reading; a cut-off last transaction is rolled back (needs write access to
// the folder), so the table opens at its last complete frame.
std::unique_ptr<SqliteDb> OpenForRead(const std::string& path) {
  if (!std::filesystem::exists(path)) ThrowError(path, "no such table");
  if (!IsSqliteFile(path)) ThrowError(path, "not an SQLite table (expected a trailpatch auto table)");
  const bool writable = access(path.c_str(), W_OK) == 0;
  auto db = std::make_unique<SqliteDb>(path, writable ? SqliteDb::Mode::kReadWrite : SqliteDb::Mode::kReadOnly);
  if (!db->HasTable("meta")) ThrowError(path, "holds no trailpatch auto table (no meta table)");
  const auto format = Meta(db.get(), "format");
  if (!format) ThrowError(path, "meta: missing format (the run was killed before it began)");
  if (*format != kAutoTableFormat)
    ThrowError(path, 0, "meta.format", "expected '" + std::string(kAutoTableFormat) + "', got '" + *format + "'");
  return db;
}

Json MetaJson(SqliteDb* db, const std::string& key) {
  const auto text = Meta(db, key);
  if (!text) ThrowError(db->path(), 0, "meta." + key, "missing");
  return ParseJson(*text, db->path() + " meta." + key);
}


}  // namespace table_internal

using namespace table_internal;

namespace {

// The patches' packed integers. codes: fit status (bits 0-3), surface (4-6), boundary (7-8).
// pixel: twice the full-resolution pixel (an integer: seeds sit at block centres), x + 65536 y.
int64_t Codes(const PatchFit& f) {
  return static_cast<int64_t>(f.status) | static_cast<int64_t>(f.patch.surface) << 4 |
         static_cast<int64_t>(f.patch.boundary) << 7;
}
int64_t TwicePixel(float v, const char* axis) {
  const double twice = 2.0 * static_cast<double>(v);
  if (!(twice >= 0 && twice < 65536) || twice != static_cast<double>(static_cast<int64_t>(twice)))
    throw Error(std::string("auto table: pixel ") + axis + " " + std::to_string(v) +
                " is not a multiple of 0.5 in [0, 32768)");
  return static_cast<int64_t>(twice);
}

// Bits of the rowid below the frame: enough for max_seeds patches per frame.
int IndexBits(int max_seeds) {
  int bits = 1;
  while ((int64_t{1} << bits) < max_seeds) ++bits;
  return bits;
}


constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE names(kind TEXT NOT NULL, code INTEGER NOT NULL, name TEXT NOT NULL,
                   PRIMARY KEY(kind, code));
CREATE TABLE frames(frame INTEGER PRIMARY KEY, timestamp_s REAL NOT NULL,
  processed INTEGER NOT NULL, skip_reason TEXT, gravity_source TEXT NOT NULL,
  gravity_x REAL, gravity_y REAL, gravity_z REAL, fixation_x REAL, fixation_y REAL, fixation_z REAL,
  valid_points_D INTEGER, in_roi INTEGER, removed_no_normal INTEGER, removed_don INTEGER,
  removed_dong INTEGER, salient INTEGER, removed_subsample INTEGER,
  removed_no_neighbourhood INTEGER, fitted INTEGER, valid INTEGER, rejected_curvature INTEGER,
  rejected_residual INTEGER, rejected_coverage INTEGER, fit_failed INTEGER);
CREATE TABLE bad_frames(frame INTEGER PRIMARY KEY, error TEXT NOT NULL);
CREATE TABLE patches(pixel INTEGER NOT NULL, codes INTEGER NOT NULL,
  neighbourhood_points INTEGER NOT NULL, iterations INTEGER NOT NULL,
  don_deg REAL NOT NULL, dong_deg REAL NOT NULL,
  kx REAL, ky REAL, rx REAL, ry REAL, rz REAL, center_x REAL, center_y REAL, center_z REAL,
  dx REAL, dy REAL, residual_rms_m REAL, coverage_good INTEGER, coverage_cells INTEGER);
)sql";

// patch_view: P.json's patch keys from the packed columns. kmin, kmax, coverage and the pixel
// are exact; normal (Exp(r) by Rodrigues' formula) and patch_dong_deg are SQLite's arithmetic
// (within ~1e-15 of P.json's; the C++ and Python readers recompute them exactly).
// CASE expr WHEN code THEN 'name' ... END: names without a join per row.
template <typename Enum>
std::string NameCase(const std::string& expr, int count, const char* (*name)(Enum)) {
  std::string sql = "CASE " + expr;
  for (int c = 0; c < count; ++c)
    sql += " WHEN " + std::to_string(c) + " THEN '" + name(static_cast<Enum>(c)) + "'";
  return sql + " END";
}

std::string ViewSql(int bits) {
  const std::string b = std::to_string(bits);
  return R"sql(
CREATE VIEW patch_view AS SELECT
  n.id >> )sql" + b + R"sql( AS frame, n.id & ((1 << )sql" + b + R"sql() - 1) AS seed_index,
  (n.pixel & 65535) / 2.0 AS pixel_x, (n.pixel >> 16) / 2.0 AS pixel_y,
  )sql" + NameCase("n.codes & 15", kFitStatuses, VerdictName) + R"sql( AS status,
  )sql" + NameCase("n.codes & 15", kFitStatuses, FitStatusName) + R"sql( AS fit_status,
  n.don_deg, n.dong_deg, n.neighbourhood_points,
  n.iterations, min(n.kx, n.ky) AS kmin, max(n.kx, n.ky) AS kmax, n.kx, n.ky, n.rx, n.ry, n.rz,
  n.center_x, n.center_y, n.center_z, n.dx, n.dy,
  CASE WHEN n.kx IS NULL THEN NULL ELSE )sql" + NameCase("(n.codes >> 4) & 7", kSurfaces, SurfaceTypeName) + R"sql( END AS surface,
  CASE WHEN n.kx IS NULL THEN NULL ELSE )sql" + NameCase("(n.codes >> 7) & 3", kBoundaries, BoundaryTypeName) + R"sql( END AS boundary,
  n.residual_rms_m,
  CASE WHEN n.kx IS NULL THEN NULL
       WHEN n.coverage_cells > 0 THEN CAST(n.coverage_good AS REAL) / n.coverage_cells
       ELSE 0.0 END AS coverage,
  n.nx AS normal_x, n.ny AS normal_y, n.nz AS normal_z,
  degrees(acos(max(-1.0, min(1.0, -(n.nx * f.gravity_x + n.ny * f.gravity_y + n.nz * f.gravity_z)
    / sqrt(f.gravity_x * f.gravity_x + f.gravity_y * f.gravity_y + f.gravity_z * f.gravity_z)))))
    AS patch_dong_deg
FROM (SELECT q.*,
        CASE WHEN q.t = 0 THEN 0.0 ELSE sin(q.t) * q.ry / q.t + (1 - cos(q.t)) * q.rz * q.rx / (q.t * q.t) END AS nx,
        CASE WHEN q.t = 0 THEN 0.0 ELSE -sin(q.t) * q.rx / q.t + (1 - cos(q.t)) * q.rz * q.ry / (q.t * q.t) END AS ny,
        CASE WHEN q.t = 0 THEN 1.0 ELSE cos(q.t) + (1 - cos(q.t)) * q.rz * q.rz / (q.t * q.t) END AS nz
      FROM (SELECT rowid AS id, *, sqrt(rx * rx + ry * ry + rz * rz) AS t FROM patches) q) n
JOIN frames f ON f.frame = n.id >> )sql" + b + R"sql(;
)sql";
}

void InsertNames(SqliteDb* db) {
  SqliteStatement s = db->Prepare("INSERT INTO names VALUES (?1, ?2, ?3)");
  auto add = [&](const char* kind, int code, const std::string& name) {
    s.Bind(1, std::string(kind));
    s.Bind(2, int64_t{code});
    s.Bind(3, name);
    s.Run();
  };
  for (int c = 0; c < kFitStatuses; ++c) {
    add("fit_status", c, FitStatusName(static_cast<FitStatus>(c)));
    add("status", c, VerdictName(static_cast<FitStatus>(c)));
  }
  for (int c = 0; c < kSurfaces; ++c) add("surface", c, SurfaceTypeName(static_cast<SurfaceType>(c)));
  for (int c = 0; c < kBoundaries; ++c) add("boundary", c, BoundaryTypeName(static_cast<BoundaryType>(c)));
}

// The writer's settings: no fsync (a killed process loses nothing the OS has; README says what
// a power cut does), a rollback journal so every frame's transaction is all or nothing.
void WriterPragmas(SqliteDb* db) {
  db->Exec("PRAGMA journal_mode = TRUNCATE; PRAGMA synchronous = OFF;");
}


}  // namespace

bool IsTablePath(const std::string& path) {
  if (EndsWith(path, ".h5") || EndsWith(path, ".hdf5"))
    throw Error(path + ": HDF5 is not written (measured and not chosen, README \"Output formats\"); "
                "use .sqlite or .json");
  return EndsWith(path, ".sqlite") || EndsWith(path, ".db");
}

bool IsTableFile(const std::string& path) {
  return IsSqliteFile(path) || EndsWith(path, ".sqlite") || EndsWith(path, ".db");
}

AutoTableWriter::AutoTableWriter(std::string path, std::vector<size_t> frames, bool resume)
    : path_(std::move(path)), frames_(std::move(frames)), resume_(resume) {}

AutoTableWriter::~AutoTableWriter() = default;

void AutoTableWriter::Prepare() {
  insert_frame_ = std::make_unique<SqliteStatement>(
      db_->handle(),
      "INSERT INTO frames VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15,"
      " ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25)",
      path_);
  insert_patch_ = std::make_unique<SqliteStatement>(
      db_->handle(),
      "INSERT INTO patches (rowid, pixel, codes, neighbourhood_points, iterations, don_deg, dong_deg,"
      " kx, ky, rx, ry, rz, center_x, center_y, center_z, dx, dy, residual_rms_m, coverage_good,"
      " coverage_cells) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15,"
      " ?16, ?17, ?18, ?19, ?20)",
      path_);
  insert_bad_ = std::make_unique<SqliteStatement>(db_->handle(), "INSERT INTO bad_frames VALUES (?1, ?2)", path_);
}

void AutoTableWriter::Begin(const AutoRun& run) {
  index_bits_ = IndexBits(run.options.max_seeds);
  if (resume_) {
    db_ = std::make_unique<SqliteDb>(path_, SqliteDb::Mode::kReadWrite);
    WriterPragmas(db_.get());
    if (!db_->HasTable("meta")) resume_ = false;  // Killed before the schema: start it below.
  }
  if (!resume_) {
    db_.reset();
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    std::filesystem::remove(path_ + "-journal", ec);
    db_ = std::make_unique<SqliteDb>(path_, SqliteDb::Mode::kCreate);
    db_->Exec("PRAGMA page_size = 4096;");
    WriterPragmas(db_.get());
    db_->Exec("BEGIN");
    db_->Exec(kSchema);
    db_->Exec(ViewSql(index_bits_));
    InsertNames(db_.get());
    SetMeta(db_.get(), "format", kAutoTableFormat);
    SetMeta(db_.get(), "tool", "trailpatch auto");
    SetMeta(db_.get(), "version", run.version);
    SetMeta(db_.get(), "input", InputJson(run.input));
    SetMeta(db_.get(), "options", DumpJson(run.options.ToJson()));
    SetMeta(db_.get(), "thresholds", ThresholdsJson(run));
    SetMeta(db_.get(), "frames_requested", FrameRanges(frames_));
    SetMeta(db_.get(), "patch_index_bits", std::to_string(index_bits_));
    db_->Exec("COMMIT");
  }
  Prepare();
}

void AutoTableWriter::Frame(const FrameResult& r) {
  db_->Exec("BEGIN");
  SqliteStatement& f = *insert_frame_;
  f.Bind(1, static_cast<int64_t>(r.frame));
  f.Bind(2, r.timestamp_s);
  f.Bind(3, int64_t{r.processed});
  if (r.processed) f.BindNull(4); else f.Bind(4, r.skip_reason);
  f.Bind(5, std::string(ToString(r.gravity_source)));
  if (r.processed) {
    for (int i = 0; i < 3; ++i) f.Bind(6 + i, r.gravity_in_cam[i]);
    for (int i = 0; i < 3; ++i) f.Bind(9 + i, r.fixation_point[i]);
    const StatusCounts c = r.Counts();
    const int64_t counts[] = {r.counts.valid_points, r.counts.roi_seeds, r.counts.no_normal,
                              r.counts.removed_don, r.counts.removed_dong, r.counts.kept,
                              r.subsampled_out, r.no_neighbourhood,
                              static_cast<int64_t>(r.patches.size()), static_cast<int64_t>(c.valid),
                              static_cast<int64_t>(c.rejected_curvature),
                              static_cast<int64_t>(c.rejected_residual),
                              static_cast<int64_t>(c.rejected_coverage), static_cast<int64_t>(c.fit_failed)};
    for (int i = 0; i < 14; ++i) f.Bind(12 + i, counts[i]);
  }
  f.Run();
  SqliteStatement& p = *insert_patch_;
  if (r.patches.size() >= (size_t{1} << index_bits_))
    throw Error(path_ + ": frame " + std::to_string(r.frame) + " has more patches than max_seeds");
  for (size_t k = 0; k < r.patches.size(); ++k) {
    const AutoPatch& a = r.patches[k];
    const PatchFit& fit = a.fit;
    p.Bind(1, static_cast<int64_t>(r.frame << index_bits_ | k));
    p.Bind(2, TwicePixel(a.pixel.x(), "x") | TwicePixel(a.pixel.y(), "y") << 16);
    p.Bind(3, Codes(fit));
    p.Bind(4, int64_t{a.neighbourhood_points});
    p.Bind(5, int64_t{fit.iterations});
    p.Bind(6, a.seed_don_deg);
    p.Bind(7, a.seed_dong_deg);
    if (FitHasPatch(fit.status)) {
      const Patch& q = fit.patch;
      const double v[] = {q.k.x(), q.k.y(), q.r.x(), q.r.y(), q.r.z(), q.c.x(), q.c.y(), q.c.z(),
                          q.d.x(), q.d.y(), fit.residual_rms_m};
      for (int i = 0; i < 11; ++i) p.Bind(8 + i, v[i]);
      const double coverage = fit.coverage_cells > 0
                                  ? static_cast<double>(fit.coverage_good_cells) / fit.coverage_cells
                                  : 0.0;
      if (coverage != fit.coverage) throw Error(path_ + ": internal error: coverage is not good/cells");
      p.Bind(19, int64_t{fit.coverage_good_cells});
      p.Bind(20, int64_t{fit.coverage_cells});
    }
    p.Run();
  }
  db_->Exec("COMMIT");
}

void AutoTableWriter::Bad(const BadFrame& b) {
  insert_bad_->Bind(1, static_cast<int64_t>(b.frame));
  insert_bad_->Bind(2, b.error);
  insert_bad_->Run();  // Its own (autocommit) transaction.
}

void AutoTableWriter::End(const AutoRun&) {
  SetMeta(db_.get(), "complete", "1");
  insert_frame_.reset();
  insert_patch_.reset();
  insert_bad_.reset();
  db_.reset();
  std::error_code ec;
  std::filesystem::remove(path_ + "-journal", ec);  // TRUNCATE mode leaves it empty.
}

AutoRunResume ReadAutoTableResume(const std::string& path, const AutoRun& header,
                                  const std::vector<size_t>& frames) {
  AutoRunResume resume;
  if (!std::filesystem::exists(path)) ThrowError(path, "--resume: no such table (run without --resume)");
  {
    SqliteDb probe(path, SqliteDb::Mode::kReadWrite);  // Rolls a cut-off transaction back.
    if (!probe.HasTable("meta")) return resume;        // Killed before its schema: from frame 0.
  }
  auto db = OpenForRead(path);
  auto expect = [&](const std::string& key, const std::string& want, const std::string& what) {
    const auto got = Meta(db.get(), key);
    if (!got || *got != want)
      ThrowError(path, 0, "meta." + key,
                 "--resume: the table was made with another " + what + " than this run's");
  };
  expect("version", header.version, "trailpatch version");
  expect("input", InputJson(header.input), "recording (path, format or content hash)");
  expect("options", DumpJson(header.options.ToJson()), "set of options");
  expect("thresholds", ThresholdsJson(header), "thresholds");
  expect("frames_requested", FrameRanges(frames), "list of frames");
  if (Meta(db.get(), "complete")) ThrowError(path, "--resume: the run is already complete");
  db.reset();
  std::vector<size_t> held;
  const AutoTable t = ReadAutoTable(path, [&](const FrameResult& r) { held.push_back(r.frame); }, false);
  for (const BadFrame& b : t.run.bad_frames) held.push_back(b.frame);
  std::sort(held.begin(), held.end());
  // Frames are written in the requested order, so a table holds a prefix of them.
  if (held.size() > frames.size() || !std::equal(held.begin(), held.end(), frames.begin()))
    ThrowError(path, "--resume: the table's frames are not the first requested frames of this run");
  resume.frames_done = held.size();
  resume.summary = t.run.summary;
  resume.bad_frames = t.run.bad_frames;
  return resume;
}

}  // namespace trailpatch
