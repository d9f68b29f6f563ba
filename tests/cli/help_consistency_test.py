# SPDX-License-Identifier: Apache-2.0
"""One command-line language (docs/cli.md#shared-options): the shared options have the same help
entry in every tool that has them, --help shows the defaults and the values of enumerated
options, an invalid value names the valid ones, `Usage:` names the tool, --version comes last.

usage: help_consistency_test.py BIN_DIR SCRATCH_DIR"""
import os
import re
import shutil
import subprocess
import sys

BIN, SCRATCH = (os.path.abspath(a) for a in sys.argv[1:3])
TOOLS = ["shproject", "irradiance", "shadowbake", "specular", "probeview"]
# The options of docs/cli.md#shared-options and, for each, the tools that have it.
SHARED = {
    "--layout": ["shproject", "specular"],
    "--latlong-convention": ["shproject", "specular"],
    "--up": ["shproject", "specular"],
    "--rotate-y": ["shproject", "specular"],
    "--rotate": ["shproject", "specular"],
    "--flip-x": ["shproject", "specular"],
    "--faces": ["shproject", "specular"],
    "--colorspace": ["shproject", "specular"],
    "--working-space": ["shproject", "specular"],
    "--clamp": ["shproject", "specular"],
    "--channels": ["shproject", "specular"],
    "--nonfinite": ["shproject", "specular"],
    "--negative": ["shproject", "irradiance", "specular", "probeview"],
    "--max-pixels": ["shproject", "irradiance", "shadowbake", "specular"],
    "--threads": ["shproject", "irradiance", "shadowbake", "specular"],
    "--window": ["shproject", "irradiance"],
    "--window-cutoff": ["shproject", "irradiance"],
    "-q,--quiet": TOOLS,
    "--json-errors": TOOLS,
    "--version": TOOLS,
    "-h,--help": TOOLS,
}
# The same option under another name where the tool's plain name means its output.
RENAMED = {("irradiance", "--input-layout"): "--layout",
           ("irradiance", "--input-latlong-convention"): "--latlong-convention"}
# Options of a tool that share a name but not the meaning: irradiance's --layout and
# --latlong-convention are the output's; its --nonfinite has no clamp (the exact convolution has
# no --clamp), documented in docs/cli.md#shared-options.
OWN = {("irradiance", "--layout"), ("irradiance", "--latlong-convention"), ("irradiance", "--nonfinite")}
# Each tool's --max-pixels counts its own inputs and has its own default (docs/cli.md).
DEFAULT_DIFFERS = {"--max-pixels"}
# Arguments after which each tool checks option values (no file is read before that).
DUMMY = {"shproject": ["in.exr"], "irradiance": ["in.exr", "-o", "out.exr"], "shadowbake": ["in.gltf", "-o", "o"],
         "specular": ["in.exr", "-o", "o_%l_%f.exr"], "probeview": ["in.gltf", "--sh", "in.json", "-o", "o.png"]}
failures = []
checked = []


def run(argv):
    return subprocess.run(argv, cwd=SCRATCH, capture_output=True, text=True)


def entries(help_text):
    """{option name: its help entry, the name and any continuation line}, in order."""
    out = {}
    name = None
    for line in help_text.split("\n"):
        m = re.match(r"  (-[^ ]+)", line)
        if m:
            name = m.group(1)
            out[name] = line
        elif name and line.startswith("    "):
            out[name] += "\n" + line
        else:
            name = None
    return out


def normalised(tool, name, entry):
    canonical = RENAMED.get((tool, name), name)
    entry = entry.replace(name, canonical, 1)
    if canonical in DEFAULT_DIFFERS:
        entry = re.sub(r"=\d+", "=N", entry)
    return " ".join(entry.split())  # the column of the description depends on the name's length


def check_tool(tool, helps):
    text = helps[tool]
    first = text.split("\n")[1] if "\n" in text else ""
    if not first.startswith(f"Usage: {tool} "):
        failures.append(f"{tool}: the usage line is {first!r}, expected 'Usage: {tool} ...'")
    names = list(entries(text))
    if names[-1] != "--version":
        failures.append(f"{tool}: --version is not the last option ({names[-3:]})")
    for name, entry in entries(text).items():
        head = entry.split("\n")[0]
        typed = re.match(r"  \S+ ([A-Z]+)", head)
        # An enumerated option lists its values; every one is also checked on the command line.
        values = re.search(r":\{([^}]*)\}", head)
        if values:
            checked.append((tool, name))
            bad = run([os.path.join(BIN, tool), *DUMMY[tool], name, "zz_not_a_value"])
            want = values.group(1).split(",")
            if bad.returncode != 1 or bad.stderr.count("\n") != 1 or not all(v in bad.stderr for v in want):
                failures.append(f"{tool} {name} zz_not_a_value: exit {bad.returncode}, {bad.stderr!r} "
                                f"(expected exit 1 and one line naming {want})")
        if typed and name in ("--threads", "--negative", "--nonfinite", "--layout", "--window", "--up",
                              "--max-pixels", "--working-space") and "=" not in head:
            failures.append(f"{tool} {name}: no default shown: {head!r}")


def main():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    helps = {}
    for t in TOOLS:
        if not os.path.exists(os.path.join(BIN, t)):
            print(f"skip {t}: not built")
            continue
        p = run([os.path.join(BIN, t), "--help"])
        if p.returncode != 0:
            failures.append(f"{t} --help: exit {p.returncode}")
        helps[t] = p.stdout
    for t in helps:
        check_tool(t, helps)
    for name, tools in SHARED.items():
        seen = {}
        for t in tools:
            if t not in helps:
                continue
            found = {n: e for n, e in entries(helps[t]).items() if RENAMED.get((t, n), n) == name}
            if not found:
                failures.append(f"{t}: no {name}")
                continue
            for n, e in found.items():
                seen[t] = normalised(t, n, e)
        if len(set(seen.values())) > 1:
            failures.append(f"{name} differs: " + " | ".join(f"{t}: {e}" for t, e in seen.items()))
    # The tools without a given shared option really lack it (the table above is complete).
    for name, tools in SHARED.items():
        for t in helps:
            if t not in tools and name in entries(helps[t]) and (t, name) not in OWN:
                failures.append(f"{t} has {name}, missing from the shared table")
    # Bounds and values in the messages: short, one line.
    for t in ("shproject", "irradiance", "shadowbake", "specular"):
        if t in helps:
            p = run([os.path.join(BIN, t), *DUMMY[t], "--threads", "-1"])
            if p.returncode != 1 or "0 to 1024" not in p.stderr or len(p.stderr) > 120:
                failures.append(f"{t} --threads -1: exit {p.returncode}, {p.stderr!r}")
    # --window-cutoff auto is a value wherever the option exists: the run gets as far as the input.
    for t in ("shproject", "irradiance"):
        if t in helps:
            p = run([os.path.join(BIN, t), *DUMMY[t], "--window", "sinc4", "--window-cutoff", "auto"])
            if p.returncode != 2 or "no such file" not in p.stderr:
                failures.append(f"{t} --window-cutoff auto: exit {p.returncode}, {p.stderr!r}")
    for f in failures:
        print("FAIL", f)
    print(f"{len(helps)} tools, {len(SHARED)} shared options, {len(checked)} enumerated options tried with an "
          f"invalid value, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
