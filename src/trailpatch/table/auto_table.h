// P.sqlite: `trailpatch auto`'s output as an SQLite table, written frame by frame as the run
// streams (one transaction per frame, in frame order), readable while partial and after a kill.
// Same content as P.json (README "Output formats"): the input identity, the resolved options and
// thresholds, every frame, every patch, the bad frames; numbers equal to P.json's bit for bit
// (stored as the same doubles, or as the integers they are made from); no timings (those go to
// P.sqlite.timings.json), so the file is the same bytes for a seed whatever --threads is, and a
// resumed run gives the bytes of an uninterrupted one.
//
// Tables: meta(key, value), frames (one row per requested frame that was read), bad_frames,
// patches (packed: pixel, codes and coverage as integers, frame and seed index in the rowid),
// names (codes to names), and the view patch_view with one documented column per P.json key.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "trailpatch/pipeline/auto_run.h"

namespace trailpatch {

class SqliteDb;
class SqliteStatement;

inline constexpr const char* kAutoTableFormat = "trailpatch auto table 1";

// A table output: the path ends in .sqlite (or .db). ".h5" is refused with the reason.
bool IsTablePath(const std::string& path);
// A file to read as a table: its content is SQLite's, or its name says it is one (so a broken
// P.sqlite gets the table reader's error, not a JSON parse error).
bool IsTableFile(const std::string& path);

class AutoTableWriter : public AutoRunSink {
 public:
  // `frames`: the requested frames (resolved), recorded so --resume can check them. With
  // `resume` the table must hold what ReadAutoTableResume checked; otherwise it is created anew
  // (an existing file is replaced).
  AutoTableWriter(std::string path, std::vector<size_t> frames, bool resume);
  ~AutoTableWriter() override;
  void Begin(const AutoRun& run) override;
  void Frame(const FrameResult& frame) override;
  void Bad(const BadFrame& bad) override;
  void End(const AutoRun& run) override;

 private:
  void Prepare();
  std::string path_;
  std::vector<size_t> frames_;
  bool resume_;
  int index_bits_ = 0;
  std::unique_ptr<SqliteDb> db_;
  std::unique_ptr<SqliteStatement> insert_frame_, insert_patch_, insert_bad_;
};

// What an interrupted table holds, checked against the run about to continue it: the same
// recording (path, format, content hash), options, thresholds, version and requested frames.
// Throws one line naming the first mismatch. A table with no frame yet resumes from 0.
AutoRunResume ReadAutoTableResume(const std::string& path, const AutoRun& header,
                                  const std::vector<size_t>& frames);

// A table read back. complete = false for a run that did not finish (killed): then summary
// counts the frames it holds and `frames_requested` says how many were asked for.
struct AutoTable {
  AutoRun run;  // version, input, options, thresholds, summary, bad_frames; frames when read.
  bool complete = false;
  size_t frames_done = 0;  // Frames (and bad frames) it holds.
};

// Reads the header and counts, and calls `frame` for each frame in order (none if empty).
// Warns on stderr (naming the file) when the run did not finish, unless `warn` is false. Throws
// Error naming the file for a file that is not an auto table.
// `range` limits the frames read (and counted) to those with first <= frame < end, so that
// readers can split a table between threads.
struct AutoTableFrames {
  size_t first = 0, end = SIZE_MAX;
};
AutoTable ReadAutoTable(const std::string& path,
                        const std::function<void(const FrameResult&)>& frame = nullptr,
                        bool warn = true, const AutoTableFrames& range = {});

// Patch by patch, each with its frame (whose `patches` is empty) beside it: no vector per
// frame, the fastest way through a large table. Same warning and counts as ReadAutoTable.
using AutoTablePatchFn = std::function<void(const FrameResult& frame, const AutoPatch& patch)>;
AutoTable ReadAutoTablePatches(const std::string& path, const AutoTablePatchFn& patch,
                               bool warn = true, const AutoTableFrames& range = {});

// The header only (version, input, options, thresholds, bad frames, frames_requested, complete):
// no frame is read, so the summary counts none.
AutoTable ReadAutoTableHeader(const std::string& path);

// Every frame the table holds with its patch count, in frame order (one small query).
std::vector<std::pair<size_t, size_t>> ReadAutoTablePatchCounts(const std::string& path);

// One frame of a table (with its patches), or nothing when the table does not hold it.
std::optional<FrameResult> ReadAutoTableFrame(const std::string& path, size_t frame);

}  // namespace trailpatch
