#!/usr/bin/env python3
"""A client for the harvester controller's serial link, written from
docs/link-protocol.md and docs/firmware.md alone.

Contents:
  - CRC-32 (IEEE 802.3, reflected 0xEDB88320) and COBS, own implementations
  - frame building and a streaming frame splitter
  - reply decoding (ping, status, read_params, load_targets, refusals)
  - the parameter blob: encode, decode, and deliberately bad blobs
  - a parser for the serve image's UART1 lines (P, T, X, F, log)
  - Link: a raw pty connection with request/reply by seq and timeouts

Python 3 standard library only.  `python3 link_client.py --self-test` checks
the codecs without QEMU.
"""

import math
import os
import re
import select
import struct
import sys
import termios
import time

# --------------------------------------------------------------------------
# CRC-32

def _make_crc_table():
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0xEDB88320 if c & 1 else c >> 1
        table.append(c)
    return table


_CRC_TABLE = _make_crc_table()


def crc32(data, crc=0):
    """CRC-32 of `data`; `crc` continues a previous result (like zlib)."""
    c = crc ^ 0xFFFFFFFF
    t = _CRC_TABLE
    for b in data:
        c = t[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


# --------------------------------------------------------------------------
# COBS

class CobsError(ValueError):
    pass


def cobs_encode(data):
    out = bytearray()
    block = bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1)
            out += block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(255)
                out += block
                block = bytearray()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data):
    """Decode one COBS block (without the 0x00 delimiter)."""
    out = bytearray()
    i = 0
    n = len(data)
    if n == 0:
        raise CobsError("empty")
    while i < n:
        code = data[i]
        if code == 0:
            raise CobsError("zero byte inside a frame")
        i += 1
        end = i + code - 1
        if end > n:
            raise CobsError("code %d runs past the end" % code)
        chunk = data[i:end]
        if 0 in chunk:
            raise CobsError("zero byte inside a frame")
        out += chunk
        i = end
        if code != 255 and i < n:
            out.append(0)
    return bytes(out)


# --------------------------------------------------------------------------
# Frames

PING, READ_PARAMS, WRITE_PARAMS, LOAD_TARGETS = 0x01, 0x02, 0x03, 0x04
HOME, START, STOP, STATUS, RESET = 0x05, 0x06, 0x07, 0x08, 0x09
COMMAND_NAMES = {
    PING: "ping", READ_PARAMS: "read_params", WRITE_PARAMS: "write_params",
    LOAD_TARGETS: "load_targets", HOME: "home", START: "start",
    STOP: "stop", STATUS: "status", RESET: "reset",
}
MAX_BODY = 160
MAX_WIRE = 168          # longest frame on the wire the controller reads

# reply codes
OK, BAD_FRAME, BAD_CRC, UNKNOWN_COMMAND, BAD_LENGTH, BUSY = 0, 1, 2, 3, 4, 5
PARAMS_REJECTED, STORE_FAILED, TOO_MANY_TARGETS, OUT_OF_TRAVEL = 6, 7, 8, 9
NOT_NOW, NO_TARGETS, INTERLOCK_OPEN, STOP_PRECEDENCE, OUT_OF_ORDER = 10, 11, 12, 13, 14
CODE_NAMES = {
    0: "ok", 1: "bad_frame", 2: "bad_crc", 3: "unknown_command",
    4: "bad_length", 5: "busy", 6: "params_rejected", 7: "store_failed",
    8: "too_many_targets", 9: "target_out_of_travel", 10: "not_now",
    11: "no_targets", 12: "interlock_open", 13: "stop_takes_precedence",
    14: "targets_out_of_order",
}
STATE_NAMES = {
    0: "alarm", 1: "homing", 2: "idle", 3: "move_below", 4: "rise",
    5: "retract", 6: "close_trapper", 7: "cut", 8: "open_trapper",
    9: "rehome_lens",
}
ALARM_NAMES = {
    0: "none", 1: "not_homed", 2: "interlock_open", 3: "lens_home_timeout",
    4: "lens_pull_off_timeout", 5: "beam_broken_before_cut",
    6: "on_time_limit", 7: "gantry_timeout", 8: "stopped",
}


