#include "stemcut/plot/figure.h"

#include <plplot/plstream.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string_view>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/output_table.h"

namespace stemcut::plot {
namespace {

// `text` for PLplot, which reads '#' as the start of an escape sequence
// (#u superscript, #g Greek, ...): a '#' in a title or label is doubled, so
// that "recording.mp4#2" is drawn as it is written.
std::string PlText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

// PLplot keeps global state; one figure is drawn at a time.
std::mutex& PlplotMutex() {
  static std::mutex m;
  return m;
}

struct Rgb {
  int r, g, b;
};

Rgb ToRgb(Color c) {
  switch (c) {
    case Color::kBlack:
      return {0, 0, 0};
    case Color::kOrange:
      return {230, 159, 0};
    case Color::kSkyBlue:
      return {86, 180, 233};
    case Color::kGreen:
      return {0, 158, 115};
    case Color::kYellow:
      return {240, 228, 66};
    case Color::kBlue:
      return {0, 114, 178};
    case Color::kVermilion:
      return {213, 94, 0};
    case Color::kPurple:
      return {204, 121, 167};
    case Color::kGray:
      return {120, 120, 120};
  }
  return {0, 0, 0};
}

// Colour map index 0 is the background, 1 the axes; 2.. the palette, then a
// translucent copy of each for bands.
constexpr int kPaletteBase = 2;
constexpr int kPaletteSize = 9;

int Index(Color c) {
  return kPaletteBase + static_cast<int>(c);
}
int BandIndex(Color c) {
  return kPaletteBase + kPaletteSize + static_cast<int>(c);
}

// The data's extent in one panel (infinite when it has none).
void DataRange(const Panel& p, double* x_lo, double* x_hi, double* y_lo, double* y_hi) {
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  auto take = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      xmin = std::min(xmin, xs[i]);
      xmax = std::max(xmax, xs[i]);
      ymin = std::min(ymin, ys[i]);
      ymax = std::max(ymax, ys[i]);
    }
  };
  for (const auto& s : p.series) take(s.x, s.y);
  for (const auto& b : p.bands) {
    take(b.x, b.lo);
    take(b.x, b.hi);
  }
  for (const auto& e : p.error_bars) {
    take(e.x, e.lo);
    take(e.x, e.hi);
  }
  for (const auto& m : p.markers) {
    if (!std::isfinite(m.at)) continue;
    if (m.axis == Marker::Axis::kVertical) {
      xmin = std::min(xmin, m.at);
      xmax = std::max(xmax, m.at);
    } else {
      ymin = std::min(ymin, m.at);
      ymax = std::max(ymax, m.at);
    }
  }
  *x_lo = xmin, *x_hi = xmax, *y_lo = ymin, *y_hi = ymax;
}

