// The commands the README and docs/ show, as tests read them: test_options parses each one,
// test_docs runs each one.
#pragma once

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace shiftlaw::testing {

namespace doc_fs = std::filesystem;

/// The `build/shiftlaw ...` command lines of a Markdown file's indented code (continuation
/// lines joined, comments cut, `a && b` split), with the file:line they start on.
inline std::vector<std::pair<std::string, std::string>>
documentedCommands(const doc_fs::path& file) {
  std::ifstream in(file);
  std::vector<std::pair<std::string, std::string>> out;
  std::string line, pending, where;
  int n = 0;
  auto finish = [&] {
    std::string text = pending;
    pending.clear();
    size_t hash = text.find(" #");
    if (hash != std::string::npos) text = text.substr(0, hash);
    size_t start = 0;
    while (start < text.size()) {
      size_t amp = text.find("&&", start);
      std::string part = text.substr(start, amp == std::string::npos ? amp : amp - start);
      part.erase(0, part.find_first_not_of(" "));
      if (part.rfind("build/shiftlaw ", 0) == 0) out.push_back({where, part});
      if (amp == std::string::npos) break;
      start = amp + 2;
    }
  };
  while (std::getline(in, line)) {
    ++n;
    std::string body = line;
    body.erase(0, body.find_first_not_of(" "));
    if (pending.empty() && body.rfind("time build/shiftlaw ", 0) == 0) body.erase(0, 5);
    if (pending.empty()) {
      if (line.rfind("    ", 0) != 0 || body.rfind("build/shiftlaw ", 0) != 0) continue;
      where = fmt::format("{}:{}", file.filename().string(), n);
    }
    bool more = !body.empty() && body.back() == '\\';
    pending += (pending.empty() ? "" : " ") + (more ? body.substr(0, body.size() - 1) : body);
    if (!more) finish();
  }
  return out;
}

/// Shell words: spaces split, single and double quotes group (no escapes inside).
inline std::vector<std::string> shellWords(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  char quote = 0;
  bool inWord = false;
  for (char c : text) {
    if (quote) {
      if (c == quote)
        quote = 0;
      else
        word += c;
    } else if (c == '"' || c == '\'') {
      quote = c, inWord = true;
    } else if (c == ' ') {
      if (inWord) words.push_back(word), word.clear(), inWord = false;
    } else {
      word += c, inWord = true;
    }
  }
  if (inWord) words.push_back(word);
  return words;
}

/// The tutorial's inline single-stage commands (`shiftlaw train ... --out DIR/train`), in order,
/// without "shiftlaw " and with DIR as written; a command with "..." is a pattern, not a command.
inline std::vector<std::string> tutorialCommands(const doc_fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::string t = text.str();
  std::regex inlineCommand("`shiftlaw ([a-z]+ [^`]+)`");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(t.begin(), t.end(), inlineCommand);
       it != std::sregex_iterator(); ++it)
    if ((*it)[1].str().find("...") == std::string::npos) out.push_back((*it)[1].str());
  return out;
}

} // namespace shiftlaw::testing
