"""Response times of `cspace view` on the paper's example at full density (180 x 36 x 180 x 36):
a section on demand (no stored C-space) and from a stored one, a hover's distances (every
pair's exact distance and the closest pair's points), and a pose update in the page (forward
kinematics and a three.js frame in headless Chromium, SwiftShader WebGL).

    python3 bench/view_latency.py [--cspace target/release/cspace] [--runs 20] [--screenshots docs]

Needs Playwright for Python and /usr/bin/chromium for the page figures and screenshots
(skipped with a message otherwise). Times are wall clock per request over loopback (urllib,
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
    parser.add_argument("--screenshots", help="directory to write the README's screenshots into")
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
            page_figures(stored_url, args)
        finally:
            for s in servers:
                s.terminate()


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
        if args.screenshots:
            os.makedirs(args.screenshots, exist_ok=True)
            page.select_option("#axis-y", "2")
            page.wait_for_function("window.cspaceViewer.state.section.axes.join() === '0,2'")
            # A cell of the section blocked by a pair other than the hulls' (so that the
            # highlighted bodies are a gun barrel and an obstacle), near the middle of its region.
            page.evaluate(
                "(() => { const v = window.cspaceViewer, s = v.state.section, ny = s.shape[1];"
                " const cells = s.labels.map((l, k) => [l, k]).filter(([l]) => l > 0 && s.names[l - 1].startsWith('g1-o'));"
                " const k = cells[Math.floor(cells.length / 2)][1]; const c = v.state.cell.slice();"
                " c[s.axes[0]] = Math.floor(k / ny); c[s.axes[1]] = k % ny; return v.setCell(c, 'clicked'); })()")
            page.wait_for_function("document.getElementById('cell-info').innerText.includes('nearest pairs')")
            page.screenshot(path=os.path.join(args.screenshots, "view-section.png"))
            page.check("#circular")
            page.evaluate("window.cspaceViewer.showSample(Math.floor(window.cspaceViewer.state.path.samples.length * 0.45))")
            page.screenshot(path=os.path.join(args.screenshots, "view-path.png"))
            print(f"(screenshots in {args.screenshots})")
        browser.close()


if __name__ == "__main__":
    sys.exit(main())
