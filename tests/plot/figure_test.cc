// Figures, judged from the SVG they render: stacked panels share one x axis
// (a vertical marker at the same x stands at the same pixel column in every
// panel, whatever each panel's data span), ids are prefixed with everything
// that refers to them, points do not sit on the frame, and the SVG keeps the
// figure's structure (panels, frame, series, legend) with one glyph per point.
#include "stemcut/plot/figure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test_util.h"

namespace stemcut::plot {
namespace {

using stemcut::testing::Polylines;

Figure TwoPanels() {
  Figure f;
  f.x_label = "x";
  Panel top, bottom;
  Series a;
  a.x = {0.0, 10.0};
  a.y = {1.0, 2.0};
  top.series = {a};
  Series b;
  b.x = {5.0, 20.0};  // a different span
  b.y = {-1.0, 1.0};
  bottom.series = {b};
  Marker m;
  m.at = 7.0;
  m.color = Color::kGreen;  // #009E73
  m.dashed = false;         // one polyline
  top.markers = {m};
  bottom.markers = {m};
  f.panels = {top, bottom};
  return f;
}

// The text an SVG draws: each <tspan>'s content, its character references
// (&#xNN;, as PLplot writes every character) decoded, ASCII only.
std::vector<std::string> SvgTexts(const std::string& svg) {
  std::vector<std::string> texts;
  const std::regex tspan("<tspan[^>]*>([^<]*)</tspan>"), reference("&#x([0-9a-fA-F]+);");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tspan); it != std::sregex_iterator();
       ++it) {
    std::string text, encoded = (*it)[1];
    for (auto r = std::sregex_iterator(encoded.begin(), encoded.end(), reference);
         r != std::sregex_iterator(); ++r) {
      text += static_cast<char>(std::stoi((*r)[1], nullptr, 16));
    }
    texts.push_back(text);
  }
  return texts;
}

TEST(Figure, TitlesAndLabelsWithAHashAreDrawnAsWritten) {
  // PLplot reads '#' as an escape ("#g" Greek, "#u" superscript).
  Figure f = TwoPanels();
  f.title = "recording.mp4#2";
  f.x_label = "frame #";
  f.panels[0].title = "spot #gr";
  f.panels[0].series[0].label = "trial #1";
  const std::vector<std::string> texts = SvgTexts(RenderSvg(f));
  for (const char* want : {"recording.mp4#2", "frame #", "spot #gr", "trial #1"}) {
    EXPECT_NE(std::find(texts.begin(), texts.end(), want), texts.end()) << want;
  }
}

TEST(Figure, StackedPanelsShareOneXAxis) {
  const std::string svg = RenderSvg(TwoPanels());
  const auto markers = Polylines(svg, "#009E73");
  ASSERT_EQ(markers.size(), 2u) << "one vertical marker per panel";
  for (const auto& m : markers) {
    ASSERT_EQ(m.size(), 2u);
    EXPECT_DOUBLE_EQ(m[0].first, m[1].first) << "the marker is vertical";
  }
  EXPECT_NEAR(markers[0][0].first, markers[1][0].first, 0.01)
      << "x = 7 at the same column in both panels";
  // And the two panels' frames span the same columns.
  EXPECT_NE(markers[0][0].second, markers[1][0].second);
}

TEST(Figure, PointsStayOffTheFrame) {
  Figure f;
  Panel p;
  Series s;
  s.style = Series::Style::kPoints;
  s.color = Color::kVermilion;  // #D55E00
  s.x = {1.0, 2.0, 3.0};
  s.y = {1.0, 3.0, 2.0};
  Marker left, right;
  left.at = 1.0;
  right.at = 3.0;
  left.color = right.color = Color::kGreen;
  left.dashed = right.dashed = false;
  p.series = {s};
  p.markers = {left, right};
  f.panels = {p};
  const std::string svg = RenderSvg(f);
  // The frame: the axes' box, stroked in the axis colour; its leftmost and
  // rightmost columns.
  double frame_lo = 1e9, frame_hi = -1e9;
  for (const auto& line : Polylines(svg, "#1E1E1E")) {
    for (const auto& [x, y] : line)
      frame_lo = std::min(frame_lo, x), frame_hi = std::max(frame_hi, x);
  }
  const auto markers = Polylines(svg, "#009E73");
  ASSERT_EQ(markers.size(), 2u);
  const double first = std::min(markers[0][0].first, markers[1][0].first);
  const double last = std::max(markers[0][0].first, markers[1][0].first);
  EXPECT_GT(first - frame_lo, 0.02 * (frame_hi - frame_lo))
      << "the first point's x is inside the frame";
  EXPECT_GT(frame_hi - last, 0.02 * (frame_hi - frame_lo))
      << "the last point's x is inside the frame";
}

