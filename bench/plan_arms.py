"""Certified planning on real arms against OMPL: the Franka Panda (hand, MoveIt SRDF) from
../shared/robots before a table, a shelf and a bookcase, and two UR5s facing each other.

    python3 bench/plan_arms.py [--queries 30] [--scenes panda-table,...] [--skip-ompl]

Needs the cspace package (a release build: `pip install ./python`), numpy, and for the
comparison OMPL's Python package (`pip install ompl==2.0.1`), used by this script alone. One
thread each (RAYON_NUM_THREADS=1 is set before cspace is imported). Per scene: 30 seeded
start/goal pairs, each free with its straight line blocked; every tool plans each query with
a 1 s budget, and every path of every tool is replayed by cspace's exact verification
(`Scene.verify`, surface distances, the task's safe distance of 10 mm):

- cspace: `Scene.plan(planner="rrt-connect", method="surface", time_limit=1)`, every motion
  certified; its shortcutting included.
- OMPL, 10 mrad: RRT-Connect with cspace's `Scene.free` as the state validity checker (exact
  surface distances, the same 10 mm margin) and OMPL's discrete motion checks every 10 mrad
  of joint travel, then OMPL's `simplifySolution` within what is left of the second.
- OMPL, default: the same at OMPL's default resolution (1 % of the space's extent).

Times are whole queries (search and shortening) on a scene loaded once; the load is
reported apart.
"""
import argparse
import os
import statistics
import sys
import tempfile
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")
import numpy as np  # noqa: E402

import cspace  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import arm_scenes  # noqa: E402

BUDGET = 1.0


def queries(scene, count, seed):
    """`count` start/goal pairs: each end free, the straight motion between them not."""
    rng = np.random.default_rng(seed)
    lo = np.array([a["start"] for a in scene.axes])
    hi = np.array([a["start"] + (a["count"] - 1) * a["step"] for a in scene.axes])
    found = []
    while len(found) < count:
        a, b = rng.uniform(lo, hi), rng.uniform(lo, hi)
        if scene.free(a) and scene.free(b) and not scene.motion_free(list(a), list(b)):
            found.append((a, b))
    return found, lo, hi


def plan_cspace(scene, start, goal, seed):
    t = time.perf_counter()
    status, path = scene.plan(list(start), list(goal), planner="rrt-connect", method="surface", seed=seed,
                              time_limit=BUDGET)
    seconds = time.perf_counter() - t
    return (path if status["status"] == "found" else None), seconds


def plan_ompl(scene, lo, hi, start, goal, seed, resolution):
    from ompl import base as ob, geometric as og, util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed)
    n = len(lo)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for k in range(n):
        bounds.setLow(k, float(lo[k]))
        bounds.setHigh(k, float(hi[k]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: bool(scene.free([s[k] for k in range(n)])))
    si = ss.getSpaceInformation()
    if resolution is not None:
        si.setStateValidityCheckingResolution(resolution / si.getMaximumExtent())
    ends = []
    for q in (start, goal):
        s = space.allocState()
        for k in range(n):
            s[k] = float(q[k])
        ends.append(s)
    ss.setStartAndGoalStates(ends[0], ends[1])
    ss.setPlanner(og.RRTConnect(si))
    t = time.perf_counter()
    solved = ss.solve(BUDGET)
    if not (solved and str(ss.getLastPlannerStatus()) == "Exact solution"):
        return None, time.perf_counter() - t
    left = BUDGET - (time.perf_counter() - t)
    if left > 0:
        ss.simplifySolution(left)
    seconds = time.perf_counter() - t
    p = ss.getSolutionPath()
    path = np.array([[p.getState(i)[k] for k in range(n)] for i in range(p.getStateCount())])
    return path, seconds


def length(path):
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def run_tool(name, plan, scene, qs):
    rows = []
    for k, (a, b) in enumerate(qs):
        path, seconds = plan(a, b, k + 1)
        if path is None or seconds > BUDGET:
            rows.append((False, seconds, None, None))
            continue
        v = scene.verify(path, method="surface")
        rows.append((True, seconds, length(path), v))
    solved = [r for r in rows if r[0]]
    times = [r[1] for r in rows]
    safe = sum(1 for r in solved if r[3]["safe"])
    median = statistics.median(times)
    p90 = float(np.percentile(times, 90))
    lengths = [r[2] for r in solved]
    print(f"| {name} | {len(solved)}/{len(rows)} | {median:.4f} s | {p90:.4f} s | "
          f"{statistics.median(lengths) if lengths else float('nan'):.2f} | {safe}/{len(solved)} | "
          f"{min((r[3]['distance'] for r in solved), default=float('nan')) * 1e3:.2f} mm |", flush=True)
    return median


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--queries", type=int, default=30)
    ap.add_argument("--scenes", default=",".join(arm_scenes.SCENES))
    ap.add_argument("--skip-ompl", action="store_true")
    args = ap.parse_args()
    if not os.path.isdir(arm_scenes.ROBOTS):
        sys.exit(f"{arm_scenes.ROBOTS} is absent: this benchmark needs ../shared/robots")
    out = tempfile.mkdtemp(prefix="plan-arms-")
    print(f"cspace {cspace.__version__}, {os.environ['RAYON_NUM_THREADS']} thread, {args.queries} queries a scene, "
          f"a {BUDGET} s budget a query, {time.strftime('%Y-%m-%d')}\n")
    for name in args.scenes.split(","):
        task = arm_scenes.write(out, name)
        t = time.perf_counter()
        scene = cspace.Scene.load(task, package_paths=[arm_scenes.ROBOTS])
        scene.free([a["start"] for a in scene.axes])
        loaded = time.perf_counter() - t
        qs, lo, hi = queries(scene, args.queries, seed=2026)
        print(f"### {name}: {len(scene.axes)} axes, {len(scene.pairs)} pairs checked, loaded in {loaded:.2f} s\n")
        print("| planner | solved in 1 s | median | p90 | median length (rad) | paths keeping 10 mm (exact replay) | smallest clearance |")
        print("|---|---|---|---|---|---|---|")
        ours = run_tool("cspace rrt-connect, certified", lambda a, b, s: plan_cspace(scene, a, b, s), scene, qs)
        if not args.skip_ompl:
            fine = run_tool("OMPL RRT-Connect, checked every 10 mrad",
                            lambda a, b, s: plan_ompl(scene, lo, hi, a, b, s, 0.01), scene, qs)
            run_tool("OMPL RRT-Connect, default resolution",
                     lambda a, b, s: plan_ompl(scene, lo, hi, a, b, s, None), scene, qs)
            print(f"\nmedian, OMPL at 10 mrad over cspace: {fine / ours:.1f}x\n")
        else:
            print()


if __name__ == "__main__":
    main()