// One x range for every panel (stacked panels share their x axis): the
// figure's, else all panels' data with a 3% margin, so no point sits on the
// frame.
void SharedXRange(const Figure& f, double* x0, double* x1) {
  double xmin = INFINITY, xmax = -INFINITY;
  for (const Panel& p : f.panels) {
    double a, b, c, d;
    DataRange(p, &a, &b, &c, &d);
    xmin = std::min(xmin, a);
    xmax = std::max(xmax, b);
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1;
  if (xmax <= xmin) xmax = xmin + 1;
  const double pad = 0.03 * (xmax - xmin);
  *x0 = f.x_min.value_or(xmin - pad);
  *x1 = f.x_max.value_or(xmax + pad);
  if (*x1 <= *x0) *x1 = *x0 + 1;
}

// A panel's y range: its own, else its data's with a 6% margin.
void YRange(const Panel& p, double* y0, double* y1) {
  double a, b, ymin, ymax;
  DataRange(p, &a, &b, &ymin, &ymax);
  if (!std::isfinite(ymin)) ymin = 0, ymax = 1;
  if (ymax <= ymin) ymax = ymin + 1;
  const double ypad = 0.06 * (ymax - ymin);
  *y0 = p.y_min.value_or(ymin - ypad);
  *y1 = p.y_max.value_or(ymax + ypad);
  if (*y1 <= *y0) *y1 = *y0 + 1;
}

// Groups in the SVG. PLplot's SVG driver writes one flat list of elements.
// To keep the figure's structure, Open and Close draw a sentinel text,
// "stemcutmark<k>", where a group opens or closes, and Apply replaces each
// sentinel's element (PLplot wraps every text in a <g clip-path=…> of its
// own) with the tag k stands for. Only the SVG gets sentinels.
class SvgGroups {
 public:
  explicit SvgGroups(bool enabled) : enabled_(enabled) {}

  // `cls` and `attributes` (name, value pairs) of the new <g>.
  void Open(plstream& pls, const std::string& cls,
            const std::vector<std::pair<std::string, std::string>>& attributes = {}) {
    std::string tag = "<g class=\"" + HtmlEscape(cls) + "\"";
    for (const auto& [name, value] : attributes)
      tag += " " + name + "=\"" + HtmlEscape(value) + "\"";
    Mark(pls, tag + ">");
  }
  void Close(plstream& pls) { Mark(pls, "</g>"); }

  std::string Apply(std::string svg) const {
    size_t from = 0;
    for (size_t k = 0; k < marks_.size(); ++k) {
      std::string encoded;
      for (char c : Sentinel(k)) encoded += Encoded(c);
      encoded += "</tspan>";
      const size_t at = svg.find(encoded, from);
      const size_t start = at == std::string::npos ? at : svg.rfind("<g", at);
      const size_t end = at == std::string::npos ? at : svg.find("</g>", at);
      if (start == std::string::npos || end == std::string::npos || start < from) {
        throw std::logic_error("figure: PLplot's SVG has no element for group mark " +
                               std::to_string(k));
      }
      svg.replace(start, end + 4 - start, marks_[k]);
      from = start + marks_[k].size();
    }
    return svg;
  }

 private:
  static std::string Sentinel(size_t k) { return "stemcutmark" + std::to_string(k); }
  // How PLplot's SVG driver writes a character: &#x<lowercase hex>;.
  static std::string Encoded(char c) {
    static constexpr char kHex[] = "0123456789abcdef";
    const auto u = static_cast<unsigned char>(c);
    std::string s = "&#x";
    if (u >= 16) s += kHex[u >> 4];
    s += kHex[u & 15];
    return s + ";";
  }
  void Mark(plstream& pls, std::string replacement) {
    if (!enabled_) return;
    // At the middle of the current window: inside any clip PLplot applies.
    PLFLT x0, x1, y0, y1;
    pls.gvpw(x0, x1, y0, y1);
    pls.ptex(0.5 * (x0 + x1), 0.5 * (y0 + y1), 1.0, 0.0, 0.0, Sentinel(marks_.size()).c_str());
    marks_.push_back(std::move(replacement));
  }

  bool enabled_;
  std::vector<std::string> marks_;
};

// The glyph drawn at each point (and in the legend): one <text> per point in
// the SVG, so that what is drawn can be counted.
constexpr const char* kPointGlyph = "\u25CF";  // ●, black circle
constexpr double kPointGlyphScale = 0.45;      // of the default character height
// Character heights (of PLplot's default): axes and titles, marker and legend labels.
constexpr double kTextScale = 0.85;
constexpr double kSmallTextScale = 0.7;

const char* StyleName(Series::Style s) {
  switch (s) {
    case Series::Style::kLine:
      return "line";
    case Series::Style::kPoints:
      return "points";
    case Series::Style::kLinePoints:
      return "line-points";
  }
  return "line";
}

// Solid or dashed lines from here on. PLplot dashes in software, one SVG
// element per dash: long dashes (4 mm, 2 mm gaps) keep a dashed line
// readable and its file small.
void SetDashed(plstream& pls, bool dashed) {
  if (!dashed) {
    pls.lsty(1);
    return;
  }
  static constexpr PLINT kMark[] = {4000}, kSpace[] = {2000};  // micrometres
  pls.styl(1, kMark, kSpace);
}

// The page's height: the figure's, or 200 per panel and margins, rounded up
// to a multiple of 3 so that the SVG's size in points is whole CSS pixels (a
// fractional height is laid out differently inline than alone).
int PageHeight(const Figure& f) {
  const int h = f.height_px > 0 ? f.height_px
                                : 90 + 200 * std::max<int>(1, static_cast<int>(f.panels.size()));
  return (h + 2) / 3 * 3;
}

// Draws `x`, `y` as polylines broken at non-finite values.
void Polyline(plstream& pls, const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<PLFLT> px, py;
  auto flush = [&] {
    if (px.size() >= 2) pls.line(static_cast<PLINT>(px.size()), px.data(), py.data());
    px.clear();
    py.clear();
  };
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      px.push_back(x[i]);
      py.push_back(y[i]);
    } else {
      flush();
    }
  }
  flush();
}

