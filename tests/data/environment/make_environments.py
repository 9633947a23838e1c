"""Writes the environment maps of voltf's environment-lighting tests with the Python standard
library only (zlib, struct): nothing here is written by voltf or by the `image` crate it reads
them with.

    python3 make_environments.py

- blue-over-red.png: 64 x 32 RGB8 PNG, rows 0-15 pure blue (0, 0, 255), rows 16-31 pure red
  (255, 0, 0): an equirectangular map whose upper hemisphere is blue and lower red.
- red-over-blue.png: the same, upside down (rows 0-15 red, rows 16-31 blue).
- left-right.png: 64 x 32 RGB8 PNG, columns 32-63 (the +x hemisphere in voltf's convention,
  u = 3/4 faces +x) white (255, 255, 255), columns 0-31 black.
- ramp.hdr: 32 x 16 Radiance RGBE, flat (uncompressed) scanlines: texel (x, y) holds the
  radiance r = (x + 1) / 16, g = (y + 1) / 8, b = 2, exact in RGBE with exponent byte 130
  (value = mantissa / 64; mantissas 4 (x + 1), 8 (y + 1), 128).
"""

import struct
import zlib


def png(path, width, height, rgb_of):
    rows = b"".join(
        b"\x00" + b"".join(bytes(rgb_of(x, y)) for x in range(width)) for y in range(height)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", header))
        f.write(chunk(b"IDAT", zlib.compress(rows, 9)))
        f.write(chunk(b"IEND", b""))


def hdr(path, width, height):
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(b"-Y %d +X %d\n" % (height, width))
        for y in range(height):
            for x in range(width):
                # value = mantissa / 256 * 2^(exponent - 128); exponent 130 scales by 4 / 256.
                f.write(bytes([4 * (x + 1), 8 * (y + 1), 128, 130]))


png("blue-over-red.png", 64, 32, lambda x, y: (0, 0, 255) if y < 16 else (255, 0, 0))
png("red-over-blue.png", 64, 32, lambda x, y: (255, 0, 0) if y < 16 else (0, 0, 255))
png("left-right.png", 64, 32, lambda x, y: (255, 255, 255) if x >= 32 else (0, 0, 0))
hdr("ramp.hdr", 32, 16)
