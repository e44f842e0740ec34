#!/usr/bin/env python3
"""Score `stemcut time` output against gen_scenes.py truth files.

    score.py --truth DIR TOOL_JSON [TOOL_JSON ...] [--json FILE] [--label TEXT]
             [--min-within1 FRACTION] [--max-beyond2 N] [--max-false N]

Every DIR/*.truth.json is one video; each tool document (the JSON written by
`stemcut time -o`, an object with a "videos" list, or a bare list of video
objects) is searched for the video by the base name of its "path".  Several
documents may be given (e.g. one per video when regions are given per video);
a video found in none of them, or with an "error", has all its events missed.

What is compared (see README.md):
  laser_on, pierce, laser_off: the tool's time_s against the timestamp of the
      first stored frame at or after the true event time (the first frame that
      shows the event; frames integrate over (ts - E, ts]).
  detach: the tool's refined_time_s (time_s when that is null) against the true
      release time itself (continuous).
  unit: the median stored frame interval; max(that, 10 ms) for detach.
  within 1 / within 2 are cumulative (|error| <= 1 unit, <= 2 units); beyond 2
  is |error| > 2 units; missed: a true event the tool reports as null; false:
  the tool reports an event the truth says did not happen.

Stdlib only.  Exit 0, or 1 when a threshold given is not met, 2 on bad input.
"""
import argparse
import glob
import json
import math
import os
import statistics
import sys

EVENTS = ["laser_on", "pierce", "detach", "laser_off"]


def load_tool_docs(paths):
    vids = {}
    for p in paths:
        with open(p) as f:
            doc = json.load(f)
        if isinstance(doc, dict):
            items = doc.get("videos", [])
        elif isinstance(doc, list):
            items = doc
        else:
            raise ValueError(f"{p}: neither an object with 'videos' nor a list")
        for v in items:
            key = os.path.basename(str(v.get("path", "")))
            if key in vids:
                print(f"warning: {key} appears more than once; the last one is used", file=sys.stderr)
            vids[key] = v
    return vids


def ms_quantized(times):
    return all(abs(t * 1000.0 - round(t * 1000.0)) < 2e-6 for t in times)


def nearest_index(times, t):
    lo, hi = 0, len(times) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if times[mid] < t:
            lo = mid + 1
        else:
            hi = mid
    if lo > 0 and abs(times[lo - 1] - t) <= abs(times[lo] - t):
        return lo - 1
    return lo


