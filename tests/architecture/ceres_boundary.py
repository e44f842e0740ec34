#!/usr/bin/env python3
"""Ceres stays inside lib/fit (and the optimum sources that drive it).

    ceres_boundary.py BUILD_DIR SOURCE_DIR

For every library source of stemcut outside lib/fit/ and lib/optimum/src/,
asks the compiler (its own command from compile_commands.json, with -M) for
every header the file pulls in, and fails when one is a Ceres header: the
public headers of lib/fit and lib/optimum that the layers above include
(result.h, cp_fit.h, ...) must not bring Ceres with them.
"""
import concurrent.futures
import json
import os
import shlex
import subprocess
import sys


def deps(entry):
    args = shlex.split(entry["command"]) if "command" in entry else list(entry["arguments"])
    if os.path.basename(args[0]) == "ccache":
        args = args[1:]
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MT", "-MF", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD"):
            continue
        out.append(a)
    r = subprocess.run(out + ["-M"], cwd=entry["directory"], capture_output=True, text=True)
    if r.returncode != 0:
        return entry["file"], None, r.stderr.strip().splitlines()[:3]
    return entry["file"], r.stdout, None


def main():
    build, source = (os.path.abspath(a) for a in sys.argv[1:3])
    entries = json.load(open(os.path.join(build, "compile_commands.json")))
    lib = os.path.join(source, "lib") + os.sep
    allowed = (os.path.join(lib, "fit") + os.sep, os.path.join(lib, "optimum", "src") + os.sep)
    wanted = [e for e in entries
              if os.path.abspath(e["file"]).startswith(lib) and not os.path.abspath(e["file"]).startswith(allowed)]
    if len(wanted) < 40:
        sys.exit("FAIL: only %d library sources in compile_commands.json" % len(wanted))
    bad = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for path, text, error in pool.map(deps, wanted):
            if error:
                sys.exit("FAIL: %s: %s" % (path, error))
            ceres = sorted({w for w in text.replace("\\\n", " ").split() if "/ceres/" in w})
            if ceres:
                bad.append("%s includes %s" % (os.path.relpath(path, source), ceres[0]))
    if bad:
        sys.exit("FAIL: Ceres outside lib/fit:\n  " + "\n  ".join(bad))
    print("ok: %d library sources outside lib/fit include no Ceres header" % len(wanted))


if __name__ == "__main__":
    main()
