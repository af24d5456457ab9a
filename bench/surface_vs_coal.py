"""cspace's surface method against a coal-based grid, side by side, on three scenes.

    python3 bench/surface_vs_coal.py [--cspace target/release/cspace] [--robots ../shared/robots]
                                     [--scenes arms,primitives,turrets] [--turret-step 2]
                                     [--refine 1] [--exact-only] [--query N]

Needs numpy and coal (pip install numpy coal; `--exact-only` needs numpy alone); coal is not a
dependency of cspace. The scenes:

- arms: a UR5 and a Panda (with its hand and its MoveIt capsules) from ../shared/robots facing
  each other over a table, four joints (skipped with a message without ../shared/robots);
- primitives: two arms of cylinders, capsules (a cylinder and two spheres), spheres and boxes
  over a table, four joints;
- turrets: the paper's double turret (`cspace example double-turret`), its 2-degree grid by
  default (42 million cells).

The coal grid is written as a competent Python user would write it, from the same parsed
scene (`cspace info TASK --json`: joints, axis values, shapes, checked pairs): each pair over
its own axes only (pair factoring), forward kinematics vectorised in numpy, bounding-sphere
pruning per body and per shape, `coal.collide` with `security_margin = delta` (a decision,
cheaper than a distance) stopping at the first shape pair within delta, pairs over the same
axes sharing a factor so that a cell found colliding is not checked again, and the candidate
cells split over 2 worker processes. Meshes are coal `BVHModelOBBRSS` (surfaces), primitives
coal's Box, Cylinder and Sphere (solids): the meaning cspace's surface method has.

For each scene it prints coal's time, cspace's time (the whole `cspace compute --method
surface` process, loading included), their ratio, and how the C-spaces differ: every
differing cell's coal distance is measured, and the script reports how many lie within 1e-4 m
of delta and fails if cspace calls a cell free whose coal distance is below delta by more than
1e-4 m (cspace's distances between primitives are never above the true distance and at most
1e-6 m below it; coal's own tolerance is of the same order).

The coal grid stops a cell at its first colliding pair, as `cspace compute --occupancy-only`
does (pairs of fewer axes first, each deciding only the cells the ones before it left free);
both cspace runs are timed, and must give the same occupancy.

Then, for both methods, how many exact single-cell checks cspace made, with factors and with
`--occupancy-only`, beside counts of cells that no certificate from a displacement bound can
decide in bulk:
- *free cells next to a colliding one* (of the C-space): every pair near such a cell must be
  proven apart at it, and a box holding it is proven free only where its bound is close to
  exact: roughly the floor of `--occupancy-only`'s exact checks.

With factors, each pair's factor must be exact for its blocking reports, so two counts of
pair cells (the cells of each pair's factor) bound the work instead:
- *boundary*: pair cells with a neighbour along some axis in the other state (wrapping axes
  are not wrapped). The distance crosses delta within one grid step there, so a certificate
  decides such a cell only where its bound is close to exact. This count falls with the step.
- *occupied*: pair cells in collision. A box is certified occupied only when the distance at
  its centre is below delta minus the box's displacement bound, and distances are never
  negative: only boxes that move the bodies less than delta can be, and where one grid step
  moves a link farther than delta (the arms scenes, but for bodies near their own axis) no box
  of two cells or more is, so this count grows with the grid's cells, not with its boundary.
`--refine K` divides the arms' and the primitives' steps by K (2, 4 or 5 keep them dividing
the ranges), to show how the counts move with the step; `--exact-only` skips coal and prints that
report alone.

`--query N` (N = 200 on the arms scene is what the README quotes) times instead `cspace query
--configs C.csv --method surface` on N random configurations (seeded, uniform over the axes'
ranges), fastest of three runs, less the fastest of three runs on one configuration (loading),
against coal's distance for every checked pair at each of them (2 worker processes), and prints
the time per configuration, the ratio and the largest disagreement between the two libraries'
distances; it fails if they disagree by more than 1e-5 m or on any pair's collision flag. (coal's
GJK stops within about a millionth of the distance between primitives: 1.5e-6 m too far for a
box and a cylinder 1.3 m apart, against alternating projections, where cspace's distance, taken
from below, was exact.)
"""
import argparse
import json
import multiprocessing as mp
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import coal
except ImportError:
    coal = None

