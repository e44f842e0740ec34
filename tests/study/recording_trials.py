#!/usr/bin/env python3
"""A study's tables name trials of a recording, recording.mp4#k.

In a copy of data/, renders four 4 s trial videos (two pierce trials, a cut
trial and a fourth pierce trial) with `stemcut synth video`, joins them into
one recording with ffmpeg's concat demuxer (stream copy), and points three
rows of the synthetic study at trials 1-3 of it (two of pierce.csv, one of
cut.csv), with a correction by hand naming trial 2. `stemcut run` must:

- fill each row with its trial's time (t_p of trials 1 and 2, t_c of trial
  3, as timing.json gives them), with trial 1's laser_on and pierce and trial
  3's laser_on within one frame interval of the truth of the clip each came
  from (shifted by the clip's start), and trial 2's pierce time the corrected
  one;
- list the three trials in timing.json as trials 1-3 of the recording, and
  name them recording.mp4#k in the report, with the correction;
- warn that trial 4 is named by no table and leave it out;
- with trial 2 excluded under checks.exclude (and its correction taken
  away), leave it out of timing.json without that warning; with the whole
  recording excluded, time none of it.

Then each mistake is an exit 2 with a one-line error saying what is wrong: a
row naming trial 9 of a four-trial recording (naming the table and line), a
recording named both whole and by its trials, regions naming a trial, a
correction naming the recording without its trial, and a trial of a
recording that does not exist.

usage: recording_trials.py STEMCUT SOURCE_DATA_DIR WORK_DIR
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys

FPS = 30.0
DURATION_S = 4.0
CLIPS = [  # (extra synth options, seed)
    (["--laser-on", "1.5", "--pierce-time", "0.52"], 31),
    (["--laser-on", "1.6", "--pierce-time", "0.71"], 32),
    (["--laser-on", "1.4", "--pierce-time", "0.45", "--cut-time", "1.05"], 33),
    (["--laser-on", "1.7", "--pierce-time", "0.6"], 34),
]
REC = "../../videos/recording.mp4"
CORRECTED_S = DURATION_S + 1.6 + 0.8  # trial 2 (the second clip) pierced by hand, in the recording's time


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def rows(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def point_rows(study, table, mapping):
    """Sets the video of the rows trial_id → video in study/table (comments kept)."""
    path = os.path.join(study, table)
    out = []
    for line in open(path):
        fields = line.rstrip("\n").split(",")
        if not line.startswith("#") and fields[0] in mapping:
            fields[6] = mapping[fields[0]]
            line = ",".join(fields) + "\n"
        out.append(line)
    open(path, "w").write("".join(out))


def main():
    stemcut, source_data, work = (os.path.abspath(a) for a in sys.argv[1:4])
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(source_data, os.path.join(work, "data"))
    videos = os.path.join(work, "data", "videos")
    study = os.path.join(work, "data", "studies", "synthetic")
    run = lambda *args, cwd=study: subprocess.run([stemcut, *args], cwd=cwd, capture_output=True, text=True)

    truths = []
    for k, (extra, seed) in enumerate(CLIPS):
        name = "clip%d.mp4" % k
        r = run("synth", "video", name, "--duration", str(DURATION_S), "--fps", str(FPS), "--seed", str(seed), *extra,
                cwd=videos)
        if r.returncode != 0:
            fail("synth: " + r.stderr)
        truths.append(json.load(open(os.path.join(videos, "clip%d.truth.json" % k))))
    with open(os.path.join(videos, "list.txt"), "w") as f:
        f.writelines("file 'clip%d.mp4'\n" % k for k in range(len(CLIPS)))
    r = subprocess.run(["ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-f", "concat", "-safe", "0",
                        "-i", "list.txt", "-c", "copy", "recording.mp4"], cwd=videos, capture_output=True, text=True)
    if r.returncode != 0:
        fail("ffmpeg concat: " + r.stderr)

    point_rows(study, "pierce.csv", {"v0001": REC + "#1", "v0002": REC + "#2"})
    point_rows(study, "cut.csv", {"v0003": REC + "#3"})
    with open(os.path.join(study, "corrections.csv"), "w") as f:
        f.write("video,event,time_s,who,why\n%s#2,pierce,%.4f,ab,exit light hidden by smoke\n" % (REC, CORRECTED_S))
    manifest = open(os.path.join(study, "study.yaml")).read()
    manifest = manifest.replace("  timing: {baseline_s: 0.2}\n",
                                "  timing: {baseline_s: 0.2}\n  corrections: corrections.csv\n")
    open(os.path.join(study, "study.yaml"), "w").write(manifest)

    r = run("run", "study.yaml", "--no-cache")
    if r.returncode != 0:
        fail("stemcut run: " + r.stderr)
    if "recording.mp4: trial 4 named by no table, left out" not in r.stderr:
        fail("no warning for the trial named by no table:\n" + r.stderr)
    fits = os.path.join(work, "fits", "synthetic")
    timing = json.load(open(os.path.join(fits, "timing.json")))
    trials = {v["trial"]["index"]: v for v in timing["videos"] if v["path"].endswith("recording.mp4")}
    if sorted(trials) != [1, 2, 3]:
        fail("timing.json holds trials %s of the recording, expected 1-3" % sorted(trials))
    pierce = {row["trial_id"]: row for row in rows(os.path.join(fits, "tables", "pierce.csv"))}
    cut = {row["trial_id"]: row for row in rows(os.path.join(fits, "tables", "cut.csv"))}
    interval = 1.0 / FPS
    for k, event in ((1, "laser_on"), (1, "pierce"), (3, "laser_on")):
        found = trials[k]["events"][event]
        true_s = truths[k - 1][event + "_s"] + (k - 1) * DURATION_S
        if found is None or abs(found["time_s"] - true_s) > interval + 1e-6:
            fail("trial %d: %s %r, truth %.4f s" % (k, event, found, true_s))
    for table, trial_id, k, column in ((pierce, "v0001", 1, "pierce_time_s"), (cut, "v0003", 3, "cut_time_s")):
        if trials[k][column] is None or float(table[trial_id][column]) != float("%.6g" % trials[k][column]):
            fail("%s: %s %s, trial %d gives %r" % (trial_id, column, table[trial_id][column], k, trials[k][column]))
    laser_on_2 = trials[2]["events"]["laser_on"]["time_s"]
    got = float(pierce["v0002"]["pierce_time_s"])
    if abs(got - (CORRECTED_S - laser_on_2)) > 1e-4:
        fail("v0002 (trial 2): pierce time %.4f s, the correction gives %.4f s" % (got, CORRECTED_S - laser_on_2))
    report = open(os.path.join(work, "reports", "synthetic", "report.md")).read()
    for k in (1, 2, 3):
        if "recording.mp4#%d" % k not in report:
            fail("the report does not name recording.mp4#%d" % k)
    if not re.search(r"recording\.mp4#2 \| pierce \|[^\n]*\| ab \| exit light hidden by smoke", report):
        fail("the report's corrections table does not list trial 2's correction")

    def run_excluding(video, reason):
        """Runs the study without its corrections and with `video` excluded; the recording's trials in timing.json."""
        open(os.path.join(study, "study.yaml"), "w").write(manifest.replace("  corrections: corrections.csv\n", "").replace(
            "outputs:", "checks:\n  exclude:\n    - {video: '%s', reason: %s}\noutputs:" % (video, reason)))
        r = run("run", "study.yaml", "--no-cache")
        open(os.path.join(study, "study.yaml"), "w").write(manifest)
        if r.returncode != 0:
            fail("stemcut run with %s excluded: %s" % (video, r.stderr))
        timing = json.load(open(os.path.join(fits, "timing.json")))
        return sorted(v["trial"]["index"] for v in timing["videos"] if v["path"].endswith("recording.mp4")), r.stderr

    # A trial excluded with a reason is left out, and is no "named by no table"
    # (its correction goes too: a correction of an excluded video is an error).
    kept, err = run_excluding(REC + "#2", "fruit knocked by hand")
    if kept != [1, 3] or "trial 2" in err or "trial 4 named by no table" not in err:
        fail("trial 2 excluded: trials %s kept, stderr:\n%s" % (kept, err))
    # Excluding the recording excludes every trial of it.
    kept, err = run_excluding(REC, "camera moved")
    if kept or "named by no table" in err:
        fail("the recording excluded: trials %s timed, stderr:\n%s" % (kept, err))

    # Mistakes, each an exit 2 with a one-line error.
    def expect_error(what, pattern):
        r = run("run", "study.yaml", "--no-cache", "--fits-dir", "/tmp/none", "--reports-dir", "/tmp/none2")
        lines = r.stderr.strip().splitlines()
        if r.returncode != 2 or not lines or not re.search(pattern, lines[-1]):
            fail("%s: exit %d, stderr %r; expected exit 2 and /%s/" % (what, r.returncode, r.stderr, pattern))

    pristine = {name: open(os.path.join(study, name)).read() for name in ("pierce.csv", "cut.csv", "study.yaml",
                                                                          "corrections.csv")}

    def restore():
        for name, text in pristine.items():
            open(os.path.join(study, name), "w").write(text)

    point_rows(study, "pierce.csv", {"v0001": REC + "#9"})
    line = next(i for i, l in enumerate(pristine["pierce.csv"].splitlines(), 1) if l.startswith("v0001,"))
    expect_error("a row naming trial 9", r"pierce\.csv:%d.*no trial 9 in the recording .*recording\.mp4: it was "
                 r"split into 4 trials" % line)
    restore()
    point_rows(study, "pierce.csv", {"v0001": REC})
    expect_error("a recording named whole and by its trials", r"recording\.mp4 is named both as a video and by its "
                 r"trials")
    restore()
    open(os.path.join(study, "study.yaml"), "w").write(pristine["study.yaml"].replace(
        "  corrections: corrections.csv\n",
        "  corrections: corrections.csv\n  regions: {'%s#1': {exit: [10, 10, 8, 8]}}\n" % REC))
    expect_error("regions naming a trial", r"study\.yaml:\d+.*videos\.regions'?: '.*recording\.mp4#1' is a trial of a "
                 r"recording; name its recording, .*recording\.mp4$")
    restore()
    open(os.path.join(study, "corrections.csv"), "w").write(
        "video,event,time_s,who,why\n%s,pierce,5.0,ab,no trial named\n" % REC)
    expect_error("a correction naming the recording", r"corrections\.csv:2.*is split into trials; name the trial")
    restore()
    point_rows(study, "cut.csv", {"v0003": "../../videos/nothere.mp4#3"})
    expect_error("a trial of no recording", r"cut\.csv:\d+.*no such recording: \.\./\.\./videos/nothere\.mp4")
    restore()
    print("PASS: a study's tables name the trials of a recording")


if __name__ == "__main__":
    main()
