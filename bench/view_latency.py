"""Response times of `cspace view` on the paper's example at full density (180 x 36 x 180 x 36):
a section on demand (no stored C-space) and from a stored one, a hover's distances (every
pair's exact distance and the closest pair's points), and a pose update in the page (forward
kinematics and a three.js frame in headless Chromium, SwiftShader WebGL).

    python3 bench/view_latency.py [--cspace target/release/cspace] [--runs 20]

Needs Playwright for Python and /usr/bin/chromium for the page figures (skipped with a
message otherwise); the README's screenshots are taken by the browser tests
(`CSPACE_SCREENSHOTS=docs pytest tests/browser -k readme`). Times are wall clock per request over loopback (urllib,
one request at a time), median and range over --runs requests.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

FLAGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]


def start(cli, *args):
    process = subprocess.Popen([cli, "view", *args, "--port", "0"], stdout=subprocess.PIPE, text=True)
    url = re.search(r"(http://[\d.:]+/)", process.stdout.readline()).group(1)
    return process, url


def timed(url, runs):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        with urllib.request.urlopen(url) as r:
            body = json.loads(r.read())
        times.append(time.perf_counter() - t)
    return times, body


def row(name, times, note=""):
    ms = [t * 1000 for t in times]
    print(f"| {name} | {statistics.median(ms):.1f} ms | {min(ms):.1f}–{max(ms):.1f} ms | {note} |")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cspace", default=os.path.join(here, "..", "target", "release", "cspace"))
    parser.add_argument("--runs", type=int, default=20)
    args = parser.parse_args()
    cli = args.cspace
    with tempfile.TemporaryDirectory() as d:
        run = lambda *a: subprocess.run([cli, *a], check=True, capture_output=True, text=True)
        run("example", "double-turret", "--out", f"{d}/dt")
        task = f"{d}/dt/task.toml"
        run("compute", task, "--out", f"{d}/dt.npz")
        run("plan", task, "--cspace", f"{d}/dt.npz", "--start", "40,-10,160,16", "--goal", "264,0,10,-10", "--out", f"{d}/path.csv")
        at = "20,0,80,13"
        print("| request | median | range | |\n|---|---|---|---|")
        servers = []
        try:
            demand, url = start(cli, task)
            servers.append(demand)
            times, body = timed(f"{url}api/section?axes=0,2&at={at}", args.runs)
            row("section on demand, traverse1 x traverse2 (180 x 180 cells, point clouds)", times, f"server's own {body['seconds'] * 1000:.1f} ms")
            times, body = timed(f"{url}api/section?axes=1,3&at={at}", args.runs)
            row("section on demand, elevation1 x elevation2 (36 x 36)", times)
            times, _ = timed(f"{url}api/cell?at={at}", args.runs)
            row("hover: 24 pairs' distances + closest points (point clouds)", times)
            surface, surl = start(cli, task, "--method", "surface")
            servers.append(surface)
            times, body = timed(f"{surl}api/section?axes=0,2&at={at}", args.runs)
            row("section on demand, 180 x 180, surfaces", times)
            times, _ = timed(f"{surl}api/cell?at={at}", args.runs)
            row("hover: 24 pairs' distances (surfaces)", times)
            stored, stored_url = start(cli, task, "--cspace", f"{d}/dt.npz", "--path", f"{d}/path.csv")
            servers.append(stored)
            times, _ = timed(f"{stored_url}api/section?axes=0,2&at={at}", args.runs)
            row("section from the stored C-space, 180 x 180", times)
            plan_figures(cli, task, stored_url, args.runs)
            page_figures(stored_url, args)
        finally:
            for s in servers:
                s.terminate()


def plan_figures(cli, task, url, runs):
    """The page's plan request (the plan, its clearance replayed for the plot) against `cspace
    plan` for the same request (the whole process: loading and the plan) and against `cspace
    plan` then `cspace verify` (which replays it as the page does), `runs` times each, seeds 1..,
    one after the other."""
    cells = {"start": [20, 5, 80, 8], "goal": [132, 5, 5, 0]}
    values = {k: ",".join(str(i * 2 if n % 2 == 0 else i * 2 - 10) for n, i in enumerate(c)) for k, c in cells.items()}
    page, command, verified = [], [], []
    for seed in range(1, runs + 1):
        t = time.perf_counter()
        with urllib.request.urlopen(
            f"{url}api/plan?start={','.join(map(str, cells['start']))}&goal={','.join(map(str, cells['goal']))}"
            f"&planner=rrt-connect&seed={seed}"
        ) as r:
            json.loads(r.read())
        page.append(time.perf_counter() - t)
        t = time.perf_counter()
        out = os.path.join(os.path.dirname(task), "planned.csv")
        subprocess.run([cli, "plan", task, "--start", values["start"], "--goal", values["goal"],
                        "--planner", "rrt-connect", "--seed", str(seed), "--out", out], check=True, capture_output=True)
        command.append(time.perf_counter() - t)
        subprocess.run([cli, "verify", task, out], check=True, capture_output=True)
        verified.append(time.perf_counter() - t)
    ratio = statistics.median(page) / statistics.median(command)
    row("plan from the page, rrt-connect (plan + its clearance replayed for the plot)", page,
        f"{ratio:.2f}x `cspace plan`, {statistics.median(page) / statistics.median(verified):.2f}x plan + verify")
    row("cspace plan, the same request (whole process)", command)
    row("cspace plan + cspace verify (the path and its clearance, as the page shows them)", verified)


def page_figures(url, args):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("(page figures skipped: pip install playwright)")
        return
    if not os.path.exists("/usr/bin/chromium"):
        print("(page figures skipped: /usr/bin/chromium is missing)")
        return
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1150})
        page.goto(url)
        page.wait_for_selector("body[data-ready='1']", timeout=60000)
        poses = page.evaluate(
            "(() => { const v = window.cspaceViewer, s = v.state; const c = s.cell.map((i, k) => s.data.axes[k].start + i * s.data.axes[k].step);"
            " const t = []; for (let k = 0; k < 100; k++) { c[0] += 2; const a = performance.now(); v.poseBodies(c); t.push(performance.now() - a); }"
            " t.sort((x, y) => x - y); return [t[50], t[0], t[99]]; })()")
        print(f"| pose update in the page (forward kinematics + one three.js frame, SwiftShader) | {poses[0]:.1f} ms | {poses[1]:.1f}–{poses[2]:.1f} ms | 100 updates |")
        browser.close()


if __name__ == "__main__":
    sys.exit(main())
