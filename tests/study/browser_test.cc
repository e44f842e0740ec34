// The HTML reports open in headless Chromium (Debian's chromium, no network):
// the page renders (a screenshot that is not blank), every figure is in the
// rendered DOM with its SVG, and the console stays silent.
#include <gtest/gtest.h>
#include <png.h>

#include <cstdlib>
#include <filesystem>
#include <set>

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
         " --headless --no-sandbox --disable-gpu --disable-background-networking --disable-extensions"
         " --disable-sync --disable-default-apps --no-first-run --no-default-browser-check --hide-scrollbars"
         " --disable-component-update --mute-audio --user-data-dir=" +
         profile.string() + " --enable-logging=stderr --v=0";
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

void ExpectRenders(const std::string& study) {
  ASSERT_TRUE(fs::exists(kChromium)) << "Debian's chromium is not installed (scripts/setup.sh installs it)";
  const fs::path dir = ScratchDir("browser_" + study);
  const fs::path page = SourcePath("reports/" + study + "/index.html");
  const std::string url = "file://" + fs::absolute(page).string();
  const fs::path shot = dir / "shot.png", dom = dir / "dom.html", log = dir / "log.txt", log2 = dir / "log2.txt";
  const std::string base = "timeout 120 " + ChromiumCommand(dir / "profile");
  ASSERT_EQ(std::system((base + " --window-size=1200,2000 --screenshot=" + shot.string() + " " + url + " 2>" +
                         log.string() + " >/dev/null")
                            .c_str()),
            0)
      << ReadText(log);
  ASSERT_EQ(std::system((base + " --dump-dom " + url + " >" + dom.string() + " 2>" + log2.string()).c_str()), 0)
      << ReadText(log2);

  // Not blank: plenty of non-white pixels, in more than a handful of colours.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, shot.c_str())) << image.message;
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) << image.message;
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
}

TEST(Browser, PaperReportRendersInHeadlessChromium) { ExpectRenders("paper"); }

TEST(Browser, SyntheticReportRendersInHeadlessChromium) { ExpectRenders("synthetic"); }

}  // namespace
}  // namespace stemcut
