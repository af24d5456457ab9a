"""Exact mesh distance and the "within delta?" decision, cspace's piece trees against FCL's
RSS distance, side by side.

Two closed meshes of 6,400 triangles each (UV spheres, 80 x 40), 50 relative poses a few
millimetres to a few centimetres apart, the same poses for both libraries. Needs numpy and
python-fcl (pip install numpy python-fcl); FCL is not a dependency of cspace.

    python3 bench/fcl_compare.py
"""
import os
import struct
import subprocess
import sys
import tempfile
import time

import fcl
import numpy as np

DELTA = 0.01  # the decision's threshold (m), inside the poses' 2-30 mm gaps


def uv_sphere(radius, seg=80, rings=40):
    verts = [(0.0, 0.0, radius)]
    for i in range(1, rings):
        phi = np.pi * i / rings
        for k in range(seg):
            a = 2 * np.pi * k / seg
            verts.append((radius * np.sin(phi) * np.cos(a), radius * np.sin(phi) * np.sin(a), radius * np.cos(phi)))
    verts.append((0.0, 0.0, -radius))
    south = len(verts) - 1
    at = lambda r, k: 1 + (r - 1) * seg + k % seg
    tris = []
    for k in range(seg):
        tris.append((0, at(1, k), at(1, k + 1)))
        for r in range(1, rings - 1):
            a, b, c, d = at(r, k), at(r + 1, k), at(r + 1, k + 1), at(r, k + 1)
            tris += [(a, b, c), (a, c, d)]
        tris.append((south, at(rings - 1, k + 1), at(rings - 1, k)))
    return np.array(verts), np.array(tris)


def write_stl(path, verts, tris):
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for i in t:
                f.write(struct.pack("<3f", *verts[i]))
            f.write(b"\0\0")


def main():
    rng = np.random.default_rng(7)
    va, ta = uv_sphere(0.1)
    vb, tb = uv_sphere(0.12)
    # STL stores f32: both libraries get the same rounded vertices.
    va, vb = va.astype(np.float32).astype(np.float64), vb.astype(np.float32).astype(np.float64)
    poses = []
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, np.pi)
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rot = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        gap = rng.uniform(0.002, 0.03)
        poses.append((rot, direction * (0.22 + gap)))
    with tempfile.TemporaryDirectory() as d:
        a_stl, b_stl, pose_file = (os.path.join(d, n) for n in ("a.stl", "b.stl", "poses.txt"))
        write_stl(a_stl, va, ta)
        write_stl(b_stl, vb, tb)
        with open(pose_file, "w") as f:
            for rot, t in poses:
                m = np.hstack([rot, t[:, None]])
                f.write(" ".join(f"{x:.17g}" for x in m.ravel()) + "\n")
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        out = subprocess.run(
            ["cargo", "run", "--quiet", "--release", "--example", "mesh_distance", "--", a_stl, b_stl, pose_file, str(DELTA)],
            cwd=root, check=True, capture_output=True, text=True,
        ).stdout.splitlines()
    ours = [float(x) for x in out[:-3]]
    ours_ms = float(out[-3].split(":")[1])
    decision_ms = float(out[-2].split(":")[1])
    within = int(out[-1].split(":")[1])

    def model(v, t):
        m = fcl.BVHModel()
        m.beginModel(len(v), len(t))
        m.addSubModel(v, t)
        m.endModel()
        return m

    ma, mb = model(va, ta), model(vb, tb)
    ob = fcl.CollisionObject(mb, fcl.Transform())
    theirs, started, repeats = [], time.perf_counter(), 5
    for _ in range(repeats):
        theirs = []
        for rot, t in poses:
            oa = fcl.CollisionObject(ma, fcl.Transform(rot, t))
            theirs.append(fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult()))
    fcl_ms = (time.perf_counter() - started) / (repeats * len(poses)) * 1e3
    worst = max(abs(x - y) for x, y in zip(ours, theirs))
    print(f"meshes: {len(ta)} and {len(tb)} triangles, {len(poses)} poses, gaps 2-30 mm")
    print(f"cspace piece trees: {ours_ms:.4f} ms per distance")
    print(f"FCL (python-fcl {fcl.__version__}, OBBRSS): {fcl_ms:.4f} ms per distance")
    print(f"ratio cspace / FCL: {ours_ms / fcl_ms:.2f}; largest disagreement {worst:.2e} m")
    expected = sum(d <= DELTA for d in theirs)
    print(
        f"cspace 'within {DELTA * 1e3:.0f} mm?' decision: {decision_ms:.4f} ms, "
        f"{fcl_ms / decision_ms:.1f}x faster than FCL's distance; {within} of {len(poses)} within "
        f"(FCL's distances say {expected})"
    )
    if within != expected:
        sys.exit("the decisions disagree with FCL's distances")


if __name__ == "__main__":
    sys.exit(main())
