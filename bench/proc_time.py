#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Whole-process wall time and peak RSS of a command, run several times.

    bench/proc_time.py [-n RUNS] -- COMMAND [ARGS...]

Prints one line: "min_ms median_ms peak_rss_MB": wall clock from just before the child is
started to its exit (time.perf_counter), and the peak RSS of one more run under /usr/bin/time
(a fork of this Python process would report Python's own RSS before the exec).
Stdout of the command is discarded; a non-zero exit aborts with the command's stderr.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time


def main() -> int:
    args = sys.argv[1:]
    runs = 7
    if len(args) >= 2 and args[0] == "-n":
        runs = int(args[1])
        args = args[2:]
    if args and args[0] == "--":
        args = args[1:]
    if not args:
        print(__doc__, file=sys.stderr)
        return 1
    walls, rss = [], 0
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, _ = os.wait4(p.pid, 0)
        t1 = time.perf_counter()
        err = p.stderr.read().decode(errors="replace")
        p.stderr.close()
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            print(f"proc_time: {' '.join(args)} exited {p.returncode}: {err.strip()}", file=sys.stderr)
            return 2
        walls.append((t1 - t0) * 1000.0)
    with tempfile.NamedTemporaryFile("r") as out:
        subprocess.run(["/usr/bin/time", "-f", "%M", "-o", out.name] + args, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        rss = int(out.read().split()[-1])
    print(f"{min(walls):.1f} {statistics.median(walls):.1f} {rss / 1024.0:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
