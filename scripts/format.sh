#!/usr/bin/env bash
# Formats every C++ source and header of the project with clang-format and
# the project's .clang-format. With --check, changes nothing and exits 1
# naming each file that is not formatted (CTest's architecture.format runs
# this, so .ci/run fails on a formatting violation).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=fix
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  *) echo "format.sh: error: unknown argument '$1' (expected --check or nothing)" >&2; exit 2 ;;
esac

formatter=${CLANG_FORMAT:-clang-format}
if ! command -v "$formatter" > /dev/null; then
  echo "format.sh: error: $formatter not found (scripts/setup.sh installs Debian's clang-format)" >&2
  exit 2
fi

# The sources under the code folders: in a git checkout the tracked ones and
# new ones not ignored, otherwise (a source tarball) every one. Generated
# files are left as their generator writes them: the committed outputs under
# fits/ (params.h) and the fuzz corpora's seeds.
folders=(apps bench lib tests)
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- "${folders[@]/%//*.h}" "${folders[@]/%//*.cc}" | grep -v '_corpus/' | sort)
else
  mapfile -t files < <(find "${folders[@]}" -type f \( -name '*.h' -o -name '*.cc' \) -not -path '*_corpus/*' | sort)
fi

if [ "$mode" = fix ]; then
  printf '%s\0' "${files[@]}" | xargs -0 "$formatter" -i
  exit 0
fi

# One clang-format run over all files; each violation is reported as
# "file:line:col: error: code should be clang-formatted".
report=$(printf '%s\0' "${files[@]}" | xargs -0 "$formatter" --dry-run --Werror 2>&1 > /dev/null) && status=0 || status=$?
if [ "$status" -ne 0 ]; then
  bad=$(grep -o '^[^ :]*:[0-9]*:[0-9]*: error' <<< "$report" | sort -t: -k1,1 -u | cut -d: -f1-3 || true)
  if [ -z "$bad" ]; then
    echo "format.sh: error: $formatter failed: $(head -1 <<< "$report")" >&2
    exit 2
  fi
  while read -r where; do
    echo "format.sh: ${where%%:*} is not formatted (first at $where); run scripts/format.sh" >&2
  done <<< "$bad"
  echo "format.sh: $(wc -l <<< "$bad") of ${#files[@]} files are not formatted ($("$formatter" --version))" >&2
  exit 1
fi
echo "format.sh: all ${#files[@]} files formatted"
