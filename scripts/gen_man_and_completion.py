#!/usr/bin/env python3
"""Man pages and bash completion for stemcut, generated from its own help.

    gen_man_and_completion.py STEMCUT OUT_DIR VERSION

Runs `STEMCUT help` for the command table and `STEMCUT <command> --help` for
each command's options, and writes
    OUT_DIR/man/man1/stemcut.1            the command list, exit codes
    OUT_DIR/man/man1/stemcut-<command>.1  one page per command
    OUT_DIR/bash-completion/stemcut       command, subcommand, option and
                                          choice completion
Nothing is written by hand, so the pages and the completion say what the
binary does. The build runs this after linking stemcut; `cmake --install`
puts the results under share/man/man1 and
share/bash-completion/completions.
"""
import os
import re
import subprocess
import sys

TH_DATE = "2026"  # fixed, so the pages are byte-for-byte reproducible


def run(stemcut, *args):
    r = subprocess.run([stemcut, *args], capture_output=True, text=True, check=False)
    if r.returncode != 0:
        sys.exit(f"gen_man_and_completion: '{' '.join(['stemcut', *args])}' exited "
                 f"{r.returncode}: {r.stderr.strip()}")
    return r.stdout


def command_table(stemcut):
    """[(name, summary)] from `stemcut help`, and the footer lines."""
    out = run(stemcut, "help")
    commands, footer, section = [], [], None
    for line in out.splitlines():
        if line == "commands:":
            section = "commands"
            continue
        if section == "commands":
            m = re.match(r"^  (\S+)\s{2,}(.*)$", line)
            if m:
                commands.append((m.group(1), m.group(2)))
            elif line.strip():
                section = "footer"
        if section == "footer" and line.strip():
            footer.append(line.strip())
    if not commands:
        sys.exit("gen_man_and_completion: `stemcut help` listed no commands")
    return commands, footer


def parse_help(text):
    """A CLI11 help text: description, usage, sections of (term, text), example."""
    lines = text.splitlines()
    description, usage, example = [], "", ""
    sections, current = [], None
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("Usage: "):
            usage = line[len("Usage: "):]
        elif line == "Example:":
            example = lines[i + 1].strip() if i + 1 < len(lines) else ""
            i += 1
        elif re.match(r"^[A-Z][A-Za-z ]*:$", line):
            current = (line[:-1], [])
            sections.append(current)
        elif current is not None and re.match(r"^  \S", line):
            m = re.match(r"^  (\S.*?)(?:\s{2,}(\S.*))?$", line)
            current[1].append([m.group(1).strip(), m.group(2) or ""])
        elif current is not None and line.startswith("    ") and current[1]:
            sep = " " if current[1][-1][1] else ""
            current[1][-1][1] += sep + line.strip()
        elif not usage and line.strip():
            description.append(line.strip())
        i += 1
    return " ".join(description), usage, sections, example


def roff(text):
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return "\n".join(("\\&" + l) if l.startswith((".", "'")) else l for l in text.split("\n"))


def man_command(name, summary, help_text, version):
    description, usage, sections, example = parse_help(help_text)
    out = [f'.TH STEMCUT\\-{roff(name.upper())} 1 "{TH_DATE}" "stemcut {version}" "stemcut manual"',
           ".SH NAME", f"stemcut\\-{roff(name)} \\- {roff(summary)}",
           ".SH SYNOPSIS", f".B {roff(usage)}", ".SH DESCRIPTION", roff(description)]
    for title, entries in sections:
        out.append(f".SH {roff(title.upper())}")
        for term, text in entries:
            out += [".TP", f".B {roff(term)}", roff(text)]
    if example:
        out += [".SH EXAMPLE", ".nf", roff(example), ".fi"]
    out += [".SH SEE ALSO", "\\fBstemcut\\fR(1)"]
    return "\n".join(out) + "\n"