BAND = 1e-4
CHUNK = 1 << 20


# ---------------------------------------------------------------- scenes


def arms_task(robots, refine=1):
    r = os.path.abspath(robots)
    text = f"""safe_distance = 0.01
point_spacing = 0.01

[[robot]]
description = "{r}/ur_description/urdf/ur5.xacro"
prefix = "ur_"
srdf = "{r}/ur5_moveit_config/config/ur5.srdf"
xacro_args = {{ name = "ur5" }}

[[robot]]
description = "{r}/franka_description/robots/panda/panda.urdf.xacro"
prefix = "fr_"
base = {{ xyz = [0.9, 0, 0], rpy = [0, 0, 3.14159265] }}
xacro_args = {{ hand = "true" }}
srdf = "{r}/panda_moveit_config/config/panda.srdf.xacro"

[[obstacle]]
name = "table"
shape = "box"
size = [1.6, 0.8, 0.04]
xyz = [0.45, 0, -0.03]

[[axis]]
joint = "ur_shoulder_lift_joint"
start = -180
end = 0
step = 7.5

[[axis]]
joint = "ur_elbow_joint"
start = -150
end = 150
step = 12.5

[[axis]]
joint = "fr_panda_joint2"
start = -100
end = 100
step = 8

[[axis]]
joint = "fr_panda_joint4"
start = -170
end = -10
step = 8
"""
    return refined(text, ("7.5", "12.5", "8"), refine)


def refined(task, steps, refine):
    """The task with each of `steps` (as written in it) divided by `refine`."""
    for step in steps:
        task = task.replace(f"step = {step}\n", f"step = {float(step) / refine:g}\n")
    return task


def primitives_urdf():
    """Two three-link arms facing each other over a table: cylinders, capsules (a cylinder and
    two spheres), spheres and boxes."""
    lim = '<limit lower="-3.2" upper="3.2" effort="1" velocity="1"/>'
    out = ['<robot name="primitives"><link name="world"/>']
    out.append(
        '<link name="table"><collision><origin xyz="0.5 0 -0.05"/><geometry><box size="1.6 0.8 0.04"/>'
        "</geometry></collision></link>"
        '<joint name="table_fix" type="fixed"><parent link="world"/><child link="table"/></joint>'
    )
    for side, x, yaw in (("L", 0.0, 0.0), ("R", 1.0, 3.14159265)):
        out.append(
            f'<link name="{side}_base"><collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.08" length="0.1"/>'
            f"</geometry></collision></link>"
            f'<joint name="{side}_mount" type="fixed"><parent link="world"/><child link="{side}_base"/>'
            f'<origin xyz="{x} 0 0" rpy="0 0 {yaw}"/></joint>'
            # link1: a capsule along x, pivoting about z at the base
            f'<link name="{side}_link1"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963 0"/><geometry>'
            f'<cylinder radius="0.04" length="0.4"/></geometry></collision>'
            f'<collision><geometry><sphere radius="0.04"/></geometry></collision>'
            f'<collision><origin xyz="0.4 0 0"/><geometry><sphere radius="0.04"/></geometry></collision></link>'
            f'<joint name="{side}_j1" type="revolute"><parent link="{side}_base"/><child link="{side}_link1"/>'
            f'<origin xyz="0 0 0.15"/><axis xyz="0 0 1"/>{lim}</joint>'
            # link2: a cylinder capped by a sphere, pivoting about z at link1's end
            f'<link name="{side}_link2"><collision><origin xyz="0.15 0 0" rpy="0 1.5707963 0"/><geometry>'
            f'<cylinder radius="0.03" length="0.3"/></geometry></collision>'
            f'<collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.045"/></geometry></collision></link>'
            f'<joint name="{side}_j2" type="revolute"><parent link="{side}_link1"/><child link="{side}_link2"/>'
            f'<origin xyz="0.4 0 0.09"/><axis xyz="0 0 1"/>{lim}</joint>'
            # a box gripper fixed to link2
            f'<link name="{side}_tool"><collision><origin xyz="0.06 0 0"/><geometry><box size="0.12 0.08 0.03"/>'
            f"</geometry></collision></link>"
            f'<joint name="{side}_tool_fix" type="fixed"><parent link="{side}_link2"/><child link="{side}_tool"/>'
            f'<origin xyz="0.34 0 0"/></joint>'
        )
    out.append("</robot>")
    return "\n".join(out)