// A legend's size as PLplot drew it, as fractions of the page (so that it
// holds when the plot area changes width), and whether it had to go outside.
struct LegendSize {
  bool drawn = false;
  double page_width = 0.0, page_height = 0.0;
  bool outside = false;
};

// The plot area's left and right edges on the page (fractions); the right
// edge moves left when a legend goes outside the plot area.
constexpr double kPlotLeft = 0.10, kPlotRight = 0.96;

// The legend's inset from the frame (fractions of the plot area).
constexpr double kLegendInsetX = 0.015, kLegendInsetY = 0.03;

// Where a legend goes: one of the plot area's inside corners, and the top of
// the panel's y range.
//
// The legend fills `width` × `height` of the plot area at a corner, inset
// from the frame. The corner chosen hides the fewest data points (a point of
// a series, an error bar's end), then the fewest samples of lines and bands,
// preferring top right, top left, bottom right, bottom left. When every
// corner would hide something and the panel's y range is its data's (not
// set by the caller), the range grows upward until a top corner hides
// nothing: headroom above the data for the legend. Growth stops at 2.5 times
// the range; beyond it, only the points are kept clear, and beyond that the
// legend goes outside the plot area, right of it (`outside`).
struct LegendPlace {
  PLINT corner;
  double y1;
  bool outside = false;
};

LegendPlace PlaceLegend(const Panel& p, double x0, double x1, double y0, double y1, double width,
                        double height) {
  static constexpr PLINT kCorners[] = {
      PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
      PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  const double span_x = width + kLegendInsetX, span_y = height + kLegendInsetY;
  // Every sample, in plot-area fractions, with whether it is a point.
  struct Sample {
    double u, v;
    bool point;
    bool fixed = false;  // a marker's label: stays where it is in the plot area whatever the range
  };
  std::vector<Sample> samples;
  auto take = [&](const std::vector<double>& xs, const std::vector<double>& ys, bool point) {
    for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      const double u = (xs[i] - x0) / (x1 - x0), v = (ys[i] - y0) / (y1 - y0);
      if (std::isfinite(u) && std::isfinite(v) && u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0) {
        samples.push_back({u, v, point});
      }
    }
  };
  for (const Series& s : p.series) take(s.x, s.y, s.style != Series::Style::kLine);
  for (const ErrorBars& e : p.error_bars) take(e.x, e.lo, true), take(e.x, e.hi, true);
  for (const Band& b : p.bands) take(b.x, b.lo, false), take(b.x, b.hi, false);
  for (const Marker& m : p.markers) {  // a vertical marker's label, near the top (see DrawPanel)
    const double u = (m.at - x0) / (x1 - x0);
    if (m.axis == Marker::Axis::kVertical && !m.label.empty() && u >= 0.0 && u <= 1.0) {
      samples.push_back({u, 0.95, true, true});
      samples.push_back({u + 0.03, 0.95, true, true});
    }
  }
  auto in_x = [&](PLINT corner, const Sample& s) {
    return (corner & PL_POSITION_RIGHT) ? s.u >= 1.0 - span_x : s.u <= span_x;
  };
  PLINT best = kCorners[0];
  std::pair<size_t, size_t> fewest{SIZE_MAX, SIZE_MAX};  // points, then line samples
  for (PLINT corner : kCorners) {
    std::pair<size_t, size_t> hidden{0, 0};
    for (const Sample& s : samples) {
      const bool in_y = (corner & PL_POSITION_TOP) ? s.v >= 1.0 - span_y : s.v <= span_y;
      if (in_x(corner, s) && in_y) (s.point ? hidden.first : hidden.second)++;
    }
    if (hidden < fewest) fewest = hidden, best = corner;
  }
  if (fewest.first == 0 && (fewest.second == 0 || p.y_max || span_y >= 0.6)) return {best, y1};
  if (p.y_max || span_y >= 0.6) return {best, y1, true};
  // Headroom: the top of the range at which a top corner hides nothing.
  constexpr double kMaxGrowth = 2.5;
  for (bool lines_too : {true, false}) {
    double lowest = INFINITY;
    PLINT chosen = kCorners[0];
    for (PLINT corner : {kCorners[0], kCorners[1]}) {
      double top = y1;
      for (const Sample& s : samples) {
        if (!in_x(corner, s) || !(s.point || lines_too)) continue;
        if (s.fixed) top = INFINITY;  // headroom cannot clear a label that moves with the frame
        const double y = y0 + s.v * (y1 - y0);
        top = std::max(top, y0 + (y - y0) / (1.0 - span_y - 0.02));
      }
      if (top < lowest) lowest = top, chosen = corner;
    }
    if (lowest - y0 <= kMaxGrowth * (y1 - y0)) return {chosen, lowest};
  }
  return {best, y1, true};
}

