"""A Zarr store of a 6-axis scene computed by shard processes: a UR5 and a Panda (with its hand)
over a table, from ../shared/robots, three joints of each swept with N values per axis
(N = 32: 32^6 = 1.07e9 cells, whose dense grid alone is 1 GiB).

    python3 bench/store_scale.py [--values 32] [--workers 2] [--memory-limit MIB] [--occupancy-only] [--cspace target/release/cspace] [--out DIR]

Each worker is a separate `cspace compute --shard K/W --threads 1` process; then one
`--finish` (with W threads) forms the occupancy chunk by chunk. With `--occupancy-only`, the
occupancy units decide the pairs spanning the cut axes, so the shards are run a second time
for them (the occupancy stage) before `--finish`, which then only writes the metadata. Prints the wall time of each
stage, cells/s, the number of units, the bytes written and every process's peak memory
(GNU time). `--memory-limit` caps every process's address space (RLIMIT_AS): at 32 values
and 768 MiB the dense grid (1 GiB) cannot be held by any of them, and the run must complete.
Needs /usr/bin/time and ROS_PACKAGE_PATH pointing at ../shared/robots (set here).
"""
import argparse
import os
import re
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = os.path.abspath(os.path.join(HERE, "..", "..", "shared", "robots"))
SCENE = f"""# A UR5 and a Panda facing each other over a table, six joints swept.
safe_distance = 0.01
point_spacing = 0.01
angles = "deg"

[[robot]]
description = "{ROBOTS}/ur_description/urdf/ur5.xacro"
prefix = "ur_"
srdf = "{ROBOTS}/ur5_moveit_config/config/ur5.srdf"
xacro_args = {{ name = "ur5" }}

[[robot]]
description = "{ROBOTS}/franka_description/robots/panda/panda.urdf.xacro"
prefix = "fr_"
base = {{ xyz = [0.9, 0, 0], rpy = [0, 0, 3.14159265] }}
xacro_args = {{ hand = "true" }}
srdf = "{ROBOTS}/panda_moveit_config/config/panda.srdf.xacro"

[[obstacle]]
name = "table"
shape = "box"
size = [1.6, 0.8, 0.04]
xyz = [0.45, 0, -0.03]
"""
JOINTS = [("ur_shoulder_pan_joint", -180, 180), ("ur_shoulder_lift_joint", -180, 0),
          ("ur_elbow_joint", -150, 150), ("fr_panda_joint1", -160, 160),
          ("fr_panda_joint2", -100, 100), ("fr_panda_joint4", -170, -10)]


LIMIT = {"bytes": None}


def limited():
    """In a child before exec: caps its address space at --memory-limit."""
    if LIMIT["bytes"]:
        resource.setrlimit(resource.RLIMIT_AS, (LIMIT["bytes"], LIMIT["bytes"]))


def timed(cmd, env):
    """Runs `cmd` under GNU time: (wall seconds, peak KiB, stdout)."""
    start = time.time()
    p = subprocess.run(["/usr/bin/time", "-f", "PEAK %M", *cmd], capture_output=True, text=True, env=env,
                       preexec_fn=limited)
    if p.returncode != 0:
        sys.exit(p.stderr)
    peak = int(re.search(r"PEAK (\d+)", p.stderr).group(1))
    return time.time() - start, peak, p.stdout


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--values", type=int, default=32)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cspace", default=os.path.join(HERE, "..", "target", "release", "cspace"))
    parser.add_argument("--out", default="/tmp/cspace-store-scale")
    parser.add_argument("--memory-limit", type=float, help="MiB of address space per process")
    parser.add_argument("--occupancy-only", action="store_true")
    args = parser.parse_args()
    alone = ["--occupancy-only"] if args.occupancy_only else []
    if args.memory_limit:
        LIMIT["bytes"] = int(args.memory_limit * 2**20)
    if not os.path.isdir(ROBOTS):
        sys.exit(f"{ROBOTS} is missing: this benchmark needs ../shared/robots")
    os.makedirs(args.out, exist_ok=True)
    n = args.values
    task = os.path.join(args.out, f"arms6_{n}.toml")
    with open(task, "w") as f:
        f.write(SCENE)
        for joint, lo, hi in JOINTS:
            f.write(f'\n[[axis]]\njoint = "{joint}"\nstart = {lo}\nend = {hi}\nstep = {(hi - lo) / (n - 1)!r}\n')
    store = os.path.join(args.out, f"arms6_{n}_{args.workers}w{'_alone' if alone else ''}.zarr")
    subprocess.run(["rm", "-rf", store], check=True)
    env = dict(os.environ, ROS_PACKAGE_PATH=ROBOTS)

    def run_shards():
        """The W shard processes at once: (wall seconds, peak KiB per process)."""
        start = time.time()
        shards = [subprocess.Popen(["/usr/bin/time", "-f", "PEAK %M", args.cspace, "compute", task, "--out", store,
                                    "--shard", f"{k}/{args.workers}", "--threads", "1", "--quiet", *alone],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                                   preexec_fn=limited)
                  for k in range(args.workers)]
        peaks = []
        for s in shards:
            out, err = s.communicate()
            if s.returncode != 0:
                sys.exit(err)
            peaks.append(int(re.search(r"PEAK (\d+)", err).group(1)))
        return time.time() - start, peaks

    factors, peaks = run_shards()
    occupancy, occupancy_peaks = run_shards() if alone else (0.0, [0])
    finish, finish_peak, said = timed([args.cspace, "compute", task, "--out", store, "--finish",
                                       "--threads", str(args.workers), "--quiet", *alone], env)
    info = subprocess.run([args.cspace, "info", store], capture_output=True, text=True, env=env).stdout
    work = re.search(r"fast engine: .*", info)
    cells = n ** 6
    done = os.listdir(os.path.join(store, ".cspace", "done"))
    files = [os.path.join(d, f) for d, _, fs in os.walk(store) for f in fs]
    chunks = [os.path.getsize(f) for f in files if "/c/" in f]
    print(said.strip())
    print(f"cells {cells:,}; dense grid {cells / 2**20:.0f} MiB"
          + (f"; every process limited to {args.memory_limit:.0f} MiB of address space" if args.memory_limit else ""))
    print(f"units: {sum(u.startswith('factor') for u in done)} factor slabs, {sum(u.startswith('or') for u in done)} occupancy chunks")
    print(f"factor stage {factors:.1f} s on {args.workers} worker processes, peak {max(peaks) / 1024:.0f} MiB per worker")
    if alone:
        print(f"occupancy stage {occupancy:.1f} s on {args.workers} worker processes, "
              f"peak {max(occupancy_peaks) / 1024:.0f} MiB per worker")
    print(f"finish {finish:.1f} s ({args.workers} threads), peak {finish_peak / 1024:.0f} MiB")
    total = factors + occupancy + finish
    print(f"total {total:.1f} s: {cells / total:,.0f} cells/s")
    if work:
        print(work.group(0))
    print(f"written: {sum(os.path.getsize(f) for f in files):,} bytes in {len(files)} files, "
          f"{len(chunks)} chunk files ({sum(chunks):,} bytes; empty chunks are not written)")


if __name__ == "__main__":
    main()
