#!/usr/bin/env python3
"""Writes the example cages of scenes/ (run from anywhere; rewrites the files beside it).

bunny-cage.off: a box around the Stanford bunny of tests/data/fetch-meshes (world bbox
about [-4.8, 4.8] x [0, 9.6] x [-3.6, 3.7]), each face a grid of quads split in two;
bunny-cage-bent.off: the same vertices bent about the z axis (the angle grows with
height) and squashed (y x 0.8, x and z x 1.1)."""
import math
import os

here = os.path.dirname(os.path.abspath(__file__))
lo, hi = (-5.6, -0.8, -4.4), (5.6, 10.4, 4.5)
n = (3, 4, 3)  # quads along x, y, z


def cube_surface():
    pts, index, tris = [], {}, []

    def point(p):
        key = tuple(round(c, 9) for c in p)
        if key not in index:
            index[key] = len(pts)
            pts.append(p)
        return index[key]

    for axis in range(3):
        a1, a2 = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            for i in range(n[a1]):
                for j in range(n[a2]):
                    v = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = hi[axis] if side else lo[axis]
                        p[a1] = lo[a1] + (hi[a1] - lo[a1]) * (i + di) / n[a1]
                        p[a2] = lo[a2] + (hi[a2] - lo[a2]) * (j + dj) / n[a2]
                        v.append(point(p))
                    tris += [(v[0], v[1], v[2]), (v[0], v[2], v[3])]
    return pts, tris


def bend_squash(p):
    x, y, z = p
    t = (y - lo[1]) / (hi[1] - lo[1])
    ang = 0.45 * t * t  # radians, about z through the base centre
    x, y = x * math.cos(ang) - (y - lo[1]) * math.sin(ang), x * math.sin(ang) + (y - lo[1]) * math.cos(ang) + lo[1]
    return (1.1 * x, lo[1] + 0.8 * (y - lo[1]), 1.1 * z)


def write_off(name, pts, tris):
    with open(os.path.join(here, name), "w") as f:
        f.write("OFF\n# %s, written by make_cages.py\n%d %d 0\n" % (name, len(pts), len(tris)))
        for p in pts:
            f.write("%.6f %.6f %.6f\n" % tuple(p))
        for t in tris:
            f.write("3 %d %d %d\n" % t)


pts, tris = cube_surface()
write_off("bunny-cage.off", pts, tris)
write_off("bunny-cage-bent.off", [bend_squash(p) for p in pts], tris)
