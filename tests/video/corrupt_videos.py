#!/usr/bin/env python3
"""A corrupt-video corpus, timed in one batch.

From clean trial videos in every container and codec the toolkit writes
(`stemcut synth video`: MP4/H.264, Matroska/H.264, Matroska/MJPEG, AVI/MJPEG)
it makes damaged copies: truncations at several points, bit flips in the
header and in the frame data, a zero-length file, a header with no frames,
absurd frame sizes and time bases, and timestamps that go backwards. Then
`stemcut time` times the clean and the damaged files together and the
outcome is judged:

  - the process ends with exit 2 (some files failed), never a signal or 1;
  - every file is in the output once, either timed or with its error;
  - every file that cannot be whole (truncated, empty, header only) is
    refused;
  - each refusal is one line on stderr that names its file;
  - the clean files are timed as if alone: the same events as timing them
    by themselves.

Usage: corrupt_videos.py STEMCUT WORK_DIR
"""
import json
import os
import random
import struct
import subprocess
import sys

stemcut, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
failures = []


def fail(message):
    failures.append(message)
    print("FAIL: " + message, file=sys.stderr)


def run(args):
    return subprocess.run([stemcut] + args, capture_output=True, text=True, errors="replace")


# --- the clean videos ------------------------------------------------------
bases = {
    "h264.mp4": ["--codec", "h264"],
    "h264.mkv": ["--codec", "h264"],
    "mjpeg.mkv": ["--codec", "mjpeg"],
    "mjpeg.avi": ["--codec", "mjpeg"],
}
clean = {}
for name, extra in bases.items():
    path = os.path.join(work, "clean_" + name)
    r = run(["synth", "video", path, "--duration", "1.2", "--fps", "30", "--seed", "7"] + extra)
    if r.returncode != 0:
        sys.exit("cannot make %s: %s" % (path, r.stderr))
    with open(path, "rb") as f:
        clean[path] = f.read()

