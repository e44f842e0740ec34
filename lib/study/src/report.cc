#include "stemcut/study/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include "localize_figures.h"
#include "stemcut/analysis/render.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/output_table.h"
#include "stemcut/core/text.h"
#include "stemcut/core/vocabulary.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/plot/figure.h"
#include "stemcut/stats/descriptive.h"
#include "stemcut/stats/distributions.h"
#include "stemcut/study/run.h"
#include "stemcut/tune/optics.h"
#include "stemcut/version.h"
#include "stemcut/video/review.h"
#include "stemcut/video/review_page.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;
using plot::Color;

constexpr Color kSessionColors[] = {Color::kBlue, Color::kVermilion, Color::kGreen, Color::kPurple};
constexpr Color kModelColors[] = {Color::kOrange, Color::kSkyBlue, Color::kYellow, Color::kGray};

std::string Num(double v, int digits = 4) {
  return fmt::format("{:.{}g}", v, digits);
}

std::string IntervalText(const optimum::Interval& i) {
  if (!i.lo && !i.hi) return i.note.empty() ? "—" : i.note;
  return "[" + (i.lo ? Num(*i.lo) : "−∞") + ", " + (i.hi ? Num(*i.hi) : "∞") + "]";
}

// A report under construction: HTML and Markdown side by side.
class Report {
 public:
  explicit Report(std::string dir) : dir_(std::move(dir)) {}

  void Heading(const std::string& text, int level = 2) {
    html_ += fmt::format("<h{0}>{1}</h{0}>\n", level, HtmlEscape(text));
    md_ += std::string(level, '#') + " " + text + "\n\n";
  }
  void Paragraph(const std::string& text) {
    html_ += "<p>" + HtmlEscape(text) + "</p>\n";
    md_ += text + "\n\n";
  }
  void Preformatted(const std::string& text) {
    html_ += "<pre>" + HtmlEscape(text) + "</pre>\n";
    md_ += "```\n" + text + (text.empty() || text.back() == '\n' ? "" : "\n") + "```\n\n";
  }
  void Table(const OutputTable& table, int digits = 4) {
    html_ += "<div class=\"scroll\">" + ToHtml(table, digits) + "</div>\n";
    md_ += ToMarkdown(table, digits) + "\n";
  }
  void Figure(const std::string& name, const std::string& caption, plot::Figure figure) {
    figure.svg_id_prefix =
        "f" + std::to_string(figures_ + 1) + "-";  // the figure's number: unique in the page
    std::string svg = plot::RenderSvg(figure);
    const std::string file = "figures/" + name + ".svg";
    WriteFileAtomic(fs::path(dir_) / file, svg);
    written_.push_back((fs::path(dir_) / file).generic_string());
    // Inline: drop the XML prolog and doctype, keep the <svg> element.
    const size_t start = svg.find("<svg");
    html_ += "<figure id=\"fig-" + name + "\">" +
             svg.substr(start == std::string::npos ? 0 : start) + "<figcaption>" +
             HtmlEscape(caption) + "</figcaption></figure>\n";
    md_ += "![" + caption + "](" + file + ")\n\n";
    ++figures_;
  }
  void Image(const std::string& alt, const std::string& png, const std::string& file) {
    WriteFileAtomic(fs::path(dir_) / file, png);
    written_.push_back((fs::path(dir_) / file).generic_string());
    html_ += "<img class=\"sheet\" alt=\"" + HtmlEscape(alt) + "\" src=\"data:image/png;base64," +
             Base64(png) + "\">\n";
    md_ += "![" + alt + "](" + file + ")\n\n";
  }

  std::vector<std::string> Finish(const std::string& title) {
    const std::string page =
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
        HtmlEscape(title) +
        "</title>\n<style>\n"
        "body{font-family:DejaVu Sans,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 "
        "1em;color:#222}\n"
        "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}\n"
        "th,td{border:1px solid #bbb;padding:0.2em "
        "0.5em;white-space:nowrap}th{background:#eee}td.num{text-align:right}\n"
        "div.scroll{overflow-x:auto}\n"
        "figure{margin:1em 0}figure "
        "svg{width:100%;height:auto}figcaption{font-size:0.9em;color:#444}\n"
        "pre{background:#f6f6f6;padding:0.6em;overflow-x:auto;font-size:0.8em}\n"
        "img.sheet{max-width:100%;border:1px solid #ccc}\n"
        "</style>\n</head>\n<body>\n" +
        html_ + "</body>\n</html>\n";
    WriteFileAtomic(fs::path(dir_) / "index.html", page);
    WriteFileAtomic(fs::path(dir_) / "report.md", md_);
    written_.push_back((fs::path(dir_) / "index.html").generic_string());
    written_.push_back((fs::path(dir_) / "report.md").generic_string());
    return written_;
  }

