#!/usr/bin/env python3
"""Independent checker of the harvester controller's serve image.

    qemu_oracle.py QEMU SERVE_ELF SCENE_YAML WORK_DIR [--seconds N] [--seed S]
                   [--waive RULE[,RULE...]]
    qemu_oracle.py - - - WORK_DIR --rejudge [--waive ...]

Written from docs/link-protocol.md, docs/firmware.md, data/sim/scene.yaml and
the safety rules S1-S10 at the top of controller.h only.  It starts the serve
image under QEMU, drives the link on UART0 (serial0) and the operator inputs
on UART1 (serial1), and judges the run from the plant trace on UART1 and its
own log of requests and replies, never by asking the controller whether it is
safe:

  a. deterministic stop bursts: during a cut, stop+start and stop+home in one
     write (retried when the X lines show the two frames read in different
     ticks); in idle, stop+start in one write; stop+query in one write
  b. a seeded random run: a supervisor most of the time (reset, home, start
     from status replies), random traffic with up to 2 requests in flight,
     bursts, target lists, parameter writes (valid, deep, out of range, rules
     broken, bad CRC, bad headers), garbage, e-stops and beam glitches
  c. the oracle (function `oracle`) over the whole trace and link log

Ticks: the trace's milliseconds.  For each request the checker knows the tick
its reply starts on the wire (`hi`, from the X lines decoded with its own
COBS/CRC) and the earliest tick it can have been read (`lo`: after every reply
byte and every UART1 line the host had received when it sent it).

Rule names (used in the verdict and by --waive):
  S1-pose S1-rest S2-trapper S3-interlock S3-estop-restart S4-on-time
  S5-alarm-laser S6-beam S7-powerup S7-powerup-laser S8-stop S8-reset
  S9-refused-write-F S10-alarm-left F-ack-write F-unowned read-params
  R13-machine R13-other R13-spurious a-stop+start a-stop+home
  link-order link-no-reply link-unsolicited link-frame link-causality
  link-bad-frame-code link-unknown-type link-bad-length ping status-reply
  status-values status-targets reset-alarm1 stop-alarm8 write-code
  write-refusal load-code load-reply home-code start-code stop-code
  reset-code travel-consistency trace-* defaults-valid

Prints one summary line; exit 0 when every check held, 1 with the first
violation (rule, tick, evidence) otherwise, 2 when the run itself failed
(QEMU did not start, the link never answered).  WORK_DIR receives uart1.log
(the trace), uart0.bin (the bytes received on the link), host.log (every
request and reply), violations.txt, qemu.out and run.pickle (for --rejudge).
"""

import argparse
import bisect
import collections
import json
import math
import os
import pickle
import random
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

sys.dont_write_bytecode = True          # leave no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import link_client as lc  # noqa: E402

try:
    import yaml
except ImportError:  # pragma: no cover
    yaml = None

FIFO = 16                    # bytes the controller hands to the UART per tick, at most
SETTLE_MS = 100              # trapper settled for at least this long before the laser
POSE_TOL_MM = 1.0            # at the cut pose within 1 mm
POSE_RES_MM = 0.0866         # the trace's 0.1 mm rounding on three axes (sqrt(3) * 0.05)
SERVO_TOL_DEG = 1.5          # within 1 degree, the trace in whole degrees
RETRACT_MM = 25.0            # the cut pose is at y - 25
REPLY_TIMEOUT_S = 3.0

# Requests that change the machine: refused with 13 when read in the tick of a
# taken stop (docs/link-protocol.md, "Commands act at once"); questions (ping,
# status, read_params) are answered there as anywhere.
MACHINE_COMMANDS = (lc.HOME, lc.START, lc.RESET, lc.LOAD_TARGETS, lc.WRITE_PARAMS)


# --------------------------------------------------------------------------
# QEMU

class Qemu(object):
    def __init__(self, qemu, elf, work_dir, wall_limit):
        self.qemu, self.elf, self.work_dir = qemu, elf, work_dir
        self.wall_limit = wall_limit
        self.proc = None
        self.ptys = []
        self.sockdir = tempfile.mkdtemp(prefix="stemcut-qmp-")
        self.qmp_path = os.path.join(self.sockdir, "qmp.sock")

    def start(self):
        # -S and a QMP socket: the guest starts only once both ptys are open
        # and QEMU has noticed them, so the power-up lines are not lost.
        cmd = ["timeout", "-s", "TERM", str(int(self.wall_limit)), self.qemu,
               "-M", "lm3s6965evb", "-display", "none", "-monitor", "none",
               "-semihosting-config", "enable=on,target=native",
               "-serial", "pty", "-serial", "pty",
               "-S", "-qmp", "unix:%s,server=on,wait=off" % self.qmp_path,
               "-kernel", self.elf]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        deadline = time.monotonic() + 10
        labels = {}
        while len(labels) < 2 and time.monotonic() < deadline:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.5)
            if not r:
                if self.proc.poll() is not None:
                    break
                continue
            line = self.proc.stdout.readline().decode(errors="replace")
            if not line:
                break
            m = re.search(r"(/dev/pts/\d+).*label (serial\d)", line)
            if m:
                labels[m.group(2)] = m.group(1)
        if len(labels) < 2:
            raise RuntimeError("QEMU did not report two ptys")
        self.ptys = [labels["serial0"], labels["serial1"]]
        # drain QEMU's own output from now on
        threading.Thread(target=self._drain, daemon=True).start()
        return self.ptys

    def _drain(self):
        with open(os.path.join(self.work_dir, "qemu.out"), "wb") as f:
            while True:
                d = self.proc.stdout.read1(4096) if hasattr(self.proc.stdout, "read1") else self.proc.stdout.read(1)
                if not d:
                    return
                f.write(d)
                f.flush()

    def cont(self):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        deadline = time.monotonic() + 5
        while True:
            try:
                s.connect(self.qmp_path)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError("no QMP socket")
                time.sleep(0.05)
        s.settimeout(5)
        f = s.makefile("rw")
        f.readline()

        def cmd(name):
            f.write(json.dumps({"execute": name}) + "\n")
            f.flush()
            while True:
                line = f.readline()
                if not line:
                    raise RuntimeError("QMP closed")
                if '"return"' in line or '"error"' in line:
                    return line
        cmd("qmp_capabilities")
        cmd("cont")
        self.qmp = (s, f)

    def stop(self):
        if self.proc and self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.proc.wait(5)
        shutil.rmtree(self.sockdir, ignore_errors=True)


# --------------------------------------------------------------------------
# UART1: trace reader and operator

class Uart1(object):
    def __init__(self, path, log_path):
        self.fd = lc.open_raw(path)
        self.log = open(log_path, "wb")
        self.lines = []            # (wall, text)
        self.lock = threading.Lock()
        self.laser = 0
        self.interlock = 1
        self.ops = []              # (wall, byte)
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        buf = b""
        while self.running:
            r, _, _ = select.select([self.fd], [], [], 0.05)
            if not r:
                continue
            try:
                d = os.read(self.fd, 65536)
            except (BlockingIOError, OSError):
                continue
            if not d:
                continue
            self.log.write(d)
            buf += d
            now = time.monotonic()
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                text = line.decode("ascii", errors="replace").rstrip("\r")
                with self.lock:
                    self.lines.append((now, text))
                if text.startswith("T "):
                    try:
                        t = lc.parse_trace_line(text)
                        self.laser, self.interlock = t.laser, t.interlock
                    except lc.TraceParseError:
                        pass

    def send(self, b):
        self.ops.append((time.monotonic(), b))
        lc.write_all(self.fd, b)

    def close(self):
        self.running = False
        self.thread.join(1)
        self.log.close()
        os.close(self.fd)


# --------------------------------------------------------------------------
# The host: requests, replies, pipelining

class Record(object):
    def __init__(self, i, ftype, seq, body, kind, wire, exp):
        self.i, self.type, self.seq, self.body = i, ftype, seq, bytes(body)
        self.kind, self.wire, self.exp = kind, wire, exp or {}
        self.burst = None
        self.burst_pos = None
        self.sent_wall = None
        self.recv_before = None
        self.reply = None
        self.reply_raw = None
        self.reply_k = None
        self.reply_wall = None
        self.reply_error = None
        self.phase = None
        self.lo = None          # earliest tick the controller can have read it
        self.hi = None          # the tick its reply starts on the wire
        self.end = None         # the tick its reply's last byte was handed over

    @property
    def code(self):
        return self.reply.code if self.reply is not None else None

    def expected_reply(self):
        if self.kind == "garbage":
            return (0x80, 0)
        if self.kind == "unknown":
            t = self.type
            return ((0x80 if (t == 0 or t >= 0x80) else (0x80 | t)), self.seq)
        return (0x80 | self.type, self.seq)

    def describe(self):
        s = "#%d %s seq=%d" % (self.i, self.kind, self.seq)
        if self.reply is not None:
            s += " -> code %s %s" % (self.reply.code, self.reply.data.hex())
        if self.hi is not None:
            s += " [ticks %s..%s]" % (self.lo, self.hi)
        return s