PRIMITIVES_TASK = """robot = "primitives.urdf"
safe_distance = 0.02
point_spacing = 0.02

[[axis]]
joint = "L_j1"
start = -90
end = 90
step = 5

[[axis]]
joint = "L_j2"
start = -150
end = 150
step = 10

[[axis]]
joint = "R_j1"
start = -90
end = 90
step = 5

[[axis]]
joint = "R_j2"
start = -150
end = 150
step = 10
"""


def make_scenes(cspace, robots, work, which, turret_step, refine):
    scenes = []
    if "arms" in which:
        if os.path.isdir(os.path.join(robots, "ur_description")) and os.path.isdir(
            os.path.join(robots, "franka_description")
        ):
            path = os.path.join(work, "arms.toml")
            with open(path, "w") as f:
                f.write(arms_task(robots, refine))
            name = "arms (UR5 + Panda + table)" if refine == 1 else f"arms, steps / {refine}"
            scenes.append((name, path, ["--package-path", robots]))
        else:
            print(f"skipping the arms scene: no ur_description and franka_description under {robots}")
    if "primitives" in which:
        d = os.path.join(work, "primitives")
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "primitives.urdf"), "w") as f:
            f.write(primitives_urdf())
        task = refined(PRIMITIVES_TASK, ("5", "10"), refine)
        with open(os.path.join(d, "task.toml"), "w") as f:
            f.write(task)
        name = "primitives (two arms)" if refine == 1 else f"primitives, steps / {refine}"
        scenes.append((name, os.path.join(d, "task.toml"), []))
    if "turrets" in which:
        d = os.path.join(work, "turrets")
        subprocess.run([cspace, "example", "double-turret", "--out", d], check=True, capture_output=True)
        task = os.path.join(d, "task.toml")
        if turret_step != 2:
            text = open(task).read().replace("step = 2", f"step = {turret_step}")
            # keep each range divisible by the step
            text = text.replace("end = 358", f"end = {360 - turret_step}").replace(
                "end = 60", f"end = {-10 + (70 // turret_step) * turret_step}"
            )
            open(task, "w").write(text)
        scenes.append((f"turrets (paper's example, {turret_step} deg)", task, []))
    return scenes


# ---------------------------------------------------------------- coal grid

G = {}  # geometry and the current job, inherited by forked workers


def rot(axis, angle):
    """Rotation matrices (N, 3, 3) about a unit axis by angles (N,)."""
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    C = 1 - c
    return np.stack(
        [
            np.stack([c + x * x * C, x * y * C - z * s, x * z * C + y * s], -1),
            np.stack([y * x * C + z * s, c + y * y * C, y * z * C - x * s], -1),
            np.stack([z * x * C - y * s, z * y * C + x * s, c + z * z * C], -1),
        ],
        -2,
    )


def chain(desc, path, q):
    """Poses (N, 4, 4) of the link at the end of `path` for joint values q (N, joints)."""
    n = q.shape[0]
    pose = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    for j in path:
        joint = desc["joints"][j]
        origin = np.array(joint["origin"])
        m = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        axis = np.array(joint["axis"])
        if joint["kind"] in ("revolute", "continuous"):
            m[:, :3, :3] = rot(axis, q[:, j])
        elif joint["kind"] == "prismatic":
            m[:, :3, 3] = axis[None, :] * q[:, j : j + 1]
        pose = pose @ origin @ m
    return pose


