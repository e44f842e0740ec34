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
document; corrections with --split-trials are refused with exit 2.

usage: split_trials.py STEMCUT WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

CLIPS = [  # (extra synth options, seed)
    (["--laser-on", "1.1", "--pierce-time", "0.42"], 11),
    (["--laser-on", "1.35", "--pierce-time", "0.55", "--cut-time", "0.93"], 12),
    (["--laser-on", "1.2", "--no-pierce"], 13),
    (["--laser-on", "1.05", "--pierce-time", "0.61", "--cut-time", "1.27"], 14),
    (["--laser-on", "1.6", "--pierce-time", "0.37"], 15),
]
DURATION_S = 5.0
FPS = 30.0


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

    # Corrections name a video, not a trial of it: refused.
    open(os.path.join(work, "c.csv"), "w").write("video,event,time_s,who,why\nrecording.mp4,pierce,1.5,qa,test\n")
    r = run("time", "recording.mp4", "--split-trials", "--corrections", "c.csv", "--no-cache")
    if r.returncode != 2 or "split into trials" not in r.stderr:
        fail("corrections with --split-trials: exit %d, %s" % (r.returncode, r.stderr))
    print("PASS: %d trials split from one recording, each within one frame of the truth" % len(CLIPS))


if __name__ == "__main__":
    main()