// Draws panel `index` of `f` in the page's band [vy0, vy1], its plot area
// ending at `right`. `known` is the size its legend was drawn at in an
// earlier pass (not drawn: unknown, and estimated); the size it is drawn at
// now, and whether it wants to be outside the plot area, go to `*measured`.
void DrawPanel(plstream& pls, SvgGroups& groups, const Figure& f, int index, double vy0, double vy1,
               bool last, double right, const LegendSize& known, LegendSize* measured) {
  const Panel& p = f.panels[static_cast<size_t>(index)];
  double x0, x1, y0, y1;
  SharedXRange(f, &x0, &x1);
  YRange(p, &y0, &y1);
  const double plot_width = right - kPlotLeft;  // of the page
  const double page_h = PageHeight(f);
  // The legend's entries and its place, before anything is drawn: headroom
  // for it changes the y range.
  size_t entries = 0, longest = 0;
  for (const Band& b : p.bands) {
    if (!b.label.empty()) ++entries, longest = std::max(longest, b.label.size());
  }
  for (const Series& s : p.series) {
    if (!s.label.empty()) ++entries, longest = std::max(longest, s.label.size());
  }
  LegendPlace place{PL_POSITION_TOP | PL_POSITION_RIGHT, y1};
  if (entries > 0) {
    double width = known.page_width / plot_width, height = known.page_height / (vy1 - vy0);
    if (!known.drawn) {  // about 0.0085 of the page width per character, 14 px per row
      width = (0.07 + 0.0085 * static_cast<double>(longest) * 900.0 / f.width_px) / plot_width;
      height = (14.0 * static_cast<double>(entries) + 10.0) / (page_h * (vy1 - vy0));
    }
    place = PlaceLegend(p, x0, x1, y0, y1, std::min(width, 0.9), std::min(height, 0.9));
    y1 = place.y1;
    measured->outside = place.outside;
  }
  pls.vpor(kPlotLeft, right, vy0, vy1);
  pls.wind(x0, x1, y0, y1);
  groups.Open(pls, "panel", {{"data-panel", std::to_string(index)}, {"data-title", p.title}});
  std::vector<std::pair<std::string, const Series*>> legend;
  std::vector<const Band*> band_legend;
  for (const Band& b : p.bands) {
    std::vector<PLFLT> px, py;
    for (size_t i = 0; i < b.x.size(); ++i) {
      if (std::isfinite(b.x[i]) && std::isfinite(b.hi[i]))
        px.push_back(b.x[i]), py.push_back(b.hi[i]);
    }
    for (size_t i = b.x.size(); i-- > 0;) {
      if (std::isfinite(b.x[i]) && std::isfinite(b.lo[i]))
        px.push_back(b.x[i]), py.push_back(b.lo[i]);
    }
    if (px.size() >= 3) {
      pls.col0(BandIndex(b.color));
      pls.fill(static_cast<PLINT>(px.size()), px.data(), py.data());
    }
    if (!b.label.empty()) band_legend.push_back(&b);
  }
  pls.col0(1);
  pls.width(1.0);
  pls.lsty(1);
  groups.Open(pls, "frame");  // the plot area's box alone
  pls.box("bc", 0.0, 0, "bc", 0.0, 0);
  groups.Close(pls);
  pls.box(last ? "bcnst" : "bcst", 0.0, 0, "bcnstv", 0.0,
          0);  // x numbers under the last panel only
  pls.lab(last ? PlText(f.x_label).c_str() : "", PlText(p.y_label).c_str(), "");
  if (!p.title.empty()) pls.mtex("t", 0.8, 0.0, 0.0, PlText(p.title).c_str());
  for (const ErrorBars& e : p.error_bars) {
    pls.col0(Index(e.color));
    pls.width(1.0);
    std::vector<PLFLT> x, lo, hi;
    for (size_t i = 0; i < e.x.size(); ++i) {
      if (std::isfinite(e.x[i]) && std::isfinite(e.lo[i]) && std::isfinite(e.hi[i])) {
        x.push_back(e.x[i]), lo.push_back(e.lo[i]), hi.push_back(e.hi[i]);
      }
    }
    if (!x.empty()) pls.erry(static_cast<PLINT>(x.size()), x.data(), lo.data(), hi.data());
  }
  for (const Series& s : p.series) {
    groups.Open(
        pls, "series",
        {{"data-name", s.name.empty() ? s.label : s.name}, {"data-style", StyleName(s.style)}});
    pls.col0(Index(s.color));
    pls.width(s.line_width);
    SetDashed(pls, s.dashed);
    if (s.style != Series::Style::kPoints) Polyline(pls, s.x, s.y);
    if (s.style != Series::Style::kLine) {
      std::vector<PLFLT> px, py;
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          px.push_back(s.x[i]), py.push_back(s.y[i]);
      }
      pls.lsty(1);
      pls.schr(0, kPointGlyphScale);
      if (!px.empty()) pls.string(static_cast<PLINT>(px.size()), px.data(), py.data(), kPointGlyph);
      pls.schr(0, kTextScale);
    }
    groups.Close(pls);
    if (!s.label.empty()) legend.emplace_back(s.label, &s);
  }
  pls.lsty(1);
  // Vertical markers' labels sit near the top, right of their line; a label
  // that would run into the one before it (left to right) goes a row lower.
  std::vector<const Marker*> labelled;
  for (const Marker& m : p.markers) {
    if (m.axis == Marker::Axis::kVertical && !m.label.empty() && std::isfinite(m.at))
      labelled.push_back(&m);
  }
  std::sort(labelled.begin(), labelled.end(),
            [](const Marker* a, const Marker* b) { return a->at < b->at; });
  std::map<const Marker*, int> label_row;
  {
    std::vector<double> row_end;  // per row, the right end of its last label (plot-area fraction)
    for (const Marker* m : labelled) {
      const double u = (m->at - x0) / (x1 - x0) + 0.006;
      const double w =
          0.008 * static_cast<double>(m->label.size()) * 900.0 / f.width_px / plot_width;
      size_t row = 0;
      while (row < row_end.size() && row_end[row] > u) ++row;
      if (row == row_end.size()) row_end.push_back(0.0);
      row_end[row] = u + w + 0.01;
      label_row[m] = static_cast<int>(row);
    }
  }
  for (const Marker& m : p.markers) {
    if (!std::isfinite(m.at)) continue;
    pls.col0(Index(m.color));
    pls.width(1.2);
    SetDashed(pls, m.dashed);
    PLFLT x[2], y[2];
    if (m.axis == Marker::Axis::kVertical) {
      x[0] = x[1] = m.at, y[0] = y0, y[1] = y1;
    } else {
      x[0] = x0, x[1] = x1, y[0] = y[1] = m.at;
    }
    pls.line(2, x, y);
    pls.lsty(1);
    if (!m.label.empty()) {
      pls.schr(0, kSmallTextScale);
      if (m.axis == Marker::Axis::kVertical) {
        const double row_height = 16.0 / (page_h * (vy1 - vy0));  // of the plot area
        pls.ptex(m.at + 0.006 * (x1 - x0), y1 - (0.05 + row_height * label_row[&m]) * (y1 - y0),
                 1.0, 0.0, 0.0, PlText(m.label).c_str());
      } else {
        pls.ptex(x1 - 0.005 * (x1 - x0), m.at + 0.02 * (y1 - y0), 1.0, 0.0, 1.0,
                 PlText(m.label).c_str());
      }
      pls.schr(0, kTextScale);
    }
  }
  // The legend inside the plot area, at the place chosen above.
  if (entries > 0) {
    std::vector<PLINT> opts, text_colors, line_colors, line_styles, symbol_colors, symbol_numbers,
        box_colors, box_patterns;
    std::vector<PLFLT> line_widths, symbol_scales, box_scales, box_line_widths;
    std::vector<const char*> texts, symbols;
    std::deque<std::string> text_storage;  // texts points into it: a deque does not move them
    for (const Band* b : band_legend) {
      opts.push_back(PL_LEGEND_COLOR_BOX);
      texts.push_back(text_storage.emplace_back(PlText(b->label)).c_str());
      box_colors.push_back(BandIndex(b->color));
      line_colors.push_back(1), line_styles.push_back(1), line_widths.push_back(1.0);
      symbol_colors.push_back(1), symbol_numbers.push_back(0), symbol_scales.push_back(1.0);
      symbols.push_back("");
    }
    for (const auto& [label, s] : legend) {
      PLINT o = 0;
      if (s->style != Series::Style::kPoints) o |= PL_LEGEND_LINE;
      if (s->style != Series::Style::kLine) o |= PL_LEGEND_SYMBOL;
      opts.push_back(o);
      texts.push_back(text_storage.emplace_back(PlText(label)).c_str());
      box_colors.push_back(0);
      line_colors.push_back(Index(s->color));
      line_styles.push_back(s->dashed ? 2 : 1);
      line_widths.push_back(s->line_width);
      symbol_colors.push_back(Index(s->color));
      symbol_numbers.push_back(1);
      symbol_scales.push_back(0.7 * kPointGlyphScale / kSmallTextScale);  // as large as in the plot
      symbols.push_back(kPointGlyph);
    }
    for (size_t i = 0; i < entries; ++i) {
      text_colors.push_back(1);
      box_patterns.push_back(0);
      box_scales.push_back(0.8);
      box_line_widths.push_back(1.0);
    }
    PLFLT lw = 0, lh = 0;
    pls.schr(0, kSmallTextScale);
    groups.Open(pls, "legend");
    const auto n = static_cast<PLINT>(entries);
    // Outside: right of the plot area, level with its top (an inside
    // top-right place pushed out by its own width).
    const PLINT position = place.outside ? PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE
                                         : place.corner | PL_POSITION_INSIDE;
    const double outside_x = -(known.page_width / plot_width + 0.01);
    pls.legend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position,
               place.outside ? outside_x : kLegendInsetX, place.outside ? 0.0 : kLegendInsetY, 0.06,
               0, 1, 1, n, 1, n, opts.data(), 0.8, 0.8, 1.7, 0.0, text_colors.data(), texts.data(),
               box_colors.data(), box_patterns.data(), box_scales.data(), box_line_widths.data(),
               line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(),
               symbol_scales.data(), symbol_numbers.data(), symbols.data());
    groups.Close(pls);
    measured->drawn = true;
    measured->page_width = lw * plot_width;
    measured->page_height = lh * (vy1 - vy0);
    pls.schr(0, kTextScale);
  }
  groups.Close(pls);  // the panel
}

