// The report Document as one self-contained HTML5 page (pipeline/document.h).
// Requires: every Image's file under baseDir is a PNG.
// Guarantees: the page loads nothing (styles inline, images as data: URIs, no script, no
// font), so it opens from a file or an attachment as it was written; & < > " are escaped in
// all text; every h2 has a unique id, listed in a table of contents after the title.
#include "pipeline/document.h"

#include "support/diagnostics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>

namespace shiftlaw::pipeline {

namespace {

namespace fs = std::filesystem;

// One look, compact: a system font, a readable measure, tables that read as tables.
constexpr const char* kStyle = R"(
body { margin: 0; color: #1b1f24; background: #fff;
  font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1100px; margin: 0 auto; padding: 24px 32px 64px; }
h1 { font-size: 1.9em; margin: 0.3em 0 0.4em; }
h2 { font-size: 1.4em; margin: 1.8em 0 0.5em; padding-bottom: 0.2em; border-bottom: 1px solid #d8dee4; }
h3 { font-size: 1.15em; margin: 1.4em 0 0.4em; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, "DejaVu Sans Mono", monospace;
  font-size: 0.9em; }
code { background: #f0f2f4; padding: 0.1em 0.3em; border-radius: 3px; }
pre { background: #f6f8fa; border: 1px solid #d8dee4; border-radius: 4px; padding: 10px 14px;
  overflow-x: auto; line-height: 1.4; }
pre code { background: none; padding: 0; }
nav.toc { background: #f6f8fa; border: 1px solid #d8dee4; border-radius: 4px; padding: 8px 16px;
  display: inline-block; }
nav.toc p { margin: 0; font-weight: 600; }
nav.toc ol { margin: 4px 0; padding-left: 1.4em; }
a { color: #0969da; text-decoration: none; }
a:hover { text-decoration: underline; }
.table { overflow-x: auto; margin: 1em 0; }
table { border-collapse: collapse; font-size: 0.95em; }
caption { caption-side: bottom; text-align: left; padding-top: 6px; color: #57606a; font-size: 0.9em; }
th, td { border: 1px solid #d0d7de; padding: 4px 10px; text-align: left; vertical-align: top; }
th { background: #eaeef2; }
tbody tr:nth-child(even) { background: #f6f8fa; }
.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
figure { margin: 1.5em 0; text-align: center; }
figure img { max-width: 100%; height: auto; }
figcaption { color: #57606a; font-size: 0.9em; margin-top: 6px; }
)";

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

/// Where the `**` closing one opened before `from` is, skipping code spans (their `**` is
/// literal); npos when none.
size_t boldClose(const std::string& s, size_t from) {
  for (size_t i = from; i < s.size(); ++i) {
    if (s[i] == '`') {
      size_t end = s.find('`', i + 1);
      if (end != std::string::npos) i = end;
    } else if (s.compare(i, 2, "**") == 0) {
      return i;
    }
  }
  return std::string::npos;
}

/// Inline Text as HTML: escaped first, then `code` and **bold** become tags (`tags` false:
/// the markers are dropped instead, for <title> and ids). An unmatched marker stays literal.
std::string inlineHtml(const Text& text, bool tags = true) {
  std::string s = escape(text), out;
  bool bold = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      size_t end = s.find('`', i + 1);
      if (end != std::string::npos) {
        std::string body = s.substr(i + 1, end - i - 1);
        out += tags ? "<code>" + body + "</code>" : body;
        i = end;
        continue;
      }
    } else if (s.compare(i, 2, "**") == 0 && (bold || boldClose(s, i + 2) != std::string::npos)) {
      if (tags) out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
      continue;
    }
    out += s[i];
  }
  return out;
}

/// The text of an id: lower-case letters and digits, any other run (markup too) one '-'.
std::string slug(const Text& text) {
  std::string out;
  for (char c : text) {
    unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u))
      out += static_cast<char>(std::tolower(u));
    else if (!out.empty() && out.back() != '-')
      out += '-';
  }
  while (!out.empty() && out.back() == '-')
    out.pop_back();
  return out.empty() ? "section" : out;
}

/// The PNG at baseDir/path as a data: URI; a UserError (E-io) naming it otherwise.
std::string pngDataUri(const std::string& baseDir, const std::string& path) {
  std::string file = (fs::path(baseDir) / path).string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    userError(nullptr, {}, "E-io",
              fmt::format("report image '{}' cannot be read: no such file", file));
  std::string bytes = readFile(file);
  static const std::string kSignature = "\x89PNG\r\n\x1a\n";
  if (bytes.compare(0, kSignature.size(), kSignature) != 0)
    userError(nullptr, {}, "E-io",
              fmt::format("report image '{}' is not a PNG (no PNG signature)", file));
  return "data:image/png;base64," + base64(bytes);
}

struct HtmlBlock {
  const std::string& baseDir;
  std::map<const Heading*, std::string>& ids;

  std::string operator()(const Heading& h) const {
    int level = std::clamp(h.level, 1, 6);
    auto id = ids.find(&h);
    std::string attr = id == ids.end() ? "" : fmt::format(" id=\"{}\"", id->second);
    return fmt::format("<h{0}{1}>{2}</h{0}>\n", level, attr, inlineHtml(h.text));
  }
  std::string operator()(const Paragraph& p) const { return "<p>" + inlineHtml(p.text) + "</p>\n"; }
  std::string operator()(const List& l) const {
    std::string out = "<ul>\n";
    for (const Text& item : l.items)
      out += "<li>" + inlineHtml(item) + "</li>\n";
    return out + "</ul>\n";
  }
  std::string operator()(const Code& c) const {
    return "<pre><code>" + escape(c.text) + "</code></pre>\n";
  }
  std::string operator()(const Table& t) const {
    SHIFTLAW_ASSERT(t.numeric.empty() || t.numeric.size() == t.header.size(),
                    "a table's numeric flags must match its header");
    auto cells = [&](const std::vector<Text>& r, const char* tag) {
      SHIFTLAW_ASSERT(r.size() == t.header.size(), "a table row must be as wide as its header");
      std::string out = "<tr>";
      for (size_t i = 0; i < r.size(); ++i) {
        bool num = !t.numeric.empty() && t.numeric[i];
        out += fmt::format("<{0}{1}>{2}</{0}>", tag, num ? " class=\"num\"" : "", inlineHtml(r[i]));
      }
      return out + "</tr>\n";
    };
    std::string out = "<div class=\"table\"><table>\n";
    if (!t.caption.empty()) out += "<caption>" + inlineHtml(t.caption) + "</caption>\n";
    out += "<thead>\n" + cells(t.header, "th") + "</thead>\n<tbody>\n";
    for (const auto& r : t.rows)
      out += cells(r, "td");
    return out + "</tbody>\n</table></div>\n";
  }
  std::string operator()(const Image& i) const {
    std::string out = fmt::format("<figure><img src=\"{}\" alt=\"{}\">",
                                  pngDataUri(baseDir, i.path), inlineHtml(i.caption, false));
    if (!i.caption.empty()) out += "<figcaption>" + inlineHtml(i.caption) + "</figcaption>";
    return out + "</figure>\n";
  }
};

} // namespace

std::string renderHtml(const Document& doc, const std::string& baseDir) {
  // Ids first, so the table of contents can precede the sections it links to.
  std::map<const Heading*, std::string> ids;
  std::map<std::string, int> used;
  std::string title, toc;
  for (const Block& b : doc.blocks) {
    const auto* h = std::get_if<Heading>(&b);
    if (!h) continue;
    if (h->level == 1 && title.empty()) title = inlineHtml(h->text, false);
    if (h->level != 2) continue;
    std::string id = slug(h->text);
    if (int n = ++used[id]; n > 1) id += fmt::format("-{}", n);
    ids[h] = id;
    toc += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", id, inlineHtml(h->text));
  }
  if (!toc.empty()) toc = "<nav class=\"toc\">\n<p>Contents</p>\n<ol>\n" + toc + "</ol>\n</nav>\n";
  std::string body;
  bool tocPlaced = toc.empty();
  for (const Block& b : doc.blocks) {
    const auto* h = std::get_if<Heading>(&b);
    // After the title, or before the first block when there is none.
    if (!tocPlaced && !(h && h->level == 1)) {
      body += toc;
      tocPlaced = true;
    }
    body += std::visit(HtmlBlock{baseDir, ids}, b);
  }
  if (!tocPlaced) body += toc;
  return fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                     "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                     "<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<main>\n{}</main>\n"
                     "</body>\n</html>\n",
                     title.empty() ? "shiftlaw report" : title, kStyle, body);
}

} // namespace shiftlaw::pipeline