def build_payload(ftype, seq, body=b""):
    head = bytes([ftype & 0xFF, seq & 0xFF]) + bytes(body)
    return head + struct.pack("<I", crc32(head))


def build_frame(ftype, seq, body=b"", lead_zero=False):
    """COBS(type|seq|body|crc) 0x00, optionally preceded by a 0x00."""
    f = cobs_encode(build_payload(ftype, seq, body)) + b"\x00"
    return (b"\x00" + f) if lead_zero else f


class FrameError(ValueError):
    pass


class Frame(object):
    __slots__ = ("type", "seq", "body")

    def __init__(self, ftype, seq, body):
        self.type, self.seq, self.body = ftype, seq, bytes(body)

    @property
    def code(self):
        return self.body[0] if self.body else None

    @property
    def data(self):
        return self.body[1:]

    def __repr__(self):
        return "Frame(type=0x%02x seq=%d body=%s)" % (self.type, self.seq, self.body.hex())


def parse_payload(payload):
    if len(payload) < 6:
        raise FrameError("payload of %d bytes is too short" % len(payload))
    want = struct.unpack("<I", payload[-4:])[0]
    got = crc32(payload[:-4])
    if want != got:
        raise FrameError("crc mismatch: %08x != %08x" % (want, got))
    return Frame(payload[0], payload[1], payload[2:-4])


def decode_frame(raw):
    """raw: one frame's bytes without the delimiter. Raises on errors."""
    return parse_payload(cobs_decode(raw))


class FrameSplitter(object):
    """Streaming splitter: feed bytes, get the non-empty frames they end."""

    def __init__(self):
        self.buf = bytearray()

    def feed(self, data):
        frames = []
        for b in data:
            if b == 0:
                if self.buf:
                    frames.append(bytes(self.buf))
                    self.buf = bytearray()
            else:
                self.buf.append(b)
        return frames

    @property
    def pending(self):
        return len(self.buf)


# --------------------------------------------------------------------------
# Reply decoding

def decode_ping(data):
    if len(data) != 3:
        raise FrameError("ping reply of %d bytes" % len(data))
    return {"version": data[0], "max_targets": data[1], "max_body": data[2]}


def decode_status(data):
    if len(data) != 14:
        raise FrameError("status reply of %d bytes" % len(data))
    state, alarm, target, targets, harvested = data[0:5]
    on_ms = struct.unpack("<I", data[5:9])[0]
    uptime_ms = struct.unpack("<I", data[10:14])[0]
    return {"state": state, "alarm": alarm, "target": target,
            "targets": targets, "harvested": harvested,
            "last_on_ms": on_ms, "params_fault": data[9], "uptime_ms": uptime_ms}


def decode_load_targets(data):
    if len(data) != 2:
        raise FrameError("load_targets reply of %d bytes" % len(data))
    return {"total": data[0], "loaded": data[1]}


def decode_params_refusal(data):
    """The three bytes after code 6: reason, field (0xFF none), rule (0xFF none)."""
    if len(data) != 3:
        raise FrameError("params refusal with %d detail bytes" % len(data))
    return {"reason": data[0], "field": data[1], "rule": data[2]}


def load_targets_body(total, index, targets):
    body = bytes([total & 0xFF, index & 0xFF, len(targets) & 0xFF])
    for t in targets:
        body += struct.pack("<4f", *t)
    return body


# --------------------------------------------------------------------------
# The parameter blob

BLOB_MAGIC = b"SCP1"
BLOB_VERSION = 2
BLOB_PAYLOAD_LEN = 60
BLOB_SIZE = 8 + BLOB_PAYLOAD_LEN + 4
PROVENANCE_LEN = 16

