# SPDX-License-Identifier: Apache-2.0
"""--negative keep|zero|error (docs/conventions.md#negative-pixels) on crafted maps: one warning
per file with the count and the first position, whatever the chunking; zero equals the map with
those channels set to 0; error exits 2 naming the file; -Inf stays the non-finite policy's.

usage: negative_test.py BIN_DIR SCRATCH_DIR"""
import json
import math
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfm import write_pfm  # noqa: E402

BIN, SCRATCH = (os.path.abspath(a) for a in sys.argv[1:3])
W, H = 256, 128
# Negative pixels: (x, y) -> the pixel. Rows 2 to 120: many reads of every chunk size.
NEG = {(5, 2): (-0.25, 0.5, 0.5), (200, 2): (0.5, -1.0, 0.5), (7, 40): (0.5, 0.5, -2.0), (3, 120): (-1, -1, -1)}
failures = []


def base(x, y):
    return (1.0 + 0.5 * math.sin(x * 0.1), 1.0 + 0.25 * math.cos(y * 0.2), 0.75)


def crafted(x, y):
    return NEG.get((x, y), base(x, y))


def zeroed(x, y):
    return tuple(max(c, 0.0) for c in crafted(x, y))


def run(tool, *args):
    return subprocess.run([os.path.join(BIN, tool), *args], cwd=SCRATCH, capture_output=True, text=True)


def expect(cond, what, p):
    if not cond:
        failures.append(f"{what}: exit {p.returncode}, stderr {p.stderr!r}")


def warnings_of(p):
    return [l for l in p.stderr.splitlines() if "negative" in l]


def check_keep(tool, args, label):
    for threads in ("1", "0"):
        p = run(tool, *args, "--threads", threads)
        w = warnings_of(p)
        expect(p.returncode == 0 and len(w) == 1 and
               w[0].endswith(f"{label}: 4 pixel(s) have a negative value, the first at (5, 2); kept as they are"),
               f"{tool} keep --threads {threads}: one warning with the count and the first position", p)


def check_error(tool, args, path, where="(5, 2)"):
    p = run(tool, *args, "--negative", "error")
    expect(p.returncode == 2 and p.stderr.count("\n") == 1 and f": {path}: " in p.stderr and where in p.stderr
           and "--negative zero" in p.stderr, f"{tool} --negative error: exit 2, one line naming {path}", p)


def radiance(p):
    return json.loads(p.stdout)["radiance"]


def main():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    write_pfm(os.path.join(SCRATCH, "neg.pfm"), W, H, crafted)
    write_pfm(os.path.join(SCRATCH, "zeroed.pfm"), W, H, zeroed)

    # shproject: streamed in chunks of rows (8 on one thread, 2 in a ring with a decoder thread).
    check_keep("shproject", ["neg.pfm"], "neg.pfm")
    check_error("shproject", ["neg.pfm"], "neg.pfm")
    z, ref = run("shproject", "neg.pfm", "--negative", "zero"), run("shproject", "zeroed.pfm")
    expect(z.returncode == 0 and not warnings_of(z) and radiance(z) == radiance(ref),
           "shproject --negative zero: the coefficients of the zeroed map, no warning", z)
    k = run("shproject", "neg.pfm", "-q")
    expect(k.returncode == 0 and k.stderr == "" and json.loads(k.stdout)["stats"]["negative_pixels"] == 4,
           "shproject -q: no warning, stats.negative_pixels 4", k)

    # irradiance: the exact method reads the map whole; the sh method streams it.
    check_keep("irradiance", ["neg.pfm", "--method", "exact", "--size", "16x8", "-o", "e.exr"], "neg.pfm")
    check_keep("irradiance", ["neg.pfm", "-o", "s.exr"], "neg.pfm")
    check_error("irradiance", ["neg.pfm", "--method", "exact", "--size", "16x8", "-o", "e.exr"], "neg.pfm")
    z = run("irradiance", "neg.pfm", "--method", "exact", "--size", "16x8", "--negative", "zero", "-o", "z.exr")
    ref = run("irradiance", "zeroed.pfm", "--method", "exact", "--size", "16x8", "-o", "ref.exr")
    same = z.returncode == 0 and ref.returncode == 0 and \
        open(os.path.join(SCRATCH, "z.exr"), "rb").read() == open(os.path.join(SCRATCH, "ref.exr"), "rb").read()
    expect(same and not warnings_of(z), "irradiance --negative zero: the map of the zeroed input", z)

    # specular reads the map whole.
    spec = ["neg.pfm", "--size", "16", "--levels", "2", "-o", "sp_%l_%f.exr"]
    check_keep("specular", spec, "neg.pfm")
    check_error("specular", spec, "neg.pfm")

    # Six faces: the position names the face.
    for f in ("px", "nx", "py", "ny", "pz", "nz"):
        write_pfm(os.path.join(SCRATCH, f"cube_{f}.pfm"), 16, 16,
                  lambda x, y, f=f: (-0.5, 1, 1) if (f == "ny" and (x, y) == (3, 9)) else (1, 1, 1))
    p = run("shproject", "--faces", "cube_%s.pfm")
    w = warnings_of(p)
    expect(p.returncode == 0 and len(w) == 1 and "1 pixel(s) have a negative value, the first at (3, 9) of face 3"
           in w[0], "shproject --faces: the face of the first negative pixel", p)
    check_error("shproject", ["--faces", "cube_%s.pfm", "--threads", "1"], "cube_ny.pfm", "(3, 9) of face 3")

    # -Inf is not a negative value for --negative: the non-finite policy decides.
    write_pfm(os.path.join(SCRATCH, "inf.pfm"), 16, 8, lambda x, y: (-math.inf, 1, 1) if (x, y) == (1, 1) else (1, 1, 1))
    p = run("shproject", "inf.pfm", "--negative", "error", "--nonfinite", "zero")
    expect(p.returncode == 0 and not warnings_of(p), "-Inf under --nonfinite zero --negative error: accepted", p)
    p = run("shproject", "inf.pfm", "--negative", "zero")
    expect(p.returncode == 2 and "NaN or infinite" in p.stderr, "-Inf under --nonfinite error: the non-finite error", p)

    # probeview --sheet refuses before it needs a GL context.
    if os.path.exists(os.path.join(BIN, "probeview")):
        sh = run("shproject", "zeroed.pfm", "-o", "sh.json")
        expect(sh.returncode == 0, "shproject zeroed.pfm", sh)
        check_error("probeview", ["--sheet", "neg.pfm", "--sh", "sh.json", "-o", "sheet.png"], "neg.pfm")
    for f in failures:
        print("FAIL", f)
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