  // A file beside the page (in its directory), with a link to it.
  void Attachment(const std::string& text, const std::string& file, const std::string& bytes) {
    WriteFileAtomic(fs::path(dir_) / file, bytes);
    written_.push_back((fs::path(dir_) / file).generic_string());
    html_ += "<p><a href=\"" + HtmlEscape(file) + "\">" + HtmlEscape(text) + "</a></p>\n";
    md_ += "[" + text + "](" + file + ")\n\n";
  }

  int figures() const { return figures_; }

 private:
  std::string dir_;
  std::string html_, md_;
  std::vector<std::string> written_;
  int figures_ = 0;
};

// The rows of `table` whose column `column` equals `value`, without columns
// that are empty in every kept row.
OutputTable Subset(const OutputTable& table, const std::string& column, const std::string& value) {
  const auto it = std::find(table.columns.begin(), table.columns.end(), column);
  const size_t c = static_cast<size_t>(it - table.columns.begin());
  std::vector<std::vector<Cell>> rows;
  for (const auto& row : table.rows) {
    if (it != table.columns.end() && std::holds_alternative<std::string>(row[c]) &&
        std::get<std::string>(row[c]) == value) {
      rows.push_back(row);
    }
  }
  OutputTable out;
  std::vector<size_t> keep;
  for (size_t k = 0; k < table.columns.size(); ++k) {
    bool any = false;
    for (const auto& row : rows) any = any || !std::holds_alternative<std::monostate>(row[k]);
    if (any) keep.push_back(k);
  }
  for (size_t k : keep) out.columns.push_back(table.columns[k]);
  for (const auto& row : rows) {
    std::vector<Cell> cells;
    for (size_t k : keep) cells.push_back(row[k]);
    out.AddRow(std::move(cells));
  }
  return out;
}

std::vector<double> Grid(double lo, double hi, int n) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = lo + (hi - lo) * i / (n - 1);
  return x;
}

