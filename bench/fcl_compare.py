"""Exact mesh distance and the "within delta?" decision, cspace's piece trees against FCL's
RSS distance, side by side, on two scenes:

- convex: two closed UV spheres of 6,240 triangles each, 50 relative poses 2-30 mm apart.
  Their closest points lie on their convex hulls, where cspace's hull certificate ends the
  search at the first closest pair (see src/geometry/hull.rs).
- hole: a torus of 9,600 triangles and a sphere; half the poses put the sphere in the
  torus's hole, where the closest points are off the torus's hull and the certificate
  cannot help: the trees' branch and bound alone. The other half lie outside the ring.

Both libraries get the same poses and the same (f32-rounded) vertices. Needs numpy and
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
ROUNDS = 5  # alternating rounds per scene; each side reports its fastest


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


def torus(big, small, seg=120, tube=40):
    verts = []
    for k in range(seg):
        a = 2 * np.pi * k / seg
        for m in range(tube):
            b = 2 * np.pi * m / tube
            rho = big + small * np.cos(b)
            verts.append((rho * np.cos(a), rho * np.sin(a), small * np.sin(b)))
    at = lambda k, m: (k % seg) * tube + m % tube
    tris = []
    for k in range(seg):
        for m in range(tube):
            a, b, c, d = at(k, m), at(k + 1, m), at(k + 1, m + 1), at(k, m + 1)
            tris += [(a, b, c), (a, c, d)]
    return np.array(verts), np.array(tris)


def rotation(rng):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, np.pi)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def convex_scene(rng):
    va, ta = uv_sphere(0.1)
    vb, tb = uv_sphere(0.12)
    poses = []
    for _ in range(50):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        poses.append((rotation(rng), direction * (0.22 + rng.uniform(0.002, 0.03))))
    return (va, ta), (vb, tb), poses


def hole_scene(rng):
    big, small, ball = 0.1, 0.03, 0.03
    va, ta = uv_sphere(ball)
    vb, tb = torus(big, small)
    poses = []
    for i in range(50):
        around = rng.uniform(0, 2 * np.pi)
        # In the hole (the tube's inner side), or anywhere on its outer half.
        tube = np.pi if i % 2 == 0 else rng.uniform(-np.pi / 2, np.pi / 2)
        reach = small + ball + rng.uniform(0.002, 0.03)
        rho = big + reach * np.cos(tube)
        centre = np.array([rho * np.cos(around), rho * np.sin(around), reach * np.sin(tube)])
        poses.append((rotation(rng), centre))
    return (va, ta), (vb, tb), poses


def write_stl(path, verts, tris):
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for i in t:
                f.write(struct.pack("<3f", *verts[i]))
            f.write(b"\0\0")


def compare(name, a, b, poses, workdir):
    (va, ta), (vb, tb) = a, b
    # STL stores f32: both libraries get the same rounded vertices.
    va, vb = va.astype(np.float32).astype(np.float64), vb.astype(np.float32).astype(np.float64)
    a_stl, b_stl, pose_file = (os.path.join(workdir, f"{name}_{n}") for n in ("a.stl", "b.stl", "poses.txt"))
    write_stl(a_stl, va, ta)
    write_stl(b_stl, vb, tb)
    with open(pose_file, "w") as f:
        for rot, t in poses:
            m = np.hstack([rot, t[:, None]])
            f.write(" ".join(f"{x:.17g}" for x in m.ravel()) + "\n")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def model(v, t):
        m = fcl.BVHModel()
        m.beginModel(len(v), len(t))
        m.addSubModel(v, t)
        m.endModel()
        return m

    ma, mb = model(va, ta), model(vb, tb)
    ob = fcl.CollisionObject(mb, fcl.Transform())
    # Rounds alternate the two libraries, and each side keeps its fastest round: the machine
    # is shared, and a burst of other work would otherwise land on one side only.
    ours_ms = decision_ms = fcl_ms = float("inf")
    for _ in range(ROUNDS):
        out = subprocess.run(
            ["cargo", "run", "--quiet", "--release", "--example", "mesh_distance", "--", a_stl, b_stl, pose_file, str(DELTA)],
            cwd=root, check=True, capture_output=True, text=True,
        ).stdout.splitlines()
        ours = [float(x) for x in out[:-3]]
        ours_ms = min(ours_ms, float(out[-3].split(":")[1]))
        decision_ms = min(decision_ms, float(out[-2].split(":")[1]))
        within = int(out[-1].split(":")[1])
        theirs, started, repeats = [], time.perf_counter(), 5
        for _ in range(repeats):
            theirs = []
            for rot, t in poses:
                oa = fcl.CollisionObject(ma, fcl.Transform(rot, t))
                theirs.append(fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult()))
        fcl_ms = min(fcl_ms, (time.perf_counter() - started) / (repeats * len(poses)) * 1e3)
    worst = max(abs(x - y) for x, y in zip(ours, theirs))
    print(f"[{name}] meshes: {len(ta)} and {len(tb)} triangles, {len(poses)} poses, gaps 2-30 mm; fastest of {ROUNDS} rounds each")
    print(f"[{name}] cspace piece trees: {ours_ms:.4f} ms per distance")
    print(f"[{name}] FCL (python-fcl {fcl.__version__}, OBBRSS): {fcl_ms:.4f} ms per distance")
    print(f"[{name}] ratio cspace / FCL: {ours_ms / fcl_ms:.2f}; largest disagreement {worst:.2e} m")
    expected = sum(d <= DELTA for d in theirs)
    print(
        f"[{name}] cspace 'within {DELTA * 1e3:.0f} mm?' decision: {decision_ms:.4f} ms, "
        f"{fcl_ms / decision_ms:.1f}x faster than FCL's distance; {within} of {len(poses)} within "
        f"(FCL's distances say {expected})"
    )
    return within == expected


def main():
    rng = np.random.default_rng(7)
    agree = True
    with tempfile.TemporaryDirectory() as d:
        for name, scene in (("convex", convex_scene), ("hole", hole_scene)):
            a, b, poses = scene(rng)
            agree &= compare(name, a, b, poses, d)
    if not agree:
        sys.exit("the decisions disagree with FCL's distances")


if __name__ == "__main__":
    sys.exit(main())
