#!/usr/bin/env python3
"""Writes scenes/data/sky.hdr, the example environment map: a procedural sky (a blue gradient, a
warm sun disc of 1.5 degrees at 40 degrees elevation, a grey-brown ground) as a 256 x 128
latitude-longitude Radiance RGBE image with flat scanlines. Ours, made by this script, so the
repository holds no third-party image. Usage: scripts/make_sky_hdr.py [OUT [WIDTH HEIGHT]]"""
import math
import struct
import sys


def rgbe(r, g, b):
    v = max(r, g, b)
    if v < 1e-32:
        return b"\0\0\0\0"
    m, e = math.frexp(v)
    s = m * 256.0 / v
    return struct.pack("BBBB", int(r * s), int(g * s), int(b * s), e + 128)


def radiance(d):
    x, y, z = d
    sun = (math.cos(math.radians(40)) * math.sin(math.radians(120)), math.sin(math.radians(40)),
           -math.cos(math.radians(40)) * math.cos(math.radians(120)))
    if x * sun[0] + y * sun[1] + z * sun[2] > math.cos(math.radians(1.5)):
        return (3000.0, 2700.0, 2200.0)
    if y < 0:
        return (0.25, 0.22, 0.18)  # ground
    t = y ** 0.5
    return (0.6 + (0.25 - 0.6) * t, 0.75 + (0.45 - 0.75) * t, 1.0 + (0.95 - 1.0) * t)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/data/sky.hdr"
    w, h, sub = 256, 128, 4
    if len(sys.argv) > 3:
        w, h = int(sys.argv[2]), int(sys.argv[3])
    rows = []
    for j in range(h):
        row = bytearray()
        for i in range(w):
            acc = [0.0, 0.0, 0.0]
            for sj in range(sub):
                for si in range(sub):
                    u, v = (i + (si + 0.5) / sub) / w, (j + (sj + 0.5) / sub) / h
                    phi, theta = 2 * math.pi * u, math.pi * v
                    d = (math.sin(theta) * math.sin(phi), math.cos(theta),
                         -math.sin(theta) * math.cos(phi))
                    c = radiance(d)
                    for k in range(3):
                        acc[k] += c[k] / (sub * sub)
            row += rgbe(*acc)
        rows.append(bytes(row))
    with open(out, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(b"-Y %d +X %d\n" % (h, w))
        for r in rows:
            f.write(r)


if __name__ == "__main__":
    main()
