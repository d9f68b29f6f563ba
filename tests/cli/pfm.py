# SPDX-License-Identifier: Apache-2.0
"""Crafted environment maps for the CLI tests: a Portable Float Map (docs/image_io.md) written
from a pixel function, without any of the project's code."""
import array
import math
import struct


def write_pfm(path, width, height, pixel):
    """pixel(x, y) -> (r, g, b), row 0 on top; PFM stores rows bottom-up, little-endian."""
    data = array.array("f")
    for y in reversed(range(height)):
        for x in range(width):
            data.extend(pixel(x, y))
    if struct.pack("=f", 1.0) != struct.pack("<f", 1.0):
        data.byteswap()
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (width, height))
        f.write(data.tobytes())