def build_geometry(desc):
    bodies = []
    for body in desc["bodies"]:
        shapes = []
        for s in body["shapes"]:
            origin = np.array(s["origin"])
            if s["type"] == "mesh":
                v = np.array(s["vertices"], dtype=float)
                t = np.array(s["triangles"], dtype=np.int64)
                g = coal.BVHModelOBBRSS()
                g.beginModel(len(t), len(v))
                g.addVertices(v)
                g.addTriangles(t)
                g.endModel()
                centre = (v.min(0) + v.max(0)) / 2
                radius = np.linalg.norm(v - centre, axis=1).max()
            elif s["type"] == "box":
                h = np.array(s["half_extents"])
                g, centre, radius = coal.Box(*(2 * h)), np.zeros(3), np.linalg.norm(h)
            elif s["type"] == "cylinder":
                r, hl = s["radius"], s["half_length"]
                g, centre, radius = coal.Cylinder(r, 2 * hl), np.zeros(3), np.hypot(r, hl)
            else:
                g, centre, radius = coal.Sphere(s["radius"]), np.zeros(3), s["radius"]
            c = origin[:3, :3] @ centre + origin[:3, 3]
            shapes.append((g, origin, c, radius))
        centres = np.array([c for _, _, c, _ in shapes])
        mid = (centres.min(0) + centres.max(0)) / 2
        reach = max(np.linalg.norm(c - mid) + r for _, _, c, r in shapes)
        bodies.append((shapes, mid, reach))
    return bodies


def transform(m):
    return coal.Transform3s(m[:3, :3].copy(), m[:3, 3].copy())


def check_cells(indices):
    """Worker: for the job's candidate cells, whether the pair comes within delta."""
    job = G["job"]
    sa, sb = G["bodies"][job["a"]][0], G["bodies"][job["b"]][0]
    delta = G["delta"]
    req = coal.CollisionRequest()
    req.security_margin = delta
    out = np.zeros(len(indices), dtype=bool)
    for k, i in enumerate(indices):
        pa, pb = job["pa"][i], job["pb"][i]
        hit = False
        for ga, oa, ca, ra in sa:
            wa = pa @ oa
            centre_a = pa[:3, :3] @ ca + pa[:3, 3]
            for gb, ob, cb, rb in sb:
                centre_b = pb[:3, :3] @ cb + pb[:3, 3]
                if np.linalg.norm(centre_a - centre_b) - ra - rb > delta:
                    continue
                res = coal.CollisionResult()
                if coal.collide(ga, transform(wa), gb, transform(pb @ ob), req, res):
                    hit = True
                    break
            if hit:
                break
        out[k] = hit
    return out


def distance_at(desc, bodies, pair, q):
    """coal's distance between the pair's bodies at joint values q (one cell)."""
    a, b = pair["a"], pair["b"]
    pa = chain(desc, pair["path_a"], q[None])[0]
    pb = chain(desc, pair["path_b"], q[None])[0]
    best = np.inf
    for ga, oa, _, _ in bodies[a][0]:
        for gb, ob, _, _ in bodies[b][0]:
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            best = min(best, coal.distance(ga, transform(pa @ oa), gb, transform(pb @ ob), req, res))
    return best


def joint_values(desc, axes, values):
    """Joint values (N, joints) with `axes` set to the columns of `values`, mimics applied."""
    n = values.shape[0]
    q = np.tile(np.array([j["value"] for j in desc["joints"]]), (n, 1))
    for k, axis in enumerate(axes):
        q[:, desc["axes"][axis]["joint"]] = values[:, k]
    for j in desc["mimic_order"]:
        leader, mult, off = desc["joints"][j]["mimic"]
        q[:, j] = mult * q[:, leader] + off
    return q


