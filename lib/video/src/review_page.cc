#include "stemcut/video/review_page.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "frame_bgr.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/output_table.h"
#include "stemcut/core/text.h"
#include "stemcut/plot/jpeg.h"

namespace stemcut::video {
namespace {

// The frames the page shows: a window around each event (as detected or set)
// and frames spread over the whole video.
std::set<int64_t> WantedFrames(const VideoTiming& t, const ReviewPageOptions& o) {
  std::set<int64_t> wanted;
  if (t.frames <= 0) return wanted;
  const int64_t first = FirstFrame(t);  // a trial's frames are its recording's
  const auto add_window = [&](int64_t centre) {
    for (int64_t d = -o.event_window_frames; d <= o.event_window_frames; ++d) {
      if (centre + d >= first && centre + d < first + t.frames) wanted.insert(centre + d);
    }
  };
  for (EventKind k : kEventKinds) {
    if (const auto& e = t.at(k).event) add_window(e->frame);
  }
  const int64_t n = std::min<int64_t>(o.overview_frames, t.frames);
  for (int64_t i = 0; i < n; ++i) {
    wanted.insert(first + (n == 1 ? 0
                                  : static_cast<int64_t>(std::llround(
                                        double(i) * double(t.frames - 1) / double(n - 1)))));
  }
  return wanted;
}

nlohmann::ordered_json VideoJson(const ReviewVideo& v, const ReviewPageOptions& o) {
  const VideoTiming& t = *v.timing;
  nlohmann::ordered_json j;
  j["path"] = TimingName(t);
  j["width"] = t.info.width;
  j["height"] = t.info.height;
  j["frames_total"] = t.frames;
  j["frame_interval_s"] = t.median_frame_interval_s;
  nlohmann::ordered_json events = nlohmann::ordered_json::object();
  for (EventKind k : kEventKinds) {
    const EventResult& r = t.at(k);
    nlohmann::ordered_json e;
    if (r.event) {
      e["frame"] = r.event->frame;
      e["time_s"] = r.event->time_s;
      e["score"] = r.event->score;
    } else {
      e["frame"] = nullptr;
      e["time_s"] = nullptr;
      e["reason"] = r.reason;
    }
    if (r.correction) {
      e["correction"] = {
          {"detected_time_s", r.correction->detected_time_s
                                  ? nlohmann::ordered_json(*r.correction->detected_time_s)
                                  : nlohmann::ordered_json(nullptr)},
          {"who", r.correction->who},
          {"why", r.correction->why}};
    }
    events[ToString(k)] = e;
  }
  j["events"] = events;
  j["flags"] = v.flags;
  j["warnings"] = t.warnings;

  // The frames, decoded once, scaled and encoded.
  const std::set<int64_t> wanted = WantedFrames(t, o);
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  if (!wanted.empty()) {
    const int width = std::min(o.frame_width_px, std::max(1, t.info.width));
    const int height = std::max(1, static_cast<int>(std::lround(width * double(t.info.height) /
                                                                std::max(1, t.info.width))));
    const bool have_times = t.frame_times_s.size() == static_cast<size_t>(t.frames);
    internal::ForEachFrameThrough(t, v.video_file, *wanted.rbegin(), [&](const FrameView& f) {
      if (!wanted.count(f.index)) return;
      cv::Mat bgr = internal::ToBgr(f), small;
      if (width == f.width)
        small = bgr;
      else
        cv::resize(bgr, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
      const double time_s = have_times
                                ? t.frame_times_s[static_cast<size_t>(f.index - FirstFrame(t))]
                                : f.pts_s * t.time_scale;
      frames.push_back({{"index", f.index},
                        {"time_s", time_s},
                        {"src", "data:image/jpeg;base64," +
                                    Base64(plot::EncodeJpegBgr(small.data, small.cols, small.rows,
                                                               small.step, o.jpeg_quality))}});
    });
  }
  j["frames"] = frames;
  return j;
}

// The page's script and style. Plain JavaScript, no library: the page must
// work from a file:// URL on a machine without network.
constexpr const char* kStyle = R"CSS(
body{font-family:DejaVu Sans,Arial,sans-serif;margin:1em;color:#222}
h1{font-size:1.3em;margin:0 0 .3em}h2{font-size:1.1em;margin:.6em 0 .3em}
p.help{font-size:.85em;color:#444;margin:.2em 0 .8em}
table{border-collapse:collapse;font-size:.85em;margin:.4em 0}
th,td{border:1px solid #bbb;padding:.15em .45em;white-space:nowrap}th{background:#eee}
td.num{text-align:right}tr.current{background:#fff3c4}tr.pick{cursor:pointer}
td.edit{color:#a33;font-weight:bold}td.flag{color:#a33;white-space:normal;max-width:28em}
#main{display:flex;gap:1.2em;align-items:flex-start;flex-wrap:wrap}
#viewer img{display:block;border:1px solid #888;image-rendering:auto;max-width:100%}
#frameLabel{font-family:DejaVu Sans Mono,monospace;font-size:.9em;margin:.3em 0}
#scrub{width:100%}
button{font-size:.85em;margin:0 .15em}
input.why{width:22em}
#status{color:#a33;font-weight:bold;min-height:1.2em}
textarea{width:100%;height:7em;font-family:DejaVu Sans Mono,monospace;font-size:.8em}
.reason{color:#666;font-size:.85em;white-space:normal}
)CSS";

constexpr const char* kScript = R"JS(
"use strict";
const DATA = JSON.parse(document.getElementById("review-data").textContent);
const EVENTS = ["laser_on", "pierce", "detach", "laser_off"];
let cur = 0, pos = 0;
// Edits by video: event -> {time_s: number|null, frame: int|null, why: string}.
const edits = DATA.videos.map(() => ({}));
const history = DATA.videos.map(() => []);
const $ = (id) => document.getElementById(id);
const fmtTime = (t) => (t === null || t === undefined) ? "none" : t.toFixed(4);

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

// What an event is now: an edit on this page, else the timing (which already
// carries corrections read from a file).
function current(v, name) {
  const edit = edits[v][name];
  if (edit) return {time_s: edit.time_s, frame: edit.frame, by_hand: true};
  const e = DATA.videos[v].events[name];
  return {time_s: e.time_s, frame: e.frame, by_hand: !!e.correction};
}

function renderList() {
  const body = $("videoRows");
  body.replaceChildren();
  DATA.videos.forEach((v, i) => {
    const cells = [el("td", {}, v.path)];
    for (const name of EVENTS) {
      const c = current(i, name);
      cells.push(el("td", {class: c.by_hand ? "num edit" : "num"}, fmtTime(c.time_s) + (c.by_hand ? " ✎" : "")));
    }
    cells.push(el("td", {class: "flag"}, v.flags.length ? v.flags.join("; ") : ""));
    body.append(el("tr", {class: i === cur ? "pick current" : "pick", "data-video": i,
                          onclick: () => selectVideo(i)}, ...cells));
  });
}

function selectVideo(i) {
  cur = Math.max(0, Math.min(DATA.videos.length - 1, i));
  const v = DATA.videos[cur];
  // Start at the first event's frame, else the first frame.
  pos = 0;
  const first = EVENTS.map((n) => current(cur, n).frame).find((f) => f !== null && f !== undefined);
  if (first !== undefined) pos = nearest(v, first);
  $("scrub").max = Math.max(0, v.frames.length - 1);
  renderList();
  renderVideo();
}

function nearest(v, frame) {
  let best = 0;
  v.frames.forEach((f, k) => { if (Math.abs(f.index - frame) < Math.abs(v.frames[best].index - frame)) best = k; });
  return best;
}

function renderVideo() {
  const v = DATA.videos[cur];
  $("videoName").textContent = v.path;
  $("warnings").textContent = v.warnings.concat(v.flags).join("; ");
  const body = $("eventRows");
  body.replaceChildren();
  for (const name of EVENTS) {
    const e = v.events[name];
    const edit = edits[cur][name];
    const detected = e.correction ? e.correction.detected_time_s : e.time_s;
    const cells = [el("td", {}, name),
                   el("td", {class: "num"}, fmtTime(detected)),
                   el("td", {class: "num"}, e.score === undefined || e.correction ? "" : e.score.toFixed(1))];
    let set = "", why = "";
    if (edit) { set = fmtTime(edit.time_s); why = edit.why; }
    else if (e.correction) { set = fmtTime(e.time_s) + " (" + e.correction.who + ")"; why = e.correction.why; }
    cells.push(el("td", {class: edit || e.correction ? "num edit" : "num"}, set));
    const whyInput = el("input", {class: "why", "data-event": name, placeholder: "why (required)"});
    whyInput.value = why;
    whyInput.disabled = !edit;
    whyInput.addEventListener("input", () => { if (edits[cur][name]) edits[cur][name].why = whyInput.value; });
    cells.push(el("td", {}, whyInput));
    cells.push(el("td", {},
        el("button", {"data-set": name, onclick: () => setEvent(name, false)}, "set at this frame"),
        el("button", {"data-none": name, onclick: () => setEvent(name, true)}, "did not happen"),
        el("button", {onclick: () => goTo(current(cur, name).frame)}, "go")));
    cells.push(el("td", {class: "reason"}, e.reason || ""));
    body.append(el("tr", {}, ...cells));
  }
  renderFrame();
}

function renderFrame() {
  const v = DATA.videos[cur];
  if (!v.frames.length) { $("frameLabel").textContent = "no frames"; return; }
  const f = v.frames[pos];
  $("frame").src = f.src;
  $("scrub").value = pos;
  const here = EVENTS.filter((n) => current(cur, n).frame === f.index);
  const gap = pos + 1 < v.frames.length && v.frames[pos + 1].index > f.index + 1 ? "  (frames skipped after this)" : "";
  $("frameLabel").textContent = "frame #" + f.index + "  t = " + f.time_s.toFixed(6) + " s" +
      (here.length ? "  [" + here.join(", ") + "]" : "") + gap;
  $("frameLabel").dataset.frame = f.index;
  $("frameLabel").dataset.time = String(f.time_s);
}

function step(n) {
  const v = DATA.videos[cur];
  pos = Math.max(0, Math.min(v.frames.length - 1, pos + n));
  renderFrame();
}

function goTo(frame) {
  if (frame === null || frame === undefined) return;
  pos = nearest(DATA.videos[cur], frame);
  renderFrame();
}

function setEvent(name, none) {
  const v = DATA.videos[cur];
  if (!none && !v.frames.length) return;
  const f = v.frames[pos];
  history[cur].push([name, edits[cur][name]]);
  edits[cur][name] = none ? {time_s: null, frame: null, why: "no frame shows the " + name}
                          : {time_s: f.time_s, frame: f.index, why: "frame #" + f.index + " shows the " + name};
  $("status").textContent = "";
  renderList();
  renderVideo();
}

function undo() {
  const h = history[cur].pop();
  if (!h) return;
  if (h[1]) edits[cur][h[0]] = h[1]; else delete edits[cur][h[0]];
  renderList();
  renderVideo();
}

function csvField(s) {
  s = String(s);
  return /[",\r\n]|^\s|\s$/.test(s) ? '"' + s.replace(/"/g, '""') + '"' : s;
}

// The corrections CSV: every correction the timing already had, with this
// page's edits in their place.
function correctionsCsv() {
  const who = $("who").value.trim();
  const lines = ["video,event,time_s,who,why"];
  let missing = [];
  DATA.videos.forEach((v, i) => {
    for (const name of EVENTS) {
      const edit = edits[i][name], e = v.events[name];
      if (edit) {
        if (!who) missing.push("who");
        if (!edit.why.trim()) missing.push("why of " + v.path + " " + name);
        lines.push([v.path, name, edit.time_s === null ? "none" : String(edit.time_s), who, edit.why.trim()]
                       .map(csvField).join(","));
      } else if (e.correction) {
        lines.push([v.path, name, e.time_s === null ? "none" : String(e.time_s), e.correction.who, e.correction.why]
                       .map(csvField).join(","));
      }
    }
  });
  return {text: lines.join("\n") + "\n", rows: lines.length - 1, missing: [...new Set(missing)]};
}

function exportCsv() {
  const csv = correctionsCsv();
  if (csv.missing.length) { $("status").textContent = "Fill in first: " + csv.missing.join(", ") + "."; return; }
  if (!csv.rows) { $("status").textContent = "No corrections to export yet."; return; }
  $("csv").value = csv.text;
  const a = el("a", {href: URL.createObjectURL(new Blob([csv.text], {type: "text/csv"})), download: "corrections.csv"});
  document.body.append(a);
  a.click();
  a.remove();
  $("status").textContent = "Exported " + csv.rows + (csv.rows === 1 ? " correction" : " corrections") +
      " as corrections.csv.";
}

document.addEventListener("keydown", (ev) => {
  const t = ev.target;
  if (t && (t.tagName === "INPUT" && t.type !== "range" || t.tagName === "TEXTAREA")) {
    if (ev.key === "Escape") t.blur();
    return;
  }
  const digit = /^Digit([1-4])$/.exec(ev.code);
  if (digit) { setEvent(EVENTS[Number(digit[1]) - 1], ev.shiftKey); ev.preventDefault(); return; }
  const keys = {ArrowLeft: () => step(ev.shiftKey ? -10 : -1), ArrowRight: () => step(ev.shiftKey ? 10 : 1),
                Home: () => step(-1e9), End: () => step(1e9),
                PageUp: () => selectVideo(cur - 1), PageDown: () => selectVideo(cur + 1), u: undo, U: undo};
  if (keys[ev.key]) { keys[ev.key](); ev.preventDefault(); }
});
$("scrub").addEventListener("input", () => { pos = Number($("scrub").value); renderFrame(); });
$("export").addEventListener("click", exportCsv);
if (DATA.videos.length) selectVideo(0);
)JS";

}  // namespace

bool ReviewPageOptions::Validate(std::string* error) const {
  if (frame_width_px < 64 || frame_width_px > 1920)
    *error = "frame_width_px must be in [64, 1920] pixels";
  else if (jpeg_quality < 10 || jpeg_quality > 100)
    *error = "jpeg_quality must be in [10, 100]";
  else if (event_window_frames < 0 || event_window_frames > 100)
    *error = "event_window_frames must be in [0, 100]";
  else if (overview_frames < 2 || overview_frames > 2000)
    *error = "overview_frames must be in [2, 2000]";
  else
    return true;
  return false;
}

std::string ReviewPageHtml(const std::vector<ReviewVideo>& videos, const std::string& title,
                           const ReviewPageOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw std::invalid_argument("ReviewPageOptions: " + error);
  nlohmann::ordered_json data;
  data["videos"] = nlohmann::ordered_json::array();
  for (const ReviewVideo& v : videos) data["videos"].push_back(VideoJson(v, options));
  // Inside <script>, "</" could end the element: JSON may write it "<\/".
  std::string json = DumpJson(data, -1);
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3))
    json.insert(at + 1, "\\");
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta "
      "charset=\"utf-8\">\n<title>{0}</title>\n<style>{1}</style>\n"
      "</head>\n<body>\n<h1>{0}</h1>\n"
      "<p class=\"help\">Click a video to review it. Keys: ←/→ one frame (Shift: ten), Home/End, "
      "PageUp/PageDown the previous or next video; 1–4 set laser_on, pierce, detach or laser_off "
      "at the frame on screen, Shift+1–4 mark it as not having happened, U undoes. Write your "
      "initials and why, then export the corrections CSV for <code>stemcut time "
      "--corrections</code> or a study's <code>videos: corrections:</code>.</p>\n"
      "<label>who (your initials): <input id=\"who\" size=\"8\"></label>\n"
      "<button id=\"export\">Export corrections CSV</button>\n<div id=\"status\"></div>\n"
      "<table id=\"videos\"><thead><tr><th>video</th><th>laser_on (s)</th><th>pierce "
      "(s)</th><th>detach (s)</th><th>laser_off (s)</th><th>flags</th></tr></thead><tbody "
      "id=\"videoRows\"></tbody></table>\n"
      "<div id=\"main\">\n<div id=\"viewer\"><h2 id=\"videoName\"></h2><img id=\"frame\" "
      "alt=\"frame\"><div id=\"frameLabel\"></div><input id=\"scrub\" type=\"range\" min=\"0\" "
      "max=\"0\" value=\"0\"></div>\n"
      "<div><table><thead><tr><th>event</th><th>detected (s)</th><th>score</th><th>set by hand "
      "(s)</th><th>why</th><th></th><th>reason</th></tr></thead><tbody "
      "id=\"eventRows\"></tbody></table><div class=\"reason\" "
      "id=\"warnings\"></div></div>\n</div>\n"
      "<h2>Corrections CSV</h2><textarea id=\"csv\" readonly></textarea>\n"
      "<script type=\"application/json\" "
      "id=\"review-data\">{2}</script>\n<script>{3}</script>\n</body>\n</html>\n",
      HtmlEscape(title), kStyle, json, kScript);
}

}  // namespace stemcut::video
