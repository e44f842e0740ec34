#!/usr/bin/env python3
"""A recording of several laser cycles is split into one timed trial per cycle.

Renders five trial videos with `stemcut synth video` (pierce, cut and
no-pierce trials, different fruit, event times and seeds; the same size, rate
and codec), joins them into one recording with ffmpeg's concat demuxer
(stream copy: the recording's timestamps run on across the joins), and times
it with `stemcut time --split-trials`. Each trial's events must lie within one
frame interval of the truth shifted by the clip's start in the recording (the
detach's release time within max(frame, 10 ms)), with the recording's frame
numbers, and nothing found where the truth has no event. Then the same
recording through the cache, and through --shard/time-merge, gives the same
document. The review page lists each trial as recording.mp4#k with the
recording's frames of that trial (the picture of each laser_on frame is that
frame as ffmpeg decodes it, not its neighbour); a corrections CSV naming trials by those
names corrects those trials alone, and a correction naming no trial, a trial
the recording lacks or a time outside its trial is an exit 2.

usage: split_trials.py STEMCUT WORK_DIR
"""
import base64
import json
import os
import shutil
import subprocess
import sys

import numpy

CLIPS = [  # (extra synth options, seed)
    (["--laser-on", "1.1", "--pierce-time", "0.42"], 11),
    (["--laser-on", "1.35", "--pierce-time", "0.55", "--cut-time", "0.93"], 12),
    (["--laser-on", "1.2", "--no-pierce"], 13),
    (["--laser-on", "1.05", "--pierce-time", "0.61", "--cut-time", "1.27"], 14),
    (["--laser-on", "1.6", "--pierce-time", "0.37"], 15),
]
DURATION_S = 5.0
FPS = 30.0


