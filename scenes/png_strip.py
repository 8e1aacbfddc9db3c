#!/usr/bin/env python3
"""png_strip.py OUT.png SCALE IN.png... - the pictures side by side, each enlarged SCALE
times (nearest pixel), bottom-aligned on a black strip. Reads the 8-bit RGB/RGBA PNGs that
`voxwarp preview --png` writes (any filter); writes RGB. Python's standard library only."""
import struct
import sys
import zlib


def read_png(path):
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', path + ': not a PNG'
    pos, idat, w = 8, b'', None
    while pos < len(data):
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, colour = struct.unpack('>IIBB', body[:10])
            assert depth == 8 and colour in (2, 6), path + ': only 8-bit RGB or RGBA'
            bpp = 3 if colour == 2 else 4
        elif kind == b'IDAT':
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line[j] for j in range(stride) if j % bpp < 3))
        prev = line
    return w, h, rows


def main():
    out, scale, ins = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    pics = [read_png(p) for p in ins]
    gap = 2 * scale
    height = max(h for _, h, _ in pics) * scale
    width = sum(w for w, _, _ in pics) * scale + gap * (len(pics) - 1)
    canvas = [bytearray(3 * width) for _ in range(height)]
    x0 = 0
    for w, h, rows in pics:
        top = height - h * scale
        for y in range(h * scale):
            src = rows[y // scale]
            line = canvas[top + y]
            for x in range(w * scale):
                s = (x // scale) * 3
                line[3 * (x0 + x):3 * (x0 + x) + 3] = src[s:s + 3]
        x0 += w * scale + gap
    raw = b''.join(b'\x00' + bytes(r) for r in canvas)

    def chunk(kind, body):
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body))
    png = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0))
    png += chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')
    open(out, 'wb').write(png)


if __name__ == '__main__':
    main()
