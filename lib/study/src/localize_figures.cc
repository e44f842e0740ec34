#include "localize_figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stemcut/plot/png.h"

namespace stemcut::study {
namespace {

using localize::ColorPoint;

// At most `limit` of `points`, evenly strided (deterministic).
std::vector<const ColorPoint*> Thin(const std::vector<const ColorPoint*>& points, size_t limit) {
  std::vector<const ColorPoint*> out;
  const size_t step = std::max<size_t>(1, (points.size() + limit - 1) / limit);
  for (size_t i = 0; i < points.size(); i += step) out.push_back(points[i]);
  return out;
}

// A view's horizontal axis is base x; its vertical one base z (top view) or
// height, −base y (front view).
double Vertical(const ColorPoint& p, bool top) {
  return top ? static_cast<double>(p.z) : -static_cast<double>(p.y);
}

plot::Panel View(const localize::LocalizeResult& r, bool top) {
  plot::Panel panel;
  panel.title = top ? "top view (base frame)" : "front view (base frame)";
  panel.y_label = top ? "z, depth (m)" : "height, −y (m)";
  std::vector<const ColorPoint*> workspace, red;
  for (const auto& k : r.kept) {
    for (const auto& p : k.workspace) workspace.push_back(&p);
    for (const auto& p : k.red) red.push_back(&p);
  }
  // No legend (the caption says what is what): the panels keep the full width.
  const auto crop_points = Thin(workspace, 150), red_points = Thin(red, 250);
  plot::Series crop;
  crop.style = plot::Series::Style::kPoints;
  crop.color = plot::Color::kGray;
  for (const ColorPoint* p : crop_points)
    crop.x.push_back(static_cast<double>(p->x)), crop.y.push_back(Vertical(*p, top));
  plot::Series fruit;
  fruit.style = plot::Series::Style::kPoints;
  fruit.color = plot::Color::kVermilion;
  for (const ColorPoint* p : red_points)
    fruit.x.push_back(static_cast<double>(p->x)), fruit.y.push_back(Vertical(*p, top));
  plot::Series boxes;
  boxes.color = plot::Color::kBlack;
  boxes.line_width = 1.2;
  plot::Series centres;
  centres.style = plot::Series::Style::kPoints;
  centres.color = plot::Color::kBlue;
  for (const auto& c : r.clusters) {
    const double x0 = c.box_min_m.x(), x1 = c.box_max_m.x();
    const double v0 = top ? c.box_min_m.z() : -c.box_max_m.y(),
                 v1 = top ? c.box_max_m.z() : -c.box_min_m.y();
    for (const auto& [x, v] : {std::pair{x0, v0}, std::pair{x1, v0}, std::pair{x1, v1},
                               std::pair{x0, v1}, std::pair{x0, v0}}) {
      boxes.x.push_back(x), boxes.y.push_back(v);
    }
    boxes.x.push_back(NAN), boxes.y.push_back(NAN);
    centres.x.push_back(c.centre_m.x()),
        centres.y.push_back(top ? c.centre_m.z() : -c.centre_m.y());
  }
  panel.series = {crop, fruit, boxes, centres};
  return panel;
}

void SetPixel(std::vector<uint8_t>* bgr, int width, int x, int y, uint8_t r, uint8_t g, uint8_t b) {
  const size_t i =
      3 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x));
  (*bgr)[i] = b, (*bgr)[i + 1] = g, (*bgr)[i + 2] = r;
}

