#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Whole-process wall time and peak RSS of commands, run in turns.

    bench/proc_time.py [-n RUNS] [--cpu] -- COMMAND [ARGS...] [--- COMMAND [ARGS...] ...]

Runs the commands (separated by '---') one after the other, RUNS rounds, so that a change of the
machine's load during the measurement affects all of them alike. Prints one line per command:
"min_ms median_ms peak_rss_MB": wall clock from just before the child is started to its exit
(time.perf_counter), and the peak RSS of one more run under /usr/bin/time (a fork of this
Python process would report Python's own RSS before the exec). Stdout of the commands is
discarded; a non-zero exit aborts with the command's stderr. With --cpu each line ends with a
fourth number, the median CPU time (user + system, all threads) of the child in ms, the figure
to compare when the machine is loaded.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run_once(args):
    t0 = time.perf_counter()
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    t1 = time.perf_counter()
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise RuntimeError(f"{' '.join(args)} exited {code}: {err.strip()}")
    return (t1 - t0) * 1000.0, (usage.ru_utime + usage.ru_stime) * 1000.0


def peak_rss_mb(args):
    with tempfile.NamedTemporaryFile("r") as out:
        subprocess.run(["/usr/bin/time", "-f", "%M", "-o", out.name] + args, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        return int(out.read().split()[-1]) / 1024.0


def main() -> int:
    args = sys.argv[1:]
    runs = 7
    if len(args) >= 2 and args[0] == "-n":
        runs = int(args[1])
        args = args[2:]
    cpu = bool(args) and args[0] == "--cpu"
    if cpu:
        args = args[1:]
    if args and args[0] == "--":
        args = args[1:]
    commands, cur = [], []
    for a in args:
        if a == "---":
            commands.append(cur)
            cur = []
        else:
            cur.append(a)
    commands.append(cur)
    if not all(commands):
        print(__doc__, file=sys.stderr)
        return 1
    walls = [[] for _ in commands]
    cpus = [[] for _ in commands]
    try:
        for c in commands:  # one warm-up round (page cache, plugin files)
            run_once(c)
        for _ in range(runs):
            for i, c in enumerate(commands):
                wall, used = run_once(c)
                walls[i].append(wall)
                cpus[i].append(used)
        for i, c in enumerate(commands):
            extra = f" {statistics.median(cpus[i]):.1f}" if cpu else ""
            print(f"{min(walls[i]):.1f} {statistics.median(walls[i]):.1f} {peak_rss_mb(c):.1f}{extra}")
    except (RuntimeError, subprocess.CalledProcessError) as e:
        print(f"proc_time: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