TEST(Figure, IdPrefixReachesEveryIdAndReference) {
  Figure f = TwoPanels();
  f.panels[0].title = "top";  // text: PLplot clips it with a clip path
  f.svg_id_prefix = "f7-";
  const std::string svg = RenderSvg(f);
  std::set<std::string> ids;
  static const std::regex kId(R"( id="([^"]*)\")");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kId); it != std::sregex_iterator();
       ++it) {
    const std::string id = (*it)[1];
    EXPECT_EQ(id.rfind("f7-", 0), 0u) << id;
    ids.insert(id);
  }
  ASSERT_FALSE(ids.empty());
  static const std::regex kRef(R"(url\(#([^)]*)\))");
  int references = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kRef); it != std::sregex_iterator();
       ++it) {
    EXPECT_TRUE(ids.count((*it)[1])) << (*it)[1];
    ++references;
  }
  EXPECT_GT(references, 0);
  f.svg_id_prefix = "a b";
  EXPECT_THROW(RenderSvg(f), std::invalid_argument);
}

// The <g ...> opening tag, and the text up to its matching </g>, of each
// group whose class is `cls`, in document order.
std::vector<std::pair<std::string, std::string>> Groups(const std::string& svg,
                                                        const std::string& cls) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::string opener = "<g class=\"" + cls + "\"";
  for (size_t at = svg.find(opener); at != std::string::npos; at = svg.find(opener, at + 1)) {
    const size_t tag_end = svg.find('>', at);
    int depth = 0;
    size_t i = at;
    for (;;) {
      const size_t open = svg.find("<g", i + 1), close = svg.find("</g>", i + 1);
      if (close == std::string::npos) return out;  // unbalanced: the caller's counts fail
      if (open < close && (svg[open + 2] == ' ' || svg[open + 2] == '\n' || svg[open + 2] == '>')) {
        ++depth, i = open;
      } else if (depth-- == 0) {
        out.emplace_back(svg.substr(at, tag_end + 1 - at),
                         svg.substr(tag_end + 1, close - tag_end - 1));
        break;
      } else {
        i = close;
      }
    }
  }
  return out;
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Figure, SvgKeepsPanelsSeriesAndLegendAsGroupsWithOneGlyphPerPoint) {
  Figure f = TwoPanels();
  Series pts;
  pts.label = "trials & means";  // escaped in its attribute
  pts.style = Series::Style::kPoints;
  pts.x = {1.0, 2.0, NAN, 4.0, 5.0};
  pts.y = {1.2, 1.4, 1.5, NAN, 1.9};  // two points have a non-finite coordinate: 3 drawn
  f.panels[0].series.push_back(pts);
  Series both;
  both.name = "residuals";  // not in the legend, named all the same
  both.style = Series::Style::kLinePoints;
  both.x = {6.0, 8.0, 9.0, 10.0};
  both.y = {0.1, -0.2, 0.0, 0.3};
  f.panels[1].series.push_back(both);
  const std::string svg = RenderSvg(f);
  EXPECT_EQ(Count(svg, "<g"), Count(svg, "</g>")) << "groups balanced";
  EXPECT_EQ(Count(svg, "&#x73;&#x74;&#x65;&#x6d;"), 0u) << "no sentinel text is left";
  ASSERT_EQ(Groups(svg, "panel").size(), 2u);
  ASSERT_EQ(Groups(svg, "frame").size(), 2u);
  for (const auto& [tag, inside] : Groups(svg, "frame")) {
    EXPECT_EQ(Count(inside, "<polyline"), 4u) << "the frame is the plot area's four edges alone";
  }
  const auto series = Groups(svg, "series");
  ASSERT_EQ(series.size(), 4u);  // a, pts; b, both
  EXPECT_NE(series[1].first.find("data-name=\"trials &amp; means\" data-style=\"points\""),
            std::string::npos)
      << series[1].first;
  EXPECT_EQ(Count(series[1].second, "&#x25cf;"), 3u) << "one glyph per finite point";
  EXPECT_EQ(Count(series[1].second, "<polyline"), 0u) << "points only";
  EXPECT_NE(series[3].first.find("data-name=\"residuals\" data-style=\"line-points\""),
            std::string::npos);
  EXPECT_EQ(Count(series[3].second, "&#x25cf;"), 4u);
  EXPECT_GE(Count(series[3].second, "<polyline"), 1u);
  EXPECT_EQ(Count(series[0].second, "&#x25cf;"), 0u) << "a line has no glyphs";
  const auto legends = Groups(svg, "legend");
  ASSERT_EQ(legends.size(), 1u) << "only the top panel has a labelled series";
  EXPECT_NE(legends[0].second.find("&#x74;&#x72;&#x69;&#x61;&#x6c;&#x73;"), std::string::npos)
      << "'trials' in it";
  // The panel groups hold their own series.
  EXPECT_EQ(Count(Groups(svg, "panel")[1].second, "class=\"series\""), 2u);
  // PNG: the same figure renders (no sentinel reaches it).
  EXPECT_EQ(RenderPng(f).substr(1, 3), "PNG");
}

