#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""shadowbake --depfile with hostile file names, read by the real GNU make and Ninja
(docs/shadowbake.md#depfiles). For names that can be spelled, both tools must see exactly the
file: up to date after the run, out of date once the file is touched, and `ninja -t deps` names
it. Names that cannot be spelled (a newline followed by a tab and a command, `;`, quotes, ...)
are refused (exit 2; exit 1 for the output prefix) with a message, nothing is written, and the
injected command never runs.
  depfile_test.py SHADOWBAKE DATA_SAMPLES WORK"""
import json
import os
import shutil
import subprocess
import sys
import time
import urllib.parse

ACCEPTED = ["a b.bin", "d$1.bin", "h#x.bin", "c:d.bin", "p%q.bin", "ut\u20ac.bin", "x~y.bin", "b{1}@!,+.bin",
            "two  spaces.bin", "$HOME.bin", "~x.bin"]
REFUSED = ["nl\n\ttouch PWNED\n.bin", "tab\tx.bin", "semi;touch PWNED.bin", "q'x.bin", "amp&x.bin", "bs\\x.bin",
           "eq=x.bin", "$(shell touch PWNED).bin", "star*.bin", "pipe|x.bin", "cr\rx.bin"]
failures = []


def fail(msg):
    failures.append(msg)
    print("depfile_test: FAIL: " + msg)


def run(cmd, cwd, check=True):
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if check and p.returncode != 0:
        fail("%s exited %d: %s" % (cmd, p.returncode, p.stdout))
    return p


def scene(work, data, name):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    shutil.copy(os.path.join(data, "ground_box.bin"), os.path.join(work, name))
    g = json.load(open(os.path.join(data, "ground_box_sun.gltf")))
    g["buffers"][0]["uri"] = urllib.parse.quote(name, safe="")
    json.dump(g, open(os.path.join(work, "scene.gltf"), "w"))


def touch_later(path, seconds):
    t = time.time() + seconds
    os.utime(path, (t, t))


def accepted(exe, data, work, name):
    scene(work, data, name)
    bake = [exe, "scene.gltf", "-o", "out", "--size", "8", "-q", "--depfile", "out.d"]
    command = " ".join("'%s'" % a for a in bake)
    # make: the depfile included by a Makefile whose rule re-runs shadowbake
    run(bake, work)
    dep = open(os.path.join(work, "out.d"), encoding="utf-8").read()
    with open(os.path.join(work, "Makefile"), "w") as f:
        f.write("out.json:\n\t%s\n-include out.d\n" % command)
    if run(["make", "-q", "out.json"], work, check=False).returncode != 0:
        fail("%r: make thinks out.json is out of date right after the run (depfile %r)" % (name, dep))
    touch_later(os.path.join(work, name), 5)
    if run(["make", "-q", "out.json"], work, check=False).returncode != 1:
        fail("%r: make does not see the touched file as a prerequisite (depfile %r)" % (name, dep))
    touch_later(os.path.join(work, name), -100)
    # ninja (deps = gcc: it reads the depfile into .ninja_deps and deletes it), the same command
    with open(os.path.join(work, "build.ninja"), "w") as f:
        f.write("rule bake\n  command = %s\n  depfile = out.d\n  deps = gcc\nbuild out.json: bake scene.gltf\n" % command)
    run(["ninja"], work)
    deps = run(["ninja", "-t", "deps", "out.json"], work).stdout
    if ("    " + name + "\n") not in deps:  # ninja drops the "./"
        fail("%r: ninja -t deps does not list it: %r" % (name, deps))
    if "no work to do" not in run(["ninja", "-n"], work).stdout:
        fail("%r: ninja has work right after building" % name)
    touch_later(os.path.join(work, name), 10)
    if "no work to do" in run(["ninja", "-n"], work).stdout:
        fail("%r: ninja does not see the touched file" % name)
    if os.path.exists(os.path.join(work, "PWNED")):
        fail("%r: an injected command ran" % name)


def refused(exe, data, work, name, prefix="out", want=2):
    scene(work, data, name)
    p = run([exe, "scene.gltf", "-o", prefix, "--size", "8", "--depfile", "out.d"], work, check=False)
    if p.returncode != want or "cannot be named in --depfile" not in p.stdout or len(p.stdout.splitlines()) != 1:
        fail("%r: want exit %d and one line naming the problem, got %d: %r" % (name, want, p.returncode, p.stdout))
    left = sorted(set(os.listdir(work)) - {"scene.gltf", name})
    if left:
        fail("%r: refused, but wrote %s" % (name, left))
    # what an older depfile would have done: nothing exists to include, make must not run anything
    with open(os.path.join(work, "Makefile"), "w") as f:
        f.write("all:\n-include out.d\n")
    run(["make"], work, check=False)
    if os.path.exists(os.path.join(work, "PWNED")):
        fail("%r: an injected command ran" % name)


def main():
    exe, data, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    for tool in ("make", "ninja"):
        if shutil.which(tool) is None:
            print("PROBE-SKIP: %s not found" % tool)
            return
    for i, name in enumerate(ACCEPTED):
        accepted(exe, data, os.path.join(work, "ok%d" % i), name)
    for i, name in enumerate(REFUSED):
        refused(exe, data, os.path.join(work, "bad%d" % i), name)
    # the target (OUT_PREFIX.json) is a command-line argument: a usage error
    refused(exe, data, os.path.join(work, "badprefix"), "plain.bin", prefix="o%ut", want=1)
    if failures:
        sys.exit(1)
    print("depfile_test: ok (%d accepted, %d refused)" % (len(ACCEPTED), len(REFUSED) + 1))


if __name__ == "__main__":
    main()
