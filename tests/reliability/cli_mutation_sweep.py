#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Bounded CLI mutation sweep (docs/reliability.md#how-it-is-tested), ctest `cli_mutation_sweep`
(label slow): a few hundred deterministic mutants of each input kind (EXR, Radiance .hdr,
shproject JSON, glTF) through the tools that read them, each run under a memory cap (prlimit
--as) and a time limit. A run fails the sweep when it
  - ends by a signal, or with an exit status outside 0-4, or exceeds the time limit;
  - leaves a temporary (*.tmp) behind;
  - fails (exit != 0) and still leaves an output.

usage: cli_mutation_sweep.py BIN_DIR DATA_DIR SCRATCH_DIR [--mutants N] [--seed S]
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys

MEMORY_CAP = 2 << 30  # bytes of address space per run
TIME_LIMIT = 30  # seconds per run


def mutate(data: bytes, rng: random.Random, text: bool) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(7 if text else 5)
        if not b:
            b += bytes([rng.randrange(256)])
            continue
        i = rng.randrange(len(b))
        if op == 0:  # flip a byte
            b[i] = rng.randrange(256)
        elif op == 1:  # truncate
            del b[i:]
        elif op == 2:  # insert random bytes
            b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        elif op == 3:  # duplicate a chunk
            j = min(len(b), i + rng.randint(1, 256))
            b[i:i] = b[i:j]
        elif op == 4:  # an extreme 32-bit value
            v = rng.choice([0, 0xFFFFFFFF, 0x7FFFFFFF, 0x80000000, 0x10000]).to_bytes(4, "little")
            b[i:i + 4] = v
        elif op == 5:  # a number in the text replaced by an extreme one
            nums = [m.span() for m in re.finditer(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?", bytes(b))]
            if nums:
                s, e = rng.choice(nums)
                b[s:e] = rng.choice([b"4294967296", b"-1", b"1e400", b"2147483648", b"0", b"1e-400", b"99999999"])
        else:  # deep nesting or a long string
            b[i:i] = rng.choice([b"[" * 5000, b'"' + b"\xe9" * 100 + b'"', b"{" * 3000])
    return bytes(b)


def run(cmd, cwd):
    def limits():
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    try:
        p = subprocess.run(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, timeout=TIME_LIMIT, preexec_fn=limits)
        return p.returncode, p.stderr.decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        return "timeout", ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir")
    ap.add_argument("data_dir")
    ap.add_argument("scratch")
    ap.add_argument("--mutants", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    tool = lambda n: os.path.join(os.path.abspath(a.bin_dir), n)
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    a.data_dir = os.path.abspath(a.data_dir)
    data = lambda n: open(os.path.join(a.data_dir, n), "rb").read()
    sh_json = subprocess.run([tool("shproject"), os.path.join(a.data_dir, "sky_sun_latlong.exr")],
                             check=True, stdout=subprocess.PIPE).stdout
    # kind: (seed bytes, file name, text?, command lines with {in} for the mutant)
    kinds = {
        "exr": (data("sky_sun_latlong.exr"), "m.exr", False,
                [["shproject", "{in}", "-o", "out.json"], ["irradiance", "{in}", "--size", "16x8", "-o", "out.exr"]]),
        "hdr": (data("sky_sun_latlong.hdr"), "m.hdr", False,
                [["shproject", "{in}", "-o", "out.json"], ["irradiance", "{in}", "--size", "16x8", "-o", "out.exr"]]),
        "shjson": (sh_json, "m.json", True, [["irradiance", "--sh", "{in}", "--size", "16x8", "-o", "out.exr"]]),
        "gltf": (data("ground_box_sun.gltf"), "m.gltf", True, [["shadowbake", "{in}", "--size", "32", "-o", "out"]]),
    }
    rng = random.Random(a.seed)
    failures, runs = [], 0
    for kind, (seed, name, text, commands) in kinds.items():
        statuses = {}
        for k in range(a.mutants):
            work = os.path.join(a.scratch, "%s_%d" % (kind, k))
            os.makedirs(work)
            if kind == "gltf":
                shutil.copy(os.path.join(a.data_dir, "ground_box.bin"), work)
            mutant = mutate(seed, rng, text)
            with open(os.path.join(work, name), "wb") as f:
                f.write(mutant)
            before = set(os.listdir(work))
            ok = True
            for c in commands:
                cmd = [tool(c[0])] + [x.replace("{in}", name) for x in c[1:]]
                status, err = run(cmd, work)
                runs += 1
                statuses[status] = statuses.get(status, 0) + 1
                left = sorted(set(os.listdir(work)) - before)
                problem = None
                if status == "timeout":
                    problem = "exceeded %d s" % TIME_LIMIT
                elif status < 0 or status > 4:
                    problem = "exit status %d" % status
                elif any(x.endswith(".tmp") for x in left):
                    problem = "left temporaries %s" % left
                elif status != 0 and left:
                    problem = "failed (exit %d) but left %s" % (status, left)
                if problem:
                    ok = False
                    keep = os.path.join(a.scratch, "failed_%s_%d_%s" % (kind, k, name))
                    with open(keep, "wb") as f:
                        f.write(mutant)
                    failures.append("%s mutant %d, %s: %s (kept as %s)\n  %s" %
                                    (kind, k, " ".join(c), problem, keep, err.strip()[:300]))
                for x in left:  # the next command starts from the same folder
                    p = os.path.join(work, x)
                    shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
            if ok:
                shutil.rmtree(work)
        print("%-7s %d mutants, exit statuses %s" % (kind, a.mutants, dict(sorted(statuses.items(), key=str))))
    print("%d runs, %d failures" % (runs, len(failures)))
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
