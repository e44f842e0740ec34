#include "stemcut/plot/figure.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <memory>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <unistd.h>

#include "stemcut/core/atomic_file.h"

namespace stemcut::plot {
namespace {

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
    case Color::kBlack: return {0, 0, 0};
    case Color::kOrange: return {230, 159, 0};
    case Color::kSkyBlue: return {86, 180, 233};
    case Color::kGreen: return {0, 158, 115};
    case Color::kYellow: return {240, 228, 66};
    case Color::kBlue: return {0, 114, 178};
    case Color::kVermilion: return {213, 94, 0};
    case Color::kPurple: return {204, 121, 167};
    case Color::kGray: return {120, 120, 120};
  }
  return {0, 0, 0};
}

// Colour map index 0 is the background, 1 the axes; 2.. the palette, then a
// translucent copy of each for bands.
constexpr int kPaletteBase = 2;
constexpr int kPaletteSize = 9;

int Index(Color c) { return kPaletteBase + static_cast<int>(c); }
int BandIndex(Color c) { return kPaletteBase + kPaletteSize + static_cast<int>(c); }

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


// The inside corner of the plot area the legend covers the fewest data
// points in, as PLplot position flags: top right, top left, bottom right,
// bottom left, in that order of preference. The legend is taken to fill
// `width` × `height` of the plot area (fractions).
PLINT LegendCorner(const Panel& p, double x0, double x1, double y0, double y1, double width, double height) {
  static constexpr PLINT kCorners[] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                                       PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  PLINT best = kCorners[0];
  size_t fewest = SIZE_MAX;
  for (PLINT corner : kCorners) {
    const bool right = corner & PL_POSITION_RIGHT, top = corner & PL_POSITION_TOP;
    size_t covered = 0;
    auto count = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
      for (size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
        const double u = (xs[i] - x0) / (x1 - x0), v = (ys[i] - y0) / (y1 - y0);
        if (!std::isfinite(u) || !std::isfinite(v)) continue;
        const bool in_x = right ? u >= 1.0 - width : u <= width;
        const bool in_y = top ? v >= 1.0 - height : v <= height;
        covered += in_x && in_y;
      }
    };
    for (const Series& s : p.series) count(s.x, s.y);
    for (const ErrorBars& e : p.error_bars) count(e.x, e.lo), count(e.x, e.hi);
    for (const Band& b : p.bands) count(b.x, b.lo), count(b.x, b.hi);
    if (covered < fewest) fewest = covered, best = corner;
  }
  return best;
}