def score(truth_dir, tool_paths):
    tool = load_tool_docs(tool_paths)
    truth_files = sorted(glob.glob(os.path.join(truth_dir, "*.truth.json")))
    if not truth_files:
        raise ValueError(f"no *.truth.json in {truth_dir}")
    counts = {e: {"true": 0, "within1": 0, "within2": 0, "beyond2": 0, "missed": 0,
                  "false": 0, "correct_null": 0, "errors_units": []} for e in EVENTS}
    for e in EVENTS:
        if e != "detach":
            # the same events measured by time in median intervals (differs
            # from the frame count only in half-rate stretches and drops)
            counts[e]["within1_median_interval"] = 0
    details = []
    failed = []
    notes = []
    for tf in truth_files:
        with open(tf) as f:
            tr = json.load(f)
        name = tr["video"]
        times = tr["frame_times_s"]
        u = float(tr["frame_interval_s"])
        tol = 1e-6 + (0.001 if ms_quantized(times) else 0.0)  # one tick of a 1 ms time base
        tv = tool.get(name)
        err_msg = None
        if tv is None:
            err_msg = "not in the tool output"
        elif tv.get("error"):
            err_msg = str(tv["error"])
        if err_msg:
            failed.append({"video": name, "error": err_msg})
        # docs/timing.md: times are counted from the stream's first timestamp,
        # and start_time_s is that stamp; back to the container's clock.
        clock = 0.0
        if tv is not None and not err_msg:
            clock = float(tv.get("start_time_s") or 0.0)
            if abs(clock - float(times[0])) > u:
                notes.append({"video": name, "note": f"start_time_s {clock:.6f} s, but the first frame is "
                                                     f"stored at {float(times[0]):.6f} s"})
        tev = (tv or {}).get("events") or {}
        for e in EVENTS:
            t_true = tr["events"].get(e)
            got = None if err_msg else tev.get(e)
            c = counts[e]
            rec = {"video": name, "event": e, "truth_s": t_true}
            if got is not None:
                if e == "detach" and got.get("refined_time_s") is not None:
                    t_tool = float(got["refined_time_s"]) + clock
                else:
                    t_tool = float(got["time_s"]) + clock
                rec["tool_s"] = t_tool
            else:
                t_tool = None
            if t_true is None:
                if t_tool is None:
                    c["correct_null"] += 1
                    continue
                c["false"] += 1
                rec["class"] = "false"
                details.append(rec)
                continue
            c["true"] += 1
            if e == "detach":
                unit = max(u, 0.010)
                ref = float(t_true)
            else:
                unit = u
                xf = tr["expected_frame"].get(e)
                ref = float(xf["time_s"]) if xf else float(t_true)
                rec["expected_frame_s"] = ref
            rec["unit_s"] = unit
            if t_tool is None:
                c["missed"] += 1
                rec["class"] = "missed"
                if err_msg:
                    rec["why"] = err_msg
                elif tv is not None:
                    rec["why"] = (tv.get("reasons") or {}).get(e)
                details.append(rec)
                continue
            err = t_tool - ref
            eu = err / unit
            c["errors_units"].append(eu)
            rec["error_s"] = err
            rec["error_units"] = eu
            if e != "detach":
                rec["frame_offset"] = nearest_index(times, t_tool) - nearest_index(times, ref)
            else:
                # frames integrate over (ts - E, ts]: a fit taking them as instants at ts is late by E/2
                half_e = 0.5 * float((tr.get("exposure") or {}).get("E_s", 0.0))
                rec["error_minus_half_exposure_units"] = (err - half_e) / unit
                c.setdefault("errors_minus_half_exposure", []).append((err - half_e) / unit)
            if e != "detach":
                # frame events: one unit is one stored frame
                off = abs(rec["frame_offset"])
                far = 0 if off <= 1 else (1 if off <= 2 else 2)
                if abs(err) <= unit + tol:
                    c["within1_median_interval"] += 1
            else:
                far = 0 if abs(err) <= unit + tol else (1 if abs(err) <= 2 * unit + tol else 2)
            if far == 0:
                c["within1"] += 1
                c["within2"] += 1
                rec["class"] = "within1"
            elif far == 1:
                c["within2"] += 1
                rec["class"] = "within2"
            else:
                c["beyond2"] += 1
                rec["class"] = "beyond2"
            details.append(rec)
        # diagnostic: a tool clock that starts at the first frame instead of its stored pts
        t0 = float(times[0])
        offs = [d["error_s"] for d in details if d["video"] == name and "error_s" in d and d["event"] != "detach"]
        if abs(t0) > 2 * u and offs and all(abs(o + t0) <= 2 * u for o in offs):
            notes.append({"video": name, "note": f"the tool's times are about the stored times minus the first frame's pts ({t0:.3f} s): it counts from the first frame, not in the container's clock"})
    for e in EVENTS:
        c = counts[e]
        eus = c.pop("errors_units")
        c["median_error_units"] = statistics.median(eus) if eus else None
        c["max_abs_error_units"] = max(abs(x) for x in eus) if eus else None
        c["within1_fraction"] = c["within1"] / c["true"] if c["true"] else None
        if e == "detach":
            eh = [x for x in c.pop("errors_minus_half_exposure", []) if abs(x) < 5]
            c["median_error_minus_half_exposure_units"] = statistics.median(eh) if eh else None
    return {"videos": len(truth_files), "failed_videos": failed, "notes": notes, "events": counts, "details": details}