void FitSection(Report& report, const FitRun& run) {
  const optimum::CpFitResult& r = run.result;
  const optimum::ModelFit* best = r.Best();
  // The curve drawn: the best model, or without an optimum the top-ranked one.
  const optimum::ModelFit* shown = best ? best : r.TopRanked();
  report.Heading("Fit " + run.spec.name + ": C_p against spot diameter");
  report.Paragraph(
      fmt::format("Tables: {}. Model: {}{}, loss {}, {} bootstrap resamples (seed {}). {} ({}).",
                  fmt::join(run.tables, ", "), run.spec.options.model,
                  run.spec.options.joint ? " (joint over sessions)" : "",
                  fit::ToString(run.spec.options.loss), run.spec.options.bootstrap,
                  run.spec.options.seed, best ? "Best: " + best->name : "No optimum", r.rule));
  // Ranking.
  OutputTable ranking;
  ranking.columns = {
      "rank",    "model", "AICc",      "ΔAICc",          "Akaike weight",    "BIC",
      "D* (mm)", "D* se", "D* 95% CI", "D* 95% profile", "D* 95% bootstrap", "C* (mm²/s)"};
  for (const optimum::ModelFit* mp : r.InRankOrder()) {
    const auto& m = *mp;
    const bool peak = m.rank && m.info->has_optimum;
    const Cell no_peak = m.rank ? Cell(std::string("no peak")) : Cell();
    ranking.AddRow({m.rank ? Cell(static_cast<long long>(m.rank)) : Cell(std::string("unusable")),
                    m.name, m.rank ? Cell(m.fit.aicc) : Cell(), OptionalCell(m.delta_aicc),
                    OptionalCell(m.akaike_weight), m.rank ? Cell(m.fit.bic) : Cell(),
                    peak ? Cell(m.d_star.value) : no_peak,
                    peak ? OptionalCell(m.d_star.standard_error) : Cell(),
                    peak ? IntervalText(m.d_star.ci95) : Cell(),
                    peak ? IntervalText(m.d_star.ci95_profile) : Cell(),
                    peak ? IntervalText(m.d_star.ci95_bootstrap) : Cell(),
                    peak ? Cell(m.c_star.value) : Cell()});
  }
  report.Table(ranking);
  if (!best) {
    report.Paragraph("No optimum: " + r.no_optimum_reason +
                     ". The lens cannot be placed from this fit.");
  }
  if (best && run.spec.options.joint) {
    OutputTable levels;
    levels.columns = {"session", "C* (mm²/s)", "C* se", "factor vs first session", "factor se"};
    for (const auto& s : best->sessions) {
      levels.AddRow({s.session, s.c_star.value, OptionalCell(s.c_star.standard_error), s.factor,
                     OptionalCell(s.factor_se)});
    }
    report.Table(levels);
  }
  if (best) {
    report.Paragraph(fmt::format(
        "Optimum spot diameter ({}): D* = {} mm, 95% CI {} (covariance), {} (profile), {} "
        "(bootstrap).",
        best->name, Num(best->d_star.value), IntervalText(best->d_star.ci95),
        IntervalText(best->d_star.ci95_profile), IntervalText(best->d_star.ci95_bootstrap)));
    if (const optimum::QuotedOptimum& q = r.quoted; q.d_star_mm) {
      report.Paragraph(fmt::format("D* to quote: {} mm, 95% CI {}: {}. Why this one: {}.",
                                   Num(*q.d_star_mm), IntervalText(q.ci95), q.method, q.why));
    }
  }

  // The figure: data per session, every model, the best with its band, D*.
  const auto& points = r.data.points;
  double dmin = INFINITY, dmax = -INFINITY;
  for (const auto& p : points)
    dmin = std::min(dmin, p.spot_diameter_mm), dmax = std::max(dmax, p.spot_diameter_mm);
  const std::vector<double> grid = Grid(std::max(1e-3, dmin * 0.9), dmax * 1.05, 160);
  plot::Panel panel;
  panel.title = "C_p against spot diameter";
  panel.y_label = "C_p (mm²/s)";
  if (!shown->bootstrap_params.empty()) {
    plot::Band band;
    band.label = shown->name + " 95% band (bootstrap)";
    band.x = grid;
    for (double d : grid) {
      std::vector<double> values;
      for (const auto& p : shown->bootstrap_params) values.push_back(shown->EvaluateWith(p, d, 0));
      std::sort(values.begin(), values.end());
      band.lo.push_back(values[static_cast<size_t>(0.025 * (values.size() - 1))]);
      band.hi.push_back(values[static_cast<size_t>(0.975 * (values.size() - 1))]);
    }
    panel.bands.push_back(band);
  }
  int model_index = 0;
  for (const auto& m : r.models) {
    if (!m.rank || &m == shown) continue;
    plot::Series s;
    s.label = m.name;
    s.x = grid;
    for (double d : grid) s.y.push_back(m.Evaluate(d, 0));
    s.color = kModelColors[model_index++ % 4];
    s.dashed = true;
    s.line_width = 1.0;
    panel.series.push_back(s);
  }
  for (size_t session = 0; session < r.data.sessions.size(); ++session) {
    const Color color = kSessionColors[session % 4];
    // One legend entry per session when there are several: its curve, named
    // with the session, in the colour of its points.
    const bool several = r.data.sessions.size() > 1;
    plot::Series data;
    data.name = r.data.sessions[session];
    if (!several) data.label = r.data.sessions[session];
    data.style = plot::Series::Style::kPoints;
    data.color = color;
    // Per setting: mean ± 95% CI (per-trial data), or the published mean ± t·σ.
    std::map<double, std::vector<const optimum::CpPoint*>> by_spot;
    for (const auto& p : points) {
      if (p.session != static_cast<int>(session)) continue;
      data.x.push_back(p.spot_diameter_mm);
      data.y.push_back(p.pierce_constant_mm2_s);
      by_spot[p.spot_diameter_mm].push_back(&p);
    }
    panel.series.push_back(data);
    plot::ErrorBars bars;
    bars.color = color;
    for (const auto& [spot, ps] : by_spot) {
      std::vector<double> values;
      for (const auto* p : ps) values.push_back(p->pierce_constant_mm2_s);
      const stats::SampleSummary summary = stats::Summarize(values);
      if (summary.ci95_lo) {
        bars.x.push_back(spot), bars.lo.push_back(*summary.ci95_lo),
            bars.hi.push_back(*summary.ci95_hi);
      } else if (ps[0]->sigma && ps[0]->n >= 2) {  // a published mean: ± t · sd/√n
        const double half = stats::StudentTQuantile(0.975, ps[0]->n - 1.0) * *ps[0]->sigma;
        bars.x.push_back(spot), bars.lo.push_back(summary.mean - half),
            bars.hi.push_back(summary.mean + half);
      }
    }
    panel.error_bars.push_back(bars);
    plot::Series curve;
    curve.label = several ? r.data.sessions[session] + ": data and " + shown->name : shown->name;
    curve.x = grid;
    for (double d : grid) curve.y.push_back(shown->Evaluate(d, static_cast<int>(session)));
    curve.color = color;
    curve.line_width = 2.0;
    panel.series.push_back(curve);
  }
  if (best) {
    panel.markers.push_back(
        {plot::Marker::Axis::kVertical, best->d_star.value, "D*", Color::kBlack, false});
    if (best->d_star.ci95.lo)
      panel.markers.push_back(
          {plot::Marker::Axis::kVertical, *best->d_star.ci95.lo, "", Color::kBlack, true});
    if (best->d_star.ci95.hi)
      panel.markers.push_back(
          {plot::Marker::Axis::kVertical, *best->d_star.ci95.hi, "", Color::kBlack, true});
  }
  // Residuals of the best model.
  plot::Panel residuals;
  residuals.title = "residuals of " + shown->name;
  residuals.y_label = "data − model (mm²/s)";
  for (size_t session = 0; session < r.data.sessions.size(); ++session) {
    plot::Series s;
    s.name = "residuals " + r.data.sessions[session];
    s.style = plot::Series::Style::kPoints;
    s.color = kSessionColors[session % 4];
    for (const auto& p : points) {
      if (p.session != static_cast<int>(session)) continue;
      s.x.push_back(p.spot_diameter_mm);
      s.y.push_back(p.pierce_constant_mm2_s - shown->Evaluate(p.spot_diameter_mm, p.session));
    }
    residuals.series.push_back(s);
  }
  residuals.markers.push_back({plot::Marker::Axis::kHorizontal, 0.0, "", Color::kGray, true});
  panel.height_weight = 2.0;  // the fit, with its legend, over a smaller residual panel
  plot::Figure figure;
  figure.title = "Fit " + run.spec.name;
  figure.x_label = "spot diameter (mm)";
  figure.panels = {panel, residuals};
  figure.height_px = 720;
  report.Figure("fit_" + run.spec.name,
                "C_p against spot diameter: data (per setting mean ± 95% CI), every model, " +
                    (best ? best->name + " with its 95% bootstrap band, D* and its 95% interval; "
                          : shown->name + " (ranked first, no optimum); ") +
                    "residuals below.",
                figure);
}

