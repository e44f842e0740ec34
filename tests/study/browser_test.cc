// The HTML reports open in headless Chromium (Debian's chromium, no network):
// the page renders (a screenshot that is not blank), every figure is in the
// rendered DOM with its SVG, and the console stays silent. No two elements of
// the page share an id and every reference to one (a clip path) stays inside
// its own figure; and every figure, inlined beside the others as the report
// inlines it, draws the same pixels as its standalone SVG file.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "test_util.h"

namespace stemcut {
namespace {

namespace fs = std::filesystem;
using stemcut::testing::ReadText;
using stemcut::testing::ScratchDir;
using stemcut::testing::SourcePath;

constexpr char kChromium[] = "/usr/bin/chromium";

std::string ChromiumCommand(const fs::path& profile) {
  return std::string(kChromium) +
         " --headless --no-sandbox --disable-gpu --disable-background-networking "
         "--disable-extensions --disable-sync --disable-default-apps --no-first-run "
         "--no-default-browser-check --hide-scrollbars --disable-component-update --mute-audio "
         "--user-data-dir=" +
         profile.string() + " --enable-logging=stderr --v=0";
}

struct Image {
  int width = 0, height = 0;
  std::vector<png_byte> rgb;
};

Image ReadPng(const fs::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Image out;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    ADD_FAILURE() << path << ": " << image.message;
    return out;
  }
  image.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << path << ": " << image.message;
    return out;
  }
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  return out;
}

// A length attribute in CSS pixels ("900pt" is 1200 px).
int Pixels(const std::string& length) {
  const double v = std::atof(length.c_str());
  return static_cast<int>(std::lround(length.ends_with("pt") ? v * 4.0 / 3.0 : v));
}

// The value of attribute `name` in the tag starting at `tag`.
std::string Attribute(const std::string& text, size_t tag, const std::string& name) {
  const size_t end = text.find('>', tag);
  const size_t at = text.find(" " + name + "=\"", tag);
  if (at == std::string::npos || at > end) return "";
  const size_t from = at + name.size() + 3;
  return text.substr(from, text.find('"', from) - from);
}

// Ids: unique in the document, and every url(#id) or href="#id" resolves to
// an element of the same <svg> as the reference.
void ExpectIdsScopedToTheirFigures(const std::string& dom) {
  std::vector<std::pair<size_t, size_t>> svgs;  // [start, end) of each <svg> element
  for (size_t at = dom.find("<svg"); at != std::string::npos; at = dom.find("<svg", at + 4)) {
    svgs.push_back({at, dom.find("</svg>", at)});
  }
  auto svg_of = [&](size_t pos) {
    for (size_t i = 0; i < svgs.size(); ++i) {
      if (svgs[i].first <= pos && pos < svgs[i].second) return static_cast<int>(i);
    }
    return -1;
  };
  std::map<std::string, size_t> ids;
  for (size_t at = dom.find(" id=\""); at != std::string::npos; at = dom.find(" id=\"", at + 5)) {
    const std::string id = dom.substr(at + 5, dom.find('"', at + 5) - at - 5);
    EXPECT_TRUE(ids.emplace(id, at).second) << "two elements have id \"" << id << "\"";
  }
  int references = 0;
  for (const std::string opener : {"url(#", "href=\"#"}) {
    for (size_t at = dom.find(opener); at != std::string::npos; at = dom.find(opener, at + 1)) {
      const size_t from = at + opener.size();
      const std::string id = dom.substr(from, dom.find_first_of(")\"", from) - from);
      ++references;
      const auto it = ids.find(id);
      if (it == ids.end()) {
        ADD_FAILURE() << "a reference to #" << id << ", which no element has";
      } else {
        EXPECT_EQ(svg_of(it->second), svg_of(at))
            << "#" << id << " is referred to from another figure";
      }
    }
  }
  EXPECT_GT(references, 0) << "no clip-path reference found: has the plotting changed?";
}