def fmt_table(res, label):
    lines = []
    head = f"{'event':<10} {'true':>5} {'<=1u':>5} {'<=2u':>5} {'>2u':>5} {'missed':>6} {'false':>5} {'null ok':>7} {'med err(u)':>10} {'max|err|(u)':>11}"
    lines.append(f"== {label}: {res['videos']} videos, {len(res['failed_videos'])} not timed ==")
    lines.append(head)
    tot = {k: 0 for k in ("true", "within1", "within2", "beyond2", "missed", "false", "correct_null")}
    for e in EVENTS:
        c = res["events"][e]
        for k in tot:
            tot[k] += c[k]
        med = "-" if c["median_error_units"] is None else f"{c['median_error_units']:+.2f}"
        mx = "-" if c["max_abs_error_units"] is None else f"{c['max_abs_error_units']:.2f}"
        lines.append(f"{e:<10} {c['true']:>5} {c['within1']:>5} {c['within2']:>5} {c['beyond2']:>5} {c['missed']:>6} {c['false']:>5} {c['correct_null']:>7} {med:>10} {mx:>11}")
    lines.append(f"{'all':<10} {tot['true']:>5} {tot['within1']:>5} {tot['within2']:>5} {tot['beyond2']:>5} {tot['missed']:>6} {tot['false']:>5} {tot['correct_null']:>7}")
    by_time = [f"{e} {res['events'][e]['within1_median_interval']}/{res['events'][e]['true']}"
               for e in EVENTS if e != "detach" and res["events"][e]["true"]]
    if by_time:
        lines.append("(<=1u is one stored frame for laser_on, pierce, laser_off; by time, within one median "
                     "interval: " + ", ".join(by_time) + ")")
    mh = res["events"]["detach"].get("median_error_minus_half_exposure_units")
    if mh is not None:
        lines.append(f"(detach, errors under 5 u: median of error - E/2 = {mh:+.2f} u, E = exposure time)")
    bad = [d for d in res["details"] if d["class"] in ("beyond2", "missed", "false")]
    if bad:
        lines.append("problems:")
        for d in bad:
            if d["class"] == "missed":
                lines.append(f"  {d['video']:<16} {d['event']:<9} missed (truth {d['truth_s']:.4f} s){': ' + str(d.get('why')) if d.get('why') else ''}")
            elif d["class"] == "false":
                lines.append(f"  {d['video']:<16} {d['event']:<9} false: tool {d['tool_s']:.4f} s, truth null")
            else:
                lines.append(f"  {d['video']:<16} {d['event']:<9} off by {d['error_units']:+.2f} u ({d['error_s'] * 1000:+.1f} ms): tool {d['tool_s']:.4f}, reference {d.get('expected_frame_s', d['truth_s']):.4f}")
    for fv in res["failed_videos"]:
        lines.append(f"  not timed: {fv['video']}: {fv['error']}")
    for n in res["notes"]:
        lines.append(f"  note: {n['video']}: {n['note']}")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description="Score stemcut time output against independent truth files.")
    ap.add_argument("tool_json", nargs="+", help="stemcut time output document(s)")
    ap.add_argument("--truth", required=True, help="directory of *.truth.json")
    ap.add_argument("--json", help="write the summary here")
    ap.add_argument("--label", default="score")
    ap.add_argument("--min-within1", type=float, default=None,
                    help="every event type with true events must have at least this fraction within 1 unit")
    ap.add_argument("--max-beyond2", type=int, default=None,
                    help="at most this many events beyond 2 units or missed, over all event types")
    ap.add_argument("--max-false", type=int, default=None, help="at most this many false events in all")
    a = ap.parse_args()
    try:
        res = score(a.truth, a.tool_json)
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as ex:
        print(f"score.py: {ex}", file=sys.stderr)
        return 2
    print(fmt_table(res, a.label))
    fails = []
    ev = res["events"]
    if a.min_within1 is not None:
        for e in EVENTS:
            fr = ev[e]["within1_fraction"]
            if fr is not None and fr < a.min_within1:
                fails.append(f"{e}: within 1 unit {fr:.3f} < {a.min_within1}")
    nb = sum(ev[e]["beyond2"] + ev[e]["missed"] for e in EVENTS)
    nf = sum(ev[e]["false"] for e in EVENTS)
    if a.max_beyond2 is not None and nb > a.max_beyond2:
        fails.append(f"beyond 2 units or missed: {nb} > {a.max_beyond2}")
    if a.max_false is not None and nf > a.max_false:
        fails.append(f"false events: {nf} > {a.max_false}")
    res["label"] = a.label
    res["checks"] = {"min_within1": a.min_within1, "max_beyond2": a.max_beyond2, "max_false": a.max_false,
                     "beyond2_or_missed": nb, "false": nf, "failed": fails}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    for m in fails:
        print(f"FAIL {a.label}: {m}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