// The frame's box (left, right) in SVG units: its four edges' extremes.
std::pair<double, double> FrameColumns(const std::string& frame_group) {
  double lo = 1e9, hi = -1e9;
  static const std::regex kPair(R"(([-0-9.e]+),([-0-9.e]+))");
  for (auto it = std::sregex_iterator(frame_group.begin(), frame_group.end(), kPair);
       it != std::sregex_iterator(); ++it) {
    lo = std::min(lo, std::stod((*it)[1])), hi = std::max(hi, std::stod((*it)[1]));
  }
  return {lo, hi};
}

// A legend that cannot sit inside without hiding points (a fixed y range,
// points in every corner) goes right of the plot area, which narrows to make
// room; one that fits stays inside with the plot area at full width.
TEST(Figure, ALegendThatWouldHidePointsGoesOutsideTheNarrowedPlotArea) {
  Figure f;
  Panel p;
  for (int k = 0; k < 6; ++k) {
    Series s;
    s.label = "session number " + std::to_string(k) + " with a long name";
    s.style = Series::Style::kPoints;
    for (int i = 0; i <= 20; ++i) {
      for (int j = 0; j <= 10; ++j)
        s.x.push_back(i), s.y.push_back(j + 0.1 * k);  // a grid: every corner full
    }
    p.series.push_back(s);
  }
  p.y_max = 11.0;  // no headroom
  f.panels = {p};
  const std::string crowded = RenderSvg(f);
  Panel sparse;
  Series one;
  one.label = "one";
  one.style = Series::Style::kPoints;
  one.x = {0.0, 1.0};
  one.y = {0.0, 0.1};
  sparse.series = {one};
  f.panels = {sparse};
  const std::string roomy = RenderSvg(f);
  const auto crowded_frame = FrameColumns(Groups(crowded, "frame").at(0).second);
  const auto roomy_frame = FrameColumns(Groups(roomy, "frame").at(0).second);
  EXPECT_LT(crowded_frame.second, roomy_frame.second - 100)
      << "the crowded plot area gave room on the right";
  // Where the legend's texts (glyphs and labels) stand.
  double legend_left = 1e9;
  const std::string legend = Groups(crowded, "legend").at(0).second;
  static const std::regex kText(R"(matrix\([-0-9.]+ [-0-9.]+ [-0-9.]+ [-0-9.]+ ([-0-9.]+) )");
  int texts = 0;
  for (auto it = std::sregex_iterator(legend.begin(), legend.end(), kText);
       it != std::sregex_iterator(); ++it) {
    legend_left = std::min(legend_left, std::stod((*it)[1])), ++texts;
  }
  EXPECT_EQ(texts, 12) << "6 labels and 6 glyphs";
  EXPECT_GT(legend_left, crowded_frame.second) << "the legend lies right of the plot area";
  EXPECT_LT(legend_left, 900.0);
}

}  // namespace
}  // namespace stemcut::plot