def coal_grid(desc, pool_size=2):
    bodies = build_geometry(desc)
    G["bodies"], G["delta"] = bodies, desc["safe_distance"]
    delta = desc["safe_distance"]
    shape = [len(a["values"]) for a in desc["axes"]]
    groups = {}
    for pair in desc["pairs"]:
        groups.setdefault(tuple(pair["axes"]), []).append(pair)
    occupancy = np.zeros(shape, dtype=bool)
    exact = 0
    for axes, pairs in groups.items():
        grids = [np.array(desc["axes"][k]["values"]) for k in axes]
        count = int(np.prod([len(g) for g in grids]))
        factor = np.zeros(count, dtype=bool)
        # In chunks, so that the poses of a 42-million-cell factor fit in memory.
        for start in range(0, count, CHUNK):
            index = np.arange(start, min(start + CHUNK, count))
            values = np.stack(
                [g[i] for g, i in zip(grids, np.unravel_index(index, [len(g) for g in grids]))], -1
            )
            q = joint_values(desc, axes, values)
            for pair in pairs:
                pa, pb = chain(desc, pair["path_a"], q), chain(desc, pair["path_b"], q)
                (_, ma, ra), (_, mb, rb) = bodies[pair["a"]], bodies[pair["b"]]
                ca = np.einsum("nij,j->ni", pa[:, :3, :3], ma) + pa[:, :3, 3]
                cb = np.einsum("nij,j->ni", pb[:, :3, :3], mb) + pb[:, :3, 3]
                near = np.linalg.norm(ca - cb, axis=1) - ra - rb <= delta
                candidates = np.flatnonzero(near & ~factor[index])
                if len(candidates) == 0:
                    continue
                exact += len(candidates)
                G["job"] = {"a": pair["a"], "b": pair["b"], "pa": pa, "pb": pb}
                chunks = np.array_split(candidates, pool_size * 8)
                with mp.get_context("fork").Pool(pool_size) as pool:
                    results = pool.map(check_cells, chunks)
                for chunk, hit in zip(chunks, results):
                    factor[index[chunk[hit]]] = True
        view = [1] * len(shape)
        for k in axes:
            view[k] = shape[k]
        occupancy |= factor.reshape([shape[k] for k in axes]).reshape(view)
    return occupancy, exact, bodies


# ---------------------------------------------------------------- query


def pair_distances(configs):
    """Worker: coal's distance for every checked pair at each of the joint-value rows."""
    desc, bodies = G["desc"], G["bodies"]
    return np.array([[distance_at(desc, bodies, pair, q) for pair in desc["pairs"]] for q in configs])


def query_side_by_side(cspace, task, extra, desc, count, work):
    """cspace's query against coal's distances on `count` random configurations: the times
    per configuration, and whether the distances and flags agree."""
    rng = np.random.default_rng(1)
    ranges = [(min(a["values"]), max(a["values"])) for a in desc["axes"]]
    values = np.stack([rng.uniform(lo, hi, count) for lo, hi in ranges], -1)
    names = [desc["joints"][a["joint"]]["name"] for a in desc["axes"]]
    csv, one = os.path.join(work, "configs.csv"), os.path.join(work, "one.csv")
    for path, rows in ((csv, values), (one, values[:1])):
        with open(path, "w") as f:
            f.write(",".join(names) + "\n")
            # Every axis of the script's scenes is revolute, in degrees (the task files' unit).
            for row in np.degrees(rows):
                f.write(",".join(f"{x:.17g}" for x in row) + "\n")

    def run(path):
        best, out = np.inf, None
        for _ in range(3):
            started = time.perf_counter()
            out = subprocess.run(
                [cspace, "query", task, "--configs", path, "--method", "surface", "--format", "csv", *extra],
                check=True, capture_output=True, text=True,
            ).stdout
            best = min(best, time.perf_counter() - started)
        return best, out

    loading, _ = run(one)
    total, out = run(csv)
    ours_ms = (total - loading) / max(count - 1, 1) * 1e3
    lines = out.strip().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    bodies = build_geometry(desc)
    G["desc"], G["bodies"] = desc, bodies
    q = joint_values(desc, range(len(ranges)), values)
    started = time.perf_counter()
    with mp.get_context("fork").Pool(2) as pool:
        theirs = np.concatenate(pool.map(pair_distances, np.array_split(q, 16)))
    coal_ms = (time.perf_counter() - started) / count * 1e3
    # coal signs the distance of overlapping shapes (minus the depth); cspace's is 0 there.
    theirs = np.maximum(theirs, 0.0)
    delta = desc["safe_distance"]
    worst, flags = 0.0, 0
    for k, pair in enumerate(desc["pairs"]):
        a, b = desc["bodies"][pair["a"]]["name"], desc["bodies"][pair["b"]]["name"]
        column = header.index(f"distance:{a}:{b}")
        worst = max(worst, np.abs(rows[:, column] - theirs[:, k]).max())
        flags += int(((rows[:, column] <= delta) != (theirs[:, k] <= delta)).sum())
    print(
        f"  query, {count} configurations, {len(desc['pairs'])} pairs each: cspace {ours_ms:.2f} ms per "
        f"configuration (loading {loading:.2f} s, {total:.2f} s in all), coal {coal_ms:.2f} ms "
        f"(2 processes): {coal_ms / ours_ms:.1f}x; distances agree to {worst:.1e} m, "
        f"{flags} pair flags differ",
        flush=True,
    )
    return worst <= 1e-5 and flags == 0


