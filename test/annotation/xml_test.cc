// The small XML reader: what it accepts, the line of every error, and that bad input (random
// mutations, every truncation) only ever throws Error.
#include <gtest/gtest.h>

#include <functional>

#include "test_util.h"
#include "trailpatch/codec/xml.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseXml(text, "x.xml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Xml, ElementsAttributesTextAndEntities) {
  const std::string text =
      "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<!DOCTYPE annotations>\n"
      "<!-- a comment with <tags> & ampersands -->\n"
      "<root a=\"1\" b='two &amp; &lt;three&gt;'>\n"
      "  <child name=\"&quot;q&quot; &apos;s&apos;\">x &#65;&#x42; &#xE9; y</child>\n"
      "  <empty/>\n"
      "  <?pi inside?>\n"
      "  <data><![CDATA[<not> &amp; parsed]]></data>\n"
      "  <child name=\"second\"/>\n"
      "</root>\n"
      "<!-- trailing comment -->\n";
  const XmlElement root = ParseXml(text, "x.xml");
  EXPECT_EQ(root.name, "root");
  EXPECT_EQ(root.line, 4);
  ASSERT_NE(root.Attribute("a"), nullptr);
  EXPECT_EQ(*root.Attribute("a"), "1");
  EXPECT_EQ(*root.Attribute("b"), "two & <three>");
  EXPECT_EQ(root.Attribute("c"), nullptr);
  ASSERT_EQ(root.children.size(), 4u);
  const XmlElement* child = root.Child("child");
  ASSERT_NE(child, nullptr);
  EXPECT_EQ(*child->Attribute("name"), "\"q\" 's'");
  EXPECT_EQ(child->text, "x AB \xC3\xA9 y");
  EXPECT_EQ(child->line, 5);
  EXPECT_EQ(root.Children("child").size(), 2u);
  EXPECT_EQ(root.Child("data")->text, "<not> &amp; parsed");
  EXPECT_TRUE(root.Child("empty")->children.empty());
  EXPECT_EQ(root.Children("child")[1]->line, 9);
}

TEST(Xml, ErrorsNameTheLine) {
  EXPECT_EQ(ErrorOf(""), "x.xml:1: XML: expected a root element, got the end of the file");
  EXPECT_EQ(ErrorOf("<a>\n<b>\n</a>"), "x.xml:3: XML: expected </b> (opened on line 2), got </a>");
  EXPECT_EQ(ErrorOf("<a>\n<b>\n"), "x.xml:3: XML: unexpected end of file: <b> (line 2) is not closed");
  EXPECT_EQ(ErrorOf("<a x=\"1\" x=\"2\"/>"), "x.xml:1: XML: attribute x appears twice in <a>");
  EXPECT_EQ(ErrorOf("<a>\n&nbsp;</a>"),
            "x.xml:2: XML: unknown entity &nbsp; (expected &amp; &lt; &gt; &quot; &apos; or &#N;)");
  EXPECT_EQ(ErrorOf("<a>&amp</a>"), "x.xml:1: XML: expected an entity such as &amp; (missing ';')");
  EXPECT_EQ(ErrorOf("<a>&#0;</a>"), "x.xml:1: XML: character reference &#0; is not a valid character");
  EXPECT_EQ(ErrorOf("<a>&#x110000;</a>"), "x.xml:1: XML: character reference &#x110000; is beyond U+10FFFF");
  EXPECT_EQ(ErrorOf("<a x=1/>"), "x.xml:1: XML: expected a quoted value for attribute x");
  EXPECT_EQ(ErrorOf("<a x=\"1\"y=\"2\"/>"), "x.xml:1: XML: expected a space, '>' or '/>' in <a>");
  EXPECT_EQ(ErrorOf("<a x=\"<\"/>"), "x.xml:1: XML: '<' inside the value of attribute x");
  EXPECT_EQ(ErrorOf("<a/>\n<b/>"), "x.xml:2: XML: expected the end of the file after </a>");
  EXPECT_EQ(ErrorOf("text"), "x.xml:1: XML: expected '<' starting the root element");
  EXPECT_EQ(ErrorOf("<a>\n<!-- never closed\n</a>"), "x.xml:2: XML: comment is not closed (expected '-->')");
  EXPECT_EQ(ErrorOf("<!DOCTYPE a [<!ENTITY x \"y\">]><a/>"),
            "x.xml:1: XML: DOCTYPE with an internal subset is not supported");
  EXPECT_EQ(ErrorOf("<1a/>"), "x.xml:1: XML: expected an element name after '<'");
  std::string deep;
  for (int i = 0; i < kMaxXmlDepth + 1; ++i) deep += "<a>";
  EXPECT_EQ(ErrorOf(deep), "x.xml:1: XML: elements nested deeper than " + std::to_string(kMaxXmlDepth));
}

const char* kCvatLike =
    "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<annotations>\n <version>1.1</version>\n"
    " <track id=\"0\" label=\"left\" source=\"manual\">\n"
    "  <points frame=\"12\" outside=\"0\" occluded=\"0\" keyframe=\"1\" points=\"320.50,240.20\" z_order=\"0\">\n"
    "   <attribute name=\"subject\">s1 &amp; co</attribute>\n  </points>\n"
    "  <points frame=\"13\" outside=\"1\" occluded=\"0\" keyframe=\"1\" points=\"320.50,240.20\" z_order=\"0\"/>\n"
    " </track>\n<!-- c --><![CDATA[x]]>\n</annotations>\n";

// Property (seeded): random byte mutations of a valid document parse or throw Error, never crash
// or throw anything else; every truncation throws Error.
TEST(Xml, MutationsAndTruncationsOnlyThrowError) {
  const std::string base = kCvatLike;
  // The CDATA outside an element is an error in the base: use the part before it.
  const std::string valid = base.substr(0, base.find("<!-- c -->")) + "</annotations>\n";
  ASSERT_NO_THROW(ParseXml(valid, "v.xml"));
  for (size_t n = 0; n <= valid.rfind('>'); ++n)
    ASSERT_THROW(ParseXml(valid.substr(0, n), "t.xml"), Error) << "prefix " << n;
  const char alphabet[] = "<>/=\"'&;#x![]-?abc 0\n\xC3";
  Rng rng(test::BaseSeed());
  int parsed = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string s = valid;
    const int edits = 1 + static_cast<int>(rng.Below(4));
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng.Below(s.size());
      switch (rng.Below(3)) {
        case 0: s[at] = alphabet[rng.Below(sizeof(alphabet) - 1)]; break;
        case 1: s.erase(at, 1 + rng.Below(8)); break;
        default: s.insert(at, 1, alphabet[rng.Below(sizeof(alphabet) - 1)]); break;
      }
    }
    try {
      ParseXml(s, "m.xml");
      ++parsed;
    } catch (const Error& e) {
      ASSERT_EQ(std::string(e.what()).rfind("m.xml:", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(parsed, 100);  // Many mutations (inside text or values) stay valid.
}

}  // namespace
}  // namespace trailpatch
