// Figures for review pages and reports, drawn by PLplot.
//
// A Figure is one or more panels stacked vertically over a shared x axis, each
// with lines, points, error bars, shaded bands and marker lines. It renders to
// SVG (PLplot's own SVG driver: text stays text) and to PNG (PLplot's cairo
// driver). Neither output holds a date or a random id, so the same figure
// gives the same bytes on every run.
//
// The SVG keeps the figure's structure for its readers (a script, a browser
// test, a screen reader): each panel is a <g class="panel" data-panel="i">,
// its plot area's frame a <g class="frame">, each series a
// <g class="series" data-name="…" data-style="points|line|line-points">
// (one <text> glyph per drawn point) and the legend a <g class="legend">.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stemcut::plot {

// Okabe-Ito colours, distinguishable with colour-blind vision.
enum class Color { kBlack, kOrange, kSkyBlue, kGreen, kYellow, kBlue, kVermilion, kPurple, kGray };

struct Series {
  enum class Style { kLine, kPoints, kLinePoints };
  std::string label;         // legend entry; "" = not in the legend
  std::string name;          // the series' data-name in the SVG; "" = its label
  std::vector<double> x, y;  // NaN y values break a line
  Style style = Style::kLine;
  Color color = Color::kBlue;
  bool dashed = false;
  double line_width = 1.5;
};

// Vertical error bars at x from lo to hi.
struct ErrorBars {
  std::vector<double> x, lo, hi;
  Color color = Color::kBlack;
};

// A shaded band between lo(x) and hi(x).
struct Band {
  std::string label;
  std::vector<double> x, lo, hi;
  Color color = Color::kSkyBlue;
};

// A marker line across the panel: vertical at x, or horizontal at y.
struct Marker {
  enum class Axis { kVertical, kHorizontal };
  Axis axis = Axis::kVertical;
  double at = 0.0;
  std::string label;  // written beside the line
  Color color = Color::kVermilion;
  bool dashed = true;
};

struct Panel {
  std::string title;
  std::string y_label;
  std::vector<Band> bands;
  std::vector<Series> series;
  std::vector<ErrorBars> error_bars;
  std::vector<Marker> markers;
  std::optional<double> y_min, y_max;  // default: the data's range with a margin
  double height_weight = 1.0;  // share of the figure's height, against the other panels' (> 0)
};

struct Figure {
  std::string title;
  std::string x_label;
  std::vector<Panel> panels;  // stacked top to bottom
  std::optional<double> x_min, x_max;
  int width_px = 900;
  int height_px =
      0;  // 0 = 200 per panel + margins; rounded up to a multiple of 3 (whole CSS pixels)
  // Put before every id of the SVG and every reference to one (PLplot names
  // its clip paths text-clipping0, 1, ... in every file), so that several
  // figures inlined in one HTML document keep their own; "" = as PLplot
  // writes them. Letters, digits, '-' and '_' only.
  std::string svg_id_prefix;
};

// SVG text of the figure.
std::string RenderSvg(const Figure& figure);
// PNG bytes of the figure.
std::string RenderPng(const Figure& figure);

}  // namespace stemcut::plot
