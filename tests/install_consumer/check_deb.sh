#!/usr/bin/env bash
# The Debian package, as a user gets it: cpack -G DEB in the build tree,
# unpacked into a scratch root, and the installed stemcut run from another
# directory on the shipped paper study.
#   check_deb.sh BUILD_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
build=$1 work=$2 src=$3
rm -rf "$work" && mkdir -p "$work/elsewhere"
(cd "$build" && cpack -G DEB -B "$work/pkg" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/pkg/stemcut_*.deb)
fail() { echo "FAIL: $*" >&2; exit 1; }
listing=$(dpkg-deb -c "$deb")
for f in ./usr/bin/stemcut ./usr/libexec/stemcut/stemcut-commands ./usr/share/man/man1/stemcut.1 \
         ./usr/share/man/man1/stemcut-run.1 ./usr/share/bash-completion/completions/stemcut \
         ./usr/share/stemcut/data/studies/paper/study.yaml ./usr/lib/cmake/stemcut/stemcutConfig.cmake; do
  grep -q " $f\$" <<<"$listing" || fail "$deb has no $f"
done
dpkg-deb -f "$deb" Depends | grep -q libceres && fail "Depends names libceres: it is linked statically? check"
dpkg-deb -f "$deb" Depends | grep -q "libavcodec" || fail "Depends lacks the FFmpeg libraries"
root="$work/root"
dpkg-deb -x "$deb" "$root"
cd "$work/elsewhere"
"$root/usr/bin/stemcut" --version | grep -q '^stemcut ' || fail "installed --version"
"$root/usr/bin/stemcut" params check "$root/usr/share/stemcut/fits/paper/params.bin" | grep -q ': ok ' \
  || fail "installed params check"
# Defaults come from the installed data, not from here.
"$root/usr/bin/stemcut" sim --format csv > sim.csv || fail "installed sim with the shipped scene"
grep -q "$root/usr/share/stemcut/data/sim/scene.yaml" <("$root/usr/bin/stemcut" sim) || fail "sim scene not the installed one"
"$root/usr/bin/stemcut" run "$root/usr/share/stemcut/data/studies/paper/study.yaml" --fits-dir out/fits \
  --reports-dir out/reports --no-cache 2> run.log || { cat run.log; fail "installed stemcut run"; }
# The same fit, and the same parameter values. The inputs' paths differ (each
# output names its inputs from its own folder), and so does the provenance
# hash, which covers them.
without_inputs() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("inputs"); print(json.dumps(d, sort_keys=True))' "$1"; }
[ "$(without_inputs out/fits/joint.json)" = "$(without_inputs "$src/fits/paper/joint.json")" ] \
  || fail "installed run's joint.json differs from fits/paper (inputs aside)"
python3 - out/fits/joint.json <<'PY' || fail "installed run's joint.json names an input that is not there"
import json, os, sys
f = sys.argv[1]
for p in json.load(open(f))["inputs"]:
    if not os.path.isfile(os.path.join(os.path.dirname(f), p)):
        sys.exit("no %s from %s" % (p, f))
PY
diff <(grep -v '"provenance"' out/fits/params.json) <(grep -v '"provenance"' "$src/fits/paper/params.json") \
  || fail "installed run's params.json values differ from fits/paper"
test -s out/reports/index.html || fail "no report"
echo "ok: $(basename "$deb") installs and runs the paper study from another directory"