# ---------------------------------------------------------------- exact checks


def boundary(cells):
    """Cells with a neighbour along some axis in the other state."""
    out = np.zeros(cells.shape, dtype=bool)
    for axis in range(cells.ndim):
        change = np.diff(cells, axis=axis) != 0
        before = [slice(None)] * cells.ndim
        after = list(before)
        before[axis], after[axis] = slice(0, -1), slice(1, None)
        out[tuple(before)] |= change
        out[tuple(after)] |= change
    return out


def exact_checks(cspace, task, extra, work, method):
    """cspace's work for `method`, with factors and with `--occupancy-only`, and the floors:
    (stats, occupancy-only stats, boundary pair cells, occupied pair cells, free cells next
    to a colliding one)."""
    out = os.path.join(work, "exact.npz")

    def run(*flags):
        subprocess.run(
            [cspace, "compute", task, "--method", method, "--out", out, "--quiet", "--no-checkpoint", *flags, *extra],
            check=True,
            capture_output=True,
        )
        return np.load(out)

    with run() as z:
        stats = json.loads(bytes(z["meta"]))["stats"]
        factors = [z[k] for k in z.files if k.startswith("factor/")]
        edge = sum(int(boundary(f).sum()) for f in factors)
        occupied = sum(int(f.sum()) for f in factors)
        grid = z["occupancy"].astype(bool)
    with run("--occupancy-only") as z:
        alone = json.loads(bytes(z["meta"]))["stats"]
        if not np.array_equal(z["occupancy"].astype(bool), grid):
            sys.exit(f"{task}: --method {method} --occupancy-only gave another occupancy")
    free_edge = int((boundary(grid) & ~grid).sum())
    return stats, alone, edge, occupied, free_edge


