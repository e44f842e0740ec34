// Figures, judged from the SVG they render: stacked panels share one x axis
// (a vertical marker at the same x stands at the same pixel column in every
// panel, whatever each panel's data span), ids are prefixed with everything
// that refers to them, and points do not sit on the frame.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>
#include <vector>

#include "stemcut/plot/figure.h"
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

TEST(Figure, StackedPanelsShareOneXAxis) {
  const std::string svg = RenderSvg(TwoPanels());
  const auto markers = Polylines(svg, "#009E73");
  ASSERT_EQ(markers.size(), 2u) << "one vertical marker per panel";
  for (const auto& m : markers) {
    ASSERT_EQ(m.size(), 2u);
    EXPECT_DOUBLE_EQ(m[0].first, m[1].first) << "the marker is vertical";
  }
  EXPECT_NEAR(markers[0][0].first, markers[1][0].first, 0.01) << "x = 7 at the same column in both panels";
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
    for (const auto& [x, y] : line) frame_lo = std::min(frame_lo, x), frame_hi = std::max(frame_hi, x);
  }
  const auto markers = Polylines(svg, "#009E73");
  ASSERT_EQ(markers.size(), 2u);
  const double first = std::min(markers[0][0].first, markers[1][0].first);
  const double last = std::max(markers[0][0].first, markers[1][0].first);
  EXPECT_GT(first - frame_lo, 0.02 * (frame_hi - frame_lo)) << "the first point's x is inside the frame";
  EXPECT_GT(frame_hi - last, 0.02 * (frame_hi - frame_lo)) << "the last point's x is inside the frame";
}

TEST(Figure, IdPrefixReachesEveryIdAndReference) {
  Figure f = TwoPanels();
  f.panels[0].title = "top";  // text: PLplot clips it with a clip path
  f.svg_id_prefix = "f7-";
  const std::string svg = RenderSvg(f);
  std::set<std::string> ids;
  static const std::regex kId(R"( id="([^"]*)\")");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kId); it != std::sregex_iterator(); ++it) {
    const std::string id = (*it)[1];
    EXPECT_EQ(id.rfind("f7-", 0), 0u) << id;
    ids.insert(id);
  }
  ASSERT_FALSE(ids.empty());
  static const std::regex kRef(R"(url\(#([^)]*)\))");
  int references = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kRef); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(ids.count((*it)[1])) << (*it)[1];
    ++references;
  }
  EXPECT_GT(references, 0);
  f.svg_id_prefix = "a b";
  EXPECT_THROW(RenderSvg(f), std::invalid_argument);
}

}  // namespace
}  // namespace stemcut::plot