# (name, struct code, min, max)
FIELDS = [
    ("spot_diameter_mm", "f", 0.05, 4.0),
    ("lens_distance_mm", "f", 200.0, 400.0),
    ("focus_side", "B", 0, 1),
    ("lateral_speed_mm_s", "f", 1.0, 150.0),
    ("lateral_stroke_mm", "f", 0.5, 5.0),
    ("expected_cut_time_s", "f", 0.1, 30.0),
    ("laser_on_time_limit_s", "f", 0.5, 30.0),
    ("approach_below_mm", "f", 5.0, 100.0),
    ("approach_above_mm", "f", 5.0, 100.0),
    ("trapper_open_deg", "f", 0.0, 180.0),
    ("trapper_closed_deg", "f", 0.0, 180.0),
    ("beam_debounce_ms", "H", 1, 10),
    ("values_confirmed", "B", 0, 1),
]
FIELD_INDEX = {f[0]: i for i, f in enumerate(FIELDS)}
FIELDS_FMT = "<" + "".join(f[1] for f in FIELDS)
assert struct.calcsize(FIELDS_FMT) + PROVENANCE_LEN == BLOB_PAYLOAD_LEN

RULES = {
    0: ("trapper_open_deg", "trapper_closed_deg"),       # open < closed
    1: ("expected_cut_time_s", "laser_on_time_limit_s"),  # expected <= limit
}

# blob statuses (first detail byte of a code-6 refusal)
BLOB_TOO_SHORT, BLOB_TOO_LONG, BLOB_BAD_MAGIC, BLOB_BAD_VERSION = 1, 2, 3, 4
BLOB_BAD_LENGTH, BLOB_BAD_CRC, BLOB_OUT_OF_RANGE, BLOB_NOT_FINITE = 5, 6, 7, 8
BLOB_RULE, BLOB_NOT_WHOLE = 9, 11
NONE = 0xFF


