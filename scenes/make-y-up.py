#!/usr/bin/env python3
"""Writes scenes/y-up/*.json from the Z-up example scenes: the same warps for Y-up volumes
(Houdini, most meshes: y up, +z towards the front camera). Every scene is in bbox units, so
the turn is about the box centre h = (1/2, 1/2, 1/2): p' = R (p - h) + h, v' = R v, with
R (x, y, z) = (x, z, -y) (Blender's up z becomes y, its front -y becomes +z).
Run from the top folder: python3 scenes/make-y-up.py"""
import json, os, re

R = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
H = [0.5, 0.5, 0.5]
POINT_KEYS = {"origin", "from", "to"}
VECTOR_KEYS = {"u", "v", "w"}


def mul(m, v):
    return [sum(m[r][c] * v[c] for c in range(3)) for r in range(3)]


def point(p):
    q = mul(R, [p[i] - H[i] for i in range(3)])
    return [round(q[i] + H[i], 9) for i in range(3)]


def vector(v):
    return [round(x, 9) for x in mul(R, v)]


def geom(g):
    return {k: point(v) if k in POINT_KEYS else vector(v) if k in VECTOR_KEYS else v
            for k, v in g.items()}


def affine(m):
    L = [row[:3] for row in m[:3]]
    t = [row[3] for row in m[:3]]
    Rt = [[R[c][r] for c in range(3)] for r in range(3)]
    L2 = [[sum(R[i][a] * L[a][b] * Rt[b][j] for a in range(3) for b in range(3))
           for j in range(3)] for i in range(3)]
    # x_out' = L2 (x' - h) + R (L h + t - h) + h
    shift = mul(R, [mul(L, H)[i] + t[i] - H[i] for i in range(3)])
    t2 = [shift[i] + H[i] - mul(L2, H)[i] for i in range(3)]
    return [[round(x, 9) for x in L2[i]] + [round(t2[i], 9)] for i in range(3)]


def warp(w):
    assert w.get("space") == "bbox", "only bbox scenes turn with their volume"
    w = dict(w)
    if w["type"] == "affine":
        w["matrix"] = affine(w["matrix"])
    elif w["type"] == "features":
        w["features"] = [dict(f, source=geom(f["source"]), target=geom(f["target"]))
                         for f in w["features"]]
    else:
        raise SystemExit("cannot turn a %s warp" % w["type"])
    return w


here = os.path.dirname(os.path.abspath(__file__))
SCENES = ["bend-segments.json", "pull-points.json", "rotate-affine.json", "squash-boxes.json",
          "twist-rectangles.json"]  # the Z-up feature and affine examples
for name in SCENES:
    s = json.load(open(os.path.join(here, name)))
    s["comment"] = ("Y-up copy of ../%s, made by make-y-up.py (up is y here, the front +z; "
                    "the comment says it for Z-up): " % name) + s["comment"]
    s["warps"] = [warp(w) for w in s["warps"]]
    text = json.dumps(s, indent=1)
    flat = lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]"
    for _ in range(2):  # numbers, then the matrix's rows, on one line
        text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", flat, text)
    with open(os.path.join(here, "y-up", name), "w") as f:
        f.write(text + "\n")
