#!/usr/bin/python3
"""The same C_p(D) fit as `stemcut fit --model auto --bootstrap N --no-profile`,
done with lmfit, for the side-by-side benchmark in BENCHMARKS.md.

Same data (C_p = stem_diameter * spot_diameter / pierce_time per trial), the
same four models in the same parameterisation, the same deterministic starts
(levels at the best setting mean, D* at the best setting and on a geometric
grid, shapes 0.5/1/2/4), the best start kept, then N bootstrap refits per model
(trials resampled within each setting, each refit started at the optimum).
Prints each model's D* and the wall time of the whole fit. A third argument
"multiplicative" fits ln C_p against ln f(D) instead, as `--noise
multiplicative` does.
"""
import csv
import math
import sys
import time

import lmfit
import numpy as np


def lognormal(d, c_star_mm2_s, d_star_mm, s):
    u = np.log(d / d_star_mm)
    return c_star_mm2_s * np.exp(-(u * u) / (2.0 * s * s))


def gamma(d, c_star_mm2_s, d_star_mm, n):
    x = d / d_star_mm
    return c_star_mm2_s * np.exp(n * (np.log(x) + 1.0 - x))


def rational(d, c_star_mm2_s, d_star_mm):
    x = d / d_star_mm
    return c_star_mm2_s * 2.0 * x / (1.0 + x * x)


def blowoff(d, c_star_mm2_s, d_star_mm):
    x = d / d_star_mm
    return np.maximum(0.0, c_star_mm2_s * x * (1.0 - np.log(x)))


def _log(v):
    return np.log(np.maximum(v, 1e-300))


# ln f(D) of each model, for the multiplicative noise model.
LOG_MODELS = {
    "lognormal": lambda d, c_star_mm2_s, d_star_mm, s: _log(lognormal(d, c_star_mm2_s, d_star_mm, s)),
    "gamma": lambda d, c_star_mm2_s, d_star_mm, n: _log(gamma(d, c_star_mm2_s, d_star_mm, n)),
    "rational": lambda d, c_star_mm2_s, d_star_mm: _log(rational(d, c_star_mm2_s, d_star_mm)),
    "blowoff": lambda d, c_star_mm2_s, d_star_mm: _log(blowoff(d, c_star_mm2_s, d_star_mm)),
}

MODELS = [("lognormal", lognormal, ["s"]), ("gamma", gamma, ["n"]),
          ("rational", rational, []), ("blowoff", blowoff, [])]


def read(path):
    spots, cps = [], []
    with open(path) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for r in rows:
            spot = float(r["spot_diameter_mm"])
            spots.append(spot)
            cps.append(float(r["stem_diameter_mm"]) * spot / float(r["pierce_time_s"]))
    return np.array(spots), np.array(cps)


def starts(x, y, shapes):
    means = {d: y[x == d].mean() for d in sorted(set(x))}
    best_d = max(means, key=means.get)
    level = max(means.values())
    lo, hi = min(means), max(means)
    ds = [best_d] + [d for d in (lo * (hi / lo) ** ((g + 0.5) / 5) for g in range(5))
                     if abs(d / best_d - 1) > 0.05]
    shape_values = [0.5, 1.0, 2.0, 4.0] if shapes else [None]
    return [(level, d, s) for d in ds for s in shape_values]


def fit_model(func, shapes, x, y, start, multiplicative=False):
    # Multiplicative noise: ln C_p against ln f(D), as `stemcut fit --noise multiplicative`.
    if multiplicative:
        model = lmfit.Model(LOG_MODELS[func.__name__])
        y = np.log(y)
    else:
        model = lmfit.Model(func)
    params = model.make_params()
    params["c_star_mm2_s"].set(value=start[0], min=1e-12)
    params["d_star_mm"].set(value=start[1], min=1e-12)
    for name in shapes:
        params[name].set(value=start[2], min=1e-12)
    return model.fit(y, params, d=x, method="leastsq")


def main():
    path = sys.argv[1]
    bootstrap = int(sys.argv[2])
    multiplicative = len(sys.argv) > 3 and sys.argv[3] == "multiplicative"
    x, y = read(path)
    settings = [np.flatnonzero(x == d) for d in sorted(set(x))]
    rng = np.random.default_rng(1)
    t0 = time.perf_counter()
    fits = 0
    for name, func, shapes in MODELS:
        best = None
        for start in starts(x, y, shapes):
            r = fit_model(func, shapes, x, y, start, multiplicative)
            fits += 1
            if r.success and (best is None or r.chisqr < best.chisqr):
                best = r
        start = [best.params["c_star_mm2_s"].value, best.params["d_star_mm"].value,
                 best.params[shapes[0]].value if shapes else None]
        dstars = []
        for _ in range(bootstrap):
            idx = np.concatenate([rng.choice(s, size=len(s), replace=True) for s in settings])
            r = fit_model(func, shapes, x[idx], y[idx], start, multiplicative)
            fits += 1
            if r.success:
                dstars.append(r.params["d_star_mm"].value)
        lo, hi = np.percentile(dstars, [2.5, 97.5]) if dstars else (math.nan, math.nan)
        print(f"{name}: d_star_mm = {best.params['d_star_mm'].value:.6g} "
              f"bootstrap [{lo:.4g}, {hi:.4g}] ({bootstrap - len(dstars)} failed)")
    elapsed = time.perf_counter() - t0
    print(f"lmfit: {fits} fits in {elapsed:.3f} s ({1e3 * elapsed / fits:.3f} ms per fit)")


if __name__ == "__main__":
    main()