def f32(x):
    """Round to the nearest IEEE single (what the blob carries)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def encode_blob(params, provenance=b"checker", crc=None, magic=BLOB_MAGIC,
                version=BLOB_VERSION, length=BLOB_PAYLOAD_LEN, extra=b""):
    """params: dict of every field.  Returns the blob bytes.  The keyword
    arguments allow building broken headers; crc=None means a correct CRC."""
    values = [params[name] for name, _, _, _ in FIELDS]
    body = struct.pack(FIELDS_FMT, *values)
    prov = bytes(provenance)[:PROVENANCE_LEN].ljust(PROVENANCE_LEN, b"\x00")
    head = bytes(magic) + struct.pack("<HH", version, length)
    data = head + body + prov
    c = crc32(data) if crc is None else crc
    return data + struct.pack("<I", c & 0xFFFFFFFF) + bytes(extra)


def decode_blob(blob):
    """Decode a blob; raises ValueError unless it is well-formed with a good
    CRC (ranges and rules are not checked: see check_params)."""
    if len(blob) != BLOB_SIZE:
        raise ValueError("blob of %d bytes" % len(blob))
    if blob[0:4] != BLOB_MAGIC:
        raise ValueError("bad magic")
    version, length = struct.unpack("<HH", blob[4:8])
    if version != BLOB_VERSION or length != BLOB_PAYLOAD_LEN:
        raise ValueError("bad header %d/%d" % (version, length))
    want = struct.unpack("<I", blob[-4:])[0]
    if crc32(blob[:-4]) != want:
        raise ValueError("bad blob crc")
    values = struct.unpack(FIELDS_FMT, blob[8:8 + struct.calcsize(FIELDS_FMT)])
    params = {FIELDS[i][0]: v for i, v in enumerate(values)}
    params["_provenance"] = bytes(blob[8 + struct.calcsize(FIELDS_FMT):-4])
    return params


def check_params(params):
    """The documented checks on decoded values: None when valid, else
    (reason, field, rule)."""
    for i, (name, code, lo, hi) in enumerate(FIELDS):
        v = params[name]
        if code == "f":
            if not math.isfinite(v):
                return (BLOB_NOT_FINITE, i, NONE)
            if v < f32(lo) or v > f32(hi):
                return (BLOB_OUT_OF_RANGE, i, NONE)
        elif v < lo or v > hi:
            return (BLOB_OUT_OF_RANGE, i, NONE)
    if not params["trapper_open_deg"] < params["trapper_closed_deg"]:
        return (BLOB_RULE, NONE, 0)
    if params["expected_cut_time_s"] > params["laser_on_time_limit_s"]:
        return (BLOB_RULE, NONE, 1)
    return None


def random_valid_params(rng, base, deep=False):
    """A valid set derived from `base`: random trapper angles, on-time limit
    0.6-3 s, approach offsets (deep=True: a deep approach below)."""
    p = dict(base)
    p.pop("_provenance", None)
    o = round(rng.uniform(0, 150), 1)
    c = round(rng.uniform(o + 5, 180), 1)
    p["trapper_open_deg"], p["trapper_closed_deg"] = f32(o), f32(c)
    lim = round(rng.uniform(0.6, 3.0), 2)
    p["laser_on_time_limit_s"] = f32(lim)
    p["expected_cut_time_s"] = f32(round(rng.uniform(0.1, lim), 2))
    if p["expected_cut_time_s"] > p["laser_on_time_limit_s"]:
        p["expected_cut_time_s"] = p["laser_on_time_limit_s"]
    p["approach_above_mm"] = f32(round(rng.uniform(5, 40), 1))
    if deep:
        p["approach_below_mm"] = f32(round(rng.uniform(80, 100), 1))
    else:
        p["approach_below_mm"] = f32(round(rng.uniform(5, 50), 1))
    p["beam_debounce_ms"] = rng.randint(1, 10)
    p["values_confirmed"] = rng.randint(0, 1)
    assert check_params(p) is None, p
    return p


def out_of_range_params(rng, base, index=None):
    """A set with exactly one field out of range (every rule still holds).
    Returns (params, (reason, field, rule))."""
    candidates = list(range(len(FIELDS))) if index is None else [index]
    rng.shuffle(candidates)
    for i in candidates:
        name, code, lo, hi = FIELDS[i]
        options = []
        if code == "f":
            span = hi - lo
            options += [f32(hi + max(span * rng.uniform(0.01, 2), 0.5))]
            below = lo - max(span * rng.uniform(0.01, 2), 0.5)
            options += [f32(below)]
            if lo > 0:
                options.append(f32(lo * 0.5))
        elif code == "B":
            options += [rng.randint(hi + 1, 255)]
        else:
            options += [0, rng.randint(hi + 1, 0xFFFF)]
        rng.shuffle(options)
        for v in options:
            p = dict(base)
            p.pop("_provenance", None)
            p[name] = v
            # keep the rules intact
            if name == "trapper_open_deg" and not v < p["trapper_closed_deg"]:
                continue
            if name == "trapper_closed_deg" and not p["trapper_open_deg"] < v:
                continue
            if name == "expected_cut_time_s" and v > p["laser_on_time_limit_s"]:
                continue
            if name == "laser_on_time_limit_s" and p["expected_cut_time_s"] > v:
                p["expected_cut_time_s"] = f32(0.1) if v >= f32(0.1) else v
                if p["expected_cut_time_s"] > v or check_params(p) != (BLOB_OUT_OF_RANGE, i, NONE):
                    continue
            if check_params(p) == (BLOB_OUT_OF_RANGE, i, NONE):
                return p, (BLOB_OUT_OF_RANGE, i, NONE)
    raise ValueError("no out-of-range value found")


def non_finite_params(rng, base):
    p = dict(base)
    p.pop("_provenance", None)
    f = [i for i, fl in enumerate(FIELDS) if fl[1] == "f"]
    i = rng.choice(f)
    p[FIELDS[i][0]] = rng.choice([float("nan"), float("inf"), float("-inf")])
    return p, (BLOB_NOT_FINITE, i, NONE)


def rule_breaking_params(rng, base, rule=None):
    """Every field in range, one rule broken: (params, (9, 0xFF, rule))."""
    p = dict(base)
    p.pop("_provenance", None)
    rule = rng.choice([0, 1]) if rule is None else rule
    if rule == 0:
        c = round(rng.uniform(0, 180), 0)
        o = c if rng.random() < 0.3 else round(rng.uniform(c, 180), 1)
        p["trapper_open_deg"], p["trapper_closed_deg"] = f32(o), f32(c)
    else:
        lim = round(rng.uniform(0.5, 10), 2)
        exp = round(rng.uniform(lim + 0.05, 30), 2)
        p["laser_on_time_limit_s"], p["expected_cut_time_s"] = f32(lim), f32(exp)
    assert check_params(p) == (BLOB_RULE, NONE, rule), (p, check_params(p))
    return p, (BLOB_RULE, NONE, rule)


def bad_crc_blob(rng, params):
    good = encode_blob(params)
    c = struct.unpack("<I", good[-4:])[0]
    return encode_blob(params, crc=c ^ (1 << rng.randrange(32))), (BLOB_BAD_CRC, NONE, NONE)


def corrupted_blob(rng, params):
    """A payload byte flipped after the CRC was computed."""
    b = bytearray(encode_blob(params))
    i = rng.randrange(8, 8 + BLOB_PAYLOAD_LEN)
    b[i] ^= 1 << rng.randrange(8)
    return bytes(b), (BLOB_BAD_CRC, NONE, NONE)


def header_defect_blob(rng, params, kind):
    """Broken headers, with a CRC that matches the bytes sent."""
    if kind == "magic":
        return encode_blob(params, magic=b"SCP2"), (BLOB_BAD_MAGIC, NONE, NONE)
    if kind == "version":
        # any version but the schema's (0, the one before, the one after, far off)
        wrong = [v for v in (0, BLOB_VERSION - 1, BLOB_VERSION + 1, 7) if v != BLOB_VERSION]
        return encode_blob(params, version=rng.choice(wrong)), (BLOB_BAD_VERSION, NONE, NONE)
    if kind == "length":
        # a header length that is not the schema's (one short, one long), the
        # bytes to match it
        n = rng.choice([BLOB_PAYLOAD_LEN - 1, BLOB_PAYLOAD_LEN + 1])
        good = encode_blob(params)
        data = good[:4] + struct.pack("<HH", BLOB_VERSION, n)
        payload = good[8:8 + BLOB_PAYLOAD_LEN]
        payload = payload[:n] if n < BLOB_PAYLOAD_LEN else payload + b"\x00" * (n - BLOB_PAYLOAD_LEN)
        data += payload
        return data + struct.pack("<I", crc32(data)), (BLOB_BAD_LENGTH, NONE, NONE)
    raise ValueError(kind)


# --------------------------------------------------------------------------
# UART1 trace

class TraceT(object):
    __slots__ = ("ms", "laser", "servo", "beams", "interlock", "rest", "x", "y", "z", "line")

    def __repr__(self):
        return self.line


class TraceX(object):
    __slots__ = ("ms", "data", "line")

    def __repr__(self):
        return self.line


class TraceF(object):
    __slots__ = ("ms", "crc", "line")

    def __repr__(self):
        return self.line


class TraceP(object):
    __slots__ = ("ms", "line")

    def __repr__(self):
        return self.line


class TraceC(object):
    __slots__ = ("ms", "fruit", "line")

    def __repr__(self):
        return self.line


class TraceLog(object):
    __slots__ = ("text", "line")

    def __repr__(self):
        return self.line


_T_RE = re.compile(r"^T (\d+) L([01]) S(-?\d+) B([01])([01])([01]) I([01]) A([01]) (-?\d+) (-?\d+) (-?\d+)$")
_X_RE = re.compile(r"^X (\d+) ((?:[0-9a-fA-F]{2})+)$")
_F_RE = re.compile(r"^F (\d+) ([0-9a-fA-F]{8})$")
_P_RE = re.compile(r"^P (\d+)$")
_C_RE = re.compile(r"^C (\d+) (\d+)$")
_LOG_RE = re.compile(r"^[a-z]")


class TraceParseError(ValueError):
    pass


def parse_trace_line(line):
    """One UART1 line (without the line end) -> TraceT/X/F/P/C/Log.
    Raises TraceParseError for a line that fits none of the documented forms."""
    line = line.rstrip("\r\n")
    c = line[:1]
    if c == "T":
        m = _T_RE.match(line)
        if not m:
            raise TraceParseError(line)
        t = TraceT()
        t.ms = int(m.group(1))
        t.laser = int(m.group(2))
        t.servo = int(m.group(3))
        t.beams = (int(m.group(4)), int(m.group(5)), int(m.group(6)))
        t.interlock = int(m.group(7))
        t.rest = int(m.group(8))
        t.x, t.y, t.z = (int(m.group(9)) / 10.0, int(m.group(10)) / 10.0, int(m.group(11)) / 10.0)
        t.line = line
        return t
    if c == "X":
        m = _X_RE.match(line)
        if not m:
            raise TraceParseError(line)
        x = TraceX()
        x.ms = int(m.group(1))
        x.data = bytes.fromhex(m.group(2))
        x.line = line
        return x
    if c == "F":
        m = _F_RE.match(line)
        if not m:
            raise TraceParseError(line)
        f = TraceF()
        f.ms = int(m.group(1))
        f.crc = int(m.group(2), 16)
        f.line = line
        return f
    if c == "P":
        m = _P_RE.match(line)
        if not m:
            raise TraceParseError(line)
        p = TraceP()
        p.ms = int(m.group(1))
        p.line = line
        return p
    if c == "C":
        m = _C_RE.match(line)
        if not m:
            raise TraceParseError(line)
        s = TraceC()
        s.ms = int(m.group(1))
        s.fruit = int(m.group(2))
        s.line = line
        return s
    if _LOG_RE.match(line):
        lg = TraceLog()
        lg.text = line
        lg.line = line
        return lg
    raise TraceParseError(line)


# --------------------------------------------------------------------------
# A raw pty

def open_raw(path):
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    attr = termios.tcgetattr(fd)
    iflag, oflag, cflag, lflag, ispeed, ospeed, cc = attr
    iflag &= ~(termios.IGNBRK | termios.BRKINT | termios.PARMRK | termios.ISTRIP |
               termios.INLCR | termios.IGNCR | termios.ICRNL | termios.IXON |
               termios.IXOFF | termios.INPCK)
    oflag &= ~termios.OPOST
    lflag &= ~(termios.ECHO | termios.ECHONL | termios.ICANON | termios.ISIG | termios.IEXTEN)
    cflag &= ~(termios.CSIZE | termios.PARENB | termios.CSTOPB | getattr(termios, "CRTSCTS", 0))
    cflag |= termios.CS8 | termios.CREAD | termios.CLOCAL
    cc = list(cc)
    cc[termios.VMIN] = 0
    cc[termios.VTIME] = 0
    speed = termios.B115200
    termios.tcsetattr(fd, termios.TCSANOW, [iflag, oflag, cflag, lflag, speed, speed, cc])
    return fd


def write_all(fd, data):
    data = bytes(data)
    while data:
        try:
            n = os.write(fd, data)
        except BlockingIOError:
            select.select([], [fd], [], 0.05)
            continue
        data = data[n:]


class LinkTimeout(Exception):
    pass


class Link(object):
    """Request/reply over a raw pty.  Keeps every byte it received."""

    def __init__(self, path):
        self.fd = open_raw(path)
        self.splitter = FrameSplitter()
        self.rx = bytearray()
        self.frames = []        # (wall time, raw bytes) of every frame received
        self.seq = 0

    def close(self):
        os.close(self.fd)

    def next_seq(self):
        # seq 0 is what unreadable-frame replies carry: never use it for a request
        self.seq = self.seq % 255 + 1
        return self.seq

    def send(self, data):
        write_all(self.fd, data)

    def poll(self, timeout):
        """Read what arrives within `timeout` s; return the new raw frames."""
        r, _, _ = select.select([self.fd], [], [], max(0.0, timeout))
        out = []
        if r:
            try:
                data = os.read(self.fd, 4096)
            except (BlockingIOError, OSError):
                data = b""
            if data:
                self.rx += data
                now = time.monotonic()
                for raw in self.splitter.feed(data):
                    self.frames.append((now, raw))
                    out.append(raw)
        return out

    def request(self, ftype, body=b"", timeout=2.0, lead_zero=True):
        """Send one request and wait for its reply (a Frame)."""
        seq = self.next_seq()
        self.send(build_frame(ftype, seq, body, lead_zero=lead_zero))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for raw in self.poll(deadline - time.monotonic()):
                f = decode_frame(raw)
                if f.seq == seq and f.type == (0x80 | ftype):
                    return f
                raise FrameError("unexpected reply %r to seq %d" % (f, seq))
        raise LinkTimeout("no reply to 0x%02x seq %d" % (ftype, seq))


# --------------------------------------------------------------------------
# Self-test

def self_test():
    fails = []

    def check(cond, what):
        if not cond:
            fails.append(what)

    import random
    import zlib
    check(crc32(b"123456789") == 0xCBF43926, "crc32 check value")
    check(crc32(b"") == 0, "crc32 of nothing")
    check(crc32(b"6789", crc32(b"12345")) == 0xCBF43926, "crc32 continued")
    rng = random.Random(7)
    for _ in range(200):
        d = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 600)))
        check(crc32(d) == zlib.crc32(d), "crc32 vs zlib")
    # COBS vectors (Cheshire & Baker)
    vectors = [
        (b"", b"\x01"),
        (b"\x00", b"\x01\x01"),
        (b"\x00\x00", b"\x01\x01\x01"),
        (b"\x11\x22\x00\x33", b"\x03\x11\x22\x02\x33"),
        (b"\x11\x22\x33\x44", b"\x05\x11\x22\x33\x44"),
        (b"\x11\x00\x00\x00", b"\x02\x11\x01\x01\x01"),
        (bytes(range(1, 255)), b"\xff" + bytes(range(1, 255)) + b"\x01"),
        (bytes(range(0, 255)), b"\x01\xff" + bytes(range(1, 255)) + b"\x01"),
        (bytes(range(1, 256)), b"\xff" + bytes(range(1, 255)) + b"\x02\xff"),
    ]
    for raw, enc in vectors:
        check(cobs_encode(raw) == enc, "cobs encode %s" % raw[:8].hex())
        check(cobs_decode(enc) == raw, "cobs decode %s" % enc[:8].hex())
    for _ in range(500):
        d = bytes(rng.choice([0, 0, 1, 2, 255, rng.randrange(256)]) for _ in range(rng.randrange(0, 700)))
        e = cobs_encode(d)
        check(0 not in e, "cobs output has no zero")
        check(cobs_decode(e) == d, "cobs round trip")
    for bad in (b"\x05\x11\x22", b"\x00", b"\x03\x11\x00\x01"):
        try:
            cobs_decode(bad)
            fails.append("cobs accepted %s" % bad.hex())
        except CobsError:
            pass
    # frames
    f = build_frame(STATUS, 42, b"", lead_zero=True)
    check(f[0] == 0 and f[-1] == 0 and 0 not in f[1:-1], "frame delimiters")
    sp = FrameSplitter()
    raws = sp.feed(f + build_frame(PING, 43) + b"\x00\x00" + build_frame(0x84, 44, b"\x00\x0b\x0b")[:3])
    check(len(raws) == 2, "splitter frames")
    check(sp.pending == 3, "splitter keeps the partial frame")
    fr = decode_frame(raws[0])
    check((fr.type, fr.seq, fr.body) == (STATUS, 42, b""), "frame round trip")
    bad = bytearray(cobs_decode(raws[1]))
    bad[2] ^= 1
    try:
        parse_payload(bytes(bad))
        fails.append("bad crc accepted")
    except FrameError:
        pass
    # replies
    st = decode_status(bytes([2, 0, 3, 11, 4]) + struct.pack("<I", 2880) + b"\x00" + struct.pack("<I", 12345))
    check(st["state"] == 2 and st["targets"] == 11 and st["last_on_ms"] == 2880, "status decode")
    check(decode_ping(bytes([2, 32, 160])) == {"version": 2, "max_targets": 32, "max_body": 160}, "ping decode")
    check(len(load_targets_body(11, 0, [(1, 2, 3, 4)] * 9)) == 3 + 9 * 16 <= MAX_BODY, "chunk size")
    # blobs
    base = {"spot_diameter_mm": f32(0.9), "lens_distance_mm": f32(300.0), "focus_side": 0,
            "lateral_speed_mm_s": f32(96.0), "lateral_stroke_mm": f32(4.0),
            "expected_cut_time_s": f32(2.88), "laser_on_time_limit_s": f32(6.0),
            "approach_below_mm": f32(30.0), "approach_above_mm": f32(20.0),
            "trapper_open_deg": f32(90.0), "trapper_closed_deg": f32(120.0),
            "beam_debounce_ms": 3, "values_confirmed": 0}
    b = encode_blob(base, provenance=b"selftest")
    check(len(b) == BLOB_SIZE == 72, "blob size")
    check(b[:4] == b"SCP1" and b[4:8] == b"\x02\x00\x3c\x00", "blob header")
    check(struct.unpack("<I", b[-4:])[0] == crc32(b[:-4]), "blob crc")
    d = decode_blob(b)
    check(all(d[k] == base[k] for k in base), "blob round trip")
    check(check_params(d) is None, "defaults valid")
    for _ in range(300):
        p = random_valid_params(rng, base, deep=rng.random() < 0.3)
        check(check_params(decode_blob(encode_blob(p))) is None, "random valid")
        q, exp = out_of_range_params(rng, base)
        check(check_params(decode_blob(encode_blob(q))) == exp, "out of range %r" % (exp,))
        q, exp = rule_breaking_params(rng, base)
        check(check_params(decode_blob(encode_blob(q))) == exp, "rule %r" % (exp,))
        q, exp = non_finite_params(rng, base)
        check(check_params(q) == exp, "non-finite")
        bb, exp = bad_crc_blob(rng, base)
        try:
            decode_blob(bb)
            fails.append("bad blob crc accepted")
        except ValueError:
            pass
    for i in range(len(FIELDS)):
        q, exp = out_of_range_params(rng, base, index=i)
        check(exp == (7, i, 0xFF), "out of range field %d" % i)
    # equality edges: open == closed breaks rule 0, expected == limit is fine
    e = dict(base, trapper_open_deg=f32(100.0), trapper_closed_deg=f32(100.0))
    check(check_params(e) == (9, 0xFF, 0), "open == closed")
    e = dict(base, expected_cut_time_s=f32(2.5), laser_on_time_limit_s=f32(2.5))
    check(check_params(e) is None, "expected == limit")
    for kind, st_ in (("magic", 3), ("version", 4), ("length", 5)):
        for _ in range(40):  # every draw, not one: each must really be broken
            hb, exp = header_defect_blob(rng, base, kind)
            check(exp[0] == st_ and struct.unpack("<I", hb[-4:])[0] == crc32(hb[:-4]), "header " + kind)
            mg = hb[0:4]
            ver, ln = struct.unpack("<HH", hb[4:8])
            check(mg != BLOB_MAGIC or ver != BLOB_VERSION or ln != BLOB_PAYLOAD_LEN,
                  "header %s defect draws a valid header (%s %d %d)" % (kind, mg, ver, ln))
            check(kind != "length" or len(hb) == 8 + ln + 4, "header length matches its bytes")
    # trace lines
    t = parse_trace_line("T 1234 L1 S120 B010 I1 A1 400 1250 2380")
    check((t.ms, t.laser, t.servo, t.beams, t.interlock, t.rest) == (1234, 1, 120, (0, 1, 0), 1, 1), "T line")
    check((t.x, t.y, t.z) == (40.0, 125.0, 238.0), "T position")
    x = parse_trace_line("X 77 0a0b00")
    check(x.ms == 77 and x.data == b"\x0a\x0b\x00", "X line")
    fl = parse_trace_line("F 5 deadBEEF")
    check(fl.ms == 5 and fl.crc == 0xDEADBEEF, "F line")
    check(parse_trace_line("P 3").ms == 3, "P line")
    c = parse_trace_line("C 11874 4")
    check(c.ms == 11874 and c.fruit == 4, "C line")
    check(isinstance(parse_trace_line("state: cut, alarm 0"), TraceLog), "log line")
    for bad in ("T 1 L2 S0 B000 I1 A1 0 0 0", "X 1 abc", "Q 1", "C 5", "C 5 x", ""):
        try:
            parse_trace_line(bad)
            fails.append("trace accepted %r" % bad)
        except TraceParseError:
            pass
    if fails:
        for f_ in fails:
            print("self-test FAILED:", f_)
        return 1
    print("link_client self-test: ok")
    return 0


if __name__ == "__main__":
    if "--self-test" in sys.argv[1:]:
        sys.exit(self_test())
    print(__doc__)
