"""How `cspace coordinate` grows with the number of robots: the coordination example with 2,
3, 4, 6 and 8 arms round a table (every other arm swinging the other way, each meeting its
neighbours), each arm's path 53 slots of 0.05 s. For each: the factors' cells against the
dense N-D grid's (slots^N: what a coordination space without factors would have to decide),
the time to compute the factors (exact distances), to search the schedule, and the whole
process; and the makespan against one robot after another and all at once.

    python3 bench/coordination.py [--cspace target/release/cspace] [--arms 2,3,4,6,8]
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cspace", default=os.path.join(here, "..", "target", "release", "cspace"))
    parser.add_argument("--arms", default="2,3,4,6,8")
    args = parser.parse_args()
    print("| arms | factor cells | dense grid cells | factors | dense grid computed | schedule search | whole process | makespan | one after another | all at once |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for n in [int(a) for a in args.arms.split(",")]:
            d = os.path.join(work, f"arms{n}")
            subprocess.run([args.cspace, "example", "coordination", "--arms", str(n), "--out", d], check=True, capture_output=True)
            started = time.perf_counter()
            done = subprocess.run([args.cspace, "coordinate", os.path.join(d, "task.toml")], capture_output=True, text=True)
            whole = time.perf_counter() - started
            out = done.stdout + done.stderr
            slots = [int(s) for s in re.findall(r"(\d+) slots of", out)]
            space = re.search(r"\((\d+) cells.*?, ([\d.]+) s\n", out)
            found = re.search(r"makespan ([\d.]+) s \((\d+) slots[^)]*?, found in ([\d.]+) s\); one robot after another ([\d.]+) s.*?all at once ([\d.]+) s(, \w+)", out)
            dense = math.prod(slots)
            dense_time = "does not fit"
            if dense <= 10**7:
                timed = subprocess.run([args.cspace, "coordinate", os.path.join(d, "task.toml"), "--dense"],
                                       capture_output=True, text=True)
                match = re.search(r"dense grid: \d+ cells in ([\d.]+) s, ([\d.]+)x the factors' time; the same free cells: (\w+)", timed.stdout)
                dense_time = f"{match.group(1)} s ({match.group(2)}x), same cells: {match.group(3)}"
            if not found:
                print(f"| {n} | {space.group(1)} | {dense:.3g} | {space.group(2)} s | {dense_time} | - | {whole:.2f} s | {out.strip().splitlines()[-1]} | | |")
                continue
            bound = re.search(r"at most ([\d.]+)x the fewest", out)
            how = f" (prioritised, at most {bound.group(1)}x the fewest)" if bound else ""
            print(f"| {n} | {space.group(1)} | {dense:.3g} | {space.group(2)} s | {dense_time} | {found.group(3)} s | {whole:.2f} s | "
                  f"{found.group(1)} s{how} | {found.group(4)} s | {found.group(5)} s{found.group(6).replace(',', '')} |")


if __name__ == "__main__":
    sys.exit(main())
