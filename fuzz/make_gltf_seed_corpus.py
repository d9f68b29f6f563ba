#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the seed corpus of the glTF fuzzer (fuzz/corpus/gltf): small glTF 2.0 documents with
data-URI buffers and their GLB forms, covering what the loader reads (indexed and unindexed
triangles, strips and fans, interleaved and quantized positions, sparse accessors, morph
targets, skins, node hierarchies, MASK materials with a PNG texture, KHR_lights_punctual
lights, cameras), plus a few broken variants. Deterministic: rerunning it rewrites the same bytes.

usage: fuzz/make_gltf_seed_corpus.py [OUTDIR]   (default: fuzz/corpus/gltf beside this script)
"""
import base64
import json
import os
import struct
import sys
import zlib

TRI = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 1.0, 0.0)]


def png(w, h, alpha):
    """An RGBA8 PNG (filter 0 rows, zlib from the standard library)."""
    rows = b"".join(b"\0" + b"".join(bytes([200, 100, 50, alpha(i, j)]) for i in range(w)) for j in range(h))

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


class Doc:
    def __init__(self):
        self.bin = bytearray()
        self.j = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}], "nodes": [],
                  "meshes": [], "accessors": [], "bufferViews": []}

    def view(self, data, stride=0):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            v["byteStride"] = stride
        self.bin += data
        self.j["bufferViews"].append(v)
        return len(self.j["bufferViews"]) - 1

    def accessor(self, view, ctype, count, typ, **kw):
        a = {"componentType": ctype, "count": count, "type": typ}
        if view is not None:
            a["bufferView"] = view
        a.update(kw)
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1

    def positions(self, pts):
        data = b"".join(struct.pack("<3f", *p) for p in pts)
        lo = [min(p[k] for p in pts) for k in range(3)]
        hi = [max(p[k] for p in pts) for k in range(3)]
        return self.accessor(self.view(data), 5126, len(pts), "VEC3", min=lo, max=hi)

    def indices(self, idx):
        return self.accessor(self.view(struct.pack("<%dH" % len(idx), *idx)), 5123, len(idx), "SCALAR")

    def mesh(self, prim, root=True, **node):
        self.j["meshes"].append({"primitives": [prim]})
        node["mesh"] = len(self.j["meshes"]) - 1
        return self.node(node, root)

    def node(self, node, root=True):
        self.j["nodes"].append(node)
        n = len(self.j["nodes"]) - 1
        if root:
            self.j["scenes"][0]["nodes"].append(n)
        return n

    def gltf(self):
        d = dict(self.j)
        if self.bin:
            d["buffers"] = [{"byteLength": len(self.bin),
                             "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()}]
        return json.dumps(d, separators=(",", ":")).encode()

    def glb(self):
        d = dict(self.j)
        binc = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        if self.bin:
            d["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(d, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        out = struct.pack("<I4s", len(js), b"JSON") + js
        if self.bin:
            out += struct.pack("<I4s", len(binc), b"BIN\0") + binc
        return struct.pack("<4sII", b"glTF", 2, 12 + len(out)) + out


def triangle():
    d = Doc()
    d.mesh({"attributes": {"POSITION": d.positions(TRI[:3])}, "indices": d.indices([0, 1, 2])})
    return d


def seeds():
    out = {}
    d = triangle()
    out["triangle"] = d
    d = Doc()
    p = d.positions(TRI)
    d.mesh({"attributes": {"POSITION": p}, "mode": 5})
    d.mesh({"attributes": {"POSITION": p}, "mode": 6, "indices": d.indices([0, 1, 3, 2])},
           translation=[0, 0, 1])
    d.mesh({"attributes": {"POSITION": p}, "mode": 1})
    out["strip_fan_lines"] = d
    d = Doc()  # interleaved, quantized (SHORT normalized)
    data = b"".join(struct.pack("<3hxx", int(x * 32767), int(y * 32767), int(z * 32767)) for x, y, z in TRI[:3])
    pos = d.accessor(d.view(data, 8), 5122, 3, "VEC3", normalized=True)
    d.j["extensionsUsed"] = d.j["extensionsRequired"] = ["KHR_mesh_quantization"]
    d.mesh({"attributes": {"POSITION": pos}}, scale=[2, -1, 1])
    out["quantized"] = d
    d = Doc()  # sparse accessor without a buffer view
    si = d.view(struct.pack("<2H", 1, 2))
    sv = d.view(struct.pack("<6f", 1, 0, 0, 0, 1, 0))
    pos = d.accessor(None, 5126, 3, "VEC3",
                     sparse={"count": 2, "indices": {"bufferView": si, "componentType": 5123}, "values": {"bufferView": sv}})
    d.mesh({"attributes": {"POSITION": pos}})
    out["sparse"] = d
    d = triangle()  # morph target with POSITION and NORMAL
    nrm = d.accessor(d.view(struct.pack("<9f", *([0, 0, 1] * 3))), 5126, 3, "VEC3")
    dp = d.accessor(d.view(struct.pack("<9f", 0, 0, 1, 0, 0, 0, 0, 0, 0)), 5126, 3, "VEC3")
    d.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = nrm
    d.j["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": dp, "NORMAL": nrm}]
    d.j["meshes"][0]["weights"] = [0.5]
    out["morph"] = d
    d = triangle()  # skin with two joints
    j0 = d.node({"translation": [0, 1, 0], "children": []}, True)
    j1 = d.node({"rotation": [0, 0, 0.7071068, 0.7071068]}, False)
    d.j["nodes"][j0]["children"] = [j1]
    joints = d.accessor(d.view(bytes([0, 1, 0, 0] * 3)), 5121, 3, "VEC4")
    weights = d.accessor(d.view(struct.pack("<12f", *([0.5, 0.5, 0, 0] * 3))), 5126, 3, "VEC4")
    ibm = d.accessor(d.view(struct.pack("<32f", *([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] * 2))), 5126, 2, "MAT4")
    d.j["skins"] = [{"joints": [j0, j1], "inverseBindMatrices": ibm}]
    d.j["meshes"][0]["primitives"][0]["attributes"].update({"JOINTS_0": joints, "WEIGHTS_0": weights})
    d.j["nodes"][0]["skin"] = 0
    out["skin"] = d
    d = triangle()  # MASK material with a PNG in a buffer view, and an unused image
    uv = d.accessor(d.view(struct.pack("<6f", 0, 0, 1, 0, 0, 1)), 5126, 3, "VEC2")
    d.j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = uv
    d.j["meshes"][0]["primitives"][0]["material"] = 0
    img = d.view(png(4, 4, lambda i, j: 255 if i >= 2 else 0))
    d.j["images"] = [{"bufferView": img, "mimeType": "image/png"},
                     {"uri": "data:image/png;base64," + base64.b64encode(png(2, 2, lambda i, j: 128)).decode()}]
    d.j["samplers"] = [{"magFilter": 9728, "wrapS": 33071, "wrapT": 33648}]
    d.j["textures"] = [{"source": 0, "sampler": 0}, {"source": 1}]
    d.j["materials"] = [{"alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": True,
                         "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "baseColorTexture": {"index": 0}}}]
    out["mask_texture"] = d
    d = triangle()  # lights and a camera in a hierarchy
    d.j["extensionsUsed"] = ["KHR_lights_punctual"]
    d.j["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "name": "s", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
        {"type": "point", "range": 10}, {"type": "directional", "color": [1, 0.9, 0.8], "intensity": 2}]}}
    kids = [d.node({"translation": [0, 2, 2], "extensions": {"KHR_lights_punctual": {"light": k}}}, False)
            for k in range(3)]
    cam = d.node({"camera": 0, "translation": [0, 0, 3]}, False)
    d.j["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 50}}]
    d.node({"children": kids + [cam], "rotation": [0, 0.3826834, 0, 0.9238795]})
    out["lights_camera"] = d
    return out


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "gltf")
    os.makedirs(outdir, exist_ok=True)
    files = {}
    for name, d in seeds().items():
        files[name + ".gltf"] = d.gltf()
        files[name + ".glb"] = d.glb()
    t = triangle()
    t.j["accessors"][0]["count"] = 2 ** 31
    files["broken_count.gltf"] = t.gltf()
    t = triangle()
    t.j["nodes"][0]["mesh"] = 2 ** 32
    files["broken_index.gltf"] = t.gltf()
    t = triangle()
    t.j["extras"] = "@"
    files["broken_deep.gltf"] = t.gltf().replace(b'"@"', b"[" * 80 + b"]" * 80)
    files["broken_truncated.glb"] = triangle().glb()[:40]
    for name, data in sorted(files.items()):
        with open(os.path.join(outdir, name), "wb") as f:
            f.write(data)
    print("wrote %d files to %s" % (len(files), outdir))


if __name__ == "__main__":
    main()