// One drawing of the figure on `device`; `legends` holds, per panel, the
// size its legend was drawn at last time (not drawn: unknown), and is
// updated.
std::string RenderPass(const Figure& f, const char* device, double right,
                       std::vector<LegendSize>* legends) {
  SvgGroups groups(std::strcmp(device, "svg") == 0);
  // PLplot writes to a file by name: an unlinked temporary file, named
  // through /proc/self/fd, so nothing is left behind whatever ends the
  // process (a kill included).
  std::unique_ptr<FILE, int (*)(FILE*)> scratch(std::tmpfile(), &std::fclose);
  if (!scratch) throw std::runtime_error("cannot create a temporary file for a figure");
  const int fd = ::fileno(scratch.get());
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  const int height = PageHeight(f);
  {
    plstream pls;
    pls.sdev(device);
    pls.sfnam(path.c_str());
    pls.spage(0, 0, f.width_px, height, 0, 0);
    pls.scolbg(255, 255, 255);
    pls.scmap0n(kPaletteBase + 2 * kPaletteSize);
    pls.scol0(1, 30, 30, 30);
    for (int i = 0; i < kPaletteSize; ++i) {
      const Rgb c = ToRgb(static_cast<Color>(i));
      pls.scol0(kPaletteBase + i, c.r, c.g, c.b);
      pls.scol0a(kPaletteBase + kPaletteSize + i, c.r, c.g, c.b, 0.25);
    }
    pls.init();
    pls.adv(0);
    pls.schr(0, kTextScale);
    const double top = 1.0 - 50.0 / height, bottom = 55.0 / height;
    const double gap = 30.0 / height;
    auto weight = [](const Panel& p) { return p.height_weight > 0.0 ? p.height_weight : 1.0; };
    double weights = 0.0;
    for (const Panel& p : f.panels) weights += weight(p);
    double vy1 = top;
    for (int i = 0; i < static_cast<int>(f.panels.size()); ++i) {
      const double share = (top - bottom) * weight(f.panels[static_cast<size_t>(i)]) / weights;
      const double vy0 = vy1 - share + gap;
      const LegendSize known = (*legends)[static_cast<size_t>(i)];
      DrawPanel(pls, groups, f, i, vy0, vy1, i + 1 == static_cast<int>(f.panels.size()), right,
                known, &(*legends)[static_cast<size_t>(i)]);
      vy1 -= share;
    }
    if (!f.title.empty()) {
      pls.vpor(0.0, 1.0, 0.0, 1.0);
      pls.wind(0.0, 1.0, 0.0, 1.0);
      pls.col0(1);
      pls.schr(0, 1.0);
      pls.ptex(0.5, 1.0 - 22.0 / height, 1.0, 0.0, 0.5, PlText(f.title).c_str());
    }
  }  // the destructor finishes the file
  const off_t size = ::lseek(fd, 0, SEEK_END);
  std::string bytes(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n =
        ::pread(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (n <= 0) throw std::runtime_error("cannot read back a rendered figure");
    done += static_cast<size_t>(n);
  }
  return groups.Apply(std::move(bytes));
}

// The figure's bytes. A legend's place depends on its size, which PLplot
// knows only once it has drawn it: a figure with a legend is drawn again
// with the sizes the first drawing measured; and when a legend cannot sit
// inside its plot area without hiding data, once more with every panel's
// plot area narrowed (they share the x axis) to make room for it on the right.
std::string Render(const Figure& f, const char* device) {
  std::lock_guard<std::mutex> lock(PlplotMutex());
  std::vector<LegendSize> legends(f.panels.size());
  std::string bytes = RenderPass(f, device, kPlotRight, &legends);
  if (std::none_of(legends.begin(), legends.end(), [](const LegendSize& l) { return l.drawn; }))
    return bytes;
  bytes = RenderPass(f, device, kPlotRight, &legends);
  double outside_width = 0.0;
  for (const LegendSize& l : legends) {
    if (l.drawn && l.outside) outside_width = std::max(outside_width, l.page_width);
  }
  if (outside_width == 0.0) return bytes;
  const double right = std::max(0.5, kPlotRight - outside_width - 0.025);
  return RenderPass(f, device, right, &legends);
}

}  // namespace

namespace {

// Every id="X" becomes id="<prefix>X", and every reference to one
// (url(#X), href="#X") follows.
std::string PrefixSvgIds(const std::string& svg, const std::string& prefix) {
  if (prefix.empty()) return svg;
  std::string out;
  out.reserve(svg.size() + 256);
  static constexpr std::string_view kOpeners[] = {"id=\"", "url(#", "href=\"#"};
  for (size_t at = 0; at < svg.size();) {
    bool matched = false;
    for (std::string_view opener : kOpeners) {
      if (svg.compare(at, opener.size(), opener) == 0) {
        out.append(opener);
        out.append(prefix);
        at += opener.size();
        matched = true;
        break;
      }
    }
    if (!matched) out.push_back(svg[at++]);
  }
  return out;
}

}  // namespace

std::string RenderSvg(const Figure& figure) {
  for (char c : figure.svg_id_prefix) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') {
      throw std::invalid_argument("svg_id_prefix: letters, digits, '-' and '_' only");
    }
  }
  return PrefixSvgIds(Render(figure, "svg"), figure.svg_id_prefix);
}

std::string RenderPng(const Figure& figure) {
  return Render(figure, "pngcairo");
}

}  // namespace stemcut::plot
