// CVAT XML and CSV import (known answers on hand-written exports) and CSV export round trips.
#include <gtest/gtest.h>

#include <functional>

#include "test_util.h"
#include "trailpatch/annotation/cvat.h"
#include "trailpatch/annotation/footstep_csv.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using test::ErrorOf;

// A "CVAT for video 1.1" export as CVAT writes it: two tracks, interpolated and outside shapes,
// attributes, a box track, a shape with two points.
const char* kVideoExport = R"(<?xml version="1.0" encoding="utf-8"?>
<annotations>
  <version>1.1</version>
  <meta>
    <task>
      <id>7</id>
      <name>fells trail 1</name>
      <size>300</size>
      <mode>interpolation</mode>
      <original_size>
        <width>640</width>
        <height>480</height>
      </original_size>
    </task>
  </meta>
  <track id="0" label="left" source="manual">
    <points frame="12" outside="0" occluded="0" keyframe="1" points="320.50,240.20" z_order="0">
      <attribute name="subject">s1</attribute>
      <attribute name="pass">2</attribute>
    </points>
    <points frame="13" outside="1" occluded="0" keyframe="1" points="320.50,240.20" z_order="0">
      <attribute name="subject">s1</attribute>
      <attribute name="pass">2</attribute>
    </points>
  </track>
  <track id="1" label="foot" source="manual">
    <points frame="30" outside="0" occluded="0" keyframe="1" points="100.00,200.00" z_order="0">
      <attribute name="foot">R</attribute>
      <attribute name="Trail">fells-1</attribute>
      <attribute name="comment">heel &amp; toe</attribute>
      <attribute name="colour">red</attribute>
    </points>
    <points frame="31" outside="0" occluded="0" keyframe="0" points="101.00,201.00" z_order="0"/>
    <points frame="40" outside="0" occluded="0" keyframe="1" points="50,60" z_order="0"/>
    <points frame="41" outside="1" occluded="0" keyframe="1" points="50,60" z_order="0"/>
  </track>
  <track id="2" label="right" source="manual">
    <points frame="5" outside="0" occluded="0" keyframe="1" points="1,2;3,4" z_order="0"/>
    <points frame="6" outside="0" occluded="0" keyframe="1" points="x,4" z_order="0"/>
    <points frame="7" outside="0" occluded="0" keyframe="1" points="11.5,12.5" z_order="0"/>
  </track>
  <track id="3" label="left" source="manual">
    <box frame="1" outside="0" occluded="0" keyframe="1" xtl="1" ytl="2" xbr="3" ybr="4" z_order="0"/>
  </track>
</annotations>
)";

