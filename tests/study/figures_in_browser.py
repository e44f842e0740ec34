#!/usr/bin/env python3
"""Every figure of a report, as the browser draws it, shows all of its data.

    figures_in_browser.py REPORT_DIR FITS_DIR [--tamper]

Opens REPORT_DIR/index.html in headless Chromium (over the DevTools pipe) and,
from the laid-out page, checks each inline figure:
  - every series of points draws one visible glyph per data point, inside its
    panel's plot area, and the number of data points comes from the data the
    figure was made from (the fit's and the tuning's input tables, read here
    with Python's csv module), not from the figure;
  - every line series draws inside its plot area;
  - the legend's box lies inside the plot area with no drawn point under it,
    or (when it could not fit there) inside the figure and clear of every
    plot area;
  - no two elements of the page share an id.
A figure with a series of points this checker does not know fails it: a new
figure needs its data source named here.

--tamper breaks the page in the browser before measuring (one point of the
first series of points removed, the first legend moved off its plot area,
two elements given one id) and passes only if each break is reported: the
checker's own test.
"""
import csv
import json
import math
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "video"))
from review_page_browser import DevTools, fail  # noqa: E402  (the shared DevTools client)

# Laid out at a desktop width, so figures keep their own size.
WIDTH, HEIGHT = 1400, 900

TAMPER = r"""(() => {
  const s = document.querySelector('g.series[data-style="points"]');
  const glyph = s && s.querySelector('text');
  if (glyph) glyph.remove();
  const legend = document.querySelector('g.legend');
  if (legend) legend.setAttribute('transform', 'translate(0 400)');
  const a = document.querySelectorAll('[id]');
  if (a.length >= 2) a[1].id = a[0].id;
  return !!(glyph && legend && a.length >= 2);
})()"""

MEASURE = r"""(() => {
  const box = r => ({left: r.left, top: r.top, right: r.right, bottom: r.bottom,
                     width: r.width, height: r.height});
  const ids = {};
  for (const e of document.querySelectorAll('[id]')) ids[e.id] = (ids[e.id] || 0) + 1;
  const figures = [];
  for (const fig of document.querySelectorAll('figure[id^="fig-"]')) {
    const svg = fig.querySelector('svg');
    if (!svg) { figures.push({id: fig.id, svg: false}); continue; }
    const panels = [];
    for (const p of svg.querySelectorAll('g.panel')) {
      const frame = p.querySelector('g.frame');
      const legend = p.querySelector('g.legend');
      const series = [];
      for (const s of p.querySelectorAll('g.series')) {
        const glyphs = [...s.querySelectorAll('text')].map(t => box(t.getBoundingClientRect()));
        const lines = [...s.querySelectorAll('polyline')].map(l => box(l.getBoundingClientRect()));
        series.push({name: s.dataset.name, style: s.dataset.style, glyphs: glyphs, lines: lines,
                     color: s.querySelector('text, polyline') ?
                            getComputedStyle(s.querySelector('text, polyline')).fill : ''});
      }
      panels.push({index: +p.dataset.panel, title: p.dataset.title,
                   frame: frame ? box(frame.getBoundingClientRect()) : null,
                   legend: legend ? box(legend.getBoundingClientRect()) : null, series: series});
    }
    figures.push({id: fig.id, svg: true, box: box(svg.getBoundingClientRect()), panels: panels});
  }
  return {ids: ids, figures: figures};
})()"""


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def rows(path):
    """The data rows of a table (comment lines start with '#')."""
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def pierce_points(fit_json_path):
    """Points per session of a fit, from its input tables: a row with a spot
    diameter and a pierce constant, or a pierce time and a stem diameter."""
    fit = json.load(open(fit_json_path))
    base = os.path.dirname(fit_json_path)
    counts = {}
    for rel in fit["inputs"]:
        path = rel["path"] if isinstance(rel, dict) else rel
        for r in rows(os.path.normpath(os.path.join(base, path))):
            has_cp = number(r.get("pierce_constant_mm2_s")) is not None
            has_tp = number(r.get("pierce_time_s")) is not None and number(r.get("stem_diameter_mm")) is not None
            if number(r.get("spot_diameter_mm")) is not None and (has_cp or has_tp):
                counts[r["session"]] = counts.get(r["session"], 0) + 1
    if sum(counts.values()) != fit["data"]["n_points"]:
        fail("%s: its input tables hold %d points, the fit says it used %d"
             % (fit_json_path, sum(counts.values()), fit["data"]["n_points"]))
    return counts


def cut_points(tuned_json_path):
    """Cut trials (or published means) of the tuning's cut tables: a row with a
    cut time, a stem diameter and a spot diameter."""
    tuned = json.load(open(tuned_json_path))
    base = os.path.dirname(tuned_json_path)
    n = 0
    tables = [i["path"] for i in tuned["inputs"] if i["path"].endswith(".csv")]
    for path in tables:
        for r in rows(os.path.normpath(os.path.join(base, path))):
            if all(number(r.get(k)) is not None for k in ("cut_time_s", "stem_diameter_mm", "spot_diameter_mm")):
                n += 1
    return n, tables


