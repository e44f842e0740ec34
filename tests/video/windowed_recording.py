#!/usr/bin/env python3
"""Windowed decoding of a long recording gives the trials of a whole decode.

Renders four 12 s trial videos with `stemcut synth video` (H.264 with
B-frames; pierce, cut and no-pierce trials, the laser firing 4-6 s in) and
joins them into one recording with ffmpeg's concat demuxer (stream copy), so
most of the recording is the scene at rest between cycles. Then, for the
recording as MP4, as Matroska and as MPEG-TS (each a stream copy; a transport
stream seeks by searching its timestamps):

- `stemcut time --split-trials --decode whole` (every frame) and the default
  (`auto`, windowed for a stream with B-frames) must write the same document,
  byte for byte;
- the default must say it decoded windowed, with fewer frames in full than
  the recording has (for MP4 and Matroska, whose index makes seeks exact);
- every trial's laser_on and pierce must lie within one frame interval of the
  truth shifted by the clip's start, and nothing be found where the truth has
  no pierce.

A recording at a variable frame rate (60 fps, frames dropped) whose first
laser cycle starts 0.7 s in, before a window's lead, must also be windowed
and give the document of a whole decode.

A Motion JPEG recording has no B-frames: `auto` decodes it whole and says
why, and `--decode windowed` still gives the document of a whole decode.
`--decode` without `--split-trials`, or with a value it does not know, is an
exit 2 saying so.

usage: windowed_recording.py STEMCUT WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

CLIPS = [  # (extra synth options, seed)
    (["--laser-on", "4.6", "--pierce-time", "0.47"], 21),
    (["--laser-on", "5.3", "--pierce-time", "0.58", "--cut-time", "1.1"], 22),
    (["--laser-on", "4.2", "--no-pierce"], 23),
    (["--laser-on", "6.0", "--pierce-time", "0.66"], 24),
]
DURATION_S = 12.0
FPS = 30.0


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def render(run, work, codec, clips=CLIPS, fps=FPS, extra_all=(), prefix=""):
    truths = []
    names = []
    for k, (extra, seed) in enumerate(clips):
        name = "%s%s%d.%s" % (prefix, codec, k, "mp4" if codec == "h264" else "mkv")
        r = run("synth", "video", name, "--codec", codec, "--duration", str(DURATION_S), "--fps", str(fps),
                "--seed", str(seed), *extra_all, *extra)
        if r.returncode != 0:
            fail("synth: " + r.stderr)
        truths.append(json.load(open(os.path.join(work, name.rsplit(".", 1)[0] + ".truth.json"))))
        names.append(name)
    return names, truths


def ffmpeg(work, *args):
    r = subprocess.run(["ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-y", *args], cwd=work,
                       capture_output=True, text=True)
    if r.returncode != 0:
        fail("ffmpeg %s: %s" % (" ".join(args), r.stderr))


def concat(work, names, output):
    with open(os.path.join(work, output + ".txt"), "w") as f:
        for name in names:
            f.write("file '%s'\n" % name)
    ffmpeg(work, "-f", "concat", "-safe", "0", "-i", output + ".txt", "-c", "copy", output)


def time_both(run, work, recording, decode):
    """Times `recording` whole and with `decode`; returns (document, stderr of the second)."""
    r = run("time", recording, "--split-trials", "--no-cache", "--decode", "whole", "-o", recording + ".whole.json")
    if r.returncode != 0:
        fail("%s, --decode whole: %s" % (recording, r.stderr))
    r2 = run("time", recording, "--split-trials", "--no-cache", *(["--decode", decode] if decode else []), "-o",
             recording + ".json")
    if r2.returncode != 0:
        fail("%s, --decode %s: %s" % (recording, decode or "auto", r2.stderr))
    whole = open(os.path.join(work, recording + ".whole.json"), "rb").read()
    other = open(os.path.join(work, recording + ".json"), "rb").read()
    if whole != other:
        fail("%s: --decode %s and --decode whole wrote different documents" % (recording, decode or "auto"))
    return json.loads(whole), r2.stderr


def check_truth(recording, doc, truths):
    trials = doc["videos"]
    if len(trials) != len(truths):
        fail("%s: %d trials found, expected %d" % (recording, len(trials), len(truths)))
    interval = 1.0 / FPS
    for k, (trial, truth) in enumerate(zip(trials, truths)):
        offset = k * DURATION_S
        for event in ("laser_on", "pierce"):
            true_s = truth[event + "_s"]
            found = trial["events"][event]
            if true_s is None:
                if found is not None:
                    fail("%s trial %d: %s at %.4f s, the truth has none" % (recording, k + 1, event, found["time_s"]))
                continue
            if found is None:
                fail("%s trial %d: no %s (truth %.4f s)" % (recording, k + 1, event, true_s + offset))
            error = abs(found["time_s"] - (true_s + offset))
            if error > interval + 1e-6:
                fail("%s trial %d: %s at %.4f s, truth %.4f s" % (recording, k + 1, event, found["time_s"],
                                                                   true_s + offset))


def main():
    stemcut, work = (os.path.abspath(a) for a in sys.argv[1:3])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run = lambda *args: subprocess.run([stemcut, *args], cwd=work, capture_output=True, text=True)

    names, truths = render(run, work, "h264")
    concat(work, names, "recording.mp4")
    ffmpeg(work, "-i", "recording.mp4", "-c", "copy", "recording.mkv")
    ffmpeg(work, "-i", "recording.mp4", "-c", "copy", "recording.ts")
    notes = []
    for recording in ("recording.mp4", "recording.mkv", "recording.ts"):
        doc, err = time_both(run, work, recording, None)
        check_truth(recording, doc, truths)
        m = re.search(r"windowed: (\d+) of (\d+) frames decoded in full, after a skim of (\d+)", err)
        if recording != "recording.ts":
            if not m:
                fail("%s: the default did not decode windowed:\n%s" % (recording, err))
            full, frames, skimmed = (int(g) for g in m.groups())
            if frames != round(len(CLIPS) * DURATION_S * FPS):
                fail("%s: %d frames counted, the recording has %d" % (recording, frames,
                                                                       len(CLIPS) * DURATION_S * FPS))
            if not (0 < full < frames and 0 < skimmed < frames):
                fail("%s: %d in full and %d skimmed of %d frames" % (recording, full, skimmed, frames))
            notes.append("%s %d+%d of %d" % (recording, full, skimmed, frames))
        else:
            notes.append("%s %s" % (recording, "windowed" if m else "whole"))

    names, _ = render(run, work, "h264", clips=[(["--laser-on", "0.7", "--pierce-time", "0.5"], 25)] + CLIPS[1:2],
                      fps=60, extra_all=["--vfr"], prefix="vfr")
    concat(work, names, "vfr.mp4")
    _, err = time_both(run, work, "vfr.mp4", None)
    if "windowed:" not in err:
        fail("vfr.mp4: the default did not decode windowed:\n" + err)

    names, mjpeg_truths = render(run, work, "mjpeg")
    concat(work, names, "mjpeg.mkv")
    _, err = time_both(run, work, "mjpeg.mkv", None)
    if "every frame decoded (the stream has no B-frames" not in err:
        fail("mjpeg.mkv: auto did not say it decoded every frame for want of B-frames:\n" + err)
    doc, _ = time_both(run, work, "mjpeg.mkv", "windowed")
    check_truth("mjpeg.mkv", doc, mjpeg_truths)
    r = run("time", "mjpeg.mkv", "--decode", "whole", "--no-cache")
    if r.returncode != 2 or "--decode requires --split-trials" not in r.stderr:
        fail("--decode without --split-trials: exit %d, %r" % (r.returncode, r.stderr))
    r = run("time", "mjpeg.mkv", "--split-trials", "--decode", "fast", "--no-cache")
    if r.returncode != 2 or "--decode: fast not in {auto,windowed,whole}" not in r.stderr:
        fail("--decode fast: exit %d, %r" % (r.returncode, r.stderr))
    print("PASS: windowed decoding gives the trials of a whole decode (%s)" % ", ".join(notes))


if __name__ == "__main__":
    main()
