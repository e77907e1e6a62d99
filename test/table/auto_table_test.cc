#include "trailpatch/table/auto_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "test_util.h"
#include "trailpatch/io/pipeline_json.h"
#include "trailpatch/pipeline/auto_run.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/table/sqlite_db.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

// A short synthetic trail, generated once for the whole binary.
const std::string& Trail() {
  static const std::string dir = [] {
    const std::string d = test::ScratchDir("table_trail");
    SynthOptions o;
    o.frames = 12;
    o.seed = 3;
    o.threads = 2;
    GenerateSyntheticTrail(d, o);
    return d;
  }();
  return dir;
}

AutoRunOptions Options(int threads) {
  AutoRunOptions o;
  o.progress = false;
  o.threads = threads;
  o.version = "test";
  return o;
}

std::vector<size_t> AllFrames(const Recording& rec) {
  std::vector<size_t> f;
  for (size_t i = 0; i < rec.size(); ++i) f.push_back(i);
  return f;
}

std::string WriteTable(const Recording& rec, const AutoRunOptions& o, const std::string& path) {
  AutoTableWriter w(path, AllFrames(rec), false);
  StreamAuto(rec, o, &w);
  return ReadFileToString(path);
}

// The table read back, as P.json: equal text means every number is the same double.
std::string JsonOfTable(const std::string& path) {
  std::vector<FrameResult> frames;
  AutoTable t = ReadAutoTable(path, [&](const FrameResult& r) { frames.push_back(r); });
  t.run.frames = std::move(frames);
  return DumpJson(AutoRunToJson(t.run));
}

// Streaming P.json (frames spooled, assembled at the end) writes the bytes the in-memory writer
// writes.
TEST(AutoStream, StreamedJsonIsByteIdenticalToTheInMemoryOne) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("stream_json");
  const AutoRun whole = RunAuto(*rec, Options(2));
  ASSERT_GT(whole.summary.valid, 0u);
  WriteAutoRun(whole, dir + "/memory.json");
  AutoJsonWriter writer(dir + "/streamed.json");
  const AutoRun streamed = StreamAuto(*rec, Options(2), &writer, nullptr, /*window=*/2);
  EXPECT_EQ(ReadFileToString(dir + "/streamed.json"), ReadFileToString(dir + "/memory.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/streamed.json.frames.partial"));
  const Json timings = ReadJsonFile(dir + "/streamed.timings.json");
  EXPECT_EQ(timings["frames"].size(), streamed.summary.frames_processed);
}

// The table holds P.json's content: read back and written as JSON it is P.json, byte for byte
// (so every stored and every recomputed number is bit-equal).
TEST(AutoTable, ReadBackItIsTheJsonBitForBit) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("table_roundtrip");
  WriteTable(*rec, Options(2), dir + "/P.sqlite");
  const AutoRun whole = RunAuto(*rec, Options(1));
  EXPECT_EQ(JsonOfTable(dir + "/P.sqlite"), DumpJson(AutoRunToJson(whole)));
  const AutoTable t = ReadAutoTable(dir + "/P.sqlite");
  EXPECT_TRUE(t.complete);
  EXPECT_EQ(t.frames_done, rec->size());
  EXPECT_EQ(t.run.summary.valid, whole.summary.valid);
  EXPECT_EQ(t.run.summary.frames_requested, rec->size());
}

// Same seed, any thread count: the same file, byte for byte.
TEST(AutoTable, SameBytesWhateverTheThreadCount) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("table_threads");
  const std::string one = WriteTable(*rec, Options(1), dir + "/one.sqlite");
  const std::string three = WriteTable(*rec, Options(3), dir + "/three.sqlite");
  EXPECT_EQ(one, three);
  AutoRunOptions other = Options(2);
  other.pipeline.seed = 9;
  EXPECT_NE(WriteTable(*rec, other, dir + "/seed9.sqlite"), one);
}

// A sink that dies after `frames` frames, as a killed run would (its table holds those frames).
class Interrupting : public AutoRunSink {
 public:
  Interrupting(AutoRunSink* inner, size_t frames) : inner_(inner), left_(frames) {}
  void Begin(const AutoRun& r) override { inner_->Begin(r); }
  void Frame(const FrameResult& f) override {
    if (left_-- == 0) throw std::runtime_error("killed");
    inner_->Frame(f);
  }
  void Bad(const BadFrame& b) override { inner_->Bad(b); }
  void End(const AutoRun& r) override { inner_->End(r); }

 private:
  AutoRunSink* inner_;
  size_t left_;
};

// Interrupted after k frames and resumed: the bytes of the uninterrupted run, for any k.
TEST(AutoTable, ResumedRunGivesTheUninterruptedBytes) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("table_resume");
  const std::string whole = WriteTable(*rec, Options(2), dir + "/whole.sqlite");
  const std::vector<size_t> frames = AllFrames(*rec);
  for (size_t k : {size_t{0}, size_t{1}, size_t{5}, frames.size() - 1}) {
    const std::string path = dir + "/part" + std::to_string(k) + ".sqlite";
    {
      AutoTableWriter w(path, frames, false);
      Interrupting dying(&w, k);
      EXPECT_THROW(StreamAuto(*rec, Options(2), &dying), std::runtime_error);
    }
    const AutoTable partial = ReadAutoTable(path);
    EXPECT_FALSE(partial.complete);
    EXPECT_EQ(partial.frames_done, k);
    const AutoRunOptions o = Options(2);
    const AutoRunResume state = ReadAutoTableResume(path, AutoRunHeader(*rec, o), frames);
    EXPECT_EQ(state.frames_done, k);
    AutoTableWriter w(path, frames, true);
    const AutoRun r = StreamAuto(*rec, o, &w, &state);
    EXPECT_EQ(ReadFileToString(path), whole) << "interrupted after " << k << " frames";
    EXPECT_EQ(r.timings.frames.size() + k, frames.size());
  }
}