void TuneSection(Report& report, const tune::TuneResult& t) {
  report.Heading("Tuning: lens placement, cut time, on-time limit");
  OutputTable placements;
  placements.columns = {"placement",          "L (mm)",          "side",
                        "nominal spot (mm)",  "spot range (mm)", "worst-case C_p (mm²/s)",
                        "nominal C_p (mm²/s)"};
  for (const auto& [name, p] :
       {std::pair{"nominal", t.placement.nominal}, std::pair{"robust", t.placement.robust}}) {
    placements.AddRow({std::string(name), p.lens_distance_mm,
                       std::string(p.beyond_focus ? "beyond focus" : "before focus"),
                       p.nominal_spot_mm, Num(p.spot_range.lo_mm) + " – " + Num(p.spot_range.hi_mm),
                       p.worst_cp_mm2_s, p.nominal_cp_mm2_s});
  }
  report.Table(placements, 5);
  report.Paragraph("Curve: " + t.curve.model +
                   (t.curve.session.empty() ? "" : " (" + t.curve.session + ")") +
                   ", D* = " + Num(t.curve.d_star_mm) + " mm. " + t.placement.algorithm + ".");
  // Optics figure: spot against lens distance, tolerance band, both placements.
  const double f = t.optics.lens.focal_length_mm;
  const double lo = std::max(
      t.optics.placement.lens_distance_min_mm,
      std::min(t.placement.nominal.lens_distance_mm, t.placement.robust.lens_distance_mm) - 8.0);
  const double hi = std::min(t.optics.placement.lens_distance_max_mm, 2 * f - lo);
  const std::vector<double> grid = Grid(lo, hi, 161);
  plot::Panel optics;
  optics.title = "spot diameter against lens-to-stem distance";
  optics.y_label = "spot diameter (mm)";
  plot::Band band;
  band.label = "range over tolerances";
  band.x = grid;
  plot::Series nominal;
  nominal.label = "nominal focal length, stem centred";
  nominal.x = grid;
  for (double L : grid) {
    const tune::SpotRange range = tune::SpotRangeOverTolerance(t.optics, L, 201);
    band.lo.push_back(range.lo_mm);
    band.hi.push_back(range.hi_mm);
    nominal.y.push_back(tune::SpotDiameter(t.optics.laser, f, L));
  }
  optics.bands.push_back(band);
  optics.series.push_back(nominal);
  optics.markers.push_back(
      {plot::Marker::Axis::kHorizontal, t.curve.d_star_mm, "D*", Color::kBlack, true});
  optics.markers.push_back({plot::Marker::Axis::kVertical, t.placement.nominal.lens_distance_mm,
                            "nominal", Color::kOrange, true});
  optics.markers.push_back({plot::Marker::Axis::kVertical, t.placement.robust.lens_distance_mm,
                            "robust", Color::kGreen, false});
  plot::Figure of;
  of.x_label = "lens-to-stem distance L (mm)";
  of.panels = {optics};
  of.height_px = 420;
  report.Figure("optics",
                "Spot diameter against lens distance with the band the focal tolerance and the "
                "groove span; the nominal and robust placements.",
                of);
  // Cut-time model.
  const tune::CutTimeModel& c = t.cut;
  if (c.usable) {
    report.Paragraph(fmt::format(
        "Cut-time model t_c = k · (π φ_s² / 4) / C_p(D): k = {}, {} points ({} trials), R² of ln "
        "t_c = {}, per-trial sd of ln t = {}. Laser on-time limit {} s{}.",
        Num(c.k), c.points, c.trials, Num(c.r2_log, 3), Num(c.log_sd, 3),
        Num(t.params.laser_on_time_limit_s, 4),
        t.on_time_clamped ? " (clamped to the controller's hard limit)" : ""));
    plot::Panel cut;
    cut.title = "cut-time model against the data";
    cut.y_label = "log10 observed t_c (s)";
    plot::Series points;
    points.label = "cut trials / means";
    points.style = plot::Series::Style::kPoints;
    plot::Series identity;
    identity.label = "observed = predicted";
    identity.dashed = true;
    identity.color = Color::kGray;
    double a = INFINITY, b = -INFINITY;
    for (const auto& r : c.residuals) {
      points.x.push_back(std::log10(r.predicted_s));
      points.y.push_back(std::log10(r.point.cut_time_s));
      a = std::min({a, points.x.back(), points.y.back()});
      b = std::max({b, points.x.back(), points.y.back()});
    }
    identity.x = {a, b};
    identity.y = {a, b};
    cut.series = {identity, points};
    plot::Figure cf;
    cf.x_label = "log10 predicted t_c (s)";
    cf.panels = {cut};
    cf.height_px = 420;
    report.Figure("cut_time",
                  "Observed against predicted cut times (log10), with the identity line.", cf);
  }
  report.Heading("Exported parameters", 3);
  report.Table(paramio::ParamsTable(t.params), 6);
  for (const auto& w : t.warnings) report.Paragraph("Warning: " + w);
}