def man_main(commands, footer, version):
    out = [f'.TH STEMCUT 1 "{TH_DATE}" "stemcut {version}" "stemcut manual"',
           ".SH NAME", "stemcut \\- laser stem-cutting trials in, harvester settings out",
           ".SH SYNOPSIS", ".B stemcut", "\\fICOMMAND\\fR [\\fIOPTIONS\\fR]", ".br",
           ".B stemcut", "\\fICOMMAND\\fR \\-\\-help", ".SH COMMANDS"]
    for name, summary in commands:
        out += [".TP", f".B {roff(name)}", roff(summary)]
    out += [".SH EXIT STATUS", roff(" ".join(footer)), ".SH SEE ALSO",
            ", ".join(f"\\fBstemcut\\-{roff(n)}\\fR(1)" for n, _ in commands
                      if n not in ("help", "version"))]
    return "\n".join(out) + "\n"


def completion(commands, per_command):
    """A bash completion function: commands, then per command its options,
    subcommands and the choices of an option that lists them."""
    names = " ".join(n for n, _ in commands)
    cases = []
    for name, (options, choices, subcommands) in per_command.items():
        body = [f'      opts="{" ".join(options)}"', f'      subs="{" ".join(subcommands)}"']
        for opt, values in choices.items():
            body.append(f'      [[ $prev == {opt} ]] && {{ COMPREPLY=($(compgen -W "{" ".join(values)}" '
                        f'-- "$cur")); return; }}')
        cases.append(f"    {name})\n" + "\n".join(body) + "\n      ;;")
    return f"""# bash completion for stemcut (generated from its --help; do not edit)
_stemcut() {{
  local cur=${{COMP_WORDS[COMP_CWORD]}} prev=${{COMP_WORDS[COMP_CWORD-1]}}
  local opts="" subs=""
  if [[ $COMP_CWORD -eq 1 ]]; then
    COMPREPLY=($(compgen -W "{names} --help --version" -- "$cur"))
    return
  fi
  case ${{COMP_WORDS[1]}} in
    help)
      [[ $COMP_CWORD -eq 2 ]] && COMPREPLY=($(compgen -W "{names}" -- "$cur"))
      return
      ;;
{chr(10).join(cases)}
  esac
  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$opts" -- "$cur"))
  elif [[ $COMP_CWORD -eq 2 && -n $subs ]]; then
    COMPREPLY=($(compgen -W "$subs" -- "$cur"))
  else
    COMPREPLY=($(compgen -f -- "$cur"))
  fi
}}
complete -o filenames -o bashdefault -F _stemcut stemcut
"""


def options_of(sections):
    options, choices, subcommands = [], {}, []
    for title, entries in sections:
        for term, _ in entries:
            if title == "Subcommands":
                subcommands.append(term.split()[0])
                continue
            if not term.startswith("-"):
                continue
            flags, _, kind = term.partition(" ")
            for flag in flags.split(","):
                options.append(flag)
                m = re.search(r"\{([^}]*)\}", kind)
                if m and flag.startswith("--"):
                    choices[flag] = m.group(1).split(",")
    return options, choices, subcommands


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    stemcut, out_dir, version = sys.argv[1:]
    commands, footer = command_table(stemcut)
    man_dir = os.path.join(out_dir, "man", "man1")
    os.makedirs(man_dir, exist_ok=True)
    os.makedirs(os.path.join(out_dir, "bash-completion"), exist_ok=True)
    pages = {"stemcut.1": man_main(commands, footer, version)}
    per_command = {}
    for name, summary in commands:
        if name in ("help", "version"):
            continue
        help_text = run(stemcut, name, "--help")
        pages[f"stemcut-{name}.1"] = man_command(name, summary, help_text, version)
        options, choices, subcommands = options_of(parse_help(help_text)[2])
        for sub in subcommands:  # options of `stemcut synth video` and the like
            sub_options, sub_choices, _ = options_of(parse_help(run(stemcut, name, sub, "--help"))[2])
            options += [o for o in sub_options if o not in options]
            choices.update(sub_choices)
        per_command[name] = (options, choices, subcommands)
    files = {os.path.join(man_dir, k): v for k, v in pages.items()}
    files[os.path.join(out_dir, "bash-completion", "stemcut")] = completion(commands, per_command)
    for path, text in files.items():
        tmp = path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)


if __name__ == "__main__":
    main()
