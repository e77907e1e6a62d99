#include "trailpatch/codec/xml.h"

#include <cstdint>

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool IsNameStart(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || u >= 0x80;
}
bool IsNameChar(char c) {
  return IsNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    *out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    *out += static_cast<char>(0xC0 | (cp >> 6));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    *out += static_cast<char>(0xE0 | (cp >> 12));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    *out += static_cast<char>(0xF0 | (cp >> 18));
    *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class Parser {
 public:
  // many_roots: accept a sequence of top-level elements (ParseXmlElements).
  Parser(const std::string& text, const std::string& source, bool many_roots)
      : s_(text), source_(source), many_roots_(many_roots) {}

  XmlElement Parse() {
    // Prolog: declaration, comments, PIs, DOCTYPE, whitespace.
    if (StartsAt("\xEF\xBB\xBF")) pos_ += 3;  // UTF-8 byte order mark.
    SkipMisc(true);
    if (Eof()) Fail("expected a root element, got the end of the file");
    if (Peek() != '<') Fail("expected '<' starting the root element");
    std::vector<XmlElement> stack;
    bool done = false;
    while (!done) {
      if (Eof()) {
        if (stack.empty()) Fail("expected a root element");
        Fail("unexpected end of file: <" + stack.back().name + "> (line " +
             std::to_string(stack.back().line) + ") is not closed");
      }
      if (Peek() != '<') {
        if (stack.empty()) Fail("expected '<'");
        ReadText(&stack.back().text);
        continue;
      }
      if (StartsAt("<!--")) {
        SkipComment();
      } else if (StartsAt("<![CDATA[")) {
        if (stack.empty()) Fail("CDATA outside the root element");
        ReadCdata(&stack.back().text);
      } else if (StartsAt("<?")) {
        SkipPi();
      } else if (StartsAt("<!")) {
        Fail("expected an element, comment or CDATA section after '<!'");
      } else if (StartsAt("</")) {
        const long line = line_;
        pos_ += 2;
        const std::string name = ReadName("element name after '</'");
        SkipSpace();
        Expect('>', "'>' closing </" + name);
        if (stack.empty()) Fail("unexpected </" + name + ">");
        if (stack.back().name != name)
          FailAt(line, "expected </" + stack.back().name + "> (opened on line " +
                           std::to_string(stack.back().line) + "), got </" + name + ">");
        XmlElement e = std::move(stack.back());
        stack.pop_back();
        if (stack.empty()) {
          if (FinishRoot(std::move(e))) return std::move(roots_);
          continue;
        }
        stack.back().children.push_back(std::move(e));
      } else {
        XmlElement e;
        bool empty = false;
        ReadStartTag(&e, &empty);
        if (empty) {
          if (stack.empty()) {
            if (FinishRoot(std::move(e))) return std::move(roots_);
            continue;
          }
          stack.back().children.push_back(std::move(e));
        } else {
          if (static_cast<int>(stack.size()) >= kMaxXmlDepth)
            Fail("elements nested deeper than " + std::to_string(kMaxXmlDepth));
          stack.push_back(std::move(e));
        }
      }
    }
    Fail("unreachable");
  }

 private:
  // After a top-level element: true when the document ends here (roots_ is then the result:
  // the root itself, or with many_roots_ the nameless element holding every top-level one).
  bool FinishRoot(XmlElement root) {
    SkipMisc(false);
    const bool end = Eof();
    if (!end && !many_roots_) Fail("expected the end of the file after </" + root.name + ">");
    if (!many_roots_) {
      roots_ = std::move(root);
    } else {
      if (roots_.children.empty()) roots_.line = root.line;
      roots_.children.push_back(std::move(root));
    }
    return end;
  }

  bool Eof() const { return pos_ >= s_.size(); }
  char Peek() const { return s_[pos_]; }
  bool StartsAt(const char* lit) const { return s_.compare(pos_, std::char_traits<char>::length(lit), lit) == 0; }
  void Advance() {
    if (s_[pos_] == '\n') ++line_;
    ++pos_;
  }
  [[noreturn]] void Fail(const std::string& what) const { FailAt(line_, what); }
  [[noreturn]] void FailAt(long line, const std::string& what) const {
    ThrowError(source_, line, "XML", what);
  }
  void Expect(char c, const std::string& what) {
    if (Eof()) Fail("expected " + what + ", got the end of the file");
    if (Peek() != c) Fail("expected " + what + ", got '" + std::string(1, Peek()) + "'");
    Advance();
  }
  void SkipSpace() {
    while (!Eof() && IsSpace(Peek())) Advance();
  }

  // Whitespace, comments, PIs (and, before the root, one DOCTYPE).
  void SkipMisc(bool prolog) {
    bool doctype_seen = false;
    for (;;) {
      SkipSpace();
      if (StartsAt("<!--")) SkipComment();
      else if (StartsAt("<?")) SkipPi();
      else if (prolog && !doctype_seen && StartsAt("<!DOCTYPE")) {
        SkipDoctype();
        doctype_seen = true;
      } else return;
    }
  }

  void SkipUntil(const char* end, const std::string& what, long start_line) {
    const size_t n = std::char_traits<char>::length(end);
    while (!Eof() && !StartsAt(end)) Advance();
    if (Eof()) FailAt(start_line, what + " is not closed (expected '" + end + "')");
    pos_ += n;
  }
  void SkipComment() {
    const long line = line_;
    pos_ += 4;
    SkipUntil("-->", "comment", line);
  }
  void SkipPi() {
    const long line = line_;
    pos_ += 2;
    SkipUntil("?>", "processing instruction", line);
  }
  void SkipDoctype() {
    const long line = line_;
    while (!Eof() && Peek() != '>') {
      if (Peek() == '[') Fail("DOCTYPE with an internal subset is not supported");
      Advance();
    }
    if (Eof()) FailAt(line, "DOCTYPE is not closed");
    Advance();
  }
  void ReadCdata(std::string* out) {
    const long line = line_;
    pos_ += 9;
    const size_t start = pos_;
    while (!Eof() && !StartsAt("]]>")) Advance();
    if (Eof()) FailAt(line, "CDATA section is not closed (expected ']]>')");
    out->append(s_, start, pos_ - start);
    pos_ += 3;
  }

  std::string ReadName(const std::string& what) {
    if (Eof() || !IsNameStart(Peek())) Fail("expected " + what);
    const size_t start = pos_;
    while (!Eof() && IsNameChar(Peek())) ++pos_;
    return s_.substr(start, pos_ - start);
  }

  // After '&': one entity or character reference, appended decoded.
  void ReadReference(std::string* out) {
    const size_t semi = s_.find(';', pos_);
    if (semi == std::string::npos || semi - pos_ > 12) Fail("expected an entity such as &amp; (missing ';')");
    const std::string name = s_.substr(pos_ + 1, semi - pos_ - 1);
    if (name == "amp") *out += '&';
    else if (name == "lt") *out += '<';
    else if (name == "gt") *out += '>';
    else if (name == "quot") *out += '"';
    else if (name == "apos") *out += '\'';
    else if (name.size() >= 2 && name[0] == '#') {
      const bool hex = name[1] == 'x';
      const std::string digits = name.substr(hex ? 2 : 1);
      if (digits.empty()) Fail("expected digits in the character reference &" + name + ";");
      uint32_t cp = 0;
      for (char c : digits) {
        int d = -1;
        if (c >= '0' && c <= '9') d = c - '0';
        else if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
        else if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
        if (d < 0) Fail("bad character reference &" + name + ";");
        cp = cp * (hex ? 16 : 10) + static_cast<uint32_t>(d);
        if (cp > 0x10FFFF) Fail("character reference &" + name + "; is beyond U+10FFFF");
      }
      if (cp == 0 || (cp >= 0xD800 && cp <= 0xDFFF))
        Fail("character reference &" + name + "; is not a valid character");
      AppendUtf8(cp, out);
    } else {
      Fail("unknown entity &" + name + "; (expected &amp; &lt; &gt; &quot; &apos; or &#N;)");
    }
    pos_ = semi + 1;
  }

  void ReadText(std::string* out) {
    while (!Eof() && Peek() != '<') {
      if (Peek() == '&') ReadReference(out);
      else {
        *out += Peek();
        Advance();
      }
    }
  }

  void ReadStartTag(XmlElement* e, bool* empty) {
    e->line = line_;
    ++pos_;  // '<'
    e->name = ReadName("an element name after '<'");
    for (;;) {
      const bool had_space = !Eof() && IsSpace(Peek());
      SkipSpace();
      if (Eof()) FailAt(e->line, "start tag <" + e->name + " is not closed");
      if (Peek() == '>') {
        Advance();
        *empty = false;
        return;
      }
      if (StartsAt("/>")) {
        pos_ += 2;
        *empty = true;
        return;
      }
      if (!had_space) Fail("expected a space, '>' or '/>' in <" + e->name + ">");
      const std::string key = ReadName("an attribute name or '>' in <" + e->name + ">");
      SkipSpace();
      Expect('=', "'=' after attribute " + key);
      SkipSpace();
      if (Eof() || (Peek() != '"' && Peek() != '\'')) Fail("expected a quoted value for attribute " + key);
      const char quote = Peek();
      const long value_line = line_;
      Advance();
      std::string value;
      while (!Eof() && Peek() != quote) {
        if (Peek() == '<') Fail("'<' inside the value of attribute " + key);
        if (Peek() == '&') ReadReference(&value);
        else {
          value += Peek();
          Advance();
        }
      }
      if (Eof()) FailAt(value_line, "value of attribute " + key + " is not closed");
      Advance();
      if (e->Attribute(key)) Fail("attribute " + key + " appears twice in <" + e->name + ">");
      e->attributes.emplace_back(key, std::move(value));
    }
  }

  const std::string& s_;
  const std::string& source_;
  const bool many_roots_;
  XmlElement roots_;
  size_t pos_ = 0;
  long line_ = 1;
};

}  // namespace

const std::string* XmlElement::Attribute(const std::string& key) const {
  for (const auto& [k, v] : attributes)
    if (k == key) return &v;
  return nullptr;
}

const XmlElement* XmlElement::Child(const std::string& child_name) const {
  for (const auto& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

std::vector<const XmlElement*> XmlElement::Children(const std::string& child_name) const {
  std::vector<const XmlElement*> out;
  for (const auto& c : children)
    if (c.name == child_name) out.push_back(&c);
  return out;
}

XmlElement ParseXml(const std::string& text, const std::string& source_name) {
  return Parser(text, source_name, /*many_roots=*/false).Parse();
}

XmlElement ParseXmlElements(const std::string& text, const std::string& source_name) {
  return Parser(text, source_name, /*many_roots=*/true).Parse();
}

}  // namespace trailpatch