def inside(inner, outer, slack=1.0):
    return (inner["left"] >= outer["left"] - slack and inner["right"] <= outer["right"] + slack and
            inner["top"] >= outer["top"] - slack and inner["bottom"] <= outer["bottom"] + slack)


def overlaps(a, b):
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]


def centre_in(g, b):
    x, y = (g["left"] + g["right"]) / 2, (g["top"] + g["bottom"]) / 2
    return b["left"] < x < b["right"] and b["top"] < y < b["bottom"]


def expected_points(figure_id, panel, series_name, fits_dir):
    """The number of data points a series of points should draw, or None when
    this checker does not know the series."""
    name = figure_id[len("fig-"):]
    if name.startswith("fit_"):
        counts = pierce_points(os.path.join(fits_dir, name[len("fit_"):] + ".json"))
        session = series_name[len("residuals "):] if series_name.startswith("residuals ") else series_name
        if (panel == 0) == series_name.startswith("residuals "):
            return None
        return counts.get(session, 0) if session in counts else None
    if name == "cut_time" and series_name == "cut trials / means":
        return cut_points(os.path.join(fits_dir, "tuned.json"))[0]
    return None


def main():
    args = [a for a in sys.argv[1:] if a != "--tamper"]
    tamper = len(args) != len(sys.argv) - 1
    if len(args) != 2:
        fail("usage: figures_in_browser.py REPORT_DIR FITS_DIR [--tamper]")
    report_dir, fits_dir = os.path.abspath(args[0]), os.path.abspath(args[1])
    profile = tempfile.mkdtemp(prefix="figures_in_browser_")
    chrome = DevTools(profile)
    try:
        chrome.open_page(os.path.join(report_dir, "index.html"), WIDTH, HEIGHT)
        if tamper and not chrome.evaluate(TAMPER):
            fail("--tamper: the page has no series of points, legend or ids to break")
        page = chrome.evaluate(MEASURE)
    finally:
        chrome.close()
        shutil.rmtree(profile, ignore_errors=True)

    problems = []
    for id_, n in sorted(page["ids"].items()):
        if n > 1:
            problems.append("%d elements have id %r" % (n, id_))
    if not page["figures"]:
        problems.append("the report has no figures")
    checked = 0
    for fig in page["figures"]:
        if not fig["svg"]:
            continue  # an image (a contact sheet): nothing to count
        if not fig["panels"]:
            problems.append("%s: no panels (the SVG lost its groups)" % fig["id"])
        for p in fig["panels"]:
            where = "%s panel %d (%s)" % (fig["id"], p["index"], p["title"] or "untitled")
            frame = p["frame"]
            if frame is None or frame["width"] < 50 or frame["height"] < 30:
                problems.append("%s: no plot area drawn (%r)" % (where, frame))
                continue
            if not inside(frame, fig["box"]):
                problems.append("%s: the plot area %r sticks out of the figure %r" % (where, frame, fig["box"]))
            legend = p["legend"]
            if legend is not None and not inside(legend, frame):
                clear = all(not overlaps(legend, q["frame"]) for q in fig["panels"] if q["frame"])
                if not (clear and inside(legend, fig["box"])):
                    problems.append("%s: the legend %r is not inside the plot area %r, nor outside every plot "
                                    "area within the figure" % (where, legend, frame))
            for s in p["series"]:
                label = "%s, series %r" % (where, s["name"])
                drawn = [g for g in s["glyphs"] if g["width"] > 0 and g["height"] > 0 and centre_in(g, frame)]
                if s["style"] in ("points", "line-points"):
                    want = expected_points(fig["id"], p["index"], s["name"], fits_dir)
                    if want is None:
                        problems.append("%s: a series of points with no known data source" % label)
                        continue
                    if len(drawn) != want:
                        problems.append("%s: %d points drawn inside the plot area (%d glyphs in all), "
                                        "the data has %d" % (label, len(drawn), len(s["glyphs"]), want))
                    if p["legend"] is not None:
                        hidden = [g for g in drawn if centre_in(g, p["legend"])]
                        if hidden:
                            problems.append("%s: %d points lie under the legend" % (label, len(hidden)))
                    checked += 1
                if s["style"] in ("line", "line-points"):
                    visible = [b for b in s["lines"] if b["width"] + b["height"] > 0]
                    if not visible:
                        problems.append("%s: a line series draws nothing" % label)
                    elif not any(inside(b, frame) for b in visible):
                        problems.append("%s: the line lies outside the plot area" % label)
    if checked == 0:
        problems.append("no series of points was checked")
    if tamper:
        caught = {"one point missing": any("points drawn inside" in p for p in problems),
                  "legend moved out": any("legend" in p and "not inside" in p for p in problems),
                  "shared id": any("elements have id" in p for p in problems)}
        missed = [k for k, v in caught.items() if not v]
        if missed:
            fail("--tamper: not reported: %s (reported: %r)" % (", ".join(missed), problems))
        print("figures_in_browser: --tamper: every break reported (%d problems)" % len(problems))
        return
    if problems:
        for p in problems:
            print("figures_in_browser: " + p)
        sys.exit(1)
    print("figures_in_browser: %s: %d figures, %d series of points, every point drawn, legends inside"
          % (os.path.basename(report_dir), len(page["figures"]), checked))


if __name__ == "__main__":
    main()