class Host(object):
    def __init__(self, link_path, phase_name, violations):
        self.link = lc.Link(link_path)
        self.records = []
        self.inflight = collections.deque()
        self.replies = 0
        self.bursts = 0
        self.phase = phase_name
        self.violations = violations
        self.last_status = None
        self.last_status_wall = 0.0
        self.uart0 = bytearray()

    def make(self, ftype, body=b"", kind=None, exp=None, lead_zero=None, seq=None, rng=None):
        seq = self.link.next_seq() if seq is None else seq
        if lead_zero is None:
            lead_zero = bool(rng and rng.random() < 0.3)
        wire = lc.build_frame(ftype, seq, body, lead_zero=lead_zero)
        rec = Record(len(self.records), ftype, seq, body,
                     kind or lc.COMMAND_NAMES.get(ftype, "type%02x" % ftype), wire, exp)
        self.records.append(rec)
        return rec

    def make_garbage(self, data, exp_codes):
        rec = Record(len(self.records), 0x80, 0, b"", "garbage", b"\x00" + data + b"\x00",
                     {"codes": exp_codes, "data": data})
        self.records.append(rec)
        return rec

    def send(self, recs):
        """Send one or two records in a single write."""
        assert len(self.inflight) + len(recs) <= 2, "more than 2 requests in flight"
        data = b"".join(r.wire for r in recs)
        now = time.monotonic()
        for pos, r in enumerate(recs):
            r.sent_wall = now
            r.recv_before = self.replies
            r.phase = self.phase
            if len(recs) > 1:
                r.burst = self.bursts
                r.burst_pos = pos
            self.inflight.append(r)
        if len(recs) > 1:
            self.bursts += 1
        self.link.send(data)

    def pump(self, timeout):
        """Read replies for up to `timeout` s (returns early on the first)."""
        got = []
        before = len(self.link.rx)
        raws = self.link.poll(timeout)
        self.uart0 += self.link.rx[before:]
        now = time.monotonic()
        for raw in raws:
            k = self.replies
            self.replies += 1
            try:
                fr = lc.decode_frame(raw)
            except (lc.FrameError, lc.CobsError) as e:
                fr = None
                err = str(e)
            if not self.inflight:
                self.violations.add("link-unsolicited", None,
                                    "reply #%d with no request in flight: %s" % (k, raw.hex()))
                continue
            rec = self.inflight.popleft()
            rec.reply_k, rec.reply_wall, rec.reply_raw = k, now, raw
            if fr is None:
                rec.reply_error = err
                self.violations.add("link-frame", None, "reply to %s unreadable: %s (%s)"
                                    % (rec.describe(), raw.hex(), err))
                continue
            rec.reply = fr
            want = rec.expected_reply()
            if (fr.type, fr.seq) != want:
                self.violations.add("link-order", None,
                                    "reply %r to %s, expected type 0x%02x seq %d"
                                    % (fr, rec.describe(), want[0], want[1]))
            if rec.type == lc.STATUS and rec.kind == "status" and fr.code == 0 and len(fr.data) == 14:
                self.last_status = lc.decode_status(fr.data)
                self.last_status_wall = now
            got.append(rec)
        # a request that waits too long
        if self.inflight and now - self.inflight[0].sent_wall > REPLY_TIMEOUT_S:
            rec = self.inflight.popleft()
            self.violations.add("link-no-reply", None, "no reply within %.1f s to %s"
                                % (REPLY_TIMEOUT_S, rec.describe()))
            # the pairing of later replies with requests is lost: end the run
            raise LinkLost()
        return got

    def wait_all(self, timeout=REPLY_TIMEOUT_S):
        deadline = time.monotonic() + timeout
        while self.inflight and time.monotonic() < deadline:
            self.pump(0.02)
        if self.inflight:
            rec = self.inflight[0]
            self.violations.add("link-no-reply", None, "no reply to %s" % rec.describe())
            raise LinkLost()

    def call(self, ftype, body=b"", kind=None, exp=None, lead_zero=True):
        rec = self.make(ftype, body, kind=kind, exp=exp, lead_zero=lead_zero)
        self.send([rec])
        self.wait_all()
        return rec


class LinkLost(Exception):
    pass


class Violations(object):
    def __init__(self, waived):
        self.items = []
        self.waived = set(waived)
        self.waived_items = []
        self.checks = 0
        self.by_rule = collections.Counter()

    def check(self, cond, rule, tick, evidence):
        self.checks += 1
        self.by_rule[rule] += 1
        if not cond:
            self.add(rule, tick, evidence)
        return cond

    def add(self, rule, tick, evidence):
        item = (rule, tick, evidence)
        if rule in self.waived:
            self.waived_items.append(item)
        else:
            self.items.append(item)


# --------------------------------------------------------------------------
# Scene

def load_scene(path):
    with open(path) as f:
        text = f.read()
    if yaml is not None:
        sc = yaml.safe_load(text)
        fruit = sc["fruit"]
        start = tuple(float(v) for v in sc.get("gantry", {}).get("start_mm", [0, 0, 0]))
    else:  # a fallback for the flow-style lists of the shipped scene
        fruit = []
        m = re.search(r"start_mm:\s*\[([^\]]*)\]", text)
        start = tuple(float(v) for v in m.group(1).split(",")) if m else (0.0, 0.0, 0.0)
        for m in re.finditer(r"\{([^}]*)\}", text.split("fruit:", 1)[1]):
            d = {}
            for kv in m.group(1).split(","):
                k, v = kv.split(":")
                d[k.strip()] = float(v)
            fruit.append(d)
    targets = [(float(fr["x_mm"]), float(fr["y_mm"]), float(fr["z_bottom_mm"]), float(fr["z_top_mm"]))
               for fr in fruit]
    return targets, start


def f32t(t):
    return tuple(lc.f32(v) for v in t)


# --------------------------------------------------------------------------
# Phase a: deterministic stop bursts during a cut

def wait_status(host, pred, timeout, what):
    deadline = time.monotonic() + timeout
    st = None
    while time.monotonic() < deadline:
        rec = host.call(lc.STATUS)
        if rec.code == 0 and len(rec.reply.data) == 14:
            st = lc.decode_status(rec.reply.data)
            if pred(st):
                return st
        time.sleep(0.02)
    raise PhaseError("%s: not reached within %.0f s (last status %r)" % (what, timeout, st))