void LocalizeSection(Report& report, const LocalizeRun& run) {
  const localize::LocalizeResult& r = run.result;
  const LocalizeFigures f = MakeLocalizeFigures(r);
  report.Heading("Fruit localization");
  report.Paragraph(
      fmt::format("Cameras: {}; rig {}; settings {}. {} fruit from {} red points; {} targets for "
                  "the controller (approach {} mm below, {} mm above, from {}). Outputs: {}.",
                  fmt::join(run.spec.cameras, ", "), run.spec.rig,
                  run.spec.config.empty() ? "the defaults" : run.spec.config, r.clusters.size(),
                  r.red_points, r.targets.size(), Num(r.params.approach_below_mm),
                  Num(r.params.approach_above_mm), run.params_label, fmt::join(run.outputs, ", ")));
  report.Table(f.cameras, 5);
  report.Image(
      "palette references: per camera its mean colour (left) and its palette points (right)",
      f.palette_png, "figures/localize_palette.png");
  report.Figure(
      "localize_views",
      "Top and front views: the workspace crop (grey, thinned), the red points (vermilion, "
      "thinned), each cluster's bounding box (black) and its fruit centre (blue).",
      f.views);
  report.Image(
      "front view of the workspace crop in its own colours, cluster boxes and fruit centres",
      f.colour_png, "figures/localize_colour.png");
  report.Table(localize::ClusterTable(r), 5);
  for (const auto& w : r.warnings) report.Paragraph("Warning: " + w);
}

