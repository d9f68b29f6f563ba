#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Builds tests/consumer/ against an installed probe with one CMake generator and checks the
asset steps (docs/build.md#asset-steps):
  - the outputs equal direct runs of the installed tools, byte for byte;
  - a second build runs no step (Ninja: `ninja -n` says "no work to do");
  - touching the glTF's buffer, then its texture, re-runs only the shadow step;
  - deleting one output re-creates it;
  - the program linking probe::probe runs;
  - the consumer's lighting regression test (probediff against tests/consumer/reference/) passes,
    and fails once the sky changes.
The scene is data_samples/ground_box_sun.gltf with its buffer renamed "ground box#1.bin" and an
alpha-MASK texture "Logo$1.png", names that depfiles must escape.
  run_consumer.py PREFIX DATA_SAMPLES SOURCE_DIR WORK_DIR GENERATOR"""
import json
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

STEPS = ("probe_sh:", "probe_irradiance:", "probe_specular:", "probe_shadow_maps:")


def fail(msg):
    print("run_consumer: FAIL: " + msg)
    sys.exit(1)


def run(cmd, **kw):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if p.returncode != 0:
        fail("%s exited %d:\n%s" % (" ".join(cmd), p.returncode, p.stdout))
    return p.stdout


def png_rgba(w, h, alpha):
    raw = b"".join(b"\0" + bytes([200, 100, 50, alpha]) * w for _ in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def make_samples(data, dst):
    os.makedirs(dst)
    shutil.copy(os.path.join(data, "sky_sun_latlong.exr"), dst)
    shutil.copy(os.path.join(data, "ground_box.bin"), os.path.join(dst, "ground box#1.bin"))
    with open(os.path.join(dst, "Logo$1.png"), "wb") as f:
        f.write(png_rgba(2, 2, 255))
    g = json.load(open(os.path.join(data, "ground_box_sun.gltf")))
    g["buffers"][0]["uri"] = "ground%20box%231.bin"
    g["images"] = [{"uri": "Logo$1.png"}]
    g["textures"] = [{"source": 0}]
    box = g["materials"][1]
    box["alphaMode"] = "MASK"
    box["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    json.dump(g, open(os.path.join(dst, "scene.gltf"), "w"), indent=1)


def steps_run(log):
    return [s for s in STEPS if s in log]


def build(bdir, generator):
    log = run(["cmake", "--build", bdir])
    return log


def main():
    prefix, data, source, work, generator = sys.argv[1:6]
    shutil.rmtree(work, ignore_errors=True)
    samples = os.path.join(work, "samples")
    make_samples(data, samples)
    bdir = os.path.join(work, "build")
    run(["cmake", "-S", source, "-B", bdir, "-G", generator, "-DCMAKE_PREFIX_PATH=" + prefix,
         "-DPROBE_SAMPLES=" + samples])
    log = build(bdir, generator)
    if steps_run(log) != list(STEPS):
        fail("first build did not run every step:\n" + log)

    # direct runs of the installed tools
    bin_ = os.path.join(prefix, "bin")
    direct = os.path.join(work, "direct")
    os.makedirs(os.path.join(direct, "shadows"))
    sky = os.path.join(samples, "sky_sun_latlong.exr")
    run([os.path.join(bin_, "shproject"), sky, "-q", "-o", os.path.join(direct, "sky.json")])
    run([os.path.join(bin_, "shproject"), sky, "--format", "threejs", "-q", "-o", os.path.join(direct, "sky.threejs.json")])
    run([os.path.join(bin_, "irradiance"), "--sh", os.path.join(direct, "sky.json"), "--size", "64x32", "-q", "-o",
         os.path.join(direct, "sky_irr.exr")])
    run([os.path.join(bin_, "specular"), sky, "--size", "16", "--levels", "2", "-q", "-o",
         os.path.join(direct, "sky.ktx2")])
    run([os.path.join(bin_, "shadowbake"), os.path.join(samples, "scene.gltf"), "-o", os.path.join(direct, "shadows", "scene"),
         "--manifest", os.path.join(direct, "shadows", "scene.shadows.json"), "--size", "64", "-q"])
    pairs = [("sh/sky.json", "sky.json"), ("sh/sky.threejs.json", "sky.threejs.json"), ("irr/sky_irr.exr", "sky_irr.exr"),
             ("ibl/sky.ktx2", "sky.ktx2")]
    shadow_files = open(os.path.join(bdir, "shadow_files.txt")).read().split(";")
    if len(shadow_files) < 2:
        fail("probe_shadow_maps declared no maps: %s" % shadow_files)
    for f in shadow_files:
        pairs.append((os.path.relpath(f, bdir), os.path.join("shadows", os.path.basename(f))))
    if sorted(os.listdir(os.path.join(direct, "shadows"))) != sorted(os.path.basename(f) for f in shadow_files):
        fail("declared shadow outputs %s differ from what shadowbake wrote %s"
             % (shadow_files, os.listdir(os.path.join(direct, "shadows"))))
    for built, ref in pairs:
        a, b = open(os.path.join(bdir, built), "rb").read(), open(os.path.join(direct, ref), "rb").read()
        if a != b:
            fail("%s differs from the direct run's %s" % (built, ref))

    def expect(what, wanted):
        log = build(bdir, generator)
        if steps_run(log) != wanted:
            fail("%s: expected steps %s, ran %s:\n%s" % (what, wanted, steps_run(log), log))
        if not wanted and generator == "Ninja" and "no work to do" not in run(["ninja", "-C", bdir, "-n"]):
            fail("%s: ninja -n reports work" % what)

    expect("second build", [])
    for dep in ("ground box#1.bin", "Logo$1.png"):
        time.sleep(1.1)  # file systems with 1 s mtimes
        os.utime(os.path.join(samples, dep))
        expect("touching " + dep, ["probe_shadow_maps:"])
        expect("build after touching " + dep, [])
    summary = json.load(open(os.path.join(bdir, "ibl", "sky.ktx2.json")))
    if [lv["size"] for lv in summary["levels"]] != [16, 8]:
        fail("probe_specular's summary lists levels %s" % summary["levels"])
    for built in ("irr/sky_irr.exr", "ibl/sky.ktx2", os.path.relpath(shadow_files[-1], bdir)):
        os.remove(os.path.join(bdir, built))
        build(bdir, generator)
        if not os.path.exists(os.path.join(bdir, built)):
            fail("deleting %s: the build did not re-create it" % built)
        expect("build after re-creating " + built, [])

    out = run([os.path.join(bdir, "probe_consumer_lib"), os.path.join(samples, "scene.gltf")])
    if not out.startswith("Y00 0.282094792 triangles ") or "lights 1" not in out:
        fail("probe_consumer_lib printed " + out)
    # the lighting regression test: passes on the committed reference, fails once the sky changes
    run(["ctest", "--test-dir", bdir, "-R", "lighting_regression"])
    time.sleep(1.1)
    shutil.copy(os.path.join(data, "studio_latlong.exr"), sky)
    build(bdir, generator)
    p = subprocess.run(["ctest", "--test-dir", bdir, "-R", "lighting_regression", "--output-on-failure"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode == 0:
        fail("lighting_regression passed after the sky changed:\n" + p.stdout)
    print("run_consumer: %s: ok (%d outputs)" % (generator, len(pairs)))


if __name__ == "__main__":
    main()
