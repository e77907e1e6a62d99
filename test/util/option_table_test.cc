// util/option_table.h and util/option_json.h: one table per Options struct drives Check, ToJson
// and the config reader. Known answers on a small struct with every kind of row.
#include <gtest/gtest.h>

#include "trailpatch/util/error.h"
#include "trailpatch/util/option_json.h"
#include "trailpatch/util/option_table.h"

namespace trailpatch {
namespace {

enum class Colour { kRed, kBlue };
const char* ColourName(Colour c) { return c == Colour::kRed ? "red" : "blue"; }
bool ParseColour(const std::string& s, Colour* c) {
  if (s == "red") *c = Colour::kRed;
  else if (s == "blue") *c = Colour::kBlue;
  else return false;
  return true;
}

struct Inner {
  double radius_m = 0.1;
  int count = 5;
};
struct Flat {
  double angle_deg = 15;
};
struct Outer {
  std::string mode = "fast";
  Colour colour = Colour::kRed;
  bool on = true;
  uint64_t seed = 1;
  double tol = 1e-3;  // Internal: checked, never in JSON.
  Inner inner;
  Flat flat;
};

const OptionTableOf<Inner>& InnerTable() {
  static const auto t = OptionTableOf<Inner>("inner")
                            .Real("radius_m", &Inner::radius_m, Range::LeftOpen(0, 10), "m")
                            .Int("count", &Inner::count, Range::Closed(1, 8));
  return t;
}
const OptionTableOf<Flat>& FlatTable() {
  static const auto t =
      OptionTableOf<Flat>("flat").Real("angle_deg", &Flat::angle_deg, Range::Closed(0, 180), "deg");
  return t;
}
const OptionTableOf<Outer>& OuterTable() {
  static const auto t = OptionTableOf<Outer>("")
                            .String("mode", &Outer::mode, {"fast", "slow"})
                            .Enum("colour", &Outer::colour, &ColourName, &ParseColour, {"red", "blue"})
                            .Bool("on", &Outer::on)
                            .UInt64("seed", &Outer::seed)
                            .Real("tol", &Outer::tol, Range::Above(0))
                            .Internal()
                            .Group("inner", &Outer::inner, InnerTable())
                            .Group("", &Outer::flat, FlatTable());
  return t;
}

std::string ReadError(const std::string& text) {
  const Json j = Json::parse(text);
  Outer o;
  try {
    UpdateOptionsFromJson(JsonReader(j, "c.json"), OuterTable(), &o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RangeTest, TextAndContains) {
  EXPECT_EQ(Range::Closed(1, 1000).Text(false), "[1, 1000]");
  EXPECT_EQ(Range::Closed(1, 8).Text(true), "1..8");
  EXPECT_EQ(Range::LeftOpen(0, 10).Text(false), "(0, 10]");
  EXPECT_EQ(Range::AtLeast(0).Text(false), ">= 0");
  EXPECT_EQ(Range::Above(0).Text(false), "> 0");
  EXPECT_EQ(Range::Any().Text(false), "finite");
  EXPECT_TRUE(Range::LeftOpen(0, 10).Contains(10));
  EXPECT_FALSE(Range::LeftOpen(0, 10).Contains(0));
  EXPECT_FALSE(Range::Any().Contains(std::nan("")));
  EXPECT_FALSE(Range::AtLeast(0).Contains(std::numeric_limits<double>::infinity()));
}

TEST(OptionTableTest, CheckNamesTheFieldItsRangeAndUnit) {
  Outer o;
  std::string why;
  EXPECT_TRUE(OuterTable().Check(o, &why));
  o.inner.radius_m = 0;
  EXPECT_FALSE(OuterTable().Check(o, &why));
  EXPECT_EQ(why, "inner.radius_m must be in (0, 10] m");
  o = Outer();
  o.flat.angle_deg = 200;
  EXPECT_FALSE(OuterTable().Check(o, &why));
  EXPECT_EQ(why, "flat.angle_deg must be in [0, 180] deg");
  o = Outer();
  o.tol = 0;  // Internal rows are checked too.
  EXPECT_FALSE(OuterTable().Check(o, &why));
  EXPECT_EQ(why, "tol must be > 0");
  o = Outer();
  o.mode = "medium";
  EXPECT_FALSE(OuterTable().Check(o, &why));
  EXPECT_EQ(why, "mode: expected fast or slow, got 'medium'");
}

TEST(OptionJsonTest, ToJsonWritesEveryJsonFieldInlinedGroupsAtTheirLevel) {
  Outer o;
  o.colour = Colour::kBlue;
  const Json j = OptionsToJson(o, OuterTable());
  EXPECT_EQ(j.dump(),
            R"({"angle_deg":15.0,"colour":"blue","inner":{"count":5,"radius_m":0.1},)"
            R"("mode":"fast","on":true,"seed":1})");
}

TEST(OptionJsonTest, ReadingRoundTripsAndLeavesAbsentFields) {
  Outer a;
  a.mode = "slow";
  a.inner.count = 7;
  a.flat.angle_deg = 40;
  a.seed = 12345678901234ull;
  const Json j = OptionsToJson(a, OuterTable());
  Outer b;
  b.tol = 0.5;
  UpdateOptionsFromJson(JsonReader(j, "x.json"), OuterTable(), &b);
  EXPECT_EQ(OptionsToJson(b, OuterTable()), j);
  EXPECT_EQ(b.tol, 0.5);  // Internal: not read.
  Outer c;
  UpdateOptionsFromJson(JsonReader(Json::parse(R"({"inner": {"count": 3}})"), "y.json"),
                        OuterTable(), &c);
  EXPECT_EQ(c.inner.count, 3);
  EXPECT_EQ(c.inner.radius_m, 0.1);
  EXPECT_EQ(c.mode, "fast");
}

TEST(OptionJsonTest, ErrorsNameTheFileTheFieldAndWhatWasExpected) {
  EXPECT_EQ(ReadError(R"({"inner": {"count": 0}})"),
            "c.json: inner.count: must be in 1..8, got 0");
  EXPECT_EQ(ReadError(R"({"angle_deg": -1})"), "c.json: angle_deg: must be in [0, 180] deg, got -1");
  EXPECT_NE(ReadError(R"({"bogus": 1})").find("bogus"), std::string::npos);
  EXPECT_NE(ReadError(R"({"tol": 1})").find("tol"), std::string::npos);  // Internal: unknown.
  EXPECT_NE(ReadError(R"({"inner": {"radius": 1}})").find("inner.radius"), std::string::npos);
  EXPECT_EQ(ReadError(R"({"colour": "green"})"), "c.json: colour: expected red or blue");
  EXPECT_EQ(ReadError(R"({"mode": "x"})"), "c.json: mode: expected fast or slow, got 'x'");
  EXPECT_NE(ReadError(R"({"seed": -1})").find("seed"), std::string::npos);
  EXPECT_NE(ReadError(R"({"inner": {"count": 2.5}})").find("inner.count"), std::string::npos);
}

}  // namespace
}  // namespace trailpatch