// One experiment's settings for the page: session, setting, n, and each
// quantity measured there as "mean [95% CI]"; quantities no row has are left
// out.
OutputTable CompactTable(const TabulateResult& result, Experiment experiment) {
  std::vector<const TabulateRow*> rows;
  for (const auto& row : result.rows) {
    if (row.experiment == experiment) rows.push_back(&row);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const TabulateRow* a, const TabulateRow* b) {
    return std::tie(a->session, a->spot_diameter_mm) < std::tie(b->session, b->spot_diameter_mm);
  });
  const auto any = [&](auto has) { return std::any_of(rows.begin(), rows.end(), has); };
  const bool lateral = any([](const auto* row) { return row->lateral_speed_mm_s.has_value(); });
  const bool published = any([](const auto* row) { return row->published; });
  std::vector<Quantity> quantities;
  for (Quantity q : kAllQuantities) {
    if (any([&](const auto* row) { return row->stats[Index(q)].has_value(); }))
      quantities.push_back(q);
  }
  OutputTable t;
  t.columns = {std::string(col::kSession), std::string(col::kSpotDiameter)};
  if (lateral) t.columns.push_back(std::string(col::kLateralSpeed));
  t.columns.push_back(std::string(col::kN));
  if (published) t.columns.push_back("source");
  for (Quantity q : quantities) t.columns.push_back(std::string(Label(q)));
  for (const auto* row : rows) {
    std::vector<Cell> cells{row->session, row->spot_diameter_mm};
    if (lateral) cells.push_back(OptionalCell(row->lateral_speed_mm_s));
    cells.push_back(static_cast<long long>(row->n));
    if (published) cells.push_back(std::string(row->published ? "published" : "trials"));
    for (Quantity q : quantities) {
      const auto& s = row->stats[Index(q)];
      if (!s) {
        cells.emplace_back();
        continue;
      }
      std::string text = Num(s->mean);
      if (s->ci95_lo && s->ci95_hi) text += " [" + Num(*s->ci95_lo) + ", " + Num(*s->ci95_hi) + "]";
      cells.push_back(text);
    }
    t.AddRow(std::move(cells));
  }
  return t;
}

void VideoSection(Report& report, const std::vector<video::VideoOutcome>& videos,
                  const std::map<std::string, std::string>& video_files,
                  const std::vector<DataFlag>& flags) {
  report.Heading("Trial videos");
  report.Table(video::BatchTable(videos), 6);
  std::vector<video::ReviewVideo> review;
  for (const auto& o : videos) {
    if (!o.timing) continue;
    const auto file = video_files.find(o.path);
    video::ReviewVideo v{&*o.timing, file == video_files.end() ? "" : file->second, {}};
    for (const DataFlag& f : flags) {
      if (f.item == o.path) v.flags.push_back(f.key() + ": " + f.detail);
    }
    review.push_back(std::move(v));
  }
  report.Attachment(
      "Review page: step through the frames around each event, set events by hand and export the "
      "corrections CSV (videos.corrections in the manifest)",
      "review.html",
      video::ReviewPageHtml(review, "Timing review: " + std::to_string(review.size()) +
                                        (review.size() == 1 ? " video" : " videos")));
  for (const auto& o : videos) {
    if (!o.timing) continue;
    const std::string stem = video::TimingFileStem(*o.timing);
    report.Heading(o.path, 3);
    const auto file = video_files.find(o.path);
    report.Image(
        "contact sheet of " + o.path,
        video::ContactSheetPng(*o.timing, 150, file == video_files.end() ? "" : file->second),
        "figures/sheet_" + stem + ".png");
    if (!o.timing->signals.empty() && !o.timing->frame_times_s.empty()) {
      // The signals the events were found in, as on the review page; lines
      // only (a glyph per frame would make the report several MB).
      plot::Figure signals = video::SignalsFigure(*o.timing);
      for (auto& panel : signals.panels) {
        for (auto& series : panel.series) series.style = plot::Series::Style::kLine;
      }
      report.Figure("signals_" + stem,
                    "The per-frame signals of " + o.path +
                        " the events were detected in, with each signal's baseline and threshold "
                        "and the events as vertical lines.",
                    signals);
    }
  }
}

}  // namespace

