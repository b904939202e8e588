// A report as structured content, rendered two ways from the one source: Markdown (report.md,
// images beside it as relative links) and a self-contained HTML page (report.html: styles
// inline, every image embedded as a data: URI, so it opens from a file or an email
// attachment). No Markdown is parsed anywhere: the pipeline builds a Document, and each
// renderer prints it.
#pragma once

#include <string>
#include <variant>
#include <vector>

namespace shiftlaw::pipeline {

/// Inline text: plain text with `code` spans and **bold** (the only inline markup). Both
/// renderers escape everything else (HTML: & < > "; Markdown: | inside table cells).
using Text = std::string;

struct Heading {
  int level = 2; ///< 1 = the title (once), 2 = a section, 3 = a subsection
  Text text;
};

struct Paragraph {
  Text text;
};

/// A bulleted list.
struct List {
  std::vector<Text> items;
};

/// Preformatted text (a law, a command): printed verbatim in a monospace block.
struct Code {
  std::string text;
};

/// A table: a header row and body rows of the same width. `numeric[i]` right-aligns column i.
struct Table {
  std::vector<Text> header;
  std::vector<std::vector<Text>> rows;
  std::vector<bool> numeric; ///< empty: every column left-aligned
  Text caption;              ///< printed under the table; may be empty
};

/// A PNG on disk. `path` is relative to the directory the report is written to.
struct Image {
  std::string path;
  Text caption; ///< also the image's alt text
};

using Block = std::variant<Heading, Paragraph, List, Code, Table, Image>;

struct Document {
  std::vector<Block> blocks;

  Document& heading(int level, Text text);
  Document& paragraph(Text text);
  Document& list(std::vector<Text> items);
  Document& code(std::string text);
  Document& table(Table t);
  Document& image(std::string path, Text caption);
};

/// GitHub-flavoured Markdown. Images are relative links (`![caption](path)`).
std::string renderMarkdown(const Document& doc);

/// One HTML5 page: a <style> block, every Image read from `baseDir`/path and embedded as
/// data:image/png;base64. Throws a UserError (E-io) naming an image that cannot be read or
/// is not a PNG (checked by its signature), so a report never shows a broken image.
std::string renderHtml(const Document& doc, const std::string& baseDir);

/// RFC 4648 base64 (with padding).
std::string base64(const std::string& bytes);

} // namespace shiftlaw::pipeline
