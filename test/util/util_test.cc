#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "test_util.h"
#include "trailpatch/util/arg_parser.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/csv.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

using test::ErrorOf;

TEST(Error, FormatsFileLineFieldOnOneLine) {
  EXPECT_EQ(FormatLocation("a.csv", 3, "x", "bad\nvalue"), "a.csv:3: x: bad value");
  EXPECT_EQ(FormatLocation("a.json", 0, "", "oops"), "a.json: oops");
}

TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 h;  // Streaming in odd pieces gives the same digest.
  const std::string s(1000, 'a');
  for (size_t i = 0; i < s.size(); i += 7) h.Update(s.substr(i, 7));
  EXPECT_EQ(h.HexDigest(), Sha256Hex(s));
}

TEST(AtomicFile, WritesAndKeepsBackup) {
  const std::string dir = test::ScratchDir("atomic");
  const std::string p = dir + "/a.json";
  WriteFileAtomic(p, "one");
  WriteFileAtomic(p, "two", {.keep_backup = true});
  EXPECT_EQ(ReadFileToString(p), "two");
  EXPECT_EQ(ReadFileToString(p + ".bak"), "one");
  // No temporaries left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

TEST(AtomicFile, FailedWriterLeavesOriginalUntouched) {
  const std::string dir = test::ScratchDir("atomic_fail");
  const std::string p = dir + "/keep.txt";
  WriteFileAtomic(p, "precious");
  EXPECT_THROW(WriteFileAtomicWith(p, [](const std::string& tmp) {
                 std::ofstream(tmp) << "half";
                 return false;
               }),
               Error);
  EXPECT_EQ(ReadFileToString(p), "precious");
  EXPECT_THROW(WriteFileAtomic(dir + "/no/such/dir/x", "y"), Error);
}

TEST(Json, ParseErrorNamesFileAndLine) {
  const std::string msg = ErrorOf([] { ParseJson("{\n  \"a\": 1,\n  \"b\": ]\n}", "cfg.json"); });
  EXPECT_NE(msg.find("cfg.json:3:"), std::string::npos) << msg;
}

TEST(Json, ReaderNamesFieldAndExpectation) {
  const Json j = ParseJson(R"({"intrinsics": {"fx": "big"}, "extra": 1})", "r.json");
  const JsonReader r(j, "r.json");
  EXPECT_EQ(ErrorOf([&] { r["intrinsics"]["fx"].Number(); }),
            "r.json: intrinsics.fx: expected a number, got string");
  EXPECT_EQ(ErrorOf([&] { r["intrinsics"]["fy"].Number(); }),
            "r.json: intrinsics.fy: missing required field");
  EXPECT_NE(ErrorOf([&] { r.RejectUnknownKeys({"intrinsics"}); }).find("extra: unknown key"),
            std::string::npos);
}

TEST(Json, DumpIsDeterministic) {
  Json a = {{"b", 1.5}, {"a", {1, 2}}};
  Json b = {{"a", {1, 2}}, {"b", 1.5}};
  EXPECT_EQ(DumpJson(a), DumpJson(b));
}

TEST(Csv, ParsesAndNamesLineAndColumn) {
  const CsvTable t = CsvTable::Parse("# comment\nx,y,z\n1,2,3\n\n4,five,6\n", "p.csv");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.Number(t.rows()[0], t.RequireColumn("z")), 3.0);
  EXPECT_EQ(ErrorOf([&] { t.Number(t.rows()[1], 1); }), "p.csv:5: y: expected a number, got 'five'");
  EXPECT_EQ(ErrorOf([&] { t.RequireColumn("w"); }), "p.csv:1: w: missing column in the header");
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b\n1\n", "q.csv"); }),
            "q.csv:2: expected 2 comma-separated cells, got 1");
}

TEST(Strings, StrictNumbers) {
  double d;
  long long i;
  EXPECT_TRUE(ParseDouble(" 1.5e3 ", &d));
  EXPECT_EQ(d, 1500.0);
  EXPECT_FALSE(ParseDouble("1.5x", &d));
  EXPECT_FALSE(ParseDouble("", &d));
  EXPECT_TRUE(ParseInt("-42", &i));
  EXPECT_FALSE(ParseInt("4.2", &i));
  for (double v : {0.1, 1.0 / 3.0, 1305031449.564825, -2.5e-9}) {
    double back;
    ASSERT_TRUE(ParseDouble(FormatDouble(v), &back));
    EXPECT_EQ(back, v);
  }
}

TEST(Rng, DeterministicPerStreamAndWellSpread) {
  Rng a(7, 3), b(7, 3), c(7, 4);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next());
    differs |= x != c.Next();
  }
  EXPECT_TRUE(differs);
  Rng r(test::BaseSeed());
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  std::set<uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t k = r.Below(10);
    ASSERT_LT(k, 10u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 10u);
}

TEST(ParallelFor, SameResultForAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    std::vector<uint64_t> out(1000);
    ParallelFor(out.size(), threads, [&](size_t i) { out[i] = Rng(1, i).Next(); });
    for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], Rng(1, i).Next());
  }
  EXPECT_THROW(ParallelFor(10, 2, [](size_t i) { if (i == 5) throw Error("x"); }), Error);
}

TEST(ArgParser, OptionsFlagsPositionalsAndErrors) {
  ArgParser p("demo", "X");
  p.AddOption("frames", "n", "300");
  p.AddRequired("out", "dir");
  p.AddFlag("json", "j");
  p.SetPositionals(1, 1, "REC");
  const char* argv[] = {"demo", "rec", "--out=o", "--json", "--frames", "12"};
  ASSERT_TRUE(p.Parse(6, const_cast<char**>(argv)));
  EXPECT_EQ(p.Get("out"), "o");
  EXPECT_EQ(p.GetInt("frames"), 12);
  EXPECT_TRUE(p.Flag("json"));
  EXPECT_EQ(p.positionals().at(0), "rec");

  ArgParser q("demo", "X");
  q.AddRequired("out", "dir");
  const char* bad[] = {"demo", "--bogus"};
  EXPECT_NE(ErrorOf([&] { q.Parse(2, const_cast<char**>(bad)); }).find("unknown option --bogus"),
            std::string::npos);
  ArgParser r("demo", "X");
  r.AddRequired("out", "dir");
  const char* none[] = {"demo"};
  EXPECT_NE(ErrorOf([&] { r.Parse(1, const_cast<char**>(none)); }).find("missing required option --out"),
            std::string::npos);
}

TEST(ArgParser, RepeatedOptionKeepsEveryValueInOrder) {
  ArgParser p("demo", "X");
  p.AddRepeated("sbatch-arg", "a");
  p.AddOption("frames", "n", "300");
  const char* argv[] = {"demo", "--sbatch-arg=--mem=8G", "--frames", "1", "--sbatch-arg", "--qos=low"};
  ASSERT_TRUE(p.Parse(6, const_cast<char**>(argv)));
  EXPECT_EQ(p.GetAll("sbatch-arg"), (std::vector<std::string>{"--mem=8G", "--qos=low"}));
  EXPECT_TRUE(p.Has("sbatch-arg"));
  EXPECT_TRUE(p.GetAll("frames").size() == 1 && p.GetAll("nothing").empty());
  EXPECT_NE(p.Help().find("(repeatable)"), std::string::npos);
}

}  // namespace
}  // namespace trailpatch