# Clean copies whose first frame is stamped 3 s (a cut from a longer
# recording, a camera's clock): whole, and timed like their originals, with
# times counted from the first frame and start_time_s the stamp.
offset_of = {}
for name in ("h264.mp4", "h264.mkv"):
    src, dst = os.path.join(work, "clean_" + name), os.path.join(work, "clean_offset3s_" + name)
    r = subprocess.run(["ffmpeg", "-nostdin", "-y", "-hide_banner", "-loglevel", "error", "-i", src, "-c", "copy",
                        "-output_ts_offset", "3", dst], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("cannot make %s: %s" % (dst, r.stderr))
    with open(dst, "rb") as f:
        clean[dst] = f.read()
    offset_of[dst] = src

# --- the damaged copies ----------------------------------------------------
must_refuse = set()
damaged = {}


def put(name, data, refuse=False):
    path = os.path.join(work, name)
    with open(path, "wb") as f:
        f.write(data)
    damaged[path] = data
    if refuse:
        must_refuse.add(path)


def patch(data, offset, packed):
    if offset < 0 or offset + len(packed) > len(data):
        return None
    return data[:offset] + packed + data[offset + len(packed):]


rng = random.Random(1)
for path, data in clean.items():
    stem = os.path.basename(path)[len("clean_"):]
    for fraction in (0.1, 0.5, 0.9, 0.99):
        put("trunc%02d_%s" % (round(fraction * 100), stem), data[: int(len(data) * fraction)], refuse=True)
    put("empty_" + stem, b"", refuse=True)
    put("headeronly_" + stem, data[:200], refuse=True)
    for k in range(3):  # bit flips in the first 512 bytes (the container's header)
        b = bytearray(data)
        for _ in range(4):
            at = rng.randrange(0, min(512, len(b)))
            b[at] ^= 1 << rng.randrange(8)
        put("hdrflip%d_%s" % (k, stem), bytes(b))
    for k in range(3):  # bit flips in the frame data (the middle half)
        b = bytearray(data)
        for _ in range(32):
            at = rng.randrange(len(b) // 4, 3 * len(b) // 4)
            b[at] ^= 1 << rng.randrange(8)
        put("dataflip%d_%s" % (k, stem), bytes(b))

    # Absurd frame sizes and time bases, and timestamps that go backwards,
    # each written where its container keeps it.
    if stem.endswith(".avi"):
        avih = data.find(b"avih")
        strh = data.find(b"strh")
        strf = data.find(b"strf")
        edits = {
            "dims": [(avih + 8 + 32, struct.pack("<II", 1 << 30, 1 << 30)), (strf + 8 + 4, struct.pack("<ii", -7, 1 << 30))],
            "rate0": [(avih + 8, struct.pack("<I", 0)), (strh + 8 + 20, struct.pack("<II", 0, 0))],
            "ratehuge": [(strh + 8 + 20, struct.pack("<II", 1, 0xFFFFFFFF))],
        }
    elif stem.endswith(".mp4"):
        avc1 = data.find(b"avc1")
        mdhd = data.find(b"mdhd")
        stts = data.find(b"stts")
        edits = {
            "dims": [(avc1 + 4 + 24, struct.pack(">HH", 0xFFFF, 0xFFFF))],
            "rate0": [(mdhd + 4 + 4 + 8, struct.pack(">I", 0))],  # version 0: flags, times, timescale
            "backwards": [(stts + 4 + 8 + 4, struct.pack(">I", 0xFFFFFF00))],  # first delta: -256 as signed
        }
    else:  # Matroska
        width = data.find(b"\xb0\x82")  # PixelWidth, 2-byte value
        scale = data.find(b"\x2a\xd7\xb1")  # TimestampScale
        cluster = data.find(b"\x1f\x43\xb6\x75")
        blocks = []
        at = cluster
        while cluster >= 0 and len(blocks) < 8:
            at = data.find(b"\xa3", at + 1)
            if at < 0:
                break
            # SimpleBlock: ID, size (a 1-4 byte vint), track 1 (0x81), int16 timecode.
            size_len = 1 + next((i for i in range(8) if data[at + 1] & (0x80 >> i)), 8)
            if size_len <= 4 and data[at + 1 + size_len] == 0x81:
                blocks.append(at + 2 + size_len)
        edits = {
            "dims": [(width + 2, struct.pack(">H", 0xFFFF))] if width >= 0 else [],
            "rate0": [(scale + 4, b"\x00" * (data[scale + 3] & 0x7F))] if scale >= 0 and data[scale + 3] & 0x80 else [],
            "backwards": [(blocks[5], struct.pack(">h", -30000))] if len(blocks) > 5 else [],
        }
    for what, changes in edits.items():
        b = data
        for offset, packed in changes:
            b = patch(b, offset, packed) if b is not None else None
        if not changes or b is None:
            fail("%s: cannot place the '%s' edit (the writer's layout changed)" % (stem, what))
            continue
        put("%s_%s" % (what, stem), b)

# --- time them all in one batch --------------------------------------------
clean_paths = sorted(clean)
paths = clean_paths + sorted(damaged)
out = os.path.join(work, "all.json")
r = run(["time", "--no-cache", "--format", "json", "-o", out] + paths)
print("%d files (%d clean), exit %d" % (len(paths), len(clean_paths), r.returncode))
if r.returncode != 2:
    fail("stemcut time exited %d, expected 2 (some files bad, no crash):\n%s" % (r.returncode, r.stderr[-2000:]))
try:
    with open(out) as f:
        result = json.load(f)
except (OSError, ValueError) as e:
    sys.exit("FAIL: no readable output: %s\n%s" % (e, r.stderr[-2000:]))

by_path = {}
for v in result["videos"]:
    if v["path"] in by_path:
        fail("%s is in the output twice" % v["path"])
    by_path[v["path"]] = v
for p in paths:
    if p not in by_path:
        fail("%s is missing from the output" % p)

lines = [l for l in r.stderr.splitlines() if l.strip()]
refused = [p for p in paths if p in by_path and "error" in by_path[p]]
for p in refused:
    named = [l for l in lines if p in l]
    if len(named) != 1:
        fail("%s: refused, but %d stderr lines name it (expected one)" % (p, len(named)))
    elif not named[0].startswith("stemcut time: error: " + p + ": "):
        fail("%s: its line does not read 'stemcut time: error: FILE: ...': %s" % (p, named[0]))
for p in sorted(must_refuse):
    if p in by_path and "error" not in by_path[p]:
        fail("%s cannot be whole but was timed" % p)
for p in clean_paths:
    if "error" in by_path.get(p, {}):
        fail("the clean file %s was refused: %s" % (p, by_path[p]["error"]))

# The clean files' events, timed alone.
alone_out = os.path.join(work, "clean.json")
r2 = run(["time", "--no-cache", "--format", "json", "-o", alone_out] + clean_paths)
if r2.returncode != 0:
    fail("the clean files alone: exit %d: %s" % (r2.returncode, r2.stderr))
else:
    with open(alone_out) as f:
        alone = {v["path"]: v for v in json.load(f)["videos"]}
    for p in clean_paths:
        if json.dumps(alone[p].get("events"), sort_keys=True) != json.dumps(by_path.get(p, {}).get("events"), sort_keys=True):
            fail("%s: its events differ when timed beside the corrupt files" % p)
    for p, src in offset_of.items():
        if abs(alone[p]["start_time_s"] - 3.0) > 0.05:
            fail("%s: start_time_s %r, expected 3" % (p, alone[p]["start_time_s"]))
        for event, e in alone[src]["events"].items():
            o = alone[p]["events"][event]
            if (e is None) != (o is None) or (e is not None and abs(e["time_s"] - o["time_s"]) > 1e-6):
                fail("%s: %s at %r, its original without the offset at %r" % (p, event, o, e))

timed = len(paths) - len(refused)
print("%d refused (%d had to be), %d timed; %d stderr lines" % (len(refused), len(must_refuse), timed, len(lines)))
if failures:
    sys.exit("%d failures" % len(failures))
print("PASS: every corrupt file refused in one line or timed, the clean files timed as alone, no crash")
