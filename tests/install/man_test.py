#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Every option a tool's --help lists is in its man page source (docs/man/TOOL.1.scd), and every
option the man page's OPTIONS section documents is one --help lists; the generated page exists
and has the sections of docs/build.md#man-pages.
  man_test.py BIN_DIR MAN_SOURCE_DIR MAN_BUILD_DIR TOOL..."""
import os
import re
import subprocess
import sys

OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")


def help_options(exe):
    out = subprocess.run([exe, "--help"], stdout=subprocess.PIPE, text=True, check=True).stdout
    opts = set()
    for line in out.splitlines():
        m = re.match(r"^\s+(-\S+)", line)
        if m:
            opts.update(o for o in m.group(1).split(",") if o.startswith("-"))
    return opts


def man_options(path):
    text = open(path).read()
    section = text.split("# OPTIONS", 1)[1].split("\n# ", 1)[0]
    opts = set()
    for line in section.splitlines():
        if line.startswith("*-"):  # an entry's term line: *-o*, *--output* _OUT_
            opts.update(re.findall(r"\*(--?[A-Za-z][\w-]*)\*", line))
    return opts, text


def main():
    bin_dir, src_dir, build_dir, tools = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    failures = []
    for t in tools:
        helped = help_options(os.path.join(bin_dir, t))
        documented, text = man_options(os.path.join(src_dir, t + ".1.scd"))
        for o in sorted(helped - documented):
            failures.append("%s: --help lists %s, the man page does not" % (t, o))
        for o in sorted(documented - helped):
            failures.append("%s: the man page documents %s, --help does not list it" % (t, o))
        for sec in ("# SYNOPSIS", "# OPTIONS", "# EXIT STATUS", "# EXAMPLES", "# FILES"):
            if sec not in text:
                failures.append("%s: the man page has no %s section" % (t, sec[2:]))
        page = os.path.join(build_dir, t + ".1")
        if not os.path.exists(page) or ".SH OPTIONS" not in open(page).read():
            failures.append("%s: %s was not generated" % (t, page))
    for f in failures:
        print("man_test: FAIL: " + f)
    if failures:
        sys.exit(1)
    print("man_test: ok (%s)" % ", ".join(tools))


if __name__ == "__main__":
    main()
