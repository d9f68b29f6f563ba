#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the seed corpora of the fuzz targets (docs/reliability.md#how-it-is-tested):
  image/   the image fuzzer: tiny Radiance .hdr files (flat, new-style RLE, old-style RLE, every
           orientation, EXPOSURE, XYZE), PFM files (both byte orders, grey) and uncompressed
           scanline EXRs, all built byte by byte from the format specs, plus broken variants;
  exr/     the EXR fuzzer: the EXRs above, headers that claim more than the file holds (a string
           attribute of 2^31 - 16 bytes, a negative size, a data window of 2^40 pixels), the
           multi-part, tiled and long-name flags, and the repository's OpenEXR-written samples;
  shjson/  the shproject JSON fuzzer: valid documents of orders 0 to 2, windowed ones, and the
           malformed kinds irradiance --sh reports (NaN, null, wrong counts, deep nesting).
Deterministic: rerunning it rewrites the same bytes.

usage: fuzz/make_seed_corpus.py [OUTDIR]   (default: fuzz/corpus beside this script)
"""
import os
import struct
import sys


def hdr(res, pixels, extra="", fmt="32-bit_rle_rgbe"):
    head = "#?RADIANCE\n# seed\n" + extra + "FORMAT=" + fmt + "\n\n" + res + "\n"
    return head.encode() + pixels


def flat(w, h, seed=0):
    out = bytearray()
    for j in range(h):
        for i in range(w):
            out += bytes([(i * 37 + seed) % 256, (j * 11) % 256, (i + j) % 256, 128 + (i % 8)])
    return bytes(out)


def rle_scanline(pix):
    """New-style RLE (Ward, Graphics Gems II): marker 2,2,hi,lo then 4 planes of runs/literals."""
    n = len(pix)
    out = bytearray([2, 2, n >> 8, n & 255])
    for ch in range(4):
        plane = [p[ch] for p in pix]
        i = 0
        while i < n:
            run = 1
            while i + run < n and run < 127 and plane[i + run] == plane[i]:
                run += 1
            if run >= 3:
                out += bytes([128 + run, plane[i]])
                i += run
            else:
                lit = min(n - i, 2)
                out += bytes([lit]) + bytes(plane[i:i + lit])
                i += lit
    return bytes(out)


def rle_image(w, h):
    out = bytearray()
    for j in range(h):
        pix = [((i // 5) % 256, j % 256, 200 if i < w // 2 else i % 256, 130) for i in range(w)]
        out += rle_scanline(pix)
    return bytes(out)


def pfm(w, h, channels, little):
    magic = b"PF" if channels == 3 else b"Pf"
    fmt = ("<" if little else ">") + "f"
    data = b"".join(struct.pack(fmt, (k % 17) * 0.5 - 2.0) for k in range(w * h * channels))
    return magic + b"\n%d %d\n%s\n" % (w, h, b"-1.0" if little else b"1.0") + data


def exr(w, h, channels=("B", "G", "R")):
    """Uncompressed single-part scanline EXR (OpenEXR file layout document), FLOAT channels."""
    def attr(name, typ, value):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(value)) + value

    chlist = b"".join(c.encode() + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in sorted(channels)) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = (attr("channels", "chlist", chlist) + attr("compression", "compression", b"\0") +
              attr("dataWindow", "box2i", box) + attr("displayWindow", "box2i", box) +
              attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
              attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
              attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    start = 8 + len(header) + 8 * h
    line_bytes = 4 * w * len(channels)
    offsets = b"".join(struct.pack("<Q", start + y * (8 + line_bytes)) for y in range(h))
    lines = b""
    for y in range(h):
        data = b"".join(struct.pack("<f", c * 10 + x + 0.25 * y) for c in range(len(channels)) for x in range(w))
        lines += struct.pack("<ii", y, line_bytes) + data
    return b"\x76\x2f\x31\x01" + struct.pack("<I", 2) + header + offsets + lines


def image_seeds():
    seeds = {
        "flat_std.hdr": hdr("-Y 3 +X 4", flat(4, 3)),
        "rle_std.hdr": hdr("-Y 4 +X 40", rle_image(40, 4)),
        "rle_exposure.hdr": hdr("-Y 2 +X 16", rle_image(16, 2), "EXPOSURE=2.0\nEXPOSURE=0.5\nGAMMA=1\n"),
        "xyze.hdr": hdr("-Y 2 +X 3", flat(3, 2), "", "32-bit_rle_xyze"),
        "primaries.hdr": hdr("-Y 1 +X 2", flat(2, 1), "PRIMARIES=0.68 0.32 0.265 0.69 0.15 0.06 0.3127 0.329\n"),
        "old_rle.hdr": hdr("-Y 2 +X 6", bytes([9, 8, 7, 130, 1, 1, 1, 5, 3, 3, 3, 129, 1, 1, 1, 5])),
        "rgbe_magic.hdr": b"#?RGBE\n\n-Y 1 +X 2\n" + flat(2, 1),
        "truncated.hdr": hdr("-Y 4 +X 40", rle_image(40, 4))[:-7],
        "pfm_le.pfm": pfm(3, 2, 3, True),
        "pfm_be.pfm": pfm(2, 3, 3, False),
        "pfm_grey.pfm": pfm(4, 2, 1, True),
        "pfm_truncated.pfm": pfm(4, 4, 3, True)[:-5],
        "rgb.exr": exr(4, 3),
        "y.exr": exr(3, 2, ("Y",)),
        "exr_truncated.exr": exr(4, 3)[:-9],
    }
    for k, (a, b) in enumerate([("-Y", "-X"), ("+Y", "+X"), ("+Y", "-X")]):
        seeds["orient_%d.hdr" % k] = hdr("%s 2 %s 3" % (a, b), flat(3, 2, k))
    for k, (a, b) in enumerate([("+X", "-Y"), ("+X", "+Y"), ("-X", "-Y"), ("-X", "+Y")]):
        seeds["transposed_%d.hdr" % k] = hdr("%s 3 %s 2" % (a, b), flat(3, 2, k))
    return seeds


def exr_attr(name, typ, size, value):
    return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", size) + value


def exr_seeds(repo):
    base = exr(4, 3)
    header_end = base.index(b"screenWindowWidth")  # insert attributes before the last one
    def with_attr(a):
        return base[:header_end] + a + base[header_end:]
    seeds = {
        "rgb.exr": base,
        "y.exr": exr(3, 2, ("Y",)),
        "truncated.exr": base[:-9],
        "string_bomb.exr": with_attr(exr_attr("comments", "string", 0x7FFFFFF0, b"a" * 16)),
        "negative_size.exr": with_attr(exr_attr("comments", "string", -8, b"")),
        "opaque_attr.exr": with_attr(exr_attr("probe:blob", "probeOpaque", 4, b"abcd")),
        "string_attr.exr": with_attr(exr_attr("owner", "string", 5, b"probe")),
        "huge_window.exr": base.replace(struct.pack("<iiii", 0, 0, 3, 2), struct.pack("<iiii", 0, 0, 1 << 20, 1 << 20), 1),
        "multipart_flag.exr": base[:5] + bytes([base[5] | 0x10]) + base[6:],
        "tiled_flag.exr": base[:5] + bytes([base[5] | 0x02]) + base[6:],
        "long_names_flag.exr": base[:5] + bytes([base[5] | 0x04]) + base[6:],
        "header_only.exr": base[:8],
    }
    for name in ("furnace_latlong.exr", "furnace_hcross.exr"):  # written by OpenEXR (compressed)
        with open(os.path.join(repo, "data_samples", name), "rb") as f:
            seeds["sample_" + name] = f.read()
    return seeds


def sh_doc(order, convention=""):
    n = (order + 1) ** 2
    rows = ",".join("[%g,%g,%g]" % (0.5 / (k + 1), 0.25 / (k + 1), -0.125 * k) for k in range(n))
    return ('{"generator":"shproject 0.1.0","convention":{%s"order":%d},"radiance":[%s]}' %
            (convention, order, rows)).encode()


def shjson_seeds():
    return {
        "order0.json": sh_doc(0),
        "order1.json": sh_doc(1),
        "order2.json": sh_doc(2),
        "hann.json": sh_doc(2, '"window":"hann","cutoff":3,'),
        "bare.json": b'{"radiance":[[1,1,1]]}',
        "nan.json": b'{"radiance":[[NaN,1,1]]}',
        "null.json": b'{"radiance":[[null,1,1]]}',
        "huge.json": b'{"radiance":[[1e400,1,1]]}',
        "count.json": b'{"radiance":[[1,1,1],[2,2,2]]}',
        "order_mismatch.json": b'{"convention":{"order":1},"radiance":[[1,1,1]]}',
        "not_triple.json": b'{"radiance":[[1,1]]}',
        "deep.json": b'{"radiance":' + b"[" * 1000 + b"]" * 1000 + b"}",
        "empty.json": b"",
        "array.json": b"[]",
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "corpus")
    for kind, seeds in (("image", image_seeds()), ("exr", exr_seeds(os.path.dirname(here))),
                        ("shjson", shjson_seeds())):
        out = os.path.join(root, kind)
        os.makedirs(out, exist_ok=True)
        for name, data in sorted(seeds.items()):
            with open(os.path.join(out, name), "wb") as f:
                f.write(data)
        print("wrote %d seeds to %s" % (len(seeds), out))


if __name__ == "__main__":
    main()