// The workspace crop seen from the cameras' side, 1 px per mm, nearest point
// per pixel in its own colour; black boxes and blue centre crosses.
std::string ColourFrontView(const localize::LocalizeResult& r) {
  const localize::Window& w = r.config.workspace;
  constexpr double kPxPerM = 1000.0;
  const int width = std::clamp(static_cast<int>(std::ceil((w.x[1] - w.x[0]) * kPxPerM)), 1, 2000);
  const int height = std::clamp(static_cast<int>(std::ceil((w.y[1] - w.y[0]) * kPxPerM)), 1, 2000);
  std::vector<uint8_t> bgr(static_cast<size_t>(width) * static_cast<size_t>(height) * 3, 235);
  std::vector<float> nearest(static_cast<size_t>(width) * static_cast<size_t>(height),
                             std::numeric_limits<float>::infinity());
  auto px = [&](double x) { return static_cast<int>(std::floor((x - w.x[0]) * kPxPerM)); };
  auto py = [&](double y) { return static_cast<int>(std::floor((y - w.y[0]) * kPxPerM)); };
  for (const auto& k : r.kept) {
    for (const ColorPoint& p : k.workspace) {
      const int x = px(static_cast<double>(p.x)), y = py(static_cast<double>(p.y));
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      float& z =
          nearest[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)];
      if (p.z >= z) continue;
      z = p.z;
      SetPixel(&bgr, width, x, y, p.r, p.g, p.b);
    }
  }
  auto plot = [&](int x, int y, uint8_t cr, uint8_t cg, uint8_t cb) {
    if (x >= 0 && y >= 0 && x < width && y < height) SetPixel(&bgr, width, x, y, cr, cg, cb);
  };
  for (const auto& c : r.clusters) {
    const int x0 = px(c.box_min_m.x()) - 1, x1 = px(c.box_max_m.x()) + 1;
    const int y0 = py(c.box_min_m.y()) - 1, y1 = py(c.box_max_m.y()) + 1;
    for (int x = x0; x <= x1; ++x) plot(x, y0, 0, 0, 0), plot(x, y1, 0, 0, 0);
    for (int y = y0; y <= y1; ++y) plot(x0, y, 0, 0, 0), plot(x1, y, 0, 0, 0);
    const int cx = px(c.centre_m.x()), cy = py(c.centre_m.y());
    for (int d = -3; d <= 3; ++d) plot(cx + d, cy, 0, 90, 200), plot(cx, cy + d, 0, 90, 200);
  }
  return plot::EncodePngBgr(bgr.data(), width, height, static_cast<size_t>(width) * 3);
}

// Per camera a 160 × 80 tile: the reference colour, and beside it the palette
// points' own colours as square cells filling the other 80 × 80 (up to 6400).
std::string PaletteSwatches(const localize::LocalizeResult& r) {
  constexpr int kTile = 80, kGap = 8;
  const int cameras = static_cast<int>(r.cameras.size());
  const int width = 2 * kTile, height = std::max(1, cameras * (kTile + kGap) - kGap);
  std::vector<uint8_t> bgr(static_cast<size_t>(width) * static_cast<size_t>(height) * 3, 255);
  for (int k = 0; k < cameras; ++k) {
    const auto& ref = r.cameras[static_cast<size_t>(k)].palette_rgb;
    const int top = k * (kTile + kGap);
    for (int y = 0; y < kTile; ++y) {
      for (int x = 0; x < kTile; ++x) {
        SetPixel(&bgr, width, x, top + y, static_cast<uint8_t>(std::lround(ref[0])),
                 static_cast<uint8_t>(std::lround(ref[1])),
                 static_cast<uint8_t>(std::lround(ref[2])));
      }
    }
    if (static_cast<size_t>(k) >= r.kept.size()) continue;
    const auto& points = r.kept[static_cast<size_t>(k)].palette;
    const size_t n = std::min<size_t>(points.size(), static_cast<size_t>(kTile * kTile));
    const int per_row = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
    const int cell = std::max(1, kTile / per_row);
    for (size_t i = 0; i < n; ++i) {
      const int cx = static_cast<int>(i) % per_row, cy = static_cast<int>(i) / per_row;
      for (int dy = 0; dy < cell; ++dy) {
        for (int dx = 0; dx < cell; ++dx) {
          SetPixel(&bgr, width, kTile + cell * cx + dx, top + cell * cy + dy, points[i].r,
                   points[i].g, points[i].b);
        }
      }
    }
  }
  return plot::EncodePngBgr(bgr.data(), width, height, static_cast<size_t>(width) * 3);
}

}  // namespace

LocalizeFigures MakeLocalizeFigures(const localize::LocalizeResult& r) {
  LocalizeFigures f;
  f.views.title = "Fruit localization";
  f.views.x_label = "x, along the row (m)";
  f.views.panels = {View(r, true), View(r, false)};
  f.views.x_min = r.config.workspace.x[0];
  f.views.x_max = r.config.workspace.x[1];
  f.views.height_px = 760;
  f.colour_png = ColourFrontView(r);
  f.palette_png = PaletteSwatches(r);
  f.cameras.columns = {"camera",         "source",          "points",    "with a measurement",
                       "palette points", "palette R",       "palette G", "palette B",
                       "red points",     "workspace points"};
  for (const auto& c : r.cameras) {
    f.cameras.AddRow({c.name, c.source, static_cast<long long>(c.points),
                      static_cast<long long>(c.valid), static_cast<long long>(c.palette_points),
                      c.palette_rgb[0], c.palette_rgb[1], c.palette_rgb[2],
                      static_cast<long long>(c.red_points),
                      static_cast<long long>(c.workspace_points)});
  }
  return f;
}

}  // namespace stemcut::study
