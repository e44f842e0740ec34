#include "stemcut/plot/figure.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cstdio>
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

void Range(const Panel& p, const Figure& f, double* x0, double* x1, double* y0, double* y1) {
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
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1;
  if (!std::isfinite(ymin)) ymin = 0, ymax = 1;
  if (xmax <= xmin) xmax = xmin + 1;
  if (ymax <= ymin) ymax = ymin + 1;
  const double ypad = 0.06 * (ymax - ymin);
  *x0 = f.x_min.value_or(xmin);
  *x1 = f.x_max.value_or(xmax);
  *y0 = p.y_min.value_or(ymin - ypad);
  *y1 = p.y_max.value_or(ymax + ypad);
  if (*x1 <= *x0) *x1 = *x0 + 1;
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

bool HasLegend(const Panel& p) {
  for (const auto& s : p.series) {
    if (!s.label.empty()) return true;
  }
  for (const auto& b : p.bands) {
    if (!b.label.empty()) return true;
  }
  return false;
}

void DrawPanel(plstream& pls, const Figure& f, const Panel& p, double vy0, double vy1, bool last,
               double right) {
  double x0, x1, y0, y1;
  Range(p, f, &x0, &x1, &y0, &y1);
  pls.vpor(0.10, right, vy0, vy1);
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
  // Legend to the right of the panel.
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
      symbols.push_back("#(728)");
    }
    for (int i = 0; i < entries; ++i) {
      text_colors.push_back(1);
      box_patterns.push_back(0);
      box_scales.push_back(0.8);
      box_line_widths.push_back(1.0);
    }
    PLFLT lw = 0, lh = 0;
    pls.schr(0, 0.7);
    pls.legend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
               PL_POSITION_RIGHT | PL_POSITION_TOP | PL_POSITION_OUTSIDE, 0.01, 0.0, 0.06, 0, 1, 1,
               0, 0, entries, opts.data(), 0.8, 0.9, 2.0, 0.0, text_colors.data(), texts.data(),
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
    bool legend = false;
    for (const Panel& p : f.panels) legend = legend || HasLegend(p);
    for (int i = 0; i < static_cast<int>(f.panels.size()); ++i) {
      const double vy1 = top - i * step, vy0 = top - (i + 1) * step + gap;
      DrawPanel(pls, f, f.panels[i], vy0, vy1, i + 1 == static_cast<int>(f.panels.size()),
                legend ? 0.78 : 0.96);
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

std::string RenderSvg(const Figure& figure) { return Render(figure, "svg", ".svg"); }

std::string RenderPng(const Figure& figure) { return Render(figure, "pngcairo", ".png"); }

}  // namespace stemcut::plot
