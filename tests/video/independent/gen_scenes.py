#!/usr/bin/env python3
"""Independent trial-video generator for testing `stemcut time`.

Renders laser stem-cutting trials with a known truth, using a scene model
written without reference to the project's own synthesizer.  Only Python 3,
numpy and the ffmpeg / ffprobe command-line tools are used.

    gen_scenes.py --out DIR --seed S --count N [--small]

For every video DIR/<name>.<ext> a DIR/<name>.truth.json is written (format
described in README.md), plus DIR/index.json listing all of them.

Exposure model: every frame INTEGRATES the scene over its exposure window
(ts - E, ts], which ENDS at the frame's timestamp ts; E = shutter * nominal
frame interval, shutter drawn per video in [0.1, 1].  An instantaneous event
at time t is therefore first visible (fully if t <= ts - E, partly otherwise)
in the first frame with ts >= t.

Seeds 1-9 are for tuning; seeds >= 100 are held out (see README.md).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

G = 9.81  # m/s^2

# ---------------------------------------------------------------- helpers


def box_blur1(a, r, axis):
    """Box blur of radius r (window 2r+1) along axis, edge-replicated."""
    if r < 1:
        return a
    pad = [(0, 0)] * a.ndim
    pad[axis] = (r + 1, r)
    p = np.pad(a, pad, mode="edge")
    c = np.cumsum(p, axis=axis, dtype=np.float64)
    n = a.shape[axis]
    hi = np.take(c, np.arange(2 * r + 1, 2 * r + 1 + n), axis=axis)
    lo = np.take(c, np.arange(0, n), axis=axis)
    return ((hi - lo) / (2 * r + 1)).astype(np.float32)


def blur(a, r, passes=3):
    """Approximately Gaussian blur (sigma ~ r*sqrt(passes/3)) of a 2-D or HxWxC array."""
    r = int(round(r))
    if r < 1:
        return a.astype(np.float32)
    out = a.astype(np.float32)
    for _ in range(passes):
        out = box_blur1(out, r, 0)
        out = box_blur1(out, r, 1)
    return out


def smooth_noise(rng, t0, t1, knot_dt):
    """A smooth random function of time (unit variance knots, linear interp.)."""
    n = int(math.ceil((t1 - t0) / knot_dt)) + 3
    knots = rng.standard_normal(n)
    kt = t0 - knot_dt + knot_dt * np.arange(n)

    def f(t):
        return np.interp(t, kt, knots)

    return f


def seg_dist(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy + 1e-12
    u = np.clip(((px - ax) * dx + (py - ay) * dy) / L2, 0.0, 1.0)
    qx, qy = ax + u * dx, ay + u * dy
    return np.hypot(px - qx, py - qy), u


def polyline_dist(px, py, pts):
    """Distance from pixel centres to a polyline; also the arc parameter (0..1)."""
    best = np.full(px.shape, np.inf, dtype=np.float64)
    arc = np.zeros(px.shape, dtype=np.float64)
    n = len(pts) - 1
    for i in range(n):
        d, u = seg_dist(px, py, pts[i][0], pts[i][1], pts[i + 1][0], pts[i + 1][1])
        m = d < best
        best[m] = d[m]
        arc[m] = (i + u[m]) / n
    return best, arc


def bezier(p0, p1, p2, n=40):
    s = np.linspace(0, 1, n)[:, None]
    return ((1 - s) ** 2) * np.array(p0) + 2 * (1 - s) * s * np.array(p1) + (s ** 2) * np.array(p2)


def over(dst_rgb, src_rgb, alpha, y0, x0):
    """Composite src (h,w,3) with alpha (h,w) over dst at (y0,x0), clipped."""
    H, W = dst_rgb.shape[:2]
    h, w = alpha.shape
    ya, xa = max(0, y0), max(0, x0)
    yb, xb = min(H, y0 + h), min(W, x0 + w)
    if ya >= yb or xa >= xb:
        return
    s = (slice(ya - y0, yb - y0), slice(xa - x0, xb - x0))
    a = alpha[s][..., None]
    dst_rgb[ya:yb, xa:xb] = dst_rgb[ya:yb, xa:xb] * (1 - a) + src_rgb[s] * a


def add_patch(dst, patch, y0, x0, scale):
    H, W = dst.shape[:2]
    h, w = patch.shape[:2]
    ya, xa = max(0, y0), max(0, x0)
    yb, xb = min(H, y0 + h), min(W, x0 + w)
    if ya >= yb or xa >= xb:
        return
    dst[ya:yb, xa:xb] += patch[ya - y0:yb - y0, xa - x0:xb - x0] * scale


def rect_overlap(a, b):
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    return ax < bx + bw and bx < ax + aw and ay < by + bh and by < ay + ah


def clip_rect(x0, y0, x1, y1, W, H):
    x0, y0 = max(0, int(math.floor(x0))), max(0, int(math.floor(y0)))
    x1, y1 = min(W, int(math.ceil(x1))), min(H, int(math.ceil(y1)))
    return [x0, y0, max(1, x1 - x0), max(1, y1 - y0)]


# ---------------------------------------------------------------- parameters

FPS_CHOICES = [25.0, 30000 / 1001, 30.0, 50.0, 60000 / 1001, 60.0, 90.0, 100.0,
               120.0, 150.0, 200.0, 240.0]
FPS_RATIONAL = {30000 / 1001: "30000/1001", 60000 / 1001: "60000/1001"}

RES_NORMAL = [(320, 240), (352, 288), (427, 241), (480, 270), (513, 387), (560, 315),
              (640, 360), (640, 480), (721, 405), (800, 450), (854, 480), (960, 540)]
RES_SMALL = [(240, 180), (256, 192), (271, 203), (288, 216), (320, 240), (321, 241),
             (352, 288), (383, 215)]

CODECS = ["x264_ultrafast", "x264_medium", "mpeg4_avi", "vp9_webm", "mjpeg_avi",
          "mjpeg_mkv", "ffv1_mkv"]


def draw_params(seed, idx, small, no_pierce=False):
    rng = np.random.default_rng([seed, idx, 7331])
    p = {}
    p["kind"] = "cut" if rng.random() < 0.6 else "pierce_only"
    codec = CODECS[idx % len(CODECS)] if rng.random() < 0.7 else CODECS[rng.integers(len(CODECS))]
    p["codec"] = codec
    fps = float(FPS_CHOICES[rng.integers(len(FPS_CHOICES))])
    if small:
        fps = float([25.0, 30.0, 50.0, 60.0, 30000 / 1001, 100.0][rng.integers(6)])
    p["fps"] = fps
    dt = 1.0 / fps
    # timeline (render clock, seconds from first frame)
    t_on = max(0.26, 7 * dt) + rng.uniform(0.0, 0.15 if not small else 0.06)
    t_p = t_on + max(0.12, 4 * dt) + rng.uniform(0.0, 0.45 if not small else 0.15)
    if p["kind"] == "cut":
        t_d = t_p + max(0.08, 3 * dt) + rng.uniform(0.0, 0.4 if not small else 0.12)
        t_off = t_d + max(0.15, 6 * dt) + rng.uniform(0.0, 0.25 if not small else 0.08)
    else:
        t_d = None
        t_off = t_p + max(0.1, 4 * dt) + rng.uniform(0.0, 0.3 if not small else 0.1)
    t_end = t_off + max(0.15, 8 * dt) + rng.uniform(0.0, 0.15 if not small else 0.05)
    p.update(t_on=t_on, t_p=t_p, t_d=t_d, t_off=t_off, t_end=t_end)
    n_frames = int(math.floor(t_end * fps)) + 1
    # resolution: keep pixels*frames within a budget
    budget = 5.0e6 if small else 3.5e7
    choices = RES_SMALL if small else RES_NORMAL
    ok = [r for r in choices if r[0] * r[1] * n_frames <= budget] or [choices[0]]
    W, H = ok[rng.integers(len(ok))]
    odd = (W % 2) or (H % 2)
    # odd sizes: x264 is given 4:4:4 (it refuses odd 4:2:0), the other encoders accept them
    p["W"], p["H"] = int(W), int(H)
    p["odd"] = bool(odd)
    # variable frame rate (only containers with real per-frame timestamps)
    p["vfr"] = bool(codec in ("x264_ultrafast", "x264_medium", "ffv1_mkv", "mjpeg_mkv")
                    and rng.random() < 0.4)
    p["ts_offset"] = float(round(rng.uniform(0.2, 12.0), 3)) if (
        codec in ("x264_ultrafast", "x264_medium", "ffv1_mkv", "mjpeg_mkv", "vp9_webm")
        and rng.random() < 0.15) else 0.0
    p["shutter"] = float(rng.choice([1.0, rng.uniform(0.1, 1.0), rng.uniform(0.1, 0.5)]))
    # geometry -----------------------------------------------------------
    # pixel scale: fruit radius 12..17 mm, shown 9..(H/7) px
    R_mm = rng.uniform(12.0, 17.0)
    R_px = rng.uniform(9.0, max(10.0, H / 6.0))
    ppmm = R_px / R_mm
    p["px_per_mm"] = ppmm
    p["R_px"] = R_px
    p["stem_thick_px"] = max(3.0, rng.uniform(1.4, 3.2) * ppmm)
    p["spot_sigma_px"] = max(1.2, rng.uniform(0.5, 1.6) * ppmm)
    p["beam_dir"] = int(rng.choice([1, -1]))          # +1: beam travels left->right
    p["beam_tilt_deg"] = float(rng.uniform(-12, 12))
    p["stem_angle_deg"] = float(rng.uniform(-35, 35))  # upper stem from vertical
    p["pedicel_mm"] = rng.uniform(9.0, 25.0)
    # optics ----------------------------------------------------------------
    p["glow_peak"] = float(rng.uniform(170, 650))      # 0..255 units, >255 saturates
    p["halo_sigma_mul"] = float(rng.uniform(2.5, 6.0))
    p["halo_amp"] = float(rng.uniform(0.08, 0.3))
    p["glow_flicker"] = float(rng.uniform(0.01, 0.05))
    p["glow_rise_s"] = float(rng.uniform(0.0002, 0.002))
    p["ember_frac"] = float(rng.uniform(0.0, 0.12))
    p["ember_tau_s"] = float(rng.uniform(0.002, 0.008))
    p["exit_peak"] = float(rng.uniform(110, 380))
    p["exit_sigma_px"] = max(1.3, p["spot_sigma_px"] * rng.uniform(0.7, 1.6))
    p["exit_tau_frames"] = float(rng.uniform(0.2, 1.0))
    p["exit_gap_px"] = float(max(1.0, rng.uniform(0.5, 8.0) * ppmm))  # distance of the lit target behind the stem
    p["exit_streak"] = bool(rng.random() < 0.5)
    p["smoke"] = bool(rng.random() < 0.4)
    # clutter / noise ------------------------------------------------------
    p["n_leaves"] = int(rng.integers(0, 5))
    p["green_berry"] = bool(rng.random() < 0.7)
    p["vignette"] = float(rng.uniform(0.05, 0.45))
    p["read_noise"] = float(rng.uniform(0.6, 2.8))
    p["shot_noise"] = float(rng.uniform(0.05, 0.25))
    p["mains_hz"] = float(rng.choice([100.0, 120.0]))
    p["mains_amp"] = float(rng.uniform(0.0, 0.03))
    p["shake_px"] = float(rng.choice([0.0, rng.uniform(0.05, 0.5), rng.uniform(0.05, 0.25)]))
    p["ae_drift"] = float(rng.uniform(0.0, 0.04))
    p["ae_dip"] = float(rng.uniform(0.0, 0.05))
    p["sag_px"] = float(rng.uniform(0.2, 0.8)) if (p["kind"] == "pierce_only" and rng.random() < 0.5) else 0.0
    p["crf"] = int(rng.integers(16, 27))
    p["qv"] = int(rng.integers(2, 7))
    if no_pierce:
        # The same scene, drawn with the same numbers, but the stem is never
        # pierced: the laser fires and goes off, no light emerges, nothing falls.
        p.update(kind="no_pierce", t_p=None, t_d=None, sag_px=0.0)
    return p


# ---------------------------------------------------------------- scene


class Scene:
    def __init__(self, p, rng):
        self.p = p
        self.rng = rng
        W, H = p["W"], p["H"]
        self.W, self.H = W, H
        yy, xx = np.mgrid[0:H, 0:W].astype(np.float32)
        yy += 0.5
        xx += 0.5
        # ---- layout of stem, spot, fruit
        R = p["R_px"]
        ppmm = p["px_per_mm"]
        fruit_len = 2.1 * R
        for _attempt in range(200):
            cx = rng.uniform(0.25, 0.75) * W
            calyx_y = rng.uniform(0.22, 0.5) * H
            ped = p["pedicel_mm"] * ppmm
            spot_y = calyx_y - max(ped, 0.6 * R + 3 * p["stem_thick_px"])
            if spot_y < 0.12 * H:
                continue
            if calyx_y + fruit_len + 1.2 * R > H:
                continue
            # exit must fit in the frame on the beam side
            reach = (p["stem_thick_px"] + 4 * p["exit_sigma_px"] + p["exit_gap_px"]
                     + 2.5 * p["spot_sigma_px"] + 8)
            if p["beam_dir"] > 0 and cx + reach > W - 3:
                continue
            if p["beam_dir"] < 0 and cx - reach < 3:
                continue
            break
        else:
            raise RuntimeError("layout failed")
        self.calyx = (cx, calyx_y)
        # upper stem: bezier from the top edge to the calyx, bent so that it is
        # about vertical near the fruit and tilted by stem_angle higher up.
        ang = math.radians(p["stem_angle_deg"])
        top_y = -5.0
        top_x = cx + math.tan(ang) * (calyx_y - top_y) * 0.9
        ctrl = (cx + math.tan(ang) * (calyx_y - top_y) * 0.25, (calyx_y + top_y) * 0.5)
        curve = bezier((top_x, top_y), ctrl, (cx, calyx_y), 60)
        # spot: point on the curve at height spot_y
        k = int(np.argmin(np.abs(curve[:, 1] - spot_y)))
        k = min(max(k, 1), len(curve) - 2)
        sx, sy = curve[k]
        tang = curve[k + 1] - curve[k - 1]
        tang = tang / (np.hypot(*tang) + 1e-9)
        self.cut_pt = (float(sx), float(sy))
        upper = curve[: k + 1]
        lower = curve[k:]
        hw = p["stem_thick_px"] / 2
        # beam direction
        tilt = math.radians(p["beam_tilt_deg"])
        bd = np.array([math.cos(tilt) * p["beam_dir"], math.sin(tilt)])
        self.beam = bd
        # the glow sits on the stem surface facing the incoming beam
        # (distance along -bd to the surface of a stem of half width hw with tangent tang)
        cosang = abs(bd[0] * (-tang[1]) + bd[1] * tang[0]) + 1e-3  # |bd . normal|
        surf = hw / cosang
        self.glow_c = (sx - bd[0] * surf * 0.7, sy - bd[1] * surf * 0.7)
        ss, se = p["spot_sigma_px"], p["exit_sigma_px"]
        exit_d = surf + p["exit_gap_px"] + 2.2 * se
        # the spot and exit rectangles never overlap: at least 3 px apart across the beam
        exit_d = max(exit_d, (2.5 * ss + 2.0 * se + 4.0) / abs(bd[0]) - 0.7 * surf)
        self.exit_c = (sx + bd[0] * exit_d, sy + bd[1] * exit_d)
        gx, gy = self.glow_c
        ex, ey = self.exit_c
        self.spot_rect = clip_rect(gx - 2.5 * ss, gy - 2.5 * ss, gx + 2.5 * ss, gy + 2.5 * ss, W, H)
        self.exit_rect = clip_rect(ex - 2.0 * se, ey - 2.0 * se, ex + 2.0 * se, ey + 2.0 * se, W, H)
        if rect_overlap(self.spot_rect, self.exit_rect):
            raise RuntimeError("spot and exit rectangles overlap")

        # ---- background
        pal = rng.integers(4)
        base = {0: (70, 95, 70), 1: (95, 100, 105), 2: (60, 80, 95), 3: (105, 112, 95)}[int(pal)]
        base = np.array(base, np.float32) * rng.uniform(0.7, 1.25)
        tex = np.zeros((H, W), np.float32)
        for scale, amp in ((W / 5, 0.25), (W / 20, 0.12), (2.0, 0.05)):
            n = rng.standard_normal((H, W)).astype(np.float32)
            n = blur(n, max(1, scale / 2))
            n /= (n.std() + 1e-6)
            tex += amp * rng.uniform(0.4, 1.0) * n
        grad = (rng.uniform(-0.25, 0.25) * (xx / W - 0.5) + rng.uniform(-0.25, 0.25) * (yy / H - 0.5))
        bg = base[None, None, :] * (1 + tex + grad)[..., None]
        # a colour-tinted second texture so that the background is not grey
        tint = blur(rng.standard_normal((H, W)).astype(np.float32), W / 12)
        tint /= (tint.std() + 1e-6)
        bg[..., 1] += 8 * tint
        bg[..., 2] -= 5 * tint
        # backstop plate behind the beam line, sometimes
        if rng.random() < 0.5:
            bx0 = ex - rng.uniform(10, 40) * p["beam_dir"]
            plate = ((xx - bx0) * p["beam_dir"] > 0) & (np.abs(yy - ey) < rng.uniform(0.15, 0.4) * H)
            plate = blur(plate.astype(np.float32), 1.5)
            shade = rng.uniform(0.6, 1.3)
            bg = bg * (1 - plate[..., None]) + bg * shade * plate[..., None]
        # critical areas where clutter must not go
        fr_x0 = cx - 1.3 * R
        crit = [
            [fr_x0, sy - 3 * ss - 10, 2.6 * R, H],                    # fruit + its fall path
            [min(gx, ex) - 12, min(gy, ey) - 12, abs(ex - gx) + 24, abs(ey - gy) + 24],
            [self.spot_rect[0] - 10, self.spot_rect[1] - 10, self.spot_rect[2] + 20, self.spot_rect[3] + 20],
            [self.exit_rect[0] - 10, self.exit_rect[1] - 10, self.exit_rect[2] + 20, self.exit_rect[3] + 20],
        ]
        self.clutter = []
        # leaves
        for _ in range(p["n_leaves"]):
            for _try in range(30):
                L = rng.uniform(0.5, 1.6) * R * 2
                Wd = L * rng.uniform(0.25, 0.45)
                lx, ly = rng.uniform(-0.1, 1.1) * W, rng.uniform(-0.1, 1.1) * H
                bb = [lx - L, ly - L, 2 * L, 2 * L]
                if not any(rect_overlap(bb, c) for c in crit):
                    break
            else:
                continue
            th = rng.uniform(0, math.pi)
            u = (xx - lx) * math.cos(th) + (yy - ly) * math.sin(th)
            v = -(xx - lx) * math.sin(th) + (yy - ly) * math.cos(th)
            edge = Wd * (1 - (u / L) ** 2) - np.abs(v)
            soft = rng.choice([0.7, 0.7, 2.5])
            a = np.clip(edge / soft + 0.5, 0, 1).astype(np.float32)
            col = np.array([rng.uniform(35, 75), rng.uniform(95, 150), rng.uniform(25, 55)], np.float32)
            shade = (1 + 0.15 * (v / (Wd + 1e-6)))[..., None]
            vein = np.clip(1 - np.abs(v) / 1.0, 0, 1)[..., None] * (np.abs(u) < L * 0.9)[..., None]
            rgb = col * shade * (1 + 0.25 * vein)
            bg = bg * (1 - a[..., None]) + rgb * a[..., None]
            self.clutter.append({"type": "leaf", "center": [float(lx), float(ly)], "length": float(L)})
        # unripe green berry on its own stem
        if p["green_berry"]:
            for _try in range(40):
                r2 = R * rng.uniform(0.6, 0.9)
                bx, by = rng.uniform(0.08, 0.92) * W, rng.uniform(0.3, 0.85) * H
                bb = [bx - 1.3 * r2, by - 4 * r2, 2.6 * r2, 6.5 * r2]
                if not any(rect_overlap(bb, c) for c in crit) and by + 2.1 * r2 < H:
                    break
            else:
                bx = None
            if bx is not None:
                d, _ = polyline_dist(xx, yy, bezier((bx + rng.uniform(-30, 30), -5), (bx, by * 0.5), (bx, by), 20))
                a = np.clip(hw * 0.8 - d + 0.5, 0, 1).astype(np.float32)
                bg = bg * (1 - a[..., None]) + np.array([80, 118, 55], np.float32) * a[..., None]
                rgb, a = self._berry(xx, yy, bx, by, r2, (rng.uniform(110, 150), rng.uniform(165, 205), rng.uniform(70, 100)), seeds=(150, 190, 90))
                bg = bg * (1 - a[..., None]) + rgb * a[..., None]
                self.clutter.append({"type": "green_berry", "center": [float(bx), float(by + r2)], "radius": float(r2)})
        # ---- upper stem (static, part of the background)
        stem_col = np.array([rng.uniform(65, 100), rng.uniform(105, 140), rng.uniform(40, 60)], np.float32)
        self.stem_col = stem_col
        d, _ = polyline_dist(xx, yy, upper)
        a = np.clip(hw - d + 0.5, 0, 1).astype(np.float32)
        cyl = (0.7 + 0.3 * np.sqrt(np.clip(1 - (d / (hw + 1e-6)) ** 2, 0, 1)))[..., None]
        bg = bg * (1 - a[..., None]) + stem_col * cyl * a[..., None]
        self.bg = np.clip(bg, 0, None).astype(np.float32)

        # ---- fruit layer: pedicel below the cut + calyx + berry, in a band
        y0 = max(0, int(sy - hw - 3))
        x0 = max(0, int(cx - 1.4 * R - 4))
        x1 = min(W, int(cx + 1.4 * R + 5))
        x0 = min(x0, max(0, int(sx - hw - 3)))
        x1 = max(x1, min(W, int(sx + hw + 4)))
        self.band = (y0, H, x0, x1)
        by_, bx_ = yy[y0:H, x0:x1], xx[y0:H, x0:x1]
        fr_rgb = np.zeros(by_.shape + (3,), np.float32)
        fr_a = np.zeros(by_.shape, np.float32)
        d, _ = polyline_dist(bx_, by_, lower)
        a = np.clip(hw * 0.85 - d + 0.5, 0, 1).astype(np.float32)
        fr_rgb = stem_col * 0.95 * a[..., None]
        fr_a = a.copy()
        # berry body
        red = (rng.uniform(170, 215), rng.uniform(20, 45), rng.uniform(25, 50))
        rgb, a = self._berry(bx_, by_, cx, calyx_y, R, red, seeds=(215, 190, 90))
        fr_rgb = fr_rgb * (1 - a[..., None]) + rgb * a[..., None]
        fr_a = fr_a * (1 - a) + a
        body_a = a
        # calyx: green star
        ang_ = np.arctan2(by_ - calyx_y, bx_ - cx)
        rr = np.hypot(bx_ - cx, (by_ - calyx_y) * 1.8)
        n_sep = int(rng.integers(5, 9))
        sep_r = R * (0.55 + 0.4 * np.abs(np.cos(ang_ * n_sep / 2)))
        a = np.clip((sep_r - rr) / 1.0 + 0.5, 0, 1) * (by_ < calyx_y + 0.45 * R)
        a = a.astype(np.float32)
        cal = np.array([55, 120, 40], np.float32) * rng.uniform(0.8, 1.2)
        fr_rgb = fr_rgb * (1 - a[..., None]) + cal * a[..., None]
        fr_a = fr_a * (1 - a) + a
        self.fr_rgb = fr_rgb.astype(np.float32)      # premultiplied
        self.fr_a = fr_a.astype(np.float32)
        m = body_a > 0.5
        ys, xs = np.nonzero(m)
        self.fruit_rect = [int(x0 + xs.min()), int(y0 + ys.min()),
                           int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]
        self.fruit_top_y = float(y0 + ys.min())

        # ---- vignette and light patches
        r2 = ((xx - W / 2) / (W / 2)) ** 2 + ((yy - H / 2) / (H / 2)) ** 2
        self.vig = (1 - p["vignette"] * r2 / 2).astype(np.float32)[..., None]
        # glow: core + halo, slightly elongated along the stem
        hs = ss * p["halo_sigma_mul"]
        rad = int(math.ceil(4 * hs)) + 2
        gx0, gy0 = int(gx) - rad, int(gy) - rad
        py, px = np.mgrid[gy0:gy0 + 2 * rad + 1, gx0:gx0 + 2 * rad + 1].astype(np.float32) + 0.5
        du = (px - gx) * tang[0] + (py - gy) * tang[1]
        dv = -(px - gx) * tang[1] + (py - gy) * tang[0]
        core = np.exp(-0.5 * ((du / (ss * 1.3)) ** 2 + (dv / ss) ** 2))
        halo = np.exp(-0.5 * (((px - gx) ** 2 + (py - gy) ** 2) / hs ** 2))
        core_col = np.array([1.0, 0.93, 0.8], np.float32)
        halo_col = np.array([1.0, 0.62, 0.32], np.float32)
        self.glow_patch = (p["glow_peak"] * (core[..., None] * core_col + p["halo_amp"] * halo[..., None] * halo_col)).astype(np.float32)
        self.glow_at = (gy0, gx0)
        # exit light: a spot on the background behind the stem, optional streak
        rad = int(math.ceil(4 * se)) + 2 + int(abs(ex - sx) + abs(ey - sy))
        ex0, ey0 = int(ex) - rad, int(ey) - rad
        py, px = np.mgrid[ey0:ey0 + 2 * rad + 1, ex0:ex0 + 2 * rad + 1].astype(np.float32) + 0.5
        spot = np.exp(-0.5 * (((px - ex) ** 2 + (py - ey) ** 2) / se ** 2))
        ecol = np.array([1.0, 0.88, 0.95], np.float32) if rng.random() < 0.5 else np.array([1.0, 0.8, 0.55], np.float32)
        ep = spot[..., None] * ecol
        if p["exit_streak"]:
            d, u = seg_dist(px, py, sx + bd[0] * surf, sy + bd[1] * surf, ex, ey)
            streak = np.exp(-0.5 * (d / max(0.8, 0.5 * se)) ** 2) * rng.uniform(0.1, 0.3)
            ep = ep + streak[..., None] * ecol
        self.exit_patch = (p["exit_peak"] * ep).astype(np.float32)
        self.exit_at = (ey0, ex0)
        # smoke puff (rising above the spot)
        self.smoke_amp = rng.uniform(5, 14) if p["smoke"] else 0.0
        self.smoke_v = rng.uniform(20, 60) * ppmm     # px/s upward
        self.smoke_sig = max(3.0, 2.5 * ppmm)

        # ---- time functions
        t_end = p["t_end"] + 0.1
        self.gf1 = smooth_noise(rng, -0.1, t_end, 0.02)
        self.gf_f = rng.uniform(8, 35)
        self.gf_ph = rng.uniform(0, 2 * math.pi)
        self.ef1 = smooth_noise(rng, -0.1, t_end, 0.02)
        self.ae_f = smooth_noise(rng, -0.1, t_end, 0.7)
        self.ae_tau = rng.uniform(0.1, 0.3)
        self.mains_ph = rng.uniform(0, 2 * math.pi)
        self.shake = []
        for _ in range(2):
            comps = [(rng.uniform(2, 25), rng.uniform(0, 2 * math.pi), w) for w in (0.6, 0.4)]
            self.shake.append(comps)
        self.sway_amp = rng.uniform(0, 0.25)
        self.sway_f = rng.uniform(1.0, 3.0)
        # AE: first-order response to glow (dip) on a fine grid, times slow drift
        grid = np.arange(-0.05, t_end + 0.05, 0.0005)
        on = ((grid > p["t_on"]) & (grid <= p["t_off"])).astype(np.float64)
        target = 1 - p["ae_dip"] * on
        a = 0.0005 / self.ae_tau
        ae = np.empty_like(target)
        acc = 1.0
        for i, v in enumerate(target):
            acc += a * (v - acc)
            ae[i] = acc
        ae *= 1 + p["ae_drift"] * np.clip(self.ae_f(grid), -2, 2) / 2
        self.ae_grid, self.ae_val = grid, ae

    def _berry(self, xx, yy, cx, top, R, col, seeds):
        """Strawberry-shaped body hanging from (cx, top); returns rgb, alpha."""
        L = 2.1 * R
        v = (yy - top) / L
        vc = np.clip(v, 0, 1)
        half = R * (0.62 + 0.5 * np.sin(np.pi * np.clip(vc * 1.15, 0, 1) * 0.75)) * (1 - vc) ** 0.55
        edge = half - np.abs(xx - cx)
        inside = (v >= -0.02) & (v <= 1.0)
        a = np.clip(edge / 0.9 + 0.5, 0, 1) * np.clip((yy - top) / 0.9 + 0.5, 0, 1) * inside
        a = a.astype(np.float32)
        xn = (xx - cx) / (half + 1e-6)
        shade = 0.78 + 0.22 * np.sqrt(np.clip(1 - xn ** 2, 0, 1)) - 0.12 * xn
        rgb = np.array(col, np.float32) * shade[..., None].astype(np.float32)
        # seeds: small yellow dots on a lattice
        sp = max(2.5, R / 4.0)
        su = ((xx - cx) / sp + 0.5 * (np.floor((yy - top) / sp) % 2))
        sv = (yy - top) / sp
        dot = (((su - np.round(su)) ** 2 + (sv - np.round(sv)) ** 2) < 0.04) & (a > 0.9)
        rgb[dot] = rgb[dot] * 0.5 + np.array(seeds, np.float32) * 0.5
        # specular highlight
        hx, hy = cx - 0.35 * R, top + 0.55 * R
        hl = np.exp(-0.5 * (((xx - hx) ** 2 + (yy - hy) ** 2) / (0.18 * R) ** 2))
        rgb = rgb + (60 * hl)[..., None].astype(np.float32)
        return rgb, a

    # --- scalar functions of time
    def glow(self, t):
        p = self.p
        t = np.asarray(t, np.float64)
        on = (t > p["t_on"]) & (t <= p["t_off"])
        rise = 1 - np.exp(-np.clip(t - p["t_on"], 0, None) / p["glow_rise_s"])
        fl = 1 + p["glow_flicker"] * (0.6 * np.sin(2 * np.pi * self.gf_f * t + self.gf_ph) + 0.6 * np.clip(self.gf1(t), -2.5, 2.5))
        v = np.where(on, rise * fl, 0.0)
        after = t > p["t_off"]
        v = v + np.where(after, p["ember_frac"] * np.exp(-np.clip(t - p["t_off"], 0, None) / p["ember_tau_s"]), 0.0)
        return v

    def exitl(self, t):
        p = self.p
        t = np.asarray(t, np.float64)
        if p["t_p"] is None:
            return np.zeros_like(t)
        tau = p["exit_tau_frames"] / p["fps"]
        on = (t > p["t_p"]) & (t <= p["t_off"])
        grow = 1 - np.exp(-np.clip(t - p["t_p"], 0, None) / tau)
        fl = 1 + 0.04 * np.clip(self.ef1(t), -2.5, 2.5)
        if p["t_d"] is not None:
            fl = fl * (1 + 0.25 * np.clip((t - p["t_d"]) / 0.03, 0, 1))  # gap fully open
        return np.where(on, grow * fl, 0.0)

    def fruit_dy(self, t):
        p = self.p
        t = np.asarray(t, np.float64)
        dy = np.zeros_like(t)
        if p["t_d"] is not None:
            dd = np.clip(t - p["t_d"], 0, None)
            dy = 0.5 * G * dd ** 2 * 1000.0 * p["px_per_mm"]
        if p["sag_px"] > 0:
            dy = dy + p["sag_px"] * (1 - np.exp(-np.clip(t - p["t_p"], 0, None) / 0.06))
        return dy

    def shake_at(self, t):
        A = self.p["shake_px"]
        out = []
        for comps in self.shake:
            out.append(A * sum(w * math.sin(2 * math.pi * f * t + ph) for f, ph, w in comps))
        return out

    # --- one frame
    def render(self, ts, E, noise_rng):
        p = self.p
        H, W = self.H, self.W
        K = 48
        tk = ts - E + (np.arange(K) + 0.5) * (E / K)
        gfac = float(self.glow(tk).mean())
        efac = float(self.exitl(tk).mean())
        w = 2 * np.pi * p["mains_hz"]
        ph = self.mains_ph
        flick = 1 + p["mains_amp"] * (math.cos(w * (ts - E) + ph) - math.cos(w * ts + ph)) / (w * E)
        tm = ts - E / 2
        ae = float(np.interp(tm, self.ae_grid, self.ae_val))
        # ambient scene with the fruit
        img = self.bg.copy()
        y0, y1, x0, x1 = self.band
        bgb = self.bg[y0:y1, x0:x1]
        dys = self.fruit_dy(ts - E + (np.arange(8) + 0.5) * (E / 8))
        sway = self.sway_amp * math.sin(2 * math.pi * self.sway_f * tm)
        if float(dys.max()) < 1e-6 and abs(sway) < 1e-3:
            img[y0:y1, x0:x1] = bgb * (1 - self.fr_a[..., None]) + self.fr_rgb
        else:
            nsub = 8 if float(dys.max() - dys.min()) > 0.05 else 1
            if nsub == 1:
                dys = np.array([float(dys.mean())])
            acc = np.zeros_like(bgb)
            for dy in dys:
                rgb, a = shift_layer(self.fr_rgb, self.fr_a, float(dy), sway)
                acc += bgb * (1 - a[..., None]) + rgb
            img[y0:y1, x0:x1] = acc / len(dys)
        img *= flick
        # light: glow, exit, smoke (additive)
        if gfac > 0:
            add_patch(img, self.glow_patch, self.glow_at[0], self.glow_at[1], gfac)
        if efac > 0:
            add_patch(img, self.exit_patch, self.exit_at[0], self.exit_at[1], efac)
        if self.smoke_amp > 0 and tm > p["t_on"] + 0.03:
            age = tm - p["t_on"] - 0.03
            sy = self.cut_pt[1] - self.smoke_v * age
            sx = self.cut_pt[0] + 0.3 * self.smoke_v * age * math.sin(3 * age)
            sg = self.smoke_sig * (1 + 3 * age)
            amp = self.smoke_amp * min(1.0, age / 0.1) * (1.0 if tm < p["t_off"] else math.exp(-(tm - p["t_off"]) / 0.2))
            r = int(3 * sg) + 1
            yy, xx = np.mgrid[int(sy) - r:int(sy) + r + 1, int(sx) - r:int(sx) + r + 1].astype(np.float32)
            puff = amp * np.exp(-0.5 * ((xx - sx) ** 2 + (yy - sy) ** 2) / sg ** 2)
            add_patch(img, np.repeat(puff[..., None], 3, axis=2), int(sy) - r, int(sx) - r, 1.0)
        img *= self.vig
        img *= ae
        # camera shake: sub-pixel translation of the whole image
        sx, sy = self.shake_at(tm)
        if abs(sx) > 1e-3 or abs(sy) > 1e-3:
            img = translate(img, sx, sy)
        # sensor noise, saturation, quantisation
        sig = np.sqrt(p["read_noise"] ** 2 + (p["shot_noise"] ** 2) * np.clip(img, 0, None))
        img = img + noise_rng.standard_normal(img.shape, dtype=np.float32) * sig
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)


def shift_layer(rgb, a, dy, dx):
    """Shift a premultiplied RGBA layer down by dy and right by dx pixels (bilinear, zero fill)."""
    def sh(arr, d, axis):
        n = int(math.floor(d))
        f = d - n
        out = np.zeros_like(arr)
        L = arr.shape[axis]
        for k, wgt in ((n, 1 - f), (n + 1, f)):
            if wgt <= 0 or abs(k) >= L:
                continue
            src = [slice(None)] * arr.ndim
            dst = [slice(None)] * arr.ndim
            if k >= 0:
                src[axis] = slice(0, L - k)
                dst[axis] = slice(k, L)
            else:
                src[axis] = slice(-k, L)
                dst[axis] = slice(0, L + k)
            out[tuple(dst)] += wgt * arr[tuple(src)]
        return out
    if abs(dy) > 1e-6:
        rgb, a = sh(rgb, dy, 0), sh(a, dy, 0)
    if abs(dx) > 1e-6:
        rgb, a = sh(rgb, dx, 1), sh(a, dx, 1)
    return rgb, a


def translate(img, dx, dy):
    """Image content moved by (dx, dy) pixels, bilinear, edges replicated."""
    pad = int(math.ceil(max(abs(dx), abs(dy)))) + 1
    P = np.pad(img, ((pad, pad), (pad, pad), (0, 0)), mode="edge")
    H, W = img.shape[:2]
    ix, iy = int(math.floor(dx)), int(math.floor(dy))
    fx, fy = dx - ix, dy - iy
    def win(oy, ox):
        return P[pad - oy:pad - oy + H, pad - ox:pad - ox + W]
    return ((1 - fy) * ((1 - fx) * win(iy, ix) + fx * win(iy, ix + 1))
            + fy * ((1 - fx) * win(iy + 1, ix) + fx * win(iy + 1, ix + 1)))


# ---------------------------------------------------------------- encoding


def codec_args(p):
    c = p["codec"]
    odd = p["odd"]
    if c == "x264_ultrafast":
        return ["-c:v", "libx264", "-preset", "ultrafast", "-crf", str(p["crf"]),
                "-pix_fmt", "yuv444p" if odd else "yuv420p"], "mp4"
    if c == "x264_medium":
        return ["-c:v", "libx264", "-preset", "medium", "-crf", str(p["crf"]),
                "-pix_fmt", "yuv444p" if odd else "yuv420p"], "mp4"
    if c == "mpeg4_avi":
        return ["-c:v", "mpeg4", "-q:v", str(p["qv"]), "-pix_fmt", "yuv420p"], "avi"
    if c == "vp9_webm":
        return ["-c:v", "libvpx-vp9", "-crf", str(p["crf"] + 10), "-b:v", "0",
                "-deadline", "realtime", "-cpu-used", "8", "-row-mt", "0",
                "-pix_fmt", "yuv420p"], "webm"
    if c == "mjpeg_avi":
        return ["-c:v", "mjpeg", "-q:v", str(p["qv"]), "-pix_fmt", "yuvj444p" if odd else "yuvj422p"], "avi"
    if c == "mjpeg_mkv":
        return ["-c:v", "mjpeg", "-q:v", str(p["qv"]), "-pix_fmt", "yuvj420p" if not odd else "yuvj444p"], "mkv"
    if c == "ffv1_mkv":
        return ["-c:v", "ffv1", "-pix_fmt", "yuv420p" if p["W"] % 3 else "yuv444p"], "mkv"
    raise ValueError(c)


def probe_times(path):
    out = subprocess.run(
        ["ffprobe", "-v", "error", "-threads", "1", "-select_streams", "v:0",
         "-show_entries", "frame=best_effort_timestamp_time,pts_time", "-of", "json", path],
        check=True, capture_output=True, text=True).stdout
    frames = json.loads(out).get("frames", [])
    tb = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                         "stream=time_base", "-of", "csv=p=0", path],
                        check=True, capture_output=True, text=True).stdout.strip()
    num, den = tb.split("/")
    probe_times.time_base = float(num) / float(den)
    ts = []
    for f in frames:
        v = f.get("best_effort_timestamp_time", f.get("pts_time"))
        ts.append(float(v))
    return ts


def make_video(p, outdir, name, seed, idx):
    rng = np.random.default_rng([seed, idx, 99])
    noise_rng = np.random.default_rng([seed, idx, 5])
    drop_rng = np.random.default_rng([seed, idx, 17])
    scene = Scene(p, rng)
    fps = p["fps"]
    dt = 1.0 / fps
    n = int(math.floor(p["t_end"] * fps)) + 1
    t_render = np.arange(n) * dt
    keep = np.ones(n, bool)
    if p["vfr"]:
        # random dropped frames (single or bursts of 2-3), never in the baseline
        first = int(math.ceil(0.25 * fps)) + 2
        nd = max(2, int(n * drop_rng.uniform(0.03, 0.10)))
        for _ in range(nd):
            i = int(drop_rng.integers(first, n - 2))
            keep[i:i + int(drop_rng.choice([1, 1, 1, 2, 3]))] = False
        # and sometimes a stretch recorded at half rate (every other frame dropped)
        if drop_rng.random() < 0.5:
            a = int(drop_rng.integers(first, n // 2))
            b = min(n - 2, a + int(drop_rng.integers(n // 8, n // 3)))
            keep[a:b:2] = False
        keep[-1] = True
    E = p["shutter"] * dt
    args, ext = codec_args(p)
    path = os.path.join(outdir, f"{name}.{ext}")
    rate = FPS_RATIONAL.get(fps, repr(fps))
    cmd = ["ffmpeg", "-v", "error", "-y", "-threads", "1",
           "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{p['W']}x{p['H']}",
           "-framerate", rate, "-i", "-"]
    if p["vfr"]:
        dropped = np.nonzero(~keep)[0]
        expr = "+".join(f"eq(n\\,{i})" for i in dropped)
        cmd += ["-vf", f"select='not({expr})'", "-fps_mode", "passthrough"]
    cmd += ["-threads", "1"] + args
    if p["ts_offset"]:
        cmd += ["-output_ts_offset", repr(p["ts_offset"])]
    cmd += [path]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE)
    last = None
    for i in range(n):
        if keep[i]:
            last = scene.render(float(t_render[i]), E, noise_rng)
        proc.stdin.write(last.tobytes())   # a dropped frame's bytes are discarded by select
    proc.stdin.close()
    if proc.wait() != 0:
        raise RuntimeError(f"ffmpeg failed for {path}")
    stored = probe_times(path)
    if len(stored) != int(keep.sum()):
        raise RuntimeError(f"{path}: {len(stored)} frames stored, {int(keep.sum())} intended")
    # the muxer may round the start offset (mp4 edit lists are in the movie's
    # time scale): the stored first pts is the clock's origin, within 5 ms
    off_actual = stored[0] - t_render[keep][0]
    if abs(off_actual - p["ts_offset"]) > 0.005:
        raise RuntimeError(f"{path}: first frame stored at {stored[0]:.6f} s, intended {p['ts_offset']:.6f} s")
    p["ts_offset_stored"] = float(off_actual)
    intended = t_render[keep] + off_actual
    tol = 1.0 * probe_times.time_base + 2e-6   # rounding to the stream's time base (1 ms in mkv/webm)
    err = np.max(np.abs(np.array(stored) - intended))
    if err > tol:
        raise RuntimeError(f"{path}: stored timestamps differ from the intended by {err:.6f} s")
    return scene, path, t_render[keep], np.array(stored), keep, E


def to_stored(t, r_times, s_times):
    """Map a render-clock time to the stored clock, piecewise linearly between frames."""
    if t is None:
        return None
    if t <= r_times[0]:
        return float(s_times[0] + (t - r_times[0]))
    if t >= r_times[-1]:
        return float(s_times[-1] + (t - r_times[-1]))
    return float(np.interp(t, r_times, s_times))


def write_truth(p, scene, path, r_times, s_times, keep, E, seed, idx, outdir, name):
    ev_r = {"laser_on": p["t_on"], "pierce": p["t_p"], "detach": p["t_d"], "laser_off": p["t_off"]}
    ev_s = {k: to_stored(v, r_times, s_times) for k, v in ev_r.items()}
    exp = {}
    for k, v in ev_r.items():
        if v is None:
            exp[k] = None
            continue
        j = int(np.searchsorted(r_times, v, side="left"))    # first frame with t >= v
        if j >= len(r_times):
            exp[k] = None
            continue
        frac = min(1.0, (r_times[j] - v) / E)
        exp[k] = {"index": j, "time_s": float(s_times[j]), "fraction_of_exposure_after_event": round(float(frac), 4)}
    # detach, informative: first frames where the drop (at mid-exposure) reaches 1 and 2 px
    fall = None
    if p["t_d"] is not None:
        dy = scene.fruit_dy(r_times - E / 2)
        f1 = np.nonzero(dy >= 1.0)[0]
        f2 = np.nonzero(dy >= 2.0)[0]
        fall = {"first_frame_drop_ge_1px": int(f1[0]) if len(f1) else None,
                "first_frame_drop_ge_2px": int(f2[0]) if len(f2) else None,
                "px_per_m": p["px_per_mm"] * 1000.0}
    dif = np.diff(s_times)
    truth = {
        "format": "independent-stemcut-truth/1",
        "video": os.path.basename(path),
        "seed": seed, "index": idx,
        "kind": p["kind"],
        "clock": "stored container timestamps (ffprobe best_effort_timestamp_time), first frame at its stored pts",
        "events": ev_s,
        "events_render_clock": ev_r,
        "expected_frame": exp,
        "fall": fall,
        "exposure": {"model": "integrate over (ts - E, ts]", "E_s": E, "shutter": p["shutter"]},
        "frame_interval_s": float(np.median(dif)),
        "nominal_fps": p["fps"],
        "vfr": p["vfr"],
        "ts_offset_s": p.get("ts_offset_stored", p["ts_offset"]),
        "frames": len(s_times),
        "dropped_render_frames": [int(i) for i in np.nonzero(~keep)[0]],
        "frame_times_s": [round(float(x), 6) for x in s_times],
        "regions": {"spot": scene.spot_rect, "exit": scene.exit_rect, "fruit": scene.fruit_rect},
        "scene": {k: v for k, v in p.items() if k not in ("t_on", "t_p", "t_d", "t_off")},
        "layout": {"glow_center": list(map(float, scene.glow_c)), "exit_center": list(map(float, scene.exit_c)),
                   "cut_point": list(scene.cut_pt), "beam_vector": [float(scene.beam[0]), float(scene.beam[1])],
                   "clutter": scene.clutter},
    }
    with open(os.path.join(outdir, f"{name}.truth.json"), "w") as f:
        json.dump(truth, f, indent=1)
    return truth


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--small", action="store_true", help="low resolutions and short clips")
    ap.add_argument("--only", type=int, default=None, help="generate only this index (debugging)")
    ap.add_argument("--no-pierce-every", type=int, default=0, metavar="N",
                    help="every N-th video (indices N-1, 2N-1, ...) is a trial in which the stem is "
                         "never pierced; 0 (the default) leaves every set as it was")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    index = []
    t0 = time.time()
    for idx in range(a.count):
        if a.only is not None and idx != a.only:
            continue
        name = f"s{a.seed}_{idx:03d}"
        no_pierce = a.no_pierce_every > 0 and (idx + 1) % a.no_pierce_every == 0
        p = draw_params(a.seed, idx, a.small, no_pierce)
        scene, path, r_times, s_times, keep, E = make_video(p, a.out, name, a.seed, idx)
        truth = write_truth(p, scene, path, r_times, s_times, keep, E, a.seed, idx, a.out, name)
        index.append({"video": os.path.basename(path), "truth": f"{name}.truth.json"})
        print(f"{os.path.basename(path)}: {p['W']}x{p['H']} {p['fps']:.3f} fps {p['codec']}"
              f"{' vfr' if p['vfr'] else ''}{' off=%.3f' % p['ts_offset'] if p['ts_offset'] else ''}"
              f" {p['kind']} frames={truth['frames']}", file=sys.stderr)
    with open(os.path.join(a.out, "index.json"), "w") as f:
        json.dump({"seed": a.seed, "count": a.count, "small": a.small, "videos": index}, f, indent=1)
    print(f"generated {len(index)} videos in {time.time() - t0:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