void DrawPanel(plstream& pls, const Figure& f, const Panel& p, double vy0, double vy1, bool last) {
  double x0, x1, y0, y1;
  SharedXRange(f, &x0, &x1);
  YRange(p, &y0, &y1);
  constexpr double kLeft = 0.10, kRight = 0.96;
  pls.vpor(kLeft, kRight, vy0, vy1);
  pls.wind(x0, x1, y0, y1);
  std::vector<std::pair<std::string, const Series*>> legend;
  std::vector<const Band*> band_legend;
  for (const Band& b : p.bands) {
    std::vector<PLFLT> px, py;
    for (size_t i = 0; i < b.x.size(); ++i) {
      if (std::isfinite(b.x[i]) && std::isfinite(b.hi[i])) px.push_back(b.x[i]), py.push_back(b.hi[i]);
    }
    for (size_t i = b.x.size(); i-- > 0;) {
      if (std::isfinite(b.x[i]) && std::isfinite(b.lo[i])) px.push_back(b.x[i]), py.push_back(b.lo[i]);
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
  pls.box(last ? "bcnst" : "bcst", 0.0, 0, "bcnstv", 0.0, 0);  // x numbers under the last panel only
  pls.lab(last ? f.x_label.c_str() : "", p.y_label.c_str(), "");
  if (!p.title.empty()) pls.mtex("t", 0.8, 0.0, 0.0, p.title.c_str());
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
    pls.col0(Index(s.color));
    pls.width(s.line_width);
    pls.lsty(s.dashed ? 2 : 1);
    if (s.style != Series::Style::kPoints) Polyline(pls, s.x, s.y);
    if (s.style != Series::Style::kLine) {
      std::vector<PLFLT> px, py;
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) px.push_back(s.x[i]), py.push_back(s.y[i]);
      }
      pls.lsty(1);
      if (!px.empty()) pls.poin(static_cast<PLINT>(px.size()), px.data(), py.data(), 17);
    }
    if (!s.label.empty()) legend.emplace_back(s.label, &s);
  }
  pls.lsty(1);
  for (const Marker& m : p.markers) {
    if (!std::isfinite(m.at)) continue;
    pls.col0(Index(m.color));
    pls.width(1.2);
    pls.lsty(m.dashed ? 2 : 1);
    PLFLT x[2], y[2];
    if (m.axis == Marker::Axis::kVertical) {
      x[0] = x[1] = m.at, y[0] = y0, y[1] = y1;
    } else {
      x[0] = x0, x[1] = x1, y[0] = y[1] = m.at;
    }
    pls.line(2, x, y);
    pls.lsty(1);
    if (!m.label.empty()) {
      pls.schr(0, 0.7);
      if (m.axis == Marker::Axis::kVertical) {
        pls.ptex(m.at, y1 - 0.04 * (y1 - y0), 0.0, -1.0, -0.05, m.label.c_str());
      } else {
        pls.ptex(x1, m.at + 0.02 * (y1 - y0), 1.0, 0.0, 1.0, m.label.c_str());
      }
      pls.schr(0, 1.0);
    }
  }
  // The legend inside the plot area, in the corner with the least data.
  const int entries = static_cast<int>(legend.size() + band_legend.size());
  if (entries > 0) {
    std::vector<PLINT> opts, text_colors, line_colors, line_styles, symbol_colors, symbol_numbers,
        box_colors, box_patterns;
    std::vector<PLFLT> line_widths, symbol_scales, box_scales, box_line_widths;
    std::vector<const char*> texts, symbols;
    for (const Band* b : band_legend) {
      opts.push_back(PL_LEGEND_COLOR_BOX);
      texts.push_back(b->label.c_str());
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
      texts.push_back(label.c_str());
      box_colors.push_back(0);
      line_colors.push_back(Index(s->color));
      line_styles.push_back(s->dashed ? 2 : 1);
      line_widths.push_back(s->line_width);
      symbol_colors.push_back(Index(s->color));
      symbol_numbers.push_back(1);
      symbol_scales.push_back(1.0);
      symbols.push_back("#(850)");
    }
    for (int i = 0; i < entries; ++i) {
      text_colors.push_back(1);
      box_patterns.push_back(0);
      box_scales.push_back(0.8);
      box_line_widths.push_back(1.0);
    }
    // Size, as a fraction of the plot area: about 0.0085 of the page width
    // per character at the legend's text size, and one line per entry.
    size_t longest = 0;
    for (const char* t : texts) longest = std::max(longest, std::strlen(t));
    const double page_h = f.height_px > 0 ? f.height_px : 90 + 200 * std::max<size_t>(1, f.panels.size());
    const double width = (0.07 + 0.0085 * static_cast<double>(longest) * 900.0 / f.width_px) / (kRight - kLeft);
    const double height = (16.0 * entries + 10.0) / (page_h * (vy1 - vy0));
    const PLINT corner = LegendCorner(p, x0, x1, y0, y1, std::min(width, 0.9), std::min(height, 0.9));
    PLFLT lw = 0, lh = 0;
    pls.schr(0, 0.7);
    pls.legend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, corner | PL_POSITION_INSIDE, 0.015, 0.03,
               0.06, 0, 1, 1, 0, 0, entries, opts.data(), 0.8, 0.9, 2.0, 0.0, text_colors.data(), texts.data(),
               box_colors.data(), box_patterns.data(), box_scales.data(), box_line_widths.data(),
               line_colors.data(), line_styles.data(), line_widths.data(), symbol_colors.data(),
               symbol_scales.data(), symbol_numbers.data(), symbols.data());
    pls.schr(0, 1.0);
  }
}

std::string Render(const Figure& f, const char* device, const char* extension) {
  std::lock_guard<std::mutex> lock(PlplotMutex());
  // PLplot writes to a file by name: an unlinked temporary file, named
  // through /proc/self/fd, so nothing is left behind whatever ends the
  // process (a kill included).
  (void)extension;
  std::unique_ptr<FILE, int (*)(FILE*)> scratch(std::tmpfile(), &std::fclose);
  if (!scratch) throw std::runtime_error("cannot create a temporary file for a figure");
  const int fd = ::fileno(scratch.get());
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  const int panels = std::max<int>(1, static_cast<int>(f.panels.size()));
  const int height = f.height_px > 0 ? f.height_px : 90 + 200 * panels;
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
    pls.schr(0, 0.85);
    const double top = 1.0 - 50.0 / height, bottom = 55.0 / height;
    const double step = (top - bottom) / panels;
    const double gap = 30.0 / height;
    for (int i = 0; i < static_cast<int>(f.panels.size()); ++i) {
      const double vy1 = top - i * step, vy0 = top - (i + 1) * step + gap;
      DrawPanel(pls, f, f.panels[i], vy0, vy1, i + 1 == static_cast<int>(f.panels.size()));
    }
    if (!f.title.empty()) {
      pls.vpor(0.0, 1.0, 0.0, 1.0);
      pls.wind(0.0, 1.0, 0.0, 1.0);
      pls.col0(1);
      pls.schr(0, 1.0);
      pls.ptex(0.5, 1.0 - 22.0 / height, 1.0, 0.0, 0.5, f.title.c_str());
    }
  }  // the destructor finishes the file
  const off_t size = ::lseek(fd, 0, SEEK_END);
  std::string bytes(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (n <= 0) throw std::runtime_error("cannot read back a rendered figure");
    done += static_cast<size_t>(n);
  }
  return bytes;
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
  return PrefixSvgIds(Render(figure, "svg", ".svg"), figure.svg_id_prefix);
}

std::string RenderPng(const Figure& figure) { return Render(figure, "pngcairo", ".png"); }

}  // namespace stemcut::plot