// --resume refuses a table of another job, naming what differs.
TEST(AutoTable, ResumeOfAnotherJobIsAOneLineError) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("table_mismatch");
  const std::vector<size_t> frames = AllFrames(*rec);
  const std::string path = dir + "/P.sqlite";
  {
    AutoTableWriter w(path, frames, false);
    Interrupting dying(&w, 3);
    EXPECT_THROW(StreamAuto(*rec, Options(1), &dying), std::runtime_error);
  }
  AutoRunOptions seed = Options(1);
  seed.pipeline.seed = 4;
  EXPECT_EQ(test::ErrorOf([&] { ReadAutoTableResume(path, AutoRunHeader(*rec, seed), frames); }),
            path + ": meta.options: --resume: the table was made with another set of options than this run's");
  const std::vector<size_t> fewer(frames.begin(), frames.end() - 1);
  EXPECT_NE(test::ErrorOf([&] { ReadAutoTableResume(path, AutoRunHeader(*rec, Options(1)), fewer); })
                .find("meta.frames_requested"),
            std::string::npos);
  AutoRunOptions version = Options(1);
  version.version = "other";
  EXPECT_NE(test::ErrorOf([&] { ReadAutoTableResume(path, AutoRunHeader(*rec, version), frames); })
                .find("trailpatch version"),
            std::string::npos);
  WriteTable(*rec, Options(1), path);
  EXPECT_EQ(test::ErrorOf([&] { ReadAutoTableResume(path, AutoRunHeader(*rec, Options(1)), frames); }),
            path + ": --resume: the run is already complete");
}

// The SQL view gives P.json's keys: exact where stored, SQLite's arithmetic (within 1e-12) for
// the normal and the patch DoNG.
TEST(AutoTable, PatchViewMatchesTheJson) {
  const auto rec = OpenRecording(Trail());
  const std::string dir = test::ScratchDir("table_view");
  WriteTable(*rec, Options(2), dir + "/P.sqlite");
  const Json j = AutoRunToJson(RunAuto(*rec, Options(2)));
  SqliteDb db(dir + "/P.sqlite", SqliteDb::Mode::kReadOnly);
  SqliteStatement s = db.Prepare(
      "SELECT frame, pixel_x, pixel_y, status, fit_status, don_deg, kmin, kmax, coverage, normal_x,"
      " normal_y, normal_z, patch_dong_deg, surface FROM patch_view ORDER BY frame, seed_index");
  size_t rows = 0;
  for (const Json& f : j["frames"]) {
    if (!f.contains("patches")) continue;
    for (const Json& p : f["patches"]) {
      ASSERT_TRUE(s.Step());
      ++rows;
      EXPECT_EQ(s.Int(0), p["frame"].get<int64_t>());
      EXPECT_EQ(s.Real(1), p["pixel"][0].get<double>());
      EXPECT_EQ(s.Real(2), p["pixel"][1].get<double>());
      EXPECT_EQ(s.Text(3), p["status"].get<std::string>());
      EXPECT_EQ(s.Text(4), p["fit_status"].get<std::string>());
      EXPECT_EQ(s.Real(5), p["don_deg"].get<double>());
      if (!p.contains("kmin")) {
        EXPECT_TRUE(s.Null(6));
        continue;
      }
      EXPECT_EQ(s.Real(6), p["kmin"].get<double>());
      EXPECT_EQ(s.Real(7), p["kmax"].get<double>());
      EXPECT_EQ(s.Real(8), p["coverage"].get<double>());
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.Real(9 + i), p["normal"][i].get<double>(), 1e-12);
      EXPECT_NEAR(s.Real(12), p["patch_dong_deg"].get<double>(), 1e-9);
      EXPECT_EQ(s.Text(13), p["surface"].get<std::string>());
    }
  }
  EXPECT_FALSE(s.Step());
  EXPECT_GT(rows, 50u);
}

TEST(AutoTable, OtherFilesAreOneLineErrors) {
  const std::string dir = test::ScratchDir("table_bad");
  WriteFileAtomic(dir + "/P.sqlite", "{\"frames\": []}\n");
  EXPECT_EQ(test::ErrorOf([&] { ReadAutoTable(dir + "/P.sqlite"); }),
            dir + "/P.sqlite: not an SQLite table (expected a trailpatch auto table)");
  EXPECT_EQ(test::ErrorOf([&] { ReadAutoTable(dir + "/none.sqlite"); }), dir + "/none.sqlite: no such table");
  {
    SqliteDb db(dir + "/other.sqlite", SqliteDb::Mode::kCreate);
    db.Exec("CREATE TABLE t(x)");
  }
  EXPECT_EQ(test::ErrorOf([&] { ReadAutoTable(dir + "/other.sqlite"); }),
            dir + "/other.sqlite: holds no trailpatch auto table (no meta table)");
  EXPECT_NE(test::ErrorOf([&] { IsTablePath("P.h5"); }).find("HDF5 is not written"), std::string::npos);
  EXPECT_TRUE(IsTablePath("a/P.sqlite"));
  EXPECT_FALSE(IsTablePath("a/P.json"));
}

}  // namespace
}  // namespace trailpatch