# ---------------------------------------------------------------- run


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cspace", default=os.path.join(here, "..", "target", "release", "cspace"))
    parser.add_argument("--robots", default=os.path.join(here, "..", "..", "shared", "robots"))
    parser.add_argument("--scenes", default="arms,primitives,turrets")
    parser.add_argument("--turret-step", type=int, default=2)
    parser.add_argument("--refine", type=int, default=1)
    parser.add_argument("--exact-only", action="store_true")
    parser.add_argument("--query", type=int, default=0, metavar="N")
    args = parser.parse_args()
    if args.refine < 1:
        parser.error("--refine must be a whole number of at least 1")
    if coal is None and not args.exact_only:
        sys.exit("coal is missing: pip install coal (or pass --exact-only)")
    if args.query < 0 or (args.query and args.exact_only):
        parser.error("--query takes a number of configurations, and needs coal (not --exact-only)")
    which = args.scenes.split(",")
    rows, exact_rows, failed = [], [], False
    with tempfile.TemporaryDirectory() as work:
        for name, task, extra in make_scenes(args.cspace, args.robots, work, which, args.turret_step, args.refine):
            desc = json.loads(
                subprocess.run([args.cspace, "info", task, "--json", *extra], check=True, capture_output=True).stdout
            )
            cells = int(np.prod([len(a["values"]) for a in desc["axes"]]))
            print(f"\n{name}: {cells} cells, {len(desc['pairs'])} pairs, delta {desc['safe_distance']} m", flush=True)
            if args.query:
                failed |= not query_side_by_side(args.cspace, task, extra, desc, args.query, work)
                continue
            for method in ("surface", "point-cloud"):
                stats, alone, edge, occupied, free_edge = exact_checks(args.cspace, task, extra, work, method)
                exact_rows.append((name, method, cells, stats, alone, edge, occupied, free_edge))
                print(
                    f"  {method}: {stats['exact_checks']} exact checks over {stats['factor_cells']} pair cells, "
                    f"{stats['certified_boxes']} boxes certified; {edge} boundary and {occupied} occupied pair cells; "
                    f"--occupancy-only: {alone['exact_checks']} exact checks, {free_edge} free cells next to a colliding one",
                    flush=True,
                )
            if args.exact_only:
                continue

            def timed(*flags):
                out = os.path.join(work, "c.npz")
                started = time.perf_counter()
                run = subprocess.run(
                    [args.cspace, "compute", task, "--method", "surface", "--out", out, "--quiet", "--no-checkpoint",
                     *flags, *extra],
                    capture_output=True,
                    text=True,
                )
                seconds = time.perf_counter() - started
                if run.returncode != 0:
                    sys.exit(f"cspace failed: {run.stderr}")
                with np.load(out) as z:
                    return seconds, z["occupancy"].astype(bool)

            ours, mine = timed()
            print(f"  cspace --method surface: {ours:.2f} s, {mine.sum()} occupied", flush=True)
            alone, occupancy = timed("--occupancy-only")
            if not np.array_equal(occupancy, mine):
                sys.exit("cspace --occupancy-only gave another occupancy")
            print(f"  cspace --method surface --occupancy-only: {alone:.2f} s, the same occupancy", flush=True)

            started = time.perf_counter()
            theirs, exact, bodies = coal_grid(desc)
            coal_time = time.perf_counter() - started
            print(f"  coal grid: {coal_time:.2f} s, {theirs.sum()} occupied, {exact} pair-cells checked by coal", flush=True)

            differ = np.argwhere(mine != theirs)
            near_delta, unsafe = 0, 0
            for cell in differ:
                values = np.array([desc["axes"][k]["values"][i] for k, i in enumerate(cell)])
                q = joint_values(desc, range(len(cell)), values[None])[0]
                d = min(distance_at(desc, bodies, p, q) for p in desc["pairs"])
                delta = desc["safe_distance"]
                near_delta += abs(d - delta) <= BAND
                if not mine[tuple(cell)] and d < delta - BAND:
                    unsafe += 1
                    print(f"  UNSAFE: cspace free at {values}, coal distance {d:.6f} m < delta", flush=True)
            failed |= unsafe > 0
            rows.append((name, cells, coal_time, ours, alone, len(differ), near_delta, unsafe))
            print(
                f"  ratio {coal_time / ours:.1f}x ({coal_time / alone:.1f}x occupancy only); {len(differ)} cells differ, "
                f"{near_delta} of them within {BAND} m of delta",
                flush=True,
            )
    if args.query:
        sys.exit(1 if failed else 0)
    print(
        "\n| scene | method | cells | pair cells | exact checks (% of cells) | occupancy only (% of cells) "
        "| free cells next to a colliding one (% of cells) | boundary pair cells (% of cells) "
        "| occupied pair cells (% of cells) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    pct = lambda n, cells: f"{n:,} ({100 * n / cells:.1f})"
    for name, method, cells, st, alone, edge, occupied, free_edge in exact_rows:
        print(
            f"| {name} | {method} | {cells:,} | {st['factor_cells']:,} | {pct(st['exact_checks'], cells)} "
            f"| {pct(alone['exact_checks'], cells)} | {pct(free_edge, cells)} | {pct(edge, cells)} "
            f"| {pct(occupied, cells)} |"
        )
    if args.exact_only:
        return
    print(
        "\n| scene | cells | coal grid (s) | cspace surface (s) | coal / cspace | --occupancy-only (s) | coal / it "
        "| cells differing | of them within 1e-4 m of delta |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name, cells, c, o, a, d, n, _ in rows:
        print(f"| {name} | {cells:,} | {c:.1f} | {o:.2f} | {c / o:.1f}x | {a:.2f} | {c / a:.1f}x | {d} | {n} |")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