def gray(path, frame=0, shape=None):
    """Frame `frame` of an image or a video as ffmpeg decodes it, in gray levels (float), scaled to `shape`."""
    if shape is None:
        probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                                "stream=width,height", "-of", "csv=p=0", path], capture_output=True, text=True)
        width, height = (int(v) for v in probe.stdout.split(",")[:2])
    else:
        height, width = shape
    r = subprocess.run(["ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-i", path, "-vf",
                        "select=eq(n\\,%d),scale=%d:%d" % (frame, width, height), "-frames:v", "1", "-f", "rawvideo",
                        "-pix_fmt", "gray", "pipe:"], capture_output=True)
    if r.returncode != 0 or len(r.stdout) != width * height:
        fail("ffmpeg could not decode frame %d of %s: %s" % (frame, path, r.stderr.decode()))
    return numpy.frombuffer(r.stdout, dtype=numpy.uint8).reshape(height, width).astype(float)


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def main():
    stemcut, work = (os.path.abspath(a) for a in sys.argv[1:3])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run = lambda *args: subprocess.run([stemcut, *args], cwd=work, capture_output=True, text=True)
    truths = []
    for k, (extra, seed) in enumerate(CLIPS):
        name = "clip%d.mp4" % k
        r = run("synth", "video", name, "--duration", str(DURATION_S), "--fps", str(FPS), "--seed", str(seed), *extra)
        if r.returncode != 0:
            fail("synth: " + r.stderr)
        truths.append(json.load(open(os.path.join(work, name[:-4] + ".truth.json"))))
    with open(os.path.join(work, "list.txt"), "w") as f:
        for k in range(len(CLIPS)):
            f.write("file 'clip%d.mp4'\n" % k)
    r = subprocess.run(["ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-f", "concat", "-safe", "0", "-i", "list.txt",
                        "-c", "copy", "recording.mp4"], cwd=work, capture_output=True, text=True)
    if r.returncode != 0:
        fail("ffmpeg concat: " + r.stderr)

    r = run("time", "recording.mp4", "--split-trials", "--cache", "cache", "-o", "split.json")
    if r.returncode != 0:
        fail("stemcut time --split-trials: " + r.stderr)
    trials = json.load(open(os.path.join(work, "split.json")))["videos"]
    if len(trials) != len(CLIPS):
        fail("%d trials found, expected %d" % (len(trials), len(CLIPS)))
    interval = 1.0 / FPS
    for k, (trial, truth) in enumerate(zip(trials, truths)):
        offset = k * DURATION_S
        if trial["trial"]["index"] != k + 1:
            fail("trial %d numbered %r" % (k + 1, trial["trial"]))
        for event in ("laser_on", "pierce", "detach", "laser_off"):
            true_s = truth[event + "_s"]
            found = trial["events"][event]
            if true_s is None:
                if found is not None:
                    fail("trial %d: %s found at %.4f s, the truth has none" % (k + 1, event, found["time_s"]))
                continue
            if found is None:
                fail("trial %d: %s missed (%s)" % (k + 1, event, trial["reasons"].get(event)))
            t = found["refined_time_s"] if event == "detach" and found["refined_time_s"] is not None else found["time_s"]
            unit = max(interval, 0.010) if event == "detach" else interval
            if abs(t - (true_s + offset)) > unit:
                fail("trial %d: %s at %.4f s, truth %.4f s" % (k + 1, event, t, true_s + offset))
            if abs(found["frame"] - found["time_s"] / interval) > 0.5:
                fail("trial %d: %s frame %d is not the recording's frame at %.4f s" %
                     (k + 1, event, found["frame"], found["time_s"]))
        print("trial %d: laser_on %.4f s (truth %.4f), pierce_time_s %s, cut_time_s %s" %
              (k + 1, trial["events"]["laser_on"]["time_s"], truth["laser_on_s"] + offset, trial["pierce_time_s"],
               trial["cut_time_s"]))

    # From the cache: the same document.
    r = run("time", "recording.mp4", "--split-trials", "--cache", "cache", "-o", "cached.json")
    if r.returncode != 0 or "(5 from cache)" not in r.stderr:
        fail("second run: %s" % r.stderr)
    if open(os.path.join(work, "cached.json")).read() != open(os.path.join(work, "split.json")).read():
        fail("the cached document differs")

    # Shards and their merge: the document of one run.
    both = ["recording.mp4", "clip1.mp4"]
    r = run("time", *both, "--split-trials", "--no-cache", "-o", "all.json")
    if r.returncode != 0:
        fail("two inputs: " + r.stderr)
    for k in (1, 2):
        r = run("time", *both, "--split-trials", "--no-cache", "--shard", "%d/2" % k, "-o", "shard%d.json" % k)
        if r.returncode != 0:
            fail("shard %d: %s" % (k, r.stderr))
    r = run("time-merge", "shard2.json", "shard1.json", "-o", "merged.json")
    if r.returncode != 0:
        fail("time-merge: " + r.stderr)
    merged, whole = (json.load(open(os.path.join(work, n))) for n in ("merged.json", "all.json"))
    if merged["videos"] != whole["videos"] or len(whole["videos"]) != len(CLIPS) + 1:
        fail("the merged shards differ from one run (%d and %d results)" %
             (len(merged["videos"]), len(whole["videos"])))

    # The review page: one entry per trial, named recording.mp4#k, showing
    # the recording's frames of that trial with their times.
    r = run("time", "recording.mp4", "--split-trials", "--no-cache", "--review", "review", "-o", "reviewed.json")
    if r.returncode != 0:
        fail("--review with --split-trials: " + r.stderr)
    html = open(os.path.join(work, "review", "index.html")).read()
    start = html.index('id="review-data"')
    start = html.index(">", start) + 1
    page = json.loads(html[start:html.index("</script>", start)])
    if [v["path"] for v in page["videos"]] != ["recording.mp4#%d" % (k + 1) for k in range(len(CLIPS))]:
        fail("review page entries %r" % [v["path"] for v in page["videos"]])
    for k, (entry, trial) in enumerate(zip(page["videos"], trials)):
        span = trial["trial"]
        indices = [f["index"] for f in entry["frames"]]
        if not indices or min(indices) < span["first_frame"] or max(indices) >= span["first_frame"] + span["frames"]:
            fail("trial %d: review frames %s outside the trial's %r" % (k + 1, indices[:3], span))
        on = trial["events"]["laser_on"]
        shown = [f for f in entry["frames"] if f["index"] == on["frame"]]
        if len(shown) != 1 or abs(shown[0]["time_s"] - on["time_s"]) > 1e-9:
            fail("trial %d: the laser_on frame %d is not on the page with its time" % (k + 1, on["frame"]))
        # The picture shown as the laser_on frame is that frame of the
        # recording, as ffmpeg decodes it, and not the one before (a trial is
        # reached by a seek, its frames numbered from its first).
        jpeg = os.path.join(work, "laser_on%d.jpg" % (k + 1))
        open(jpeg, "wb").write(base64.b64decode(shown[0]["src"].split(",", 1)[1]))
        picture = gray(jpeg)
        here, before = (gray(os.path.join(work, "recording.mp4"), n, picture.shape) for n in (on["frame"], on["frame"] - 1))
        if not ((picture - here) ** 2).sum() < ((picture - before) ** 2).sum():
            fail("trial %d: the page's laser_on picture is not frame %d of the recording" % (k + 1, on["frame"]))
        for ext in (".signals.svg", ".signals.png", ".sheet.png"):
            if not os.path.exists(os.path.join(work, "review", "recording.trial%d%s" % (k + 1, ext))):
                fail("no review file recording.trial%d%s" % (k + 1, ext))

    # Corrections by the page's names: trial 3 (never pierced) gets a pierce by
    # hand, trial 2's detach is removed; the other trials are as timed.
    pierce3 = trials[2]["events"]["laser_on"]["time_s"] + 0.5
    rows = ["video,event,time_s,who,why", "%s,pierce,%.4f,qa,light at frame" % (page["videos"][2]["path"], pierce3),
            "%s,detach,none,qa,fruit held by a leaf" % page["videos"][1]["path"]]
    open(os.path.join(work, "c.csv"), "w").write("\n".join(rows) + "\n")
    r = run("time", "recording.mp4", "--split-trials", "--corrections", "c.csv", "--no-cache", "-o", "corrected.json")
    if r.returncode != 0:
        fail("corrections with --split-trials: " + r.stderr)
    corrected = json.load(open(os.path.join(work, "corrected.json")))["videos"]
    p3 = corrected[2]["events"]["pierce"]
    if p3 is None or abs(p3["time_s"] - pierce3) > 1e-9 or "pierce" not in corrected[2]["corrections"]:
        fail("trial 3's pierce set by hand: %r, corrections %r" % (p3, corrected[2]["corrections"]))
    if abs(corrected[2]["pierce_time_s"] - 0.5) > 1e-6:
        fail("trial 3's pierce time %r, expected 0.5 s" % corrected[2]["pierce_time_s"])
    if abs(p3["frame"] - p3["time_s"] / interval) > 1.0:
        fail("trial 3's corrected pierce frame %d is not the recording's frame at %.4f s" % (p3["frame"], p3["time_s"]))
    if corrected[1]["events"]["detach"] is not None or "detach" not in corrected[1]["corrections"]:
        fail("trial 2's detach not removed: %r" % corrected[1]["events"]["detach"])
    for k in (0, 3, 4):
        if corrected[k]["events"] != trials[k]["events"] or corrected[k]["corrections"]:
            fail("trial %d changed by corrections for other trials" % (k + 1))

    # A correction must name a trial the recording has (else nothing is
    # written), at a time inside it (else the recording is reported as failed,
    # as a video is whose correction lies after its end).
    bad = {
        "recording.mp4,pierce,1.5,qa,test": ("trial of a recording", False),
        "recording.mp4#9,pierce,1.5,qa,test": ("no trial 9 in recording.mp4", False),
        "recording.mp4#2,pierce,0.5,qa,test": ("before the start of recording.mp4#2", True),
    }
    for row, (expected, reported) in bad.items():
        open(os.path.join(work, "bad.csv"), "w").write("video,event,time_s,who,why\n" + row + "\n")
        out = os.path.join(work, "bad.json")
        if os.path.exists(out):
            os.remove(out)
        r = run("time", "recording.mp4", "--split-trials", "--corrections", "bad.csv", "--no-cache", "-o", "bad.json")
        if r.returncode != 2 or expected not in r.stderr:
            fail("correction %r: exit %d, %s" % (row, r.returncode, r.stderr.strip()))
        if reported != os.path.exists(out) or (reported and expected not in json.load(open(out))["videos"][0]["error"]):
            fail("correction %r: the document %s" % (row, "is missing or lacks the error" if reported else "was written"))
    print("PASS: %d trials split from one recording, each within one frame of the truth" % len(CLIPS))


if __name__ == "__main__":
    main()