TEST(CvatImport, VideoExportKnownAnswer) {
  CvatImportOptions o;
  o.subject = "default-subject";
  o.trail = "default-trail";
  o.pass = 1;
  o.expected_width = 640;
  o.expected_height = 480;
  const ImportResult r = ImportCvatXml(kVideoExport, "t.xml", o);
  ASSERT_EQ(r.footsteps.size(), 4u);
  // Sorted by frame: 7 (track 2), 12 (track 0), 30, 40 (track 1).
  const Footstep& a = r.footsteps[0];
  EXPECT_EQ(a.frame, 7);
  EXPECT_EQ(a.pixel, Eigen::Vector2d(11.0, 12.0));  // CVAT corner-origin -> centre-at-integer.
  EXPECT_EQ(a.foot, Foot::kRight);
  EXPECT_EQ(a.subject, "default-subject");
  const Footstep& b = r.footsteps[1];
  EXPECT_EQ(b.frame, 12);
  EXPECT_NEAR(b.pixel.x(), 320.0, 1e-12);
  EXPECT_NEAR(b.pixel.y(), 239.7, 1e-12);
  EXPECT_EQ(b.foot, Foot::kLeft);
  EXPECT_EQ(b.subject, "s1");
  EXPECT_EQ(b.pass, 2);
  EXPECT_EQ(b.trail, "default-trail");
  const Footstep& c = r.footsteps[2];
  EXPECT_EQ(c.frame, 30);
  EXPECT_EQ(c.foot, Foot::kRight);  // From the attribute; the label "foot" says nothing.
  EXPECT_EQ(c.trail, "fells-1");    // Attribute names are case-insensitive.
  EXPECT_EQ(c.note, "heel & toe");
  const Footstep& d = r.footsteps[3];
  EXPECT_EQ(d.frame, 40);
  EXPECT_EQ(d.foot, Foot::kUnknown);
  EXPECT_EQ(r.source_lines, (std::vector<long>{40, 17, 27, 34}));
  // Skipped: the two-point shape, the unparsable one, the box; warned: unknown attribute and foot.
  EXPECT_EQ(r.skipped, 3);
  const std::vector<std::string> expected = {
      "t.xml:31: attribute \"colour\" is not used (known: foot, subject, trail, pass, note)",
      "t.xml:34: label \"foot\" and attributes give no foot: foot is unknown",
      "t.xml:38: points=\"1,2;3,4\" has 2 points, expected one click; skipped",
      "t.xml:39: points=\"x,4\": expected \"x,y\" with two numbers; skipped",
      "t.xml: 1 <box> shapes are not points; skipped",
  };
  EXPECT_EQ(r.warnings, expected);
}

TEST(CvatImport, FrameOffsetImagesFormatAndErrors) {
  CvatImportOptions o;
  o.frame_offset = 100;
  const std::string images = R"(<annotations><version>1.1</version>
<image id="3" name="frame_000003.png" width="640" height="480">
  <points label="right" occluded="0" source="manual" points="10.5,20.5" z_order="0"/>
  <tag label="x"/>
</image>
<image id="0" name="frame_000000.png" width="640" height="480">
  <points label="Left foot" occluded="0" source="manual" points="1.5,1.5" z_order="0">
    <attribute name="pass">x</attribute>
  </points>
</image></annotations>)";
  ImportResult r = ImportCvatXml(images, "i.xml", o);
  ASSERT_EQ(r.footsteps.size(), 1u);
  EXPECT_EQ(r.footsteps[0].frame, 103);
  EXPECT_EQ(r.footsteps[0].pixel, Eigen::Vector2d(10, 20));
  EXPECT_EQ(r.footsteps[0].foot, Foot::kRight);
  EXPECT_EQ(r.skipped, 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], "i.xml:8: attribute pass=\"x\": expected an integer >= 0; skipped");

  o.expected_width = 320;
  o.expected_height = 240;
  EXPECT_EQ(ErrorOf([&] { ImportCvatXml(kVideoExport, "t.xml", o); }),
            "t.xml:10: original_size: the CVAT task's images are 640x480 but the recording's are 320x240: "
            "annotate the recording's own RGB frames");
  EXPECT_EQ(ErrorOf([&] { ImportCvatXml("<project/>", "p.xml", {}); }),
            "p.xml:1: XML: expected a CVAT export (root element <annotations>), got <project>");
  EXPECT_EQ(ErrorOf([&] { ImportCvatXml("<annotations><track>", "q.xml", {}); }),
            "q.xml:1: XML: unexpected end of file: <track> (line 1) is not closed");
  const ImportResult empty = ImportCvatXml("<annotations/>", "e.xml", {});
  EXPECT_TRUE(empty.footsteps.empty());
  EXPECT_EQ(empty.warnings, std::vector<std::string>{"e.xml:1: no <track> or <image> elements: nothing to import"});
}