// Every event set by hand, with the time the detector gave.
OutputTable CorrectionsTable(const StudyResult& r) {
  OutputTable corrected;
  corrected.columns = {"video", "event", "detected (s)", "set by hand (s)", "who", "why"};
  for (const auto& o : r.videos) {
    for (video::EventKind k : video::kEventKinds) {
      const auto& e = o.timing->at(k);
      if (!e.correction) continue;
      corrected.AddRow(
          {o.path, std::string(video::ToString(k)),
           e.correction->detected_time_s ? Cell(*e.correction->detected_time_s) : Cell("none"),
           e.event ? Cell(e.event->time_s) : Cell("none"), e.correction->who, e.correction->why});
    }
  }
  return corrected;
}

// The answer first: the optimum to quote from each fit, where the lens goes
// and the laser's on-time limit, and how many items below need a look.
void SummarySection(Report& report, const StudyResult& r) {
  report.Heading("Summary");
  OutputTable t;
  t.columns = {"result", "value", "from"};
  for (const FitRun& f : r.fits) {
    const optimum::QuotedOptimum& q = f.result.quoted;
    // One line here; the fit's section says how the interval is made.
    const std::string basis =
        q.weights.size() > 1 ? fmt::format("Akaike-weighted average of {} models", q.weights.size())
                             : "model " + f.result.best;
    if (q.d_star_mm && q.ci95.lo && q.ci95.hi) {
      t.AddRow(
          {"optimum spot diameter D* (fit " + f.spec.name + ")",
           fmt::format("{:.3g} mm (95%: {:.3g} to {:.3g})", *q.d_star_mm, *q.ci95.lo, *q.ci95.hi),
           basis});
    } else if (q.d_star_mm) {
      t.AddRow({"optimum spot diameter D* (fit " + f.spec.name + ")",
                fmt::format("{:.3g} mm", *q.d_star_mm),
                basis + (q.ci95.note.empty() ? "" : "; " + q.ci95.note)});
    } else {
      t.AddRow({"optimum spot diameter D* (fit " + f.spec.name + ")", "none",
                f.result.no_optimum_reason.empty() ? "no optimum" : f.result.no_optimum_reason});
    }
    // C* of the model the optimum comes from (a joint fit's first session).
    if (const optimum::ModelFit* best = f.result.Best(); best && q.d_star_mm) {
      const optimum::Estimate& c = best->c_star;
      t.AddRow(
          {"peak pierce constant C* (fit " + f.spec.name + ")",
           c.ci95.lo && c.ci95.hi ? fmt::format("{:.3g} mm²/s (95%: {:.3g} to {:.3g})", c.value,
                                                *c.ci95.lo, *c.ci95.hi)
                                  : fmt::format("{:.3g} mm²/s", c.value),
           "model " + f.result.best +
               (f.result.data.sessions.size() > 1 ? ", session " + f.result.data.sessions.front()
                                                  : std::string())});
    }
  }
  if (r.tune) {
    const tune::Placement& p = r.tune->placement.robust;
    t.AddRow({"lens distance",
              fmt::format("{:.1f} mm, {} the focus", p.lens_distance_mm,
                          p.beyond_focus ? "beyond" : "before"),
              "robust placement from fit " +
                  (r.manifest.tune ? r.manifest.tune->fit : std::string("?")) + " (" +
                  r.tune->curve.model + ")"});
    t.AddRow({"laser on-time limit", fmt::format("{:.3g} s", r.tune->params.laser_on_time_limit_s),
              r.tune->on_time_clamped ? "clamped to the controller's hard range"
                                      : "cut-time model, with margin"});
  }
  const size_t corrections = CorrectionsTable(r).rows.size();
  const size_t warnings = r.warnings.size() + (r.tune ? r.tune->warnings.size() : 0);
  t.AddRow(
      {"to look at",
       fmt::format("{} data flag{}, {} exclusion{}, {} correction{}, {} warning{}", r.flags.size(),
                   r.flags.size() == 1 ? "" : "s", r.manifest.exclusions.size(),
                   r.manifest.exclusions.size() == 1 ? "" : "s", corrections,
                   corrections == 1 ? "" : "s", warnings, warnings == 1 ? "" : "s"),
       "listed in the next section"});
  report.Table(t);
}

