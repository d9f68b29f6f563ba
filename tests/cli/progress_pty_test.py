# SPDX-License-Identifier: Apache-2.0
"""Progress bars (docs/cli.md#progress): each long-running tool, run under a pseudo-terminal,
redraws its bar several times with the share done and an ETA; with stderr not a terminal, and
with -q, it draws nothing.

usage: progress_pty_test.py BIN_DIR DATA_DIR SCRATCH_DIR"""
import os
import pty
import re
import shutil
import subprocess
import sys

BIN, DATA, SCRATCH = (os.path.abspath(a) for a in sys.argv[1:4])
BAR = re.compile(rb"\r(\S[^\r\n]*?) \[[# ]{30}\] +(\d+\.\d)%  ETA (\d+:\d\d|--:--)")
failures = []


def under_pty(argv):
    """Runs argv with stdout and stderr on a pseudo-terminal; returns (exit code, bytes seen)."""
    pid, fd = pty.fork()
    if pid == 0:
        os.chdir(SCRATCH)
        os.execv(argv[0], argv)
    out = b""
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not chunk:
            break
        out += chunk
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    return os.waitstatus_to_exitcode(status), out


def check(name, argv, want_label):
    code, seen = under_pty(argv)
    bars = BAR.findall(seen)
    shares = [float(s) for label, s, _ in bars if label == want_label]
    etas = [e for label, _, e in bars if label == want_label and e != b"--:--"]
    if code != 0:
        failures.append(f"{name}: exit {code}: {seen[-300:]!r}")
    elif len(set(shares)) < 4 or not etas:
        failures.append(f"{name}: expected several bar updates with an ETA, got {len(bars)}: {seen[-400:]!r}")
    elif shares != sorted(shares):
        failures.append(f"{name}: the share went backwards: {shares}")
    else:
        print(f"ok {name}: {len(bars)} redraws, shares {shares[0]} .. {shares[-1]}, ETAs {etas[0].decode()} ..")
    # -q on a terminal, and no terminal at all: nothing drawn.
    code_q, seen_q = under_pty(argv + ["-q"])
    if code_q != 0 or b"ETA" in seen_q or b"\r" in seen_q.replace(b"\r\n", b""):
        failures.append(f"{name} -q: exit {code_q}, expected no bar: {seen_q[-300:]!r}")
    p = subprocess.run(argv, cwd=SCRATCH, capture_output=True)
    if p.returncode != 0 or b"ETA" in p.stderr or b"\r" in p.stderr:
        failures.append(f"{name} without a terminal: exit {p.returncode}, expected no bar: {p.stderr[-300:]!r}")


def tool(name):
    return os.path.join(BIN, name)


def main():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    sky = os.path.join(DATA, "sky_sun_latlong.exr")
    # The inputs: a map made by the tools from the sample sky (irradiance's EXR writer), and five
    # more names for it (a batch needs distinct stems).
    subprocess.run([tool("shproject"), sky, "-o", "sky.json"], cwd=SCRATCH, check=True)
    subprocess.run([tool("irradiance"), "--sh", "sky.json", "--window", "auto", "--size", "2048x1024",
                    "-o", "map0.exr"], cwd=SCRATCH, check=True)
    maps = [os.path.join(SCRATCH, f"map{k}.exr") for k in range(6)]
    for m in maps[1:]:
        os.link(maps[0], m)
    check("shproject batch", [tool("shproject"), *maps, "--order", "8", "--out-dir", "sh"], b"shproject")
    # The exact method on the 2048x1024 map on one thread and the sheet with 768-pixel panels:
    # long enough (a second or two) for several redraws at most every 100 ms.
    check("irradiance --method exact",
          [tool("irradiance"), "map0.exr", "--method", "exact", "--size", "256x128", "--threads", "1", "-o",
           "exact.exr"],
          b"irradiance: exact")
    check("shadowbake", [tool("shadowbake"), os.path.join(DATA, "ground_box_sun.gltf"), "-o", "sb",
                         "--size", "4096", "--cascades", "4", "--camera", "0"], b"shadowbake")
    if os.path.exists(tool("probeview")):
        check("probeview --sheet", [tool("probeview"), "--sheet", "map0.exr", "--sh", "sky.json",
                                    "--panel", "768", "-o", "sheet.png"], b"probeview: exact")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