TEST(CsvImport, ColumnsDefaultsAndErrors) {
  CsvImportOptions o;
  o.subject = "anon";
  o.pass = 3;
  o.foot = Foot::kLeft;
  const CsvTable t = CsvTable::Parse(
      "# exported by hand\nv,u,frame,foot,subject\n240.5,320,12,R,s2\n10,20,3,,\n", "f.csv");
  const ImportResult r = ImportFootstepCsv(t, o);
  ASSERT_EQ(r.footsteps.size(), 2u);
  EXPECT_EQ(r.footsteps[0].frame, 12);
  EXPECT_EQ(r.footsteps[0].pixel, Eigen::Vector2d(320, 240.5));
  EXPECT_EQ(r.footsteps[0].foot, Foot::kRight);
  EXPECT_EQ(r.footsteps[0].subject, "s2");
  EXPECT_EQ(r.footsteps[0].pass, 3);
  EXPECT_EQ(r.footsteps[1].foot, Foot::kLeft);
  EXPECT_EQ(r.footsteps[1].subject, "anon");
  EXPECT_EQ(r.source_lines, (std::vector<long>{3, 4}));

  auto error = [&](const std::string& text) {
    return ErrorOf([&] { ImportFootstepCsv(CsvTable::Parse(text, "e.csv"), o); });
  };
  EXPECT_EQ(error("frame,u\n1,2\n"), "e.csv:1: v: missing column in the header");
  EXPECT_EQ(error("frame,u,v,subjet\n1,2,3,x\n").substr(0, 33), "e.csv:1: subjet: unknown column (");
  EXPECT_EQ(error("frame,u,v\n1,2,3\n4,x,6\n"), "e.csv:3: u: expected a number, got 'x'");
  EXPECT_EQ(error("frame,u,v\n-1,2,3\n"), "e.csv:2: frame: expected a frame index >= 0");
  EXPECT_EQ(error("frame,u,v,foot\n1,2,3,both\n"), "e.csv:2: foot: expected left, right, L, R or unknown, got 'both'");
  EXPECT_EQ(error("frame,u,v,video_file\n1,2,3,a.mp4\n"),
            "e.csv:2: video_frame: video_file and video_frame go together: both or neither");
  EXPECT_EQ(error("frame,u,v\n1,2\n"), "e.csv:2: expected 3 comma-separated cells, got 2");
}

TEST(CsvExport, RoundTripThroughImport) {
  AnnotationFile a;
  for (int i = 1; i <= 3; ++i) {
    Footstep f;
    f.id = 4 - i;  // Exported by id whatever the order here.
    f.frame = 10 * i;
    f.timestamp_s = 0.1 * i;
    f.pixel = Eigen::Vector2d(1.0 / 3 * i, 200.25);
    f.subject = "s" + std::to_string(i);
    f.trail = "fells";
    f.pass = i;
    f.foot = i == 2 ? Foot::kRight : Foot::kLeft;
    f.note = i == 3 ? "loose rock" : "";
    if (i == 1) f.video = VideoRef{"v1.mp4", 77};
    a.footsteps.push_back(f);
  }
  const std::string csv = ExportFootstepCsv(a, "a.json");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "id,frame,timestamp,u,v,foot,subject,trail,pass,note,video_file,video_frame");
  const ImportResult r = ImportFootstepCsv(CsvTable::Parse(csv, "a.csv"), {});
  ASSERT_EQ(r.footsteps.size(), 3u);
  // Rows come by id: id 1 is the i = 3 footstep.
  for (size_t k = 0; k < 3; ++k) {
    const Footstep& want = a.footsteps[2 - k];
    Footstep got = r.footsteps[k];
    got.id = want.id;
    got.timestamp_s = want.timestamp_s;  // Imports take timestamps from the recording.
    EXPECT_EQ(got, want) << "row " << k;  // Pixels round-trip exactly (shortest round-trip text).
  }

  a.footsteps[0].note = "left, then right";
  EXPECT_EQ(ErrorOf([&] { ExportFootstepCsv(a, "a.json"); })
                .rfind("a.json: footstep 3: note: \"left, then right\" cannot be written to CSV", 0),
            0u);
}

}  // namespace
}  // namespace trailpatch