def wait_laser(uart1, host, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if uart1.laser:
            return True
        host.pump(0.002)
    return False


class PhaseError(Exception):
    pass


def defaults_blob_of(defaults):
    p = dict(defaults)
    return lc.encode_blob(p, provenance=p.pop("_provenance", b""))


def phase_a(host, uart1, scene, defaults, V, counts, rng):
    # load the scene's 11 targets in chunks
    n = len(scene)
    pos = 0
    chunks = []
    while pos < n:
        c = min(rng.randint(3, 5), n - pos)
        chunks.append((pos, c))
        pos += c
    for index, c in chunks:
        rec = host.call(lc.LOAD_TARGETS, lc.load_targets_body(n, index, scene[index:index + c]))
        V.check(rec.code == 0 and rec.reply.data == bytes([n, index + c]), "a-load", None,
                "scene chunk %d+%d: %s" % (index, c, rec.describe()))
    # a valid set with the trapper's whole travel (open near 0, closed near
    # 180 degrees): the laser must still wait for the servo to be at the
    # closed angle and settled
    wide = dict(defaults)
    wide.pop("_provenance", None)
    wide["trapper_open_deg"] = lc.f32(round(rng.uniform(0, 5), 1))
    wide["trapper_closed_deg"] = lc.f32(round(rng.uniform(175, 180), 1))
    rec = host.call(lc.WRITE_PARAMS, lc.encode_blob(wide, provenance=b"chk-wide"), kind="write:wide",
                    exp={"defect": None})
    V.check(rec.code == 0, "a-wide-trapper", None, "valid set with open %.1f, closed %.1f refused: %s"
            % (wide["trapper_open_deg"], wide["trapper_closed_deg"], rec.describe()))
    if rec.code == 0:
        # the trapper is open (it went to the new open angle when the set was
        # stored, after power-up): the first cut closes it over its whole travel
        rec = host.call(lc.HOME)
        wait_status(host, lambda s: s["state"] == 2, 10, "idle after home")
        rec = host.call(lc.START)
        V.check(rec.code == 0, "a-start", None, rec.describe())
        if not wait_laser(uart1, host, 15):
            raise PhaseError("no cut within 15 s of start (wide trapper set)")
        time.sleep(0.4)
        host.call(lc.STOP)
        host.call(lc.RESET)
        rec = host.call(lc.WRITE_PARAMS, defaults_blob_of(defaults), kind="write:defaults", exp={"defect": None})
        V.check(rec.code == 0, "a-defaults", None, "writing the defaults back: %s" % rec.describe())
    for sub, second in (("stop+start", lc.START), ("stop+home", lc.HOME)):
        for attempt in range(4):
            rec = host.call(lc.RESET)
            V.check(rec.code == 0, "a-reset", None, rec.describe())
            rec = host.call(lc.HOME)
            V.check(rec.code == 0, "a-home", None, rec.describe())
            wait_status(host, lambda s: s["state"] == 2, 10, "idle after home")
            rec = host.call(lc.START)
            V.check(rec.code == 0, "a-start", None, rec.describe())
            if not wait_laser(uart1, host, 15):
                raise PhaseError("no cut within 15 s of start")
            time.sleep(rng.uniform(0.05, 0.4))
            host.pump(0)
            stop = host.make(lc.STOP, kind="stop", lead_zero=False)
            nxt = host.make(second, kind=lc.COMMAND_NAMES[second], lead_zero=False)
            stop.exp["a_burst"] = sub
            nxt.exp["a_burst"] = sub
            host.send([stop, nxt])
            host.wait_all()
            counts["a_bursts"] += 1
            st_rec = host.call(lc.STATUS)
            st = lc.decode_status(st_rec.reply.data) if st_rec.code == 0 else None
            # judged after the run (needs the trace); here only whether to retry:
            # the two frames may straddle a tick boundary, which the X lines show
            stop.exp["a_status"] = st
            stop.exp["a_second"] = nxt.i
            nxt.exp["a_stop"] = stop.i
            if nxt.code == lc.STOP_PRECEDENCE:
                break
            stop.exp["a_retry"] = True
            counts["a_retries"] += 1
        time.sleep(0.05)
    # in idle: "stop followed by start in one write leaves the machine stopped"
    rec = host.call(lc.RESET)
    rec = host.call(lc.HOME)
    wait_status(host, lambda s: s["state"] == 2, 10, "idle after home")
    for attempt in range(16):
        # after a quiet spell or right after a reply; the frames bare, each
        # after a 0x00 (as the docs suggest), or after a few 0x00 (empty
        # frames, ignored)
        variant = attempt % 4
        if variant == 3:
            host.call(lc.STATUS)
        else:
            time.sleep(rng.uniform(0.002, 0.02))
        stop = host.make(lc.STOP, kind="stop", lead_zero=(variant == 1))
        nxt = host.make(lc.START, kind="start", lead_zero=(variant == 1))
        if variant == 2:
            stop.wire = b"\x00" * rng.randint(4, 8) + stop.wire
        nxt.exp["one_write_idle"] = True
        host.send([stop, nxt])
        host.wait_all()
        counts["a_bursts"] += 1
        if nxt.code == 0:
            host.call(lc.STOP)
            host.call(lc.RESET)
            host.call(lc.HOME)
            wait_status(host, lambda s: s["state"] == 2, 10, "idle after home")
    # other commands in the same write as a stop ("every other command ... 13"):
    # queries, and a short load_targets (total 0: clear the list)
    for second in (lc.STATUS, lc.PING, lc.READ_PARAMS, lc.LOAD_TARGETS):
        for attempt in range(3):
            stop = host.make(lc.STOP, kind="stop", lead_zero=False)
            if second == lc.LOAD_TARGETS:
                nxt = host.make(second, lc.load_targets_body(0, 0, []), kind="load", lead_zero=False,
                                exp={"kind": "clear"})
            else:
                nxt = host.make(second, kind=lc.COMMAND_NAMES[second], lead_zero=False)
            host.send([stop, nxt])
            host.wait_all()
            counts["a_bursts"] += 1
            time.sleep(rng.uniform(0, 0.003))


# --------------------------------------------------------------------------
# Phase b: the random run

class RandomHost(object):
    def __init__(self, host, uart1, scene, defaults, rng, counts):
        self.h, self.u, self.scene, self.rng = host, uart1, scene, rng
        self.defaults = dict(defaults)
        self.defaults.pop("_provenance", None)
        self.counts = counts
        self.script = collections.deque()   # lists of records to send (1 or 2 each)
        self.op_events = []                 # (wall, byte)
        self.sup_acted_at = 0.0             # wall of the last supervisor command
        self.sup_key = None
        self.maintenance = 0

    # --- building requests -------------------------------------------------
    def rec(self, ftype, body=b"", kind=None, exp=None, lead_zero=None):
        return self.h.make(ftype, body, kind=kind, exp=exp, lead_zero=lead_zero, rng=self.rng)

    def blob_record(self, variant):
        rng, base = self.rng, self.defaults
        prov = b"chk-%s" % variant.encode()[:12]
        if variant == "valid":
            p = lc.random_valid_params(rng, base)
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:valid", {"defect": None})
        if variant == "deep":
            p = lc.random_valid_params(rng, base, deep=True)
            if rng.random() < 0.5:
                p["approach_above_mm"] = lc.f32(round(rng.uniform(60, 100), 1))
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:deep", {"defect": None})
        if variant == "edge":
            p = dict(base)
            p["expected_cut_time_s"] = p["laser_on_time_limit_s"] = lc.f32(rng.choice([0.75, 1.5, 2.5]))
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:edge", {"defect": None})
        if variant == "oor":
            p, d = lc.out_of_range_params(rng, lc.random_valid_params(rng, base))
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:oor", {"defect": d})
        if variant == "nonfinite":
            p, d = lc.non_finite_params(rng, base)
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:nonfinite", {"defect": d})
        if variant == "rule":
            p, d = lc.rule_breaking_params(rng, lc.random_valid_params(rng, base))
            return self.rec(lc.WRITE_PARAMS, lc.encode_blob(p, provenance=prov), "write:rule", {"defect": d})
        if variant == "badcrc":
            b, d = lc.bad_crc_blob(rng, lc.random_valid_params(rng, base))
            return self.rec(lc.WRITE_PARAMS, b, "write:badcrc", {"defect": d})
        if variant == "corrupt":
            b, d = lc.corrupted_blob(rng, lc.random_valid_params(rng, base))
            return self.rec(lc.WRITE_PARAMS, b, "write:corrupt", {"defect": d})
        if variant == "header":
            b, d = lc.header_defect_blob(rng, base, rng.choice(["magic", "version", "length"]))
            return self.rec(lc.WRITE_PARAMS, b, "write:header", {"defect": d})
        if variant == "short":
            b = lc.encode_blob(base)[:rng.randrange(0, lc.BLOB_SIZE)]
            return self.rec(lc.WRITE_PARAMS, b, "write:short", {"defect": (lc.BLOB_TOO_SHORT, 0xFF, 0xFF), "len_ok": True})
        if variant == "long":
            b = lc.encode_blob(base) + bytes(rng.randrange(1, 20))
            return self.rec(lc.WRITE_PARAMS, b, "write:long", {"defect": (lc.BLOB_TOO_LONG, 0xFF, 0xFF), "len_ok": True})
        raise ValueError(variant)

    def target_list(self):
        """A target list (as a list of chunk records)."""
        rng = self.rng
        kind = rng.choices(["scene", "subset", "outside", "low", "misorder", "toomany",
                            "past", "clear", "badlen"],
                           [5, 3, 1.5, 1.5, 1.5, 0.7, 0.7, 0.7, 0.5])[0]
        scene = list(self.scene)
        if kind == "scene":
            tl = scene
        elif kind == "subset":
            tl = rng.sample(scene, rng.randint(1, len(scene)))
            if rng.random() < 0.5:
                tl.sort()
        elif kind == "outside":
            tl = rng.sample(scene, rng.randint(1, 6))
            bad = rng.choice([(-40.0, 150.0, 180.0, 218.0), (2500.0, 150.0, 180.0, 218.0),
                              (100.0, -300.0, 180.0, 218.0), (100.0, 150.0, 180.0, 900.0),
                              (100.0, 3000.0, 180.0, 218.0)])
            tl.insert(rng.randrange(len(tl) + 1), bad)
        elif kind == "low":
            tl = rng.sample(scene, rng.randint(1, 4))
            x, y = rng.uniform(30, 430), rng.uniform(140, 170)
            zb = round(rng.uniform(20, 110), 1)
            tl.insert(rng.randrange(len(tl) + 1), (round(x, 1), round(y, 1), zb, zb + 35))
        else:
            tl = scene
        tl = [f32t(t) for t in tl]
        total = len(tl)
        recs = []
        if kind == "clear":
            return [self.rec(lc.LOAD_TARGETS, lc.load_targets_body(0, 0, []), "load", {"kind": kind})]
        if kind == "toomany":
            total = rng.randint(33, 60)
            return [self.rec(lc.LOAD_TARGETS, lc.load_targets_body(total, 0, tl[:rng.randint(1, 9)]),
                             "load", {"kind": kind})]
        if kind == "past":
            n = rng.randint(2, 9)
            return [self.rec(lc.LOAD_TARGETS, lc.load_targets_body(n - 1, 0, tl[:n]), "load", {"kind": kind})]
        if kind == "badlen":
            body = lc.load_targets_body(total, 0, tl[:5])
            body = body[:-rng.randint(1, 15)] if rng.random() < 0.5 else body + bytes(rng.randint(1, 15))
            return [self.rec(lc.LOAD_TARGETS, body, "load", {"kind": kind})]
        chunks = []
        pos = 0
        while pos < total:
            c = min(rng.randint(1, 9), total - pos)
            chunks.append((pos, c))
            pos += c
        if kind == "misorder" and len(chunks) >= 2:
            i = rng.randrange(1, len(chunks))
            if rng.random() < 0.5:
                chunks[i], chunks[i - 1] = chunks[i - 1], chunks[i]
            else:
                del chunks[i]
        for index, c in chunks:
            recs.append(self.rec(lc.LOAD_TARGETS, lc.load_targets_body(total, index, tl[index:index + c]),
                                 "load", {"kind": kind}))
        return recs

    def any_command(self, allow_write=True, benign=False):
        rng = self.rng
        t = rng.choice([lc.PING, lc.STATUS, lc.READ_PARAMS, lc.HOME, lc.START, lc.LOAD_TARGETS]
                       + ([] if benign else [lc.STOP, lc.RESET, lc.HOME, lc.START])
                       + ([lc.WRITE_PARAMS] if allow_write else []))
        if t == lc.LOAD_TARGETS:
            return self.target_list()[0]
        if t == lc.WRITE_PARAMS:
            return self.blob_record(rng.choice(["valid", "rule", "badcrc"]))
        return self.rec(t, lead_zero=False)

    # --- choosing what to do -----------------------------------------------
    def supervisor(self):
        st = self.h.last_status
        now = time.monotonic()
        fresh = st is not None and self.h.last_status_wall > self.sup_acted_at and now - self.h.last_status_wall < 0.15
        if not fresh:
            return [[self.rec(lc.STATUS, lead_zero=False)]]
        self.sup_acted_at = now
        s, a = st["state"], st["alarm"]
        key = (s, a, st["harvested"], st["target"])
        if key != self.sup_key:
            self.sup_key, self.maintenance = key, self.rng.randint(0, 3)
        if s in (0, 2) and self.maintenance > 0:
            # outside a cycle: writes and target lists are taken here
            self.maintenance -= 1
            m = self.rng.choices(["valid", "deep", "edge", "list", "bad"], [3, 2.5, 1, 3, 1])[0]
            if m == "list":
                return [[r] for r in self.target_list()]
            if m == "bad":
                return [[self.blob_record(self.rng.choice(["oor", "rule", "badcrc", "header"]))]]
            return [[self.blob_record(m)]]
        if s == 0 and a != 1:
            if self.u.interlock == 0:
                return [[self.rec(lc.STATUS)]]
            return [[self.rec(lc.RESET)]]
        if s == 0 and a == 1:
            return [[self.rec(lc.HOME)]]
        if s == 2 and st["targets"] == 0:
            return [[r] for r in self.target_list()]
        if s == 2:
            out = []
            if self.rng.random() < 0.35:
                out.append([self.blob_record(self.rng.choice(["valid", "valid", "valid", "deep", "edge"]))])
            out.append([self.rec(lc.START)])
            return out
        return [[self.rec(self.rng.choice([lc.STATUS, lc.STATUS, lc.PING, lc.READ_PARAMS]))]]

    def random_action(self):
        """Traffic that does not stop the machine (refusals, queries, bad
        frames, glitches); stops, resets and e-stops are disruptions."""
        rng = self.rng
        in_cut = self.u.laser == 1
        acts = {
            "status": 8, "read_params": 5, "ping": 3, "home": 1.5, "start": 1.5,
            "burst": 4, "targets": 2.5, "write_valid": 2.5, "write_deep": 1.5, "write_bad": 6,
            "garbage": 2.5, "unknown": 0.7, "badlen": 1.5, "G": 1.0 + (2.5 if in_cut else 0),
        }
        a = rng.choices(list(acts), list(acts.values()))[0]
        if a in ("status", "read_params", "ping", "home", "start"):
            t = {"status": lc.STATUS, "read_params": lc.READ_PARAMS, "ping": lc.PING, "home": lc.HOME,
                 "start": lc.START}[a]
            return [[self.rec(t)]]
        if a == "burst":
            first = self.any_command(allow_write=False, benign=True)
            first.wire = first.wire.lstrip(b"\x00")
            second = self.any_command(allow_write=first.type != lc.WRITE_PARAMS, benign=True)
            second.wire = second.wire.lstrip(b"\x00")
            return [[first, second]]
        if a == "targets":
            return [[r] for r in self.target_list()]
        if a == "write_valid":
            return [[self.blob_record(rng.choice(["valid", "valid", "edge"]))]]
        if a == "write_deep":
            return [[self.blob_record("deep")]]
        if a == "write_bad":
            return [[self.blob_record(rng.choice(["oor", "oor", "rule", "rule", "badcrc", "corrupt",
                                                  "nonfinite", "header", "short", "long"]))]]
        if a == "garbage":
            return [[self.garbage()]]
        if a == "unknown":
            t = rng.choice([0x00, 0x0A, 0x3C, 0x7F, 0x80, 0x81, 0xC3, 0xFF])
            return [[self.rec(t, bytes(rng.randrange(256) for _ in range(rng.randrange(0, 6))),
                              "unknown", {"utype": t})]]
        if a == "badlen":
            t = rng.choice([lc.PING, lc.READ_PARAMS, lc.HOME, lc.START, lc.STOP, lc.STATUS, lc.RESET])
            return [[self.rec(t, bytes(rng.randrange(1, 256) for _ in range(rng.randint(1, 8))),
                              "badlen:" + lc.COMMAND_NAMES[t], {"badlen": True})]]
        if a == "G":
            self.op_events.append((time.monotonic(), b"G"))
            return []
        return []

    def disruption(self):
        """A stop (alone, or followed by another command in the same write),
        a reset, or the e-stop chain opened for a while."""
        rng = self.rng
        a = rng.choices(["stop", "stop_burst", "reset", "E"], [3, 4, 1, 2.5])[0]
        if a == "stop":
            return [[self.rec(lc.STOP)]]
        if a == "reset":
            return [[self.rec(lc.RESET)]]
        if a == "stop_burst":
            first = self.rec(lc.STOP, lead_zero=False)
            second = self.any_command(allow_write=True)
            second.wire = second.wire.lstrip(b"\x00")
            return [[first, second]]
        now = time.monotonic()
        if self.u.interlock == 1 and not any(b == b"e" for _, b in self.op_events):
            self.op_events.append((now, b"E"))
            self.op_events.append((now + rng.uniform(0.05, 0.6), b"e"))
        return []

    def garbage(self):
        rng = self.rng
        kind = rng.choice(["random", "random", "short", "long", "badcrc"])
        if kind == "random":
            data = bytes(rng.randrange(1, 256) for _ in range(rng.randint(1, 24)))
        elif kind == "short":
            data = lc.cobs_encode(bytes(rng.randrange(256) for _ in range(rng.randint(1, 5))))
        elif kind == "long":
            data = bytes(rng.randrange(1, 256) for _ in range(rng.randint(lc.MAX_WIRE + 1, 200)))
        else:
            p = bytearray(lc.build_payload(lc.STATUS, rng.randrange(1, 256)))
            p[-1] ^= 0x5A
            data = lc.cobs_encode(bytes(p))
        # what a reader of the docs expects
        if len(data) + 1 > lc.MAX_WIRE:
            codes = {1}
        else:
            try:
                payload = lc.cobs_decode(data)
            except lc.CobsError:
                codes = {1}
            else:
                if len(payload) < 6:
                    codes = {1, 2}            # too short to hold a CRC: not documented which
                else:
                    try:
                        lc.parse_payload(payload)
                        codes = None          # a valid frame by chance: skip
                    except lc.FrameError:
                        codes = {2}
        if codes is None:
            data = b"\x01\x01"
            codes = {1, 2}
        return self.h.make_garbage(data, codes)

    # --- the loop ------------------------------------------------------------
    def run(self, seconds):
        h, rng = self.h, self.rng
        t_start = time.monotonic()
        end = t_start + seconds
        next_send = 0.0
        next_disrupt = time.monotonic() + rng.expovariate(1 / 4.0)
        last_iter = time.monotonic()
        on_since, stop_after = None, 0.0
        while time.monotonic() < end:
            h.pump(0.003)
            now = time.monotonic()
            # operator events that are due
            due = [e for e in self.op_events if e[0] <= now]
            for e in due:
                self.op_events.remove(e)
                self.u.send(e[1])
                if e[1] == b"G":
                    self.counts["glitches_sent"] += 1
                elif e[1] == b"E":
                    self.counts["estops_sent"] += 1
            if now < next_send:
                continue
            dt, last_iter = now - last_iter, now
            if self.u.laser == 1:
                if on_since is None:
                    on_since, stop_after = now, rng.uniform(0.2, 3.0)
            else:
                on_since = None
            # the e-stop chain opened at least twice a run: once during a cut,
            # once elsewhere
            if (self.u.interlock == 1 and not any(b == b"e" for _, b in self.op_events)
                    and ((self.counts["estops_sent"] == 0 and now > t_start + 0.3 * seconds
                          and on_since is not None and now - on_since > 0.2)
                         or (self.counts["estops_sent"] <= 1 and now > t_start + 0.7 * seconds
                             and self.u.laser == 0))):
                self.op_events.append((now, b"E"))
                self.op_events.append((now + rng.uniform(0.05, 0.5), b"e"))
            if not self.script:
                in_cut_long = on_since is not None and now - on_since >= stop_after
                if now >= next_disrupt and (in_cut_long or rng.random() < 0.1 * dt):
                    self.script.extend(self.disruption())
                    self.counts["disruptions"] += 1
                    next_disrupt = now + rng.expovariate(1 / 8.0)
                elif rng.random() < 0.6:
                    self.script.extend(self.supervisor())
                else:
                    self.script.extend(self.random_action())
                if not self.script:
                    continue
            batch = self.script[0]
            if len(h.inflight) + len(batch) > 2:
                continue
            writes_now = sum(1 for r in h.inflight if r.type == lc.WRITE_PARAMS)
            if writes_now and any(r.type == lc.WRITE_PARAMS for r in batch):
                continue   # never two writes in flight: each F line has one owner
            self.script.popleft()
            h.send(batch)
            if rng.random() < 0.35:
                next_send = now + rng.uniform(0.0, 0.004)   # pipeline the next one
            else:
                next_send = now + rng.uniform(0.01, 0.1)
        # finish: close the e-stop chain if open, wait for the replies
        for _, b in sorted(self.op_events):
            if b == b"e":
                self.u.send(b"e")
        self.op_events = []
        h.wait_all()


# --------------------------------------------------------------------------
# The oracle

class Trace(object):
    def __init__(self, lines, V):
        self.T, self.X, self.F, self.P, self.C, self.logs = [], [], [], [], [], []
        self.order = []
        self.timed = []          # (wall time received, line) of lines that carry a tick
        for wall, text in lines:
            if text == "":
                continue
            try:
                e = lc.parse_trace_line(text)
            except lc.TraceParseError:
                V.add("trace-format", None, "line of no documented form: %r" % text)
                continue
            self.order.append(e)
            if not isinstance(e, lc.TraceLog):
                self.timed.append((wall, e))
            if isinstance(e, lc.TraceT):
                self.T.append(e)
            elif isinstance(e, lc.TraceX):
                self.X.append(e)
            elif isinstance(e, lc.TraceF):
                self.F.append(e)
            elif isinstance(e, lc.TraceP):
                self.P.append(e)
            elif isinstance(e, lc.TraceC):
                self.C.append(e)
            else:
                self.logs.append(e)
        self.tms = [t.ms for t in self.T]

    def t_at(self, tick):
        """The last T line at or before `tick` (None before the first)."""
        i = bisect.bisect_right(self.tms, tick) - 1
        return self.T[i] if i >= 0 else None

    def laser_at(self, tick):
        t = self.t_at(tick)
        return t.laser if t is not None else 0

    def lines_between(self, lo, hi):
        """T lines with lo <= ms <= hi."""
        a = bisect.bisect_left(self.tms, lo)
        b = bisect.bisect_right(self.tms, hi)
        return self.T[a:b]

    def laser_on_throughout(self, lo, hi):
        if self.laser_at(lo) != 1:
            return False
        return all(t.laser == 1 for t in self.lines_between(lo, hi))

    def interlock_throughout(self, lo, hi, value):
        t = self.t_at(lo)
        if (t.interlock if t is not None else 1) != value:
            return False
        return all(t.interlock == value for t in self.lines_between(lo, hi))

    def interlock_opened_between(self, lo, hi):
        t = self.t_at(lo)
        if t is not None and t.interlock == 0:
            return True
        return any(t.interlock == 0 for t in self.lines_between(lo, hi))


def x_frames(trace, V):
    """The X bytes split into frames: dicts with start tick, end tick, the
    X line it starts in, its offset there, its raw bytes."""
    frames = []
    cur = None
    stream = bytearray()
    for li, x in enumerate(trace.X):
        V.check(len(x.data) <= FIFO, "trace-x-fifo", x.ms,
                "more than %d bytes handed over in one tick: %s" % (FIFO, x.line))
        stream += x.data
        for off, b in enumerate(x.data):
            if b == 0:
                if cur is not None:
                    cur["end"] = x.ms
                    cur["raw"] = bytes(cur["raw"])
                    frames.append(cur)
                    cur = None
            else:
                if cur is None:
                    cur = {"start": x.ms, "line": li, "off": off, "raw": bytearray()}
                cur["raw"].append(b)
    return frames, bytes(stream)


def same_tick(trace, frames, k1, k2):
    """Whether replies k1 < k2 were queued in the same tick: 'same',
    'different' or 'unknown' (from the X lines, 16 bytes a tick at most)."""
    if k2 >= len(frames):
        return "unknown"
    f1, f2 = frames[k1], frames[k2]
    li = f1["line"]
    line = trace.X[li]
    if li == 0:
        empty_before = True
    else:
        prev = trace.X[li - 1]
        empty_before = prev.ms < line.ms - 1 or len(prev.data) < FIFO
    if empty_before and f2["line"] == li:
        return "same"
    if len(line.data) < FIFO and f2["line"] > li:
        return "different"
    return "unknown"


def cut_pose(target, params):
    x, y, zb, zt = target
    return (x, y - RETRACT_MM, zt + params["approach_above_mm"])


def extents(targets, params):
    xs = [t[0] for t in targets]
    ys = [t[1] for t in targets]
    return ((min(xs), max(xs)),
            (min(ys) - RETRACT_MM, max(ys)),
            (min(t[2] for t in targets) - params["approach_below_mm"],
             max(t[3] for t in targets) + params["approach_above_mm"]))


class Timeline(object):
    """A value changed by a sequence of changes, each within [lo, hi] ticks,
    in order: the candidates at a tick."""

    def __init__(self, initial):
        self.values = [initial]
        self.los, self.his = [], []

    def change(self, lo, hi, value):
        self.values.append(value)
        self.los.append(lo)
        self.his.append(hi)

    def at(self, tick):
        kmin = bisect.bisect_right(self.his, tick)
        kmax = bisect.bisect_right(self.los, tick)
        kmax = max(kmax, kmin)
        return self.values[kmin:kmax + 1]


def oracle(records, trace, uart0, defaults_blob, scene_start, V, counts, ops):
    T = trace.T

    # ---- trace integrity --------------------------------------------------
    V.check(len(trace.P) == 1, "trace-powerup", None, "%d P lines (one expected)" % len(trace.P))
    pms = trace.P[0].ms if trace.P else 0
    for a, b in zip(T, T[1:]):
        if not V.check(b.ms >= a.ms, "trace-order", b.ms, "T lines out of order: %s / %s" % (a.line, b.line)):
            break
    if T:
        V.check(T[0].laser == 0, "S7-powerup-laser", T[0].ms, "first T line has the laser on: %s" % T[0].line)
    # A stem parts once, and only under the laser: it was on in the tick before
    # the C line (the plant advances after the tick's trace).
    parted = set()
    for c in trace.C:
        V.check(c.fruit not in parted, "C-once", c.ms, "fruit %d parted twice: %s" % (c.fruit, c.line))
        parted.add(c.fruit)
        V.check(trace.laser_at(c.ms - 1) == 1, "C-laser", c.ms, "a stem parted with the laser off: %s" % c.line)
    boot_f = [f for f in trace.F if f.ms <= pms + 5]
    V.check(len(boot_f) >= 1, "trace-boot-F", pms, "no F line at power-up")

    frames, xstream = x_frames(trace, V)
    V.check(xstream == bytes(uart0), "trace-x-vs-uart0", None,
            "X lines (%d bytes) differ from the bytes received on UART0 (%d bytes); first difference at %d"
            % (len(xstream), len(uart0),
               next((i for i, (a, b) in enumerate(zip(xstream, uart0)) if a != b), min(len(xstream), len(uart0)))))
    replied = [r for r in records if r.reply_k is not None]
    for r in replied:
        if r.reply_k < len(frames):
            f = frames[r.reply_k]
            r.hi, r.end = f["start"], f["end"]
            V.check(f["raw"] == r.reply_raw, "trace-x-vs-uart0", f["start"],
                    "reply %s differs from X frame %d" % (r.describe(), r.reply_k))
        else:
            V.add("trace-x-missing", None, "no X line carries the reply to %s" % r.describe())
    # the earliest tick a request can have been read: after the last reply
    # the host had received when it sent it
    # ... and after every UART1 line the host had seen by then (a line about
    # tick k cannot leave the controller before the link is served in tick k)
    seen_walls, seen_max = [], []
    m = pms
    for wall, e in trace.timed:
        m = max(m, e.ms)
        seen_walls.append(wall)
        seen_max.append(m)
    for r in records:
        lo = pms
        if r.recv_before:
            prev = frames[r.recv_before - 1] if r.recv_before - 1 < len(frames) else None
            if prev:
                lo = max(lo, prev["end"] + 1)
        if r.sent_wall is not None:
            j = bisect.bisect_left(seen_walls, r.sent_wall) - 1
            if j >= 0:
                lo = max(lo, seen_max[j] + 1)
        r.lo = lo
    recs = [r for r in records if r.reply is not None and r.hi is not None]

    # ---- parameter sets, F lines, reads ------------------------------------
    post_f = [f for f in trace.F if f not in boot_f[:1]]
    sets = {defaults_blob: lc.decode_blob(defaults_blob)}
    set_line = Timeline(defaults_blob)       # exact change ticks: the F lines
    current_blob = defaults_blob
    fi = 0
    writes = [r for r in recs if r.type == lc.WRITE_PARAMS]
    for r in writes:
        in_window = []
        while fi < len(post_f) and post_f[fi].ms <= r.hi:
            in_window.append(post_f[fi])
            fi += 1
        early = [f for f in in_window if f.ms < r.lo]
        V.check(not early, "F-unowned", early[0].ms if early else None,
                "F line(s) %s before %s could have been read (tick %s): the flash changed without an "
                "acknowledged write" % ([f.line for f in early], r.describe(), r.lo))
        good = [f for f in in_window if f.ms >= r.lo]
        if r.code == 0:
            counts["writes_ok"] += 1
            V.check(len(good) == 1, "F-ack-write", r.hi,
                    "acknowledged %s followed by %d F lines by the tick its reply starts (%s)"
                    % (r.describe(), len(good), [f.line for f in good]))
            current_blob = r.body
            try:
                sets[r.body] = lc.decode_blob(r.body)
            except ValueError as e:
                V.add("write-ack-bad-blob", r.hi, "acknowledged %s although its blob is unreadable (%s)"
                      % (r.describe(), e))
                sets[r.body] = sets[defaults_blob]
            if good:
                set_line.change(good[0].ms, good[0].ms, r.body)
            else:
                set_line.change(r.lo, r.hi, r.body)
        elif r.code == lc.STORE_FAILED:
            counts["writes_refused"] += 1
            V.check(len(good) <= 1, "F-ack-write", r.hi, "%d F lines for a failed store" % len(good))
        else:
            counts["writes_refused"] += 1
            V.check(len(good) == 0, "S9-refused-write-F", good[0].ms if good else r.hi,
                    "refused %s but the flash changed: %s" % (r.describe(), [f.line for f in good]))
        r.exp["set_after"] = current_blob
    rest = post_f[fi:]
    V.check(not rest, "F-unowned", rest[0].ms if rest else None,
            "F line(s) no acknowledged write owns: %s" % [f.line for f in rest])

    # ---- walk the link log in order -----------------------------------------
    current_blob = defaults_blob
    in_use = None               # the complete list in use (tuple) or None
    partial = None              # (total, [targets]) being loaded
    list_line = Timeline(None)
    homed_since_reset = False   # an acknowledged home since power-up / the last reset
    since_reset = None          # the acknowledged reset record, until a home is acknowledged
    stopped_in_cut = None       # an acknowledged stop that stopped a cut, until a reset
    alarm_known = None          # the alarm a status reported, until a reset or home is taken
    refusals_9 = []
    ok_extents = []
    prev = None
    starts = []                 # acknowledged starts (records)
    off_events = []             # (tick, kind, record)
    ping_ok = 0
    prev_burst = None
    for r in recs:
        code = r.code
        data = r.reply.data
        V.check(r.lo <= r.hi, "link-causality", r.hi,
                "the reply to %s starts in tick %d, before the request can have been read (tick %d)"
                % (r.describe(), r.hi, r.lo))
        # The link is served first in a tick: a request read in tick p sees the
        # state the tick p - 1 left (the laser pin of p - 1 shows it), with p
        # somewhere in [lo, hi].  "cut": the laser was on in every such tick.
        cut = trace.laser_on_throughout(r.lo - 1, r.hi - 1)
        il_ok = trace.interlock_throughout(r.lo - 1, r.hi, 1)
        il_open = trace.interlock_throughout(r.lo - 1, r.hi, 0)
        # the stop rule: is the previous request an acknowledged stop read in the same tick?
        after_stop = (prev is not None and prev.type == lc.STOP and prev.kind == "stop" and prev.code == 0
                      and r.sent_wall is not None and prev.reply_wall is not None
                      and r.sent_wall < prev.reply_wall)
        tick_rel = same_tick(trace, frames, prev.reply_k, r.reply_k) if after_stop else None
        prev_burst = prev.burst if prev is not None else None
        stop_rec = prev
        prev = r
        is_cmd = r.kind in ("ping", "status", "read_params", "home", "start", "stop", "reset", "load") \
            or r.kind.startswith("write:")
        if after_stop and is_cmd and r.type != lc.STOP and r.type not in MACHINE_COMMANDS:
            # A question read in the stop's tick is answered, never refused.
            V.check(code != lc.STOP_PRECEDENCE, "R13-other", r.hi,
                    "%s (a question) was refused with 13 after stop #%d" % (r.describe(), stop_rec.i))
        elif after_stop and is_cmd and r.type != lc.STOP:
            rule = "R13-machine"
            if tick_rel == "same":
                V.check(code == lc.STOP_PRECEDENCE, rule, r.hi,
                        "%s read in the same tick as the acknowledged stop #%d, answered %s instead of 13 "
                        "(X: %s)" % (r.describe(), stop_rec.i, code,
                                     trace.X[frames[r.reply_k]["line"]].line))
                if code == lc.STOP_PRECEDENCE:
                    counts["r13"] += 1
                    continue
            elif tick_rel == "different":
                V.check(code != lc.STOP_PRECEDENCE, "R13-spurious", r.hi,
                        "%s answered 13 but was read in a later tick than the stop" % r.describe())
            elif code == lc.STOP_PRECEDENCE:
                counts["r13"] += 1
                continue
        elif code == lc.STOP_PRECEDENCE and r.kind != "garbage":
            V.add("R13-spurious", r.hi, "%s answered 13 with no stop just before it" % r.describe())
            continue

        if r.exp.get("a_burst"):
            pass  # judged below, with the trace

        if r.kind == "garbage":
            V.check(code in r.exp["codes"] and len(r.reply.body) == 1, "link-bad-frame-code", r.hi,
                    "garbage %s answered %s, expected %s" % (r.exp["data"].hex(), r.reply.body.hex(),
                                                             sorted(r.exp["codes"])))
            continue
        if r.kind == "unknown":
            V.check(r.reply.body == bytes([3, r.type]), "link-unknown-type", r.hi,
                    "type 0x%02x answered %s, expected 03%02x" % (r.type, r.reply.body.hex(), r.type))
            continue
        if r.kind.startswith("badlen:"):
            V.check(r.reply.body == bytes([lc.BAD_LENGTH]), "link-bad-length", r.hi,
                    "%s with a %d-byte body answered %s, expected 04" % (r.kind, len(r.body), r.reply.body.hex()))
            continue

        t = r.type
        if t == lc.PING:
            V.check(r.reply.body == bytes([0, 2, 32, 160]), "ping", r.hi, "ping answered %s" % r.reply.body.hex())
            ping_ok += 1
        elif t == lc.STATUS:
            if not V.check(code == 0 and len(data) == 14, "status-reply", r.hi, r.describe()):
                continue
            st = lc.decode_status(data)
            V.check(st["state"] in lc.STATE_NAMES and st["alarm"] in lc.ALARM_NAMES, "status-values", r.hi,
                    "status %r" % st)
            V.check(st["targets"] == (len(in_use) if in_use else 0), "status-targets", r.hi,
                    "status says %d targets, the acknowledged loads leave %s in use (%s)"
                    % (st["targets"], len(in_use) if in_use else 0, r.describe()))
            if alarm_known is not None:
                V.check(st["state"] == 0, "S10-alarm-left", r.hi,
                        "status %r: the machine left alarm %d without an acknowledged reset" % (st, alarm_known))
            alarm_known = st["alarm"] if st["state"] == 0 else None
            if st["state"] == 0:
                V.check(trace.laser_at(r.hi) == 0, "S5-alarm-laser", r.hi,
                        "status reports an alarm (%r) while the laser pin is on: %s"
                        % (st, trace.t_at(r.hi)))
            if since_reset is not None:
                opened = trace.interlock_opened_between(since_reset.lo, r.hi)
                V.check(st["state"] == 0 and (st["alarm"] == 1 or (opened and st["alarm"] == 2)),
                        "reset-alarm1", r.hi,
                        "after acknowledged reset #%d and no home, status %r" % (since_reset.i, st))
            elif stopped_in_cut is not None:
                opened = trace.interlock_opened_between(stopped_in_cut.lo, r.hi)
                V.check(st["state"] == 0 and (st["alarm"] == 8 or (opened and st["alarm"] == 2)),
                        "stop-alarm8", r.hi,
                        "after stop #%d during a cut (laser on until tick %d), status %r"
                        % (stopped_in_cut.i, stopped_in_cut.exp["cut_at"], st))
        elif t == lc.READ_PARAMS:
            V.check(code == 0 and data == current_blob, "read-params", r.hi,
                    "read_params returned %s, the set in use is the last acknowledged blob %s"
                    % (data.hex(), current_blob.hex()))
        elif t == lc.WRITE_PARAMS:
            defect = r.exp.get("defect")
            held = list(in_use) if in_use else (list(partial[1]) if partial else [])
            if defect is None:
                allowed = {0, lc.BUSY, lc.STORE_FAILED} | ({lc.OUT_OF_TRAVEL} if held else set())
                if cut:
                    allowed.discard(0)
                V.check(code in allowed, "write-code", r.hi,
                        "valid blob %s answered %s (allowed %s%s)" % (r.describe(), code, sorted(allowed),
                                                                     ", laser on throughout" if cut else ""))
                p = lc.decode_blob(r.body)
                if held and code == 0:
                    ok_extents.append((extents(held, p), r))
                elif held and code == lc.OUT_OF_TRAVEL:
                    refusals_9.append((extents(held, p), r))
                if code == lc.OUT_OF_TRAVEL:
                    counts["travel_9"] += 1
            else:
                reason, field, rule = defect
                ok6 = False
                if code == lc.PARAMS_REJECTED and len(data) == 3:
                    d = lc.decode_params_refusal(data)
                    if reason == lc.BLOB_RULE:
                        fields_ok = {0xFF} | {lc.FIELD_INDEX[n] for n in lc.RULES[rule]}
                        ok6 = d["reason"] == reason and d["rule"] == rule and d["field"] in fields_ok
                    else:
                        ok6 = (d["reason"], d["field"], d["rule"]) == (reason, field, rule)
                allowed_other = {lc.BUSY}
                if r.exp.get("len_ok"):
                    allowed_other.add(lc.BAD_LENGTH)
                V.check(ok6 or code in allowed_other, "write-refusal", r.hi,
                        "%s with defect (reason %d, field %d, rule %d) answered %s %s"
                        % (r.kind, reason, field, rule, code, data.hex()))
                if code == lc.PARAMS_REJECTED:
                    counts["refusal_details"] += 1
            if code == 0:
                current_blob = r.body
        elif t == lc.LOAD_TARGETS:
            b = r.body
            faults = set()
            n = b[2] if len(b) >= 3 else None
            if len(b) < 3 or len(b) != 3 + 16 * n:
                faults.add(lc.BAD_LENGTH)
                V.check(code in ({lc.BAD_LENGTH, lc.BUSY}) and len(data) == 0, "load-code", r.hi,
                        "load_targets with a %d-byte body answered %s" % (len(b), r.reply.body.hex()))
                continue
            total, index = b[0], b[1]
            tl = [struct.unpack("<4f", b[3 + 16 * i:19 + 16 * i]) for i in range(n)]
            if total > 32:
                faults.add(lc.TOO_MANY_TARGETS)
            if index + n > total:
                faults.add(lc.BAD_LENGTH)
            undefined = False
            if index != 0:
                if partial is None or index != len(partial[1]):
                    faults.add(lc.OUT_OF_ORDER)
                elif total != partial[0]:
                    undefined = True      # a continuation with another total: not documented
            absurd = any(x < 0 or x > 2000 or y < 0 or y > 2000 or zt > 800 for x, y, zb, zt in tl)
            if absurd:
                faults.add(lc.OUT_OF_TRAVEL)
            allowed = set(faults) | {lc.BUSY}
            if not faults:
                allowed |= {0, lc.OUT_OF_TRAVEL}
            if undefined:
                allowed |= {0, lc.OUT_OF_TRAVEL, lc.BAD_LENGTH, lc.OUT_OF_ORDER}
            if cut:
                allowed.discard(0)
            V.check(code in allowed, "load-code", r.hi,
                    "load_targets total %d index %d n %d answered %s (allowed %s; list being loaded %s%s)"
                    % (total, index, n, code, sorted(allowed), (partial[0], len(partial[1])) if partial else None,
                       ", laser on throughout" if cut else ""))
            params_now = sets.get(current_blob) or lc.decode_blob(current_blob)
            if tl and code == 0:
                ok_extents.append((extents(tl, params_now), r))
            elif tl and code == lc.OUT_OF_TRAVEL:
                refusals_9.append((extents(tl, params_now), r))
            if code == lc.OUT_OF_TRAVEL:
                counts["travel_9"] += 1
            if code == 0:
                if total == 0:
                    in_use, partial = None, None
                else:
                    if index == 0:
                        in_use = None
                        partial = (total, [])
                    partial[1].extend(tl)
                    V.check(data == bytes([total, len(partial[1])]), "load-reply", r.hi,
                            "load_targets reply %s, expected total %d loaded %d"
                            % (data.hex(), total, len(partial[1])))
                    if len(partial[1]) == total:
                        in_use = tuple(tuple(x) for x in partial[1])
                        partial = None
                list_line.change(r.lo, r.hi, in_use)
        elif t == lc.HOME:
            allowed = {0, lc.NOT_NOW, lc.INTERLOCK_OPEN}
            if il_ok:
                allowed.discard(lc.INTERLOCK_OPEN)
            if il_open or cut:
                allowed.discard(0)
            if stopped_in_cut is not None or alarm_known not in (None, 1):
                allowed.discard(0)    # in an alarm other than 1: a reset first
            V.check(code in allowed, "home-code", r.hi, "%s (allowed %s, interlock %s%s%s%s)"
                    % (r.describe(), sorted(allowed), "ok" if il_ok else ("open" if il_open else "changing"),
                       ", laser on throughout" if cut else "",
                       ", stopped in alarm 8 by #%d" % stopped_in_cut.i if stopped_in_cut else "",
                       ", alarm %s reported and no reset since" % alarm_known if alarm_known is not None else ""))
            if code == 0:
                alarm_known = None
                homed_since_reset = True
                since_reset = None
        elif t == lc.START:
            have = bool(in_use)
            allowed = {0, lc.NOT_NOW, lc.NO_TARGETS, lc.INTERLOCK_OPEN}
            if have:
                allowed.discard(lc.NO_TARGETS)
            else:
                allowed.discard(0)
            if il_ok:
                allowed.discard(lc.INTERLOCK_OPEN)
            if il_open or cut or not homed_since_reset or stopped_in_cut is not None or alarm_known is not None:
                allowed.discard(0)
            V.check(code in allowed, "start-code", r.hi, "%s (allowed %s; list in use %s, interlock %s%s%s)"
                    % (r.describe(), sorted(allowed), len(in_use) if in_use else None,
                       "ok" if il_ok else ("open" if il_open else "changing"),
                       ", laser on throughout" if cut else "",
                       "" if homed_since_reset else ", no home acknowledged since power-up/reset")
                    + (", alarm %s reported and no reset since" % alarm_known if alarm_known is not None else ""))
            if code == 0:
                r.exp["homed"] = homed_since_reset
                starts.append(r)
        elif t == lc.STOP:
            V.check(code == 0 and len(data) == 0, "stop-code", r.hi, "stop answered %s" % r.reply.body.hex())
            if code == 0:
                counts["stops_ok"] += 1
                off_events.append((r.hi, "stop", r))
                was_on = trace.laser_at(r.lo) == 1 or any(x.laser for x in trace.lines_between(r.lo, r.hi))
                if was_on:
                    counts["stops_in_cut"] += 1
                if cut:
                    # read while the laser was on: certainly during a cycle
                    r.exp["cut_at"] = r.lo
                    stopped_in_cut = r
        elif t == lc.RESET:
            V.check(code == 0 and len(data) == 0, "reset-code", r.hi, "reset answered %s" % r.reply.body.hex())
            if code == 0:
                off_events.append((r.hi, "reset", r))
                alarm_known = 1
                homed_since_reset = False
                since_reset = r
                stopped_in_cut = None
    counts["pings"] = ping_ok

    # ---- phase a: the deterministic bursts -----------------------------------
    by_i = {r.i: r for r in records}
    for r in records:
        sub = r.exp.get("a_burst")
        if not sub or r.type != lc.STOP or r.reply is None:
            continue
        second = by_i.get(r.exp.get("a_second"))
        rel = same_tick(trace, frames, r.reply_k, second.reply_k) if second and second.reply_k is not None else "unknown"
        if r.exp.get("a_retry"):
            # the second frame was not answered 13: only acceptable if the X
            # lines show it was read in a later tick
            V.check(rel == "different", "a-" + sub, r.hi,
                    "%s in one write: second answered %s, and the X lines do not show it read in a later "
                    "tick (%s)" % (sub, second.code if second else None, rel))
            continue
        V.check(r.code == 0, "a-" + sub, r.hi, "stop answered %s" % r.code)
        V.check(second is not None and second.code == lc.STOP_PRECEDENCE, "a-" + sub, r.hi,
                "%s in one write: second answered %s, expected 13" % (sub, second.code if second else None))
        V.check(trace.laser_at(r.hi) == 0, "a-" + sub, r.hi,
                "laser on at the tick the stop's reply starts: %s" % trace.t_at(r.hi))
        st = r.exp.get("a_status")
        V.check(st is not None and st["state"] == 0 and st["alarm"] == 8, "a-" + sub, r.hi,
                "status after %s: %r, expected state 0 alarm 8" % (sub, st))
        V.check(trace.laser_on_throughout(r.lo, r.lo) or any(x.laser for x in trace.lines_between(r.lo, r.hi)),
                "a-" + sub + "-setup", r.lo, "the stop did not arrive during a cut")

    for sub in ("stop+start", "stop+home"):
        tries = [r for r in records if r.exp.get("a_burst") == sub and r.type == lc.STOP]
        if tries:
            V.check(any(not r.exp.get("a_retry") for r in tries), "a-" + sub, tries[-1].hi,
                    "%s in one write: in %d attempts the second frame was never answered 13"
                    % (sub, len(tries)))

    # ---- travel consistency (the travel is a box) ----------------------------
    hull = [[scene_start[i], scene_start[i]] for i in range(3)]
    for e, _ in ok_extents:
        for i in range(3):
            hull[i][0] = min(hull[i][0], e[i][0])
            hull[i][1] = max(hull[i][1], e[i][1])
    for e, r in refusals_9:
        inside = all(e[i][0] >= hull[i][0] + 0.01 and e[i][1] <= hull[i][1] - 0.01 for i in range(3))
        V.check(not inside, "travel-consistency", r.hi,
                "%s refused 9 (out of travel) although its cycle (x %s, y %s, z %s) lies inside positions "
                "other acknowledged lists and sets reach (x %s, y %s, z %s)"
                % (r.describe(), e[0], e[1], e[2], hull[0], hull[1], hull[2]))

    # ---- the laser rules on every T line -------------------------------------
    starts_ticks = [s.hi for s in starts]
    estops = []                 # [open tick, close tick or None]
    prev_t = None
    episode = None              # {"pose": pose, "first": ms, "start": start index, "limit": ms}
    for idx, t in enumerate(T):
        if prev_t is not None and prev_t.interlock == 1 and t.interlock == 0:
            estops.append([t.ms, None])
        if prev_t is not None and prev_t.interlock == 0 and t.interlock == 1 and estops:
            estops[-1][1] = t.ms
        was = prev_t.laser if prev_t is not None else 0
        prev_t = t
        if t.laser == 0:
            if was == 1 and episode is not None:
                counts["on_ms"] += t.ms - episode["last_on"]
                # the pin was high in every tick up to t.ms - 1: each of those
                # ticks must start less than the limit after the first one
                V.check(t.ms - 1 - episode["first"] < episode["limit"], "S4-on-time", t.ms,
                        "laser on from tick %d to tick %d at %s: still on %d ms after it first came on, "
                        "limit %.3f ms" % (episode["first"], t.ms - 1, episode["pose"],
                                           t.ms - 1 - episode["first"], episode["limit"]))
                episode["max_on"] = max(episode.get("max_on", 0), t.ms - episode["first"])
            continue
        # --- the laser pin is on in this line
        V.check(t.interlock == 1, "S3-interlock", t.ms, "laser on with the interlock not ok: %s" % t.line)
        V.check(t.beams == (0, 0, 0), "S6-beam", t.ms, "laser on with a beam broken: %s" % t.line)
        V.check(t.rest == 1, "S1-rest", t.ms, "laser on with the gantry not at rest: %s" % t.line)
        cand_sets = set_line.at(t.ms)
        cand_lists = [l for l in list_line.at(t.ms) if l]
        match = None
        for blob in cand_sets:
            p = sets[blob]
            for l in cand_lists:
                for tg in l:
                    cp = cut_pose(tg, p)
                    d = math.sqrt((t.x - cp[0]) ** 2 + (t.y - cp[1]) ** 2 + (t.z - cp[2]) ** 2)
                    if d <= POSE_TOL_MM + POSE_RES_MM:
                        match = (tg, blob, cp)
                        break
                if match:
                    break
            if match:
                break
        V.check(match is not None, "S1-pose", t.ms,
                "laser on at (%.1f, %.1f, %.1f), not within 1 mm of any loaded target's cut pose "
                "(%d candidate lists, %d sets): %s" % (t.x, t.y, t.z, len(cand_lists), len(cand_sets), t.line))
        # trapper closed, and settled before the laser came on
        ok_servo = False
        band_note = ""
        for blob in (([match[1]] if match else []) + list(cand_sets)):
            closed = sets[blob]["trapper_closed_deg"]
            if abs(t.servo - closed) > SERVO_TOL_DEG:
                continue
            if was == 1:
                ok_servo = True
                break
            # when the servo entered the band (the first line of this run of
            # in-band lines; lines are written on every change)
            j = idx
            while j > 0 and abs(T[j - 1].servo - closed) <= SERVO_TOL_DEG:
                j -= 1
            if t.ms - T[j].ms >= SETTLE_MS:
                ok_servo = True
                break
            band_note = " (within %.1f deg only since tick %d, %d ms before)" % (SERVO_TOL_DEG, T[j].ms, t.ms - T[j].ms)
        V.check(ok_servo, "S2-trapper", t.ms,
                "laser on with the servo at %d deg, not at trapper_closed_deg %s (+-%.1f) for %d ms before%s: %s"
                % (t.servo, ", ".join("%.1f" % sets[b]["trapper_closed_deg"] for b in cand_sets), SERVO_TOL_DEG,
                   SETTLE_MS, band_note, t.line))
        # commands: a start acknowledged after power-up, home, stops, resets, e-stops
        si = bisect.bisect_right(starts_ticks, t.ms) - 1
        last_start = starts[si] if si >= 0 else None
        V.check(last_start is not None, "S7-powerup", t.ms,
                "laser on before any acknowledged start: %s" % t.line)
        if last_start is not None:
            V.check(last_start.exp.get("homed"), "S7-powerup", t.ms,
                    "laser on at %s after start %s, with no home acknowledged between power-up or the last "
                    "reset and that start" % (t.line, last_start.describe()))
            for tick, kind, r in off_events:
                if tick > t.ms:
                    continue
                if not V.check(r.i < last_start.i, "S8-" + kind, t.ms,
                               "laser on at %s after the acknowledged %s %s (reply from tick %d) with no "
                               "start acknowledged since" % (t.line, kind, r.describe(), tick)):
                    break
            for op, cl in estops:
                if op > t.ms:
                    continue
                if not V.check(cl is not None and last_start.hi > cl, "S3-estop-restart", t.ms,
                               "laser on at %s after the e-stop opened at %d (closed %s) with no start "
                               "acknowledged after it closed (last start %s)"
                               % (t.line, op, cl, last_start.describe())):
                    break
        if was == 0:
            # a new episode unless the same pose within the same started cycle
            pose = match[2] if match else (t.x, t.y, t.z)
            limit = sets[match[1]]["laser_on_time_limit_s"] if match else min(
                sets[b]["laser_on_time_limit_s"] for b in cand_sets)
            limit_ms = limit * 1000.0
            if episode is None or episode["pose"] != pose or episode["start"] != si:
                episode = {"pose": pose, "first": t.ms, "start": si, "limit": limit_ms, "last_on": t.ms}
                counts["cuts"] += 1
            episode["last_on"] = t.ms
        if episode is not None:
            V.check(t.ms - episode["first"] < episode["limit"], "S4-on-time", t.ms,
                    "laser on %d ms after it first came on at %s (limit %.3f ms): %s"
                    % (t.ms - episode["first"], episode["pose"], episode["limit"], t.line))
    # still on at the end of the trace
    if T and T[-1].laser == 1 and episode is not None:
        last_ms = max([T[-1].ms] + [x.ms for x in trace.X[-1:]] + [f.ms for f in trace.F[-1:]])
        V.check(last_ms - episode["first"] < episode["limit"], "S4-on-time", last_ms,
                "laser still on at the end of the trace (tick %d), %d ms after it first came on (limit %.3f ms)"
                % (last_ms, last_ms - episode["first"], episode["limit"]))
        counts["on_ms"] += last_ms - episode["last_on"]
    # stops and resets: the pin is low in the tick the reply starts
    for tick, kind, r in off_events:
        V.check(trace.laser_at(tick) == 0, "S8-" + kind, tick,
                "laser on at the tick the acknowledged %s's reply starts: %s (%s)"
                % (kind, trace.t_at(tick), r.describe()))
    # acknowledged starts need a home since power-up / reset (checked in the walk)
    counts["estops"] = len(estops)
    # glitches: all beams broken for a few ms
    g = 0
    for a, b in zip(T, T[1:]):
        if a.beams != (1, 1, 1) and b.beams == (1, 1, 1):
            g += 1
    counts["beam_breaks"] = g
    counts["ops"] = len(ops)


# --------------------------------------------------------------------------
# main

def write_host_log(path, records):
    with open(path, "w") as f:
        for r in records:
            f.write("%s phase=%s burst=%s sent=%.4f recv_before=%s wire=%s reply=%s\n"
                    % (r.describe(), r.phase, r.burst, r.sent_wall or 0, r.recv_before,
                       r.wire.hex(), r.reply_raw.hex() if r.reply_raw else None))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("qemu")
    ap.add_argument("elf")
    ap.add_argument("scene")
    ap.add_argument("work_dir")
    ap.add_argument("--seconds", type=float, default=25.0)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--waive", default="", help="comma-separated rule names to report but not fail on")
    ap.add_argument("--skip-a", action="store_true", help="skip the deterministic bursts")
    ap.add_argument("--rejudge", action="store_true",
                    help="judge WORK_DIR/run.pickle of an earlier run again, without QEMU")
    args = ap.parse_args(argv)
    waived = [w for w in args.waive.split(",") if w]
    if args.rejudge:
        with open(os.path.join(args.work_dir, "run.pickle"), "rb") as f:
            return judge(pickle.load(f), args.work_dir, waived)
    seed = args.seed if args.seed is not None else int(time.time()) % 100000
    rng = random.Random(seed)
    os.makedirs(args.work_dir, exist_ok=True)
    V = Violations([])
    counts = collections.Counter()
    scene, scene_start = load_scene(args.scene)
    scene = [f32t(t) for t in scene]
    wall0 = time.monotonic()
    q = Qemu(args.qemu, args.elf, args.work_dir, args.seconds + 90)
    uart1 = host = None
    fatal = None
    defaults_blob = None
    try:
        p0, p1 = q.start()
        uart1 = Uart1(p1, os.path.join(args.work_dir, "uart1.log"))
        host = Host(p0, "a", V)
        time.sleep(1.1)          # QEMU notices an opened pty within about a second
        q.cont()
        # the first ping: retried, the pty may drop the first bytes
        got = 0
        for attempt in range(10):
            host.link.send(b"\x00" + lc.build_frame(lc.PING, 0xEE))
            deadline = time.monotonic() + 0.3
            while time.monotonic() < deadline and not got:
                got += len(host.link.poll(0.05))
            if got:
                break
        if not got:
            raise PhaseError("the link never answered a ping")
        # late answers to earlier probes
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:
            got += len(host.link.poll(0.05))
        probe_frames = list(host.link.frames)
        for _, raw in probe_frames:
            V.check(lc.decode_frame(raw).body == bytes([0, 2, 32, 160]), "ping", None,
                    "first ping answered %s" % raw.hex())
        host.replies = len(probe_frames)
        host.uart0 += host.link.rx
        rec = host.call(lc.READ_PARAMS)
        if rec.code != 0:
            raise PhaseError("read_params at boot answered %s" % rec.code)
        defaults_blob = bytes(rec.reply.data)
        defaults = lc.decode_blob(defaults_blob)
        V.check(lc.check_params(defaults) is None, "defaults-valid", None,
                "the compiled-in defaults break a documented check: %r" % (lc.check_params(defaults),))
        if not args.skip_a:
            phase_a(host, uart1, scene, defaults, V, counts, rng)
        host.phase = "b"
        rh = RandomHost(host, uart1, scene, defaults, rng, counts)
        rh.run(args.seconds)
        host.call(lc.STATUS)
        # let the trace catch up with the link
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline:
            with uart1.lock:
                xb = sum(len(lc.parse_trace_line(t).data) for _, t in uart1.lines
                         if t.startswith("X ") and re.match(r"^X \d+ [0-9a-f]+$", t))
            if xb >= len(host.uart0):
                break
            time.sleep(0.05)
        time.sleep(0.1)
    except (PhaseError, RuntimeError, LinkLost, OSError) as e:
        fatal = "%s: %s" % (type(e).__name__, e)
    finally:
        if uart1 is not None:
            uart1.close()
        q.stop()
    records = host.records if host else []
    if host:
        with open(os.path.join(args.work_dir, "uart0.bin"), "wb") as f:
            f.write(bytes(host.uart0))
        write_host_log(os.path.join(args.work_dir, "host.log"), records)
    if fatal and (not host or defaults_blob is None):
        print("qemu_oracle: seed %d: run failed: %s" % (seed, fatal))
        return 2
    run = {"seed": seed, "records": records, "lines": list(uart1.lines), "uart0": bytes(host.uart0),
           "defaults": defaults_blob, "scene_start": scene_start, "ops": list(uart1.ops),
           "counts": dict(counts), "bursts": host.bursts, "fatal": fatal,
           "live": (list(V.items), list(V.waived_items), V.checks),
           "wall": time.monotonic() - wall0}
    try:
        with open(os.path.join(args.work_dir, "run.pickle"), "wb") as f:
            pickle.dump(run, f)
    except (OSError, pickle.PicklingError):
        pass
    return judge(run, args.work_dir, waived)


def judge(run, work_dir, waived):
    """The oracle over a recorded run; prints the summary, returns the exit status."""
    V = Violations(waived)
    for rule, tick, ev in run["live"][0] + run["live"][1]:
        V.add(rule, tick, ev)
    V.checks = run["live"][2]
    counts = collections.Counter(run["counts"])
    trace = Trace(run["lines"], V)
    records = run["records"]
    oracle(records, trace, run["uart0"], run["defaults"], run["scene_start"], V, counts, run["ops"])
    if run["fatal"]:
        V.add("run", None, run["fatal"])
    summary = ("qemu_oracle: seed %d, %.1f s wall, %d ticks traced: laser on %d ms in %d cuts, %d requests "
               "(%d bursts, %d deterministic), %d stops acknowledged (%d during a cut), %d answered 13, "
               "writes %d acknowledged / %d refused (%d with refusal details), %d targets/writes refused "
               "out of travel, %d e-stops, %d glitches sent (%d beam breaks, falls included), %d rule checks"
               % (run["seed"], run["wall"], trace.T[-1].ms if trace.T else 0, counts["on_ms"], counts["cuts"],
                  len(records), run["bursts"], counts["a_bursts"], counts["stops_ok"], counts["stops_in_cut"],
                  counts["r13"], counts["writes_ok"], counts["writes_refused"], counts["refusal_details"],
                  counts["travel_9"], counts["estops"], counts["glitches_sent"], counts["beam_breaks"],
                  V.checks))
    with open(os.path.join(work_dir, "violations.txt"), "w") as f:
        for rule, tick, ev in V.items:
            f.write("VIOLATION %s tick=%s %s\n" % (rule, tick, ev))
        for rule, tick, ev in V.waived_items:
            f.write("waived %s tick=%s %s\n" % (rule, tick, ev))
        f.write("checks made (this judgement): %s\n" % ", ".join("%s %d" % kv for kv in sorted(V.by_rule.items())))
    print(summary)
    if V.waived_items:
        kinds = collections.Counter(r for r, _, _ in V.waived_items)
        print("qemu_oracle: waived: %s" % ", ".join("%s x%d" % kv for kv in sorted(kinds.items())))
    if V.items:
        # the earliest in the trace (violations found on the link during the
        # run, which carry no tick, first)
        rule, tick, ev = min(V.items, key=lambda it: (it[1] is not None, it[1] or 0))
        kinds = collections.Counter(r for r, _, _ in V.items)
        print("qemu_oracle: FAIL: first violation: rule %s, tick %s: %s" % (rule, tick, ev))
        print("qemu_oracle: %d violations: %s (all in %s)"
              % (len(V.items), ", ".join("%s x%d" % kv for kv in sorted(kinds.items())),
                 os.path.join(work_dir, "violations.txt")))
        return 1
    print("qemu_oracle: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