// Each figure of the page, inlined beside all the others exactly as the
// report has them, against its standalone file, pixel for pixel.
void ExpectInlineFiguresDrawLikeTheirFiles(const fs::path& page, const fs::path& dir,
                                           const std::string& chromium) {
  const std::string html = ReadText(page);
  struct Placed {
    std::string name;
    int width = 0, height = 0, top = 0;
  };
  std::vector<Placed> placed;
  std::string test_page =
      "<!DOCTYPE html><html><head><meta "
      "charset=\"utf-8\"><style>body{margin:0}div{position:absolute;left:0}</style></head><body>";
  int top = 0, width = 0;
  const std::string opener = "<figure id=\"fig-";
  for (size_t at = html.find(opener); at != std::string::npos; at = html.find(opener, at + 1)) {
    const size_t name_from = at + opener.size();
    const std::string name = html.substr(name_from, html.find('"', name_from) - name_from);
    const size_t svg = html.find("<svg", at), svg_end = html.find("</svg>", svg) + 6;
    Placed p{name, Pixels(Attribute(html, svg, "width")), Pixels(Attribute(html, svg, "height")),
             top};
    ASSERT_GT(p.width, 0) << name;
    ASSERT_GT(p.height, 0) << name;
    test_page += "<div style=\"top:" + std::to_string(top) + "px\">" +
                 html.substr(svg, svg_end - svg) + "</div>";
    top += p.height + 10;
    width = std::max(width, p.width);
    placed.push_back(p);
  }
  ASSERT_FALSE(placed.empty());
  const fs::path inline_page = dir / "inline.html", inline_shot = dir / "inline.png";
  stemcut::testing::WriteText(inline_page, test_page + "</body></html>");
  ASSERT_EQ(std::system((chromium + " --window-size=" + std::to_string(width) + "," +
                         std::to_string(top) + " --screenshot=" + inline_shot.string() +
                         " file://" + inline_page.string() + " >/dev/null 2>&1")
                            .c_str()),
            0);
  const Image all = ReadPng(inline_shot);
  for (const Placed& p : placed) {
    const fs::path file = page.parent_path() / "figures" / (p.name + ".svg");
    ASSERT_TRUE(fs::exists(file)) << file;
    const fs::path shot = dir / (p.name + ".png");
    ASSERT_EQ(std::system((chromium + " --window-size=" + std::to_string(p.width) + "," +
                           std::to_string(p.height) + " --screenshot=" + shot.string() +
                           " file://" + fs::absolute(file).string() + " >/dev/null 2>&1")
                              .c_str()),
              0);
    const Image alone = ReadPng(shot);
    ASSERT_EQ(alone.width, p.width);
    ASSERT_GE(all.height, p.top + p.height);
    long differing = 0, ink = 0;
    for (int y = 0; y < p.height; ++y) {
      for (int x = 0; x < p.width; ++x) {
        const png_byte* a = &alone.rgb[3 * (static_cast<size_t>(y) * alone.width + x)];
        const png_byte* b = &all.rgb[3 * (static_cast<size_t>(p.top + y) * all.width + x)];
        int diff = 0;
        for (int c = 0; c < 3; ++c) diff = std::max(diff, std::abs(int{a[c]} - int{b[c]}));
        differing += diff > 48;
        ink += a[0] < 200 || a[1] < 200 || a[2] < 200;
      }
    }
    EXPECT_GT(ink, 1000) << p.name << ": the standalone figure is (nearly) blank";
    EXPECT_LE(differing, p.width * p.height / 1000)
        << p.name << ": inlined in the page it draws " << differing << " pixels differently from "
        << file;
  }
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
    ++n;
  return n;
}

void ExpectRenders(const std::string& study) {
  ASSERT_TRUE(fs::exists(kChromium))
      << "Debian's chromium is not installed (scripts/setup.sh installs it)";
  const fs::path dir = ScratchDir("browser_" + study);
  const fs::path page = SourcePath("reports/" + study + "/index.html");
  const std::string url = "file://" + fs::absolute(page).string();
  const fs::path shot = dir / "shot.png", dom = dir / "dom.html", log = dir / "log.txt",
                 log2 = dir / "log2.txt";
  const std::string base = "timeout 120 " + ChromiumCommand(dir / "profile");
  ASSERT_EQ(std::system((base + " --window-size=1200,2000 --screenshot=" + shot.string() + " " +
                         url + " 2>" + log.string() + " >/dev/null")
                            .c_str()),
            0)
      << ReadText(log);
  ASSERT_EQ(
      std::system(
          (base + " --dump-dom " + url + " >" + dom.string() + " 2>" + log2.string()).c_str()),
      0)
      << ReadText(log2);

  // Not blank: plenty of non-white pixels, in more than a handful of colours.
  const Image screenshot = ReadPng(shot);
  ASSERT_GT(screenshot.width, 0);
  const std::vector<png_byte>& pixels = screenshot.rgb;
  size_t ink = 0;
  std::set<uint32_t> colours;
  for (size_t i = 0; i + 2 < pixels.size(); i += 3) {
    if (pixels[i] < 240 || pixels[i + 1] < 240 || pixels[i + 2] < 240) ++ink;
    if (colours.size() < 64) colours.insert(pixels[i] << 16 | pixels[i + 1] << 8 | pixels[i + 2]);
  }
  EXPECT_GT(ink, pixels.size() / 3 / 50) << "the screenshot is (nearly) blank";
  EXPECT_GE(colours.size(), 16u);

  // Every figure of the page is in the rendered DOM, each with its SVG.
  const std::string source = ReadText(page), rendered = ReadText(dom);
  const size_t figures = Count(source, "<figure");
  EXPECT_GE(figures, 3u);
  EXPECT_EQ(Count(rendered, "<figure"), figures);
  EXPECT_GE(Count(rendered, "<svg"), figures);
  EXPECT_EQ(Count(rendered, "<img"), Count(source, "<img"));
  // No console messages (errors, failed loads) and nothing fetched from a network.
  for (const fs::path& l : {log, log2}) {
    const std::string text = ReadText(l);
    EXPECT_EQ(text.find(":CONSOLE("), std::string::npos) << text;
    EXPECT_EQ(text.find("net::ERR"), std::string::npos) << text;
  }
  EXPECT_EQ(source.find("src=\"http"), std::string::npos);
  EXPECT_EQ(source.find("href=\"http"), std::string::npos);

  ExpectIdsScopedToTheirFigures(rendered);
  ExpectInlineFiguresDrawLikeTheirFiles(page, dir, base);
}

TEST(Browser, PaperReportRendersInHeadlessChromium) {
  ExpectRenders("paper");
}

TEST(Browser, SyntheticReportRendersInHeadlessChromium) {
  ExpectRenders("synthetic");
}

}  // namespace
}  // namespace stemcut
