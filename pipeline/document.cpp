// The report Document's builders, base64 and the Markdown renderer (pipeline/document.h); the
// HTML renderer is pipeline/document_html.cpp.
// Guarantees: renderMarkdown is GitHub-flavoured Markdown whose tables keep their shape (a `|`
// in a cell is escaped, a newline becomes a space) and whose code blocks print verbatim (the
// fence is longer than any backtick run inside).
#include "pipeline/document.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>

namespace shiftlaw::pipeline {

Document& Document::heading(int level, Text text) {
  blocks.push_back(Heading{level, std::move(text)});
  return *this;
}
Document& Document::paragraph(Text text) {
  blocks.push_back(Paragraph{std::move(text)});
  return *this;
}
Document& Document::list(std::vector<Text> items) {
  blocks.push_back(List{std::move(items)});
  return *this;
}
Document& Document::code(std::string text) {
  blocks.push_back(Code{std::move(text)});
  return *this;
}
Document& Document::table(Table t) {
  blocks.push_back(std::move(t));
  return *this;
}
Document& Document::image(std::string path, Text caption) {
  blocks.push_back(Image{std::move(path), std::move(caption)});
  return *this;
}

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    // 3 bytes -> 24 bits -> 4 sextets; a short final group is padded with '='.
    size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k)
      v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k)
      out += k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

namespace {

/// The longest run of `c` in `s`.
size_t longestRun(const std::string& s, char c) {
  size_t best = 0, run = 0;
  for (char ch : s) {
    run = ch == c ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

/// A table cell: `|` would end the cell and a newline the row.
std::string cell(const Text& t) {
  std::string out;
  for (char c : t)
    out += c == '|' ? std::string("\\|") : c == '\n' ? std::string(" ") : std::string(1, c);
  return out;
}

std::string row(const std::vector<Text>& cells) {
  std::string out = "|";
  for (const Text& c : cells)
    out += " " + cell(c) + " |";
  return out + "\n";
}

/// An image's link target: <...> keeps spaces and parentheses in a path one link.
std::string linkTarget(const std::string& path) {
  bool plain = path.find_first_of(" ()<>") == std::string::npos;
  return plain ? path : "<" + path + ">";
}

/// An image's alt text: a bracket would end the link text early.
std::string altText(const Text& t) {
  std::string out;
  for (char c : t)
    out += c == '[' || c == ']' ? std::string("\\") + c : std::string(1, c);
  return out;
}

struct MarkdownBlock {
  std::string operator()(const Heading& h) const {
    return std::string(static_cast<size_t>(std::clamp(h.level, 1, 6)), '#') + " " + h.text + "\n";
  }
  std::string operator()(const Paragraph& p) const { return p.text + "\n"; }
  std::string operator()(const List& l) const {
    std::string out;
    for (const Text& item : l.items)
      out += "- " + item + "\n";
    return out;
  }
  std::string operator()(const Code& c) const {
    std::string fence(std::max<size_t>(3, longestRun(c.text, '`') + 1), '`');
    std::string body = c.text.empty() || c.text.back() == '\n' ? c.text : c.text + "\n";
    return fence + "\n" + body + fence + "\n";
  }
  std::string operator()(const Table& t) const {
    SHIFTLAW_ASSERT(t.numeric.empty() || t.numeric.size() == t.header.size(),
                    "a table's numeric flags must match its header");
    std::string out = row(t.header) + "|";
    for (size_t i = 0; i < t.header.size(); ++i)
      out += !t.numeric.empty() && t.numeric[i] ? "---:|" : "---|";
    out += "\n";
    for (const auto& r : t.rows) {
      SHIFTLAW_ASSERT(r.size() == t.header.size(), "a table row must be as wide as its header");
      out += row(r);
    }
    if (!t.caption.empty()) out += "\n*" + t.caption + "*\n";
    return out;
  }
  std::string operator()(const Image& i) const {
    std::string out = "![" + altText(i.caption) + "](" + linkTarget(i.path) + ")\n";
    if (!i.caption.empty()) out += "\n*" + i.caption + "*\n";
    return out;
  }
};

} // namespace

std::string renderMarkdown(const Document& doc) {
  std::string out;
  for (const Block& b : doc.blocks)
    out += (out.empty() ? "" : "\n") + std::visit(MarkdownBlock{}, b);
  return out;
}

} // namespace shiftlaw::pipeline
