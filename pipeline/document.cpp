// Rendering a report Document as Markdown and as self-contained HTML (pipeline/document.h).
#include "pipeline/document.h"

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

} // namespace shiftlaw::pipeline
