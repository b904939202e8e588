// The report Document (pipeline/document.h): base64 against RFC 4648's test vectors, each
// block's Markdown against strings written out by hand, HTML escaping and inline markup, the
// PNG check on embedded images, and the page in a real browser (headless Chromium): every
// image of a report with two gnuplot figures decodes from the page alone.
#include "pipeline/document.h"
#include "sim/plot.h"
#include "support/browser.h"
#include "support/diagnostics.h"
#include "support/run.h"

#include <gtest/gtest.h>

using namespace shiftlaw;
using namespace shiftlaw::pipeline;
namespace fs = std::filesystem;

namespace {

const std::string kPngSignature = "\x89PNG\r\n\x1a\n";

TEST(Base64, Rfc4648TestVectors) {
  // RFC 4648, section 10.
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

TEST(Base64, HighBytesAreUnsigned) {
  // 0xff 0x00 = 111111 110000 0000(00): '/', 'w', 'A', then one pad.
  EXPECT_EQ(base64(std::string("\xff\x00", 2)), "/wA=");
  // The PNG signature: every PNG's base64 starts so.
  EXPECT_EQ(base64(kPngSignature), "iVBORw0KGgo=");
}

TEST(Markdown, Headings) {
  Document d;
  d.heading(1, "shiftlaw report").heading(2, "Closed loop `rtl`").heading(3, "Seeds");
  EXPECT_EQ(renderMarkdown(d), "# shiftlaw report\n\n## Closed loop `rtl`\n\n### Seeds\n");
}

TEST(Markdown, ParagraphKeepsInlineMarkup) {
  Document d;
  d.paragraph("The **exact** law `x*y` < 1.");
  EXPECT_EQ(renderMarkdown(d), "The **exact** law `x*y` < 1.\n");
}

TEST(Markdown, List) {
  Document d;
  d.list({"teacher: PPO", "student: `sbq`"});
  EXPECT_EQ(renderMarkdown(d), "- teacher: PPO\n- student: `sbq`\n");
}

TEST(Markdown, CodeFenceOutrunsTheBackticksInside) {
  Document a, b, c;
  a.code("u = 0.5*x");
  EXPECT_EQ(renderMarkdown(a), "```\nu = 0.5*x\n```\n");
  b.code("a ``b`` c\n");
  EXPECT_EQ(renderMarkdown(b), "```\na ``b`` c\n```\n");
  c.code("````\n");
  EXPECT_EQ(renderMarkdown(c), "`````\n````\n`````\n");
}

TEST(Markdown, TableAlignsNumericColumnsAndEscapesPipes) {
  Table t;
  t.header = {"design", "DSPs", "error | bound"};
  t.rows = {{"this", "2", "0.01"}, {"a|b", "10", "1e-3"}};
  t.numeric = {false, true, true};
  t.caption = "Resources on the **UP5K**.";
  Document d;
  d.table(t);
  EXPECT_EQ(renderMarkdown(d), "| design | DSPs | error \\| bound |\n"
                               "|---|---:|---:|\n"
                               "| this | 2 | 0.01 |\n"
                               "| a\\|b | 10 | 1e-3 |\n"
                               "\n"
                               "*Resources on the **UP5K**.*\n");
}

TEST(Markdown, TableWithoutNumericFlagsOrCaption) {
  Table t;
  t.header = {"a", "b"};
  t.rows = {{"1\n2", "x"}};
  Document d;
  d.table(t);
  EXPECT_EQ(renderMarkdown(d), "| a | b |\n|---|---|\n| 1 2 | x |\n");
}

TEST(Markdown, ImageThenItalicCaption) {
  Document d;
  d.image("figures/returns.png", "Return per episode [seed 0..999]");
  EXPECT_EQ(renderMarkdown(d), "![Return per episode \\[seed 0..999\\]](figures/returns.png)\n"
                               "\n"
                               "*Return per episode [seed 0..999]*\n");
  Document spaced;
  spaced.image("my fig.png", "");
  EXPECT_EQ(renderMarkdown(spaced), "![](<my fig.png>)\n");
}

TEST(Markdown, BlocksAreSeparatedByOneBlankLine) {
  Document d;
  d.heading(1, "T").paragraph("p").list({"i"});
  EXPECT_EQ(renderMarkdown(d), "# T\n\np\n\n- i\n");
}

/// The part of `html` between <main> and </main>.
std::string mainOf(const std::string& html) {
  size_t a = html.find("<main>\n"), b = html.find("</main>");
  EXPECT_NE(a, std::string::npos);
  EXPECT_NE(b, std::string::npos);
  return html.substr(a + 7, b - a - 7);
}

TEST(Html, EscapesEverythingAndConvertsInlineMarkup) {
  Document d;
  d.paragraph("a < b && c > \"d\"");
  d.paragraph("**bold** and `x < y`");
  d.paragraph("2 ** 3 and a `tick");
  d.paragraph("`a**b` **c**");
  d.code("<script>alert(\"x\")</script> **not bold**");
  EXPECT_EQ(
      mainOf(renderHtml(d, ".")),
      "<p>a &lt; b &amp;&amp; c &gt; &quot;d&quot;</p>\n"
      "<p><strong>bold</strong> and <code>x &lt; y</code></p>\n"
      "<p>2 ** 3 and a `tick</p>\n"
      "<p><code>a**b</code> <strong>c</strong></p>\n"
      "<pre><code>&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; **not bold**</code></pre>\n");
}

TEST(Html, TableCellsEscapedNumericColumnsMarked) {
  Table t;
  t.header = {"name", "value"};
  t.rows = {{"<b>&", "1.5"}};
  t.numeric = {false, true};
  t.caption = "x > 0";
  Document d;
  d.table(t);
  EXPECT_EQ(mainOf(renderHtml(d, ".")),
            "<div class=\"table\"><table>\n"
            "<caption>x &gt; 0</caption>\n"
            "<thead>\n"
            "<tr><th>name</th><th class=\"num\">value</th></tr>\n"
            "</thead>\n"
            "<tbody>\n"
            "<tr><td>&lt;b&gt;&amp;</td><td class=\"num\">1.5</td></tr>\n"
            "</tbody>\n"
            "</table></div>\n");
}

TEST(Html, TitleAndTableOfContents) {
  Document d;
  d.heading(1, "Report for `thesis` & co").paragraph("intro");
  d.heading(2, "Closed loop & RTL").heading(3, "Seeds").heading(2, "Results");
  d.heading(2, "Results");
  std::string html = renderHtml(d, ".");
  EXPECT_NE(html.find("<title>Report for thesis &amp; co</title>"), std::string::npos) << html;
  std::string body = mainOf(html);
  EXPECT_EQ(body, "<h1>Report for <code>thesis</code> &amp; co</h1>\n"
                  "<nav class=\"toc\">\n<p>Contents</p>\n<ol>\n"
                  "<li><a href=\"#closed-loop-rtl\">Closed loop &amp; RTL</a></li>\n"
                  "<li><a href=\"#results\">Results</a></li>\n"
                  "<li><a href=\"#results-2\">Results</a></li>\n"
                  "</ol>\n</nav>\n"
                  "<p>intro</p>\n"
                  "<h2 id=\"closed-loop-rtl\">Closed loop &amp; RTL</h2>\n"
                  "<h3>Seeds</h3>\n"
                  "<h2 id=\"results\">Results</h2>\n"
                  "<h2 id=\"results-2\">Results</h2>\n");
}

TEST(Html, OnePageWithInlineStyleAndNothingExternal) {
  Document d;
  d.heading(1, "T").heading(2, "S").paragraph("p");
  std::string html = renderHtml(d, ".");
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n")) << html;
  EXPECT_NE(html.find("<meta charset=\"utf-8\">"), std::string::npos);
  EXPECT_NE(html.find("<style>"), std::string::npos);
  for (const char* rule : {"max-width: 1100px", "tabular-nums", "sans-serif", "monospace",
                           "nth-child(even)", "max-width: 100%", "figcaption"})
    EXPECT_NE(html.find(rule), std::string::npos) << rule;
  for (const char* external : {"http:", "https:", "<link", "<script", "@import", "url(", "src="})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  EXPECT_TRUE(html.ends_with("</body>\n</html>\n"));
}

TEST(Html, EmbedsAPngAsADataUri) {
  fs::path dir = shiftlaw::testing::scratchDir("document-embed");
  fs::create_directories(dir / "figs");
  std::ofstream(dir / "figs" / "tiny.png", std::ios::binary) << kPngSignature;
  Document d;
  d.image("figs/tiny.png", "a \"tiny\" one");
  EXPECT_EQ(mainOf(renderHtml(d, dir.string())),
            "<figure><img src=\"data:image/png;base64,iVBORw0KGgo=\" alt=\"a &quot;tiny&quot; "
            "one\"><figcaption>a &quot;tiny&quot; one</figcaption></figure>\n");
}

/// renderHtml's UserError for `path` under `dir`: E-io, naming the file.
void expectImageRejected(const fs::path& dir, const std::string& path) {
  Document d;
  d.heading(1, "T").image(path, "c");
  try {
    renderHtml(d, dir.string());
    ADD_FAILURE() << path << " was embedded";
  } catch (const UserError& e) {
    EXPECT_EQ(e.code(), "E-io");
    EXPECT_NE(std::string(e.what()).find((dir / path).string()), std::string::npos) << e.what();
  }
}

TEST(Html, RejectsMissingAndNonPngImages) {
  fs::path dir = shiftlaw::testing::scratchDir("document-reject");
  std::ofstream(dir / "fake.png", std::ios::binary) << "GIF89a not a png at all";
  std::ofstream(dir / "short.png", std::ios::binary) << kPngSignature.substr(0, 7);
  fs::create_directories(dir / "dir.png");
  expectImageRejected(dir, "missing.png");
  expectImageRejected(dir, "fake.png");
  expectImageRejected(dir, "short.png");
  expectImageRejected(dir, "dir.png");
}

/// A small real gnuplot figure: one curve from inline data.
sim::Figure smallFigure(const std::string& title) {
  sim::Figure fig;
  fig.title = title;
  fig.xlabel = "time [s]";
  fig.width = 480;
  fig.data["$d"] = "t,y\n0,0\n1,1\n2,0.5\n";
  fig.panels.push_back({"y [m]", {{"$d", "1", "2", "y", "", "", false}}});
  return fig;
}

/// The big-endian width in a PNG's IHDR chunk (bytes 16..19).
uint32_t pngWidth(const std::string& png) {
  uint32_t w = 0;
  for (size_t i = 16; i < 20 && i < png.size(); ++i)
    w = w << 8 | static_cast<unsigned char>(png[i]);
  return w;
}

TEST(HtmlInBrowser, EveryImageDecodesFromThePageAlone) {
  ASSERT_FALSE(shiftlaw::testing::chromiumBinary().empty()) << shiftlaw::testing::kNoChromium;
  fs::path dir = shiftlaw::testing::scratchDir("document-browser");
  fs::create_directories(dir / "report" / "figures");
  sim::renderFigure(smallFigure("first"), (dir / "report" / "figures" / "a.png").string());
  sim::renderFigure(smallFigure("second"), (dir / "report" / "figures" / "b.png").string());
  Table t;
  t.header = {"controller", "mean return"};
  t.rows = {{"teacher", "-150.2"}, {"RTL student", "-161.9"}};
  t.numeric = {false, true};
  Document d;
  d.heading(1, "Browser check").heading(2, "Figures");
  d.image("figures/a.png", "first figure").image("figures/b.png", "second figure");
  d.heading(2, "Table").table(t);
  fs::path page = dir / "report" / "report.html";
  std::ofstream(page) << renderHtml(d, (dir / "report").string());

  shiftlaw::testing::ImageCount n = shiftlaw::testing::countDecodedImages(page, dir / "browser");
  ASSERT_TRUE(n.error.empty()) << n.error;
  EXPECT_EQ(n.total, 2);
  EXPECT_EQ(n.decoded, 2);

  fs::path shot = dir / "shot.png";
  std::string err = shiftlaw::testing::screenshot(page, shot, 1200, 2000, dir / "browser");
  ASSERT_TRUE(err.empty()) << err;
  std::string bytes = shiftlaw::testing::readFile(shot);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(0, 8), kPngSignature);
  EXPECT_EQ(pngWidth(bytes), 1200u);
}

// The check itself can fail: an image that needs a file beside the page, or a corrupt data
// URI, does not decode in the copy the browser loads.
TEST(HtmlInBrowser, BrokenImagesAreCounted) {
  ASSERT_FALSE(shiftlaw::testing::chromiumBinary().empty()) << shiftlaw::testing::kNoChromium;
  fs::path dir = shiftlaw::testing::scratchDir("document-browser-broken");
  sim::renderFigure(smallFigure("beside"), (dir / "beside.png").string());
  std::string good =
      "data:image/png;base64," + base64(shiftlaw::testing::readFile(dir / "beside.png"));
  fs::path page = dir / "page.html";
  std::ofstream(page) << "<!DOCTYPE html><html><head><title>t</title></head><body>"
                      << "<img src=\"" << good << "\">"
                      << "<img src=\"beside.png\">"
                      << "<img src=\"data:image/png;base64,iVBORw0KGgoAAAA=\">"
                      << "</body></html>\n";
  shiftlaw::testing::ImageCount n = shiftlaw::testing::countDecodedImages(page, dir / "browser");
  ASSERT_TRUE(n.error.empty()) << n.error;
  EXPECT_EQ(n.total, 3);
  EXPECT_EQ(n.decoded, 1);
}

} // namespace
