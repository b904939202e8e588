// A real browser for tests of HTML pages: headless Chromium (Debian package `chromium`, which
// scripts/setup.sh installs) loads a page, reports how many of its images decoded, and takes a
// screenshot. The page is loaded from a copy in a fresh directory with every host name
// unresolvable, so an image that needs a file beside the page or the network does not decode:
// a page that passes is self-contained.
#pragma once

#include "run.h"
#include "support/subprocess.h"

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace shiftlaw::testing {

/// The Chromium binary, or "" when it is not installed.
inline std::string chromiumBinary() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (std::filesystem::exists(p)) return p;
  return "";
}

/// What a test reports when Chromium is missing: the set-up installs it, so this is a failure.
inline const char* kNoChromium =
    "headless Chromium is not installed (/usr/bin/chromium): run scripts/setup.sh, or "
    "apt-get install chromium";

/// One headless Chromium run on `url`; its stdout and stderr together, or the reason it failed
/// in `error`.
struct BrowserRun {
  std::string out, error;
};

inline BrowserRun runChromium(const std::filesystem::path& work, const std::string& url,
                              const std::vector<std::string>& flags) {
  std::string chromium = chromiumBinary();
  if (chromium.empty()) return {"", kNoChromium};
  // A private profile so runs do not share state (or a lock) with any other Chromium; a hard
  // time limit so a hung browser fails the test instead of the suite's timeout.
  std::vector<std::string> argv = {"timeout",
                                   "120",
                                   chromium,
                                   "--headless",
                                   "--no-sandbox",
                                   "--disable-gpu",
                                   "--no-first-run",
                                   "--user-data-dir=" + (work / "profile").string(),
                                   "--host-resolver-rules=MAP * ~NOTFOUND",
                                   "--virtual-time-budget=10000"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  argv.push_back(url);
  std::filesystem::path log = work / "chromium.log";
  std::filesystem::remove(log);
  int rc = runCommand(argv, log.string());
  std::error_code ec;
  std::filesystem::remove_all(work / "profile", ec); // a few MB per run, of no use after it
  BrowserRun r{readFile(log), ""};
  if (rc != 0) r.error = "chromium exited with status " + std::to_string(rc) + ":\n" + r.out;
  return r;
}

/// How many of a page's <img> elements decoded (naturalWidth > 0), of how many.
struct ImageCount {
  int decoded = -1, total = -1;
  std::string error; ///< empty on success
};

/// Loads the HTML file `page` in headless Chromium and counts its decoded images once the
/// window's load event (which waits for every image) has fired. `work` is a scratch directory.
inline ImageCount countDecodedImages(const std::filesystem::path& page,
                                     const std::filesystem::path& work) {
  std::string html = readFile(page);
  size_t body = html.rfind("</body>");
  if (body == std::string::npos) return {-1, -1, page.string() + " has no </body>"};
  // The count comes back through the title, which --dump-dom prints.
  html.insert(body,
              "<script>window.addEventListener('load', function () {"
              " var imgs = Array.from(document.images);"
              " var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });"
              " document.title = 'shiftlaw-images:' + ok.length + '/' + imgs.length; });"
              "</script>\n");
  std::filesystem::create_directories(work);
  std::filesystem::path copy = work / "page-under-test.html";
  std::ofstream(copy, std::ios::binary) << html;
  BrowserRun r = runChromium(work, "file://" + copy.string(), {"--dump-dom"});
  if (!r.error.empty()) return {-1, -1, r.error};
  std::smatch m;
  if (!std::regex_search(r.out, m, std::regex(R"(<title>shiftlaw-images:(\d+)/(\d+)</title>)")))
    return {-1, -1, "the page's load handler did not run; chromium printed:\n" + r.out};
  return {std::stoi(m[1]), std::stoi(m[2]), ""};
}

/// A screenshot of the HTML file `page` (width x height pixels) into `png`; "" or the error.
inline std::string screenshot(const std::filesystem::path& page, const std::filesystem::path& png,
                              int width, int height, const std::filesystem::path& work) {
  std::filesystem::create_directories(work);
  std::filesystem::remove(png);
  BrowserRun r =
      runChromium(work, "file://" + std::filesystem::absolute(page).string(),
                  {"--screenshot=" + png.string(),
                   "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                   "--hide-scrollbars"});
  if (!r.error.empty()) return r.error;
  if (!std::filesystem::exists(png)) return "chromium wrote no screenshot:\n" + r.out;
  return "";
}

} // namespace shiftlaw::testing
