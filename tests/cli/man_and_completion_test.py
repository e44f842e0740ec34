#!/usr/bin/env python3
"""The generated man pages and bash completion against the binary itself.

    man_and_completion_test.py STEMCUT SHARE_DIR

SHARE_DIR is where the build wrote man/man1/*.1 and bash-completion/stemcut.
Checks, independently of the generator's own parsing:
  - every command `stemcut help` lists has a page, groff formats each page
    without a warning, and every long option its --help shows is in it;
  - completion, run in a real bash with COMP_WORDS set as readline would:
    commands from a prefix, a command's options, an option's choices, the
    subcommands of `synth`, and the commands after `help`.
"""
import os
import re
import subprocess
import sys


def fail(msg):
    sys.exit(f"FAIL: {msg}")


def run(*args):
    return subprocess.run(args, capture_output=True, text=True, check=False)


def main():
    stemcut, share = sys.argv[1:3]
    listing = run(stemcut, "help").stdout
    commands = re.findall(r"^  (\S+)\s{2,}", listing.split("commands:", 1)[1], re.M)
    if len(commands) < 10:
        fail(f"`stemcut help` lists {len(commands)} commands")
    man1 = os.path.join(share, "man", "man1")
    for name in ["stemcut"] + [f"stemcut-{c}" for c in commands if c not in ("help", "version")]:
        page = os.path.join(man1, name + ".1")
        if not os.path.isfile(page):
            fail(f"no man page {page}")
        r = run("groff", "-man", "-Tutf8", "-ww", "-z", page)
        if r.returncode != 0 or r.stderr.strip():
            fail(f"groff on {page}: {r.stderr.strip()}")
        if name == "stemcut":
            text = run("groff", "-man", "-Tascii", "-P-c", "-P-b", "-P-u", page).stdout
            for c in commands:
                if c not in text:
                    fail(f"stemcut.1 does not list {c}")
            continue
        command = name[len("stemcut-"):]
        helptext = run(stemcut, command, "--help").stdout
        rendered = run("groff", "-man", "-Tascii", "-P-c", "-P-b", "-P-u", page).stdout
        flat = re.sub(r"-\n\s*", "-", rendered)
        for opt in sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]+", helptext))):
            if opt not in flat:
                fail(f"{name}.1 lacks {opt}")
        if "EXAMPLE" not in rendered:
            fail(f"{name}.1 has no example")

    script = os.path.join(share, "bash-completion", "stemcut")

    def complete(*words):
        line = " ".join(words)
        prog = (f"source {script}; COMP_WORDS=(stemcut {line}); COMP_CWORD={len(words)}; "
                f"_stemcut; printf '%s\\n' \"${{COMPREPLY[@]}}\"")
        r = run("bash", "-c", prog)
        if r.returncode != 0:
            fail(f"completion of {words}: {r.stderr}")
        return set(r.stdout.split())

    def expect(words, want, exact=False):
        got = complete(*words)
        if (got != set(want)) if exact else not set(want) <= got:
            fail(f"completing {' '.join(words)!r}: got {sorted(got)}, want {sorted(want)}")

    expect(["ti"], ["time", "time-merge", "time-accuracy"], exact=True)
    expect(["time", "--sp"], ["--split-trials"], exact=True)
    expect(["time", "--format", ""], ["json", "csv"], exact=True)
    expect(["synth", ""], ["scene", "study", "video"])
    expect(["help", "lo"], ["localize", "localize-accuracy"], exact=True)
    expect(["push", "--"], ["--port", "--baud"])
    print(f"ok: {len(commands)} commands, their pages and completion")


if __name__ == "__main__":
    main()
