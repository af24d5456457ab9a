"""`Scene.query` from Python against `cspace query` on the command line, side by side: the
paper's example, 10,000 random grid configurations, exact surface distances for all 24 pairs;
then the same configurations one call each, as a planner written in Python asks them, against
the work of one configuration on one thread (the batch timed in a process whose pool has one
thread, RAYON_NUM_THREADS=1), and the single calls in that process too: the call's overhead.

    python3 bench/python_query.py [--cspace target/release/cspace] [--configs 10000] [--method surface]

Needs the package installed (pip install ./python). Both sides are timed whole: the CLI
process (loading the task, the query, writing CSV) and, in Python, Scene.load plus
Scene.query (returning numpy arrays); the query alone is printed too. It fails if the two
disagree on any flag or on any distance by more than 1e-9 m (the CLI prints 17 digits).
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import cspace


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cspace", default=os.path.join(here, "..", "target", "release", "cspace"))
    parser.add_argument("--configs", type=int, default=10000)
    parser.add_argument("--method", default="surface")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        task = str(cspace.write_example(os.path.join(work, "dt")))
        scene = cspace.Scene.load(task)
        rng = np.random.default_rng(11)
        configs = np.array(
            [[a["start"] + rng.integers(0, a["count"]) * a["step"] for a in scene.axes] for _ in range(args.configs)]
        )
        table = os.path.join(work, "configs.csv")
        np.savetxt(table, configs, delimiter=",", fmt="%.6f")

        started = time.perf_counter()
        out = subprocess.run(
            [args.cspace, "query", task, "--configs", table, "--method", args.method, "--format", "csv"],
            check=True, capture_output=True, text=True,
        ).stdout
        cli = time.perf_counter() - started

        started = time.perf_counter()
        scene = cspace.Scene.load(task)
        loaded = time.perf_counter()
        distances, collides = scene.query(configs, method=args.method)
        python = time.perf_counter() - started
        query_only = time.perf_counter() - loaded

        # The work of one configuration on one thread, as a single call does it: the batch
        # timed again in a process whose pool has one thread.
        np.save(os.path.join(work, "configs.npy"), configs)
        one_thread, per_call_one_thread = map(float, subprocess.run(
            [sys.executable, "-c",
             "import sys, time, numpy as np, cspace\n"
             "s = cspace.Scene.load(sys.argv[1]); q = np.load(sys.argv[2])\n"
             "t = time.perf_counter(); s.query(q, method=sys.argv[3])\n"
             "batch = (time.perf_counter() - t) / len(q)\n"
             "t = time.perf_counter()\n"
             "for c in q[:2000]: s.query(c, method=sys.argv[3])\n"
             "print(batch, (time.perf_counter() - t) / len(q[:2000]))",
             task, os.path.join(work, "configs.npy"), args.method],
            check=True, capture_output=True, text=True, env={**os.environ, "RAYON_NUM_THREADS": "1"},
        ).stdout.split())

        singles = configs[: min(2000, len(configs))]
        started = time.perf_counter()
        one_by_one = [scene.query(c, method=args.method)[1] for c in singles]
        per_call = (time.perf_counter() - started) / len(singles)
        assert np.array_equal(np.array(one_by_one), collides[: len(singles)])

    rows = list(csv.reader(out.splitlines()))[1:]
    cli_distances = np.array([[float(x) for x in r[4:-1]] for r in rows])
    cli_flags = np.array([r[-1] == "1" for r in rows])
    worst = np.abs(cli_distances - distances).max()
    flags_agree = np.array_equal(cli_flags, collides.any(axis=1))
    n = args.configs
    print(f"{n} configurations, {len(scene.pairs)} pairs, {args.method} method")
    print(f"cspace query (CLI, whole process):  {cli:.2f} s, {cli / n * 1e3:.3f} ms per configuration")
    print(f"Scene.load + Scene.query (Python):  {python:.2f} s, {python / n * 1e3:.3f} ms per configuration")
    print(f"  of which Scene.query alone:       {query_only:.2f} s")
    print(f"Python / CLI: {python / cli:.3f}; largest distance disagreement {worst:.1e} m; flags agree: {flags_agree}")
    print(f"one configuration per call ({len(singles)} calls): {per_call * 1e3:.3f} ms a call against "
          f"{one_thread * 1e3:.3f} ms of work a configuration on one thread: {per_call / one_thread:.2f}x, "
          f"(the pairs run in parallel)")
    print(f"  on one thread too: {per_call_one_thread * 1e3:.4f} ms a call against {one_thread * 1e3:.4f} ms of "
          f"work: {per_call_one_thread / one_thread:.3f}x, overhead {(per_call_one_thread - one_thread) * 1e6:.1f} us a call")
    if worst > 1e-9 or not flags_agree:
        sys.exit("Python and the CLI disagree")


if __name__ == "__main__":
    sys.exit(main())
