// The one XML reader of trailpatch: a small, strict reader for the subset annotation tools
// export (CVAT) and PCL's ImageGrabber writes (frame_<ts>.xml calibration): elements,
// attributes ('...' or "..."), character data, CDATA sections, the five named entities and
// numeric character references, comments, processing instructions (<?xml ...?>) and a DOCTYPE
// without an internal subset (skipped). Anything else is an Error "SOURCE:LINE: XML: what was
// expected". Fuzz-safe: iterative (no recursion), nesting limited to kMaxXmlDepth, every read
// bounds-checked; bad input throws, never crashes.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace trailpatch {

constexpr int kMaxXmlDepth = 256;

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // In document order, decoded.
  std::vector<XmlElement> children;
  std::string text;  // Character data directly inside this element, decoded, concatenated.
  long line = 0;     // 1-based line of the start tag.

  // nullptr when absent.
  const std::string* Attribute(const std::string& key) const;
  const XmlElement* Child(const std::string& child_name) const;  // The first one.
  std::vector<const XmlElement*> Children(const std::string& child_name) const;
};

// The root element. Throws Error naming `source_name` and the line.
XmlElement ParseXml(const std::string& text, const std::string& source_name);

// A document with one or more top-level elements, as boost::property_tree writes a tree with
// several keys (PCL ImageGrabber's <rgb>...</rgb><depth>...</depth>): a nameless element whose
// children are the top-level elements, in order. Otherwise as strict as ParseXml.
XmlElement ParseXmlElements(const std::string& text, const std::string& source_name);

}  // namespace trailpatch