// Then: what the reader must know before trusting any number below.
void ChecksSection(Report& report, const StudyResult& r) {
  report.Heading("Data checks and warnings");
  const Manifest& m = r.manifest;
  const OutputTable corrected = CorrectionsTable(r);
  if (r.flags.empty() && m.exclusions.empty() && r.warnings.empty() &&
      (!r.tune || r.tune->warnings.empty()) && corrected.rows.empty()) {
    report.Paragraph("No data flags, exclusions, corrections or warnings.");
    return;
  }
  if (r.flags.empty()) report.Paragraph("No data flags (checks: docs/data-checks-and-optimum.md).");
  if (!r.flags.empty()) {
    OutputTable flags;
    flags.columns = {"check", "item", "detail"};
    for (const DataFlag& f : r.flags)
      flags.AddRow({f.key(), std::string(InfoOf(f.check).item) + " " + f.item, f.detail});
    report.Paragraph(
        fmt::format("{} data flag{}; flagged items stay in the data unless excluded in the "
                    "manifest (checks.exclude, with a reason).",
                    r.flags.size(), r.flags.size() == 1 ? "" : "s"));
    report.Table(flags);
  }
  if (!m.exclusions.empty()) {
    OutputTable excluded;
    excluded.columns = {"excluded", "reason"};
    for (const Exclusion& x : m.exclusions) {
      excluded.AddRow({x.trial.empty() ? "video " + x.video : "trial " + x.trial, x.reason});
    }
    report.Table(excluded);
  }
  if (!corrected.rows.empty()) {
    report.Paragraph(
        fmt::format("{} event{} set by hand (videos.corrections); the times below use them.",
                    corrected.rows.size(), corrected.rows.size() == 1 ? "" : "s"));
    report.Table(corrected);
  }
  std::vector<std::string> warnings = r.warnings;
  if (r.tune) warnings.insert(warnings.end(), r.tune->warnings.begin(), r.tune->warnings.end());
  for (const auto& w : warnings) report.Paragraph("Warning: " + w);
}

std::vector<std::string> WriteReport(const StudyResult& r, const std::string& dir) {
  const Manifest& m = r.manifest;
  Report report(dir);
  report.Heading(m.title, 1);
  report.Paragraph("Study '" + m.study + "', made by stemcut " + std::string(kVersion) + " from " +
                   fs::path(m.path).filename().generic_string() + ".");
  SummarySection(report, r);
  ChecksSection(report, r);
  report.Heading("Provenance");
  OutputTable inputs;
  inputs.columns = {"input", "SHA-256"};
  for (const auto& [path, digest] : r.inputs) inputs.AddRow({path, digest});
  report.Table(inputs);
  report.Paragraph(
      "Paths are relative to the manifest. The build's git commit is not recorded here: a "
      "committed report cannot name the commit that contains it, so the tool version and the "
      "digests above identify the run; `stemcut --version` prints the commit of a build. Effective "
      "settings: " +
      fs::path(m.fits_dir).generic_string() +
      "/run.json. Bootstrap seeds are listed with each fit.");

  report.Heading("Tables");
  report.Paragraph(
      "Per setting: the number of trials n and the mean of each quantity with its 95% confidence "
      "interval (Student t) in brackets: stem diameter φ_s, pierce time t_p, cut time t_c, pierce "
      "velocity v_p = φ_s / t_p, stem pierce constant C_p = v_p · φ_ls, cut velocity v_c = φ_s / "
      "t_c. Each full table (sd, interval bounds, published values recomputed) is linked as CSV.");
  const OutputTable all = TabulateTable(r.tabulate);
  const std::pair<Experiment, const char*> layouts[] = {
      {Experiment::kLateralSpeed, "Cut trials across the lateral laser speed"},
      {Experiment::kSpotCoarse, "Pierce trials, coarse spot-diameter sweep"},
      {Experiment::kSpotFine, "Pierce trials, fine spot-diameter sweep"},
      {Experiment::kHarvest, "Cut trials on the harvester"}};
  for (const auto& [experiment, caption] : layouts) {
    const OutputTable t = Subset(all, std::string(col::kExperiment), ToString(experiment));
    if (t.rows.empty()) continue;
    report.Heading(caption, 3);
    report.Table(CompactTable(r.tabulate, experiment));
    const std::string file = std::string("tables/") + ToString(experiment) + ".csv";
    report.Attachment("the full table: " + file, file, ToCsv(t));
  }
  for (const auto& flag : r.tabulate.flags) report.Paragraph("Check: " + flag);

  if (r.lateral) {
    report.Heading("Does lateral laser speed change the cut velocity?");
    report.Table(LateralTable(*r.lateral));
    report.Preformatted(r.lateral->verdict);
  }
  for (const auto& fit : r.fits) FitSection(report, fit);
  if (r.tune) TuneSection(report, *r.tune);
  if (r.localize) LocalizeSection(report, *r.localize);
  if (!r.videos.empty()) VideoSection(report, r.videos, r.video_files, r.flags);
  return report.Finish(m.title);
}

}  // namespace stemcut::study
