"""`cspace view` in a real headless Chromium (Debian's, driven by Playwright through the
DevTools protocol): the page loads without console errors, a click on an occupied cell names
its blocking pair and poses the robots, a slider changes the section, the path animation
reaches the goal, and the exported page works from a file:// URL with the network off.

Needs the `cspace` binary (CSPACE_CLI, default target/debug/cspace), the Python package
(for the expected answers) and /usr/bin/chromium (CHROMIUM to override); `.ci/run`
installs them.
"""
import json
import os
import re
import socket
import subprocess
import time

import numpy as np
import pytest

playwright = pytest.importorskip("playwright.sync_api")
import cspace  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("CSPACE_CLI", os.path.join(ROOT, "target", "debug", "cspace"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
# Without the background-networking flags Chromium keeps trying the closed network; WebGL
# runs on SwiftShader, which newer Chromium enables only when asked.
FLAGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]
START = "40,-10,160,16"
GOAL = "264,0,10,-10"


def run(*args):
    result = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout


def workspace(tmp_path_factory, name):
    """A fresh directory for a fixture's files; skips without Chromium."""
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is missing: install Debian's chromium package")
    return tmp_path_factory.mktemp(name)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The double turret at full density, its C-space and the paper's path planned on it."""
    d = workspace(tmp_path_factory, "view")
    run("example", "double-turret", "--out", str(d / "dt"))
    run("compute", str(d / "dt" / "task.toml"), "--out", str(d / "dt.npz"))
    run("plan", str(d / "dt" / "task.toml"), "--cspace", str(d / "dt.npz"),
        "--start", START, "--goal", GOAL, "--out", str(d / "path.csv"))
    return d


@pytest.fixture(scope="module")
def server(example):
    process = subprocess.Popen(
        [CLI, "view", str(example / "dt" / "task.toml"), "--cspace", str(example / "dt.npz"),
         "--path", str(example / "path.csv"), "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = process.stdout.readline()
    match = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
    assert match, line + process.stderr.read()
    yield match.group(1)
    process.terminate()
    process.wait(10)


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


def open_page(browser, url, offline=False):
    context = browser.new_context(viewport={"width": 1400, "height": 1100}, offline=offline)
    page = context.new_page()
    problems = []
    page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']", timeout=60000)
    return page, problems


def section_pixel(page, i, j):
    """The page coordinates of section cell (i, j) on the rectangular section."""
    box = page.locator("#section").bounding_box()
    nx, ny = page.evaluate("window.cspaceViewer.state.section.shape")
    return box["x"] + (i + 0.5) / nx * box["width"], box["y"] + box["height"] - (j + 0.5) / ny * box["height"]


def pixels(page, selector):
    """The element's screenshot as an (h, w, 3) array of ints; skips without Pillow."""
    png = page.locator(selector).screenshot()
    from io import BytesIO
    try:
        from PIL import Image
    except ImportError:
        pytest.skip("Pillow is needed for the pixel checks")
    return np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)


def red_pixels(page):
    """Pixels of the scene's canvas in the blocking pair's red (0xd62828, lit)."""
    rgb = pixels(page, "#scene canvas")
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.sum((r > 120) & (r > 2.2 * g) & (r > 2.2 * b)))


def test_the_page_loads_without_console_errors(server, browser):
    page, problems = open_page(browser, server)
    assert problems == []
    assert page.inner_text("#status") == "ready"
    assert page.locator("#error").is_hidden()
    # The section is drawn: some cells coloured by a pair.
    assert page.locator("#legend span").count() > 0
    page.context.close()


def test_clicking_an_occupied_cell_names_its_blocking_pair_and_poses_the_robots(example, server, browser):
    page, problems = open_page(browser, server)
    stored = cspace.load(example / "dt.npz")
    at = page.evaluate("window.cspaceViewer.state.cell")
    axes = [a for a in stored.meta["axes"]]
    value = lambda k, i: axes[k]["start"] + i * axes[k]["step"]
    # The section is over axes 1 and 2 through the path's start; pick occupied and free cells.
    occupied = np.argwhere(stored.occupancy[:, :, at[2], at[3]] == 1)
    free = np.argwhere(stored.occupancy[:, :, at[2], at[3]] == 0)
    i, j = occupied[len(occupied) // 2]
    fi, fj = free[len(free) // 3]
    page.mouse.click(*section_pixel(page, fi, fj))
    page.wait_for_function(f"document.getElementById('cell-info').innerText.includes('[{fi}, {fj}')"
                           " && document.getElementById('cell-info').innerText.includes('nearest pairs')")
    assert "free" in page.inner_text("#cell-info")
    assert red_pixels(page) == 0
    page.mouse.click(*section_pixel(page, i, j))
    page.wait_for_function(f"document.getElementById('cell-info').innerText.includes('[{i}, {j}')"
                           " && document.getElementById('cell-info').innerText.includes('nearest pairs')")
    config = [value(0, i), value(1, j), value(2, at[2]), value(3, at[3])]
    a, b = stored.blocking(config)[0]
    info = page.inner_text("#cell-info")
    assert f"blocked by {a}--{b}" in info and "occupied" in info
    assert page.evaluate("window.cspaceViewer.state.cell") == [int(i), int(j), at[2], at[3]]
    # The blocking pair's bodies are drawn red.
    assert red_pixels(page) > 50
    # The page's forward kinematics poses each body where the library does.
    served = page.evaluate("window.cspaceViewer.state.info.poses")
    computed = page.evaluate(
        "(() => { const s = window.cspaceViewer.state; const p = window.cspaceViewer.linkPoses(s.cell.map((i, k) => s.data.axes[k].start + i * s.data.axes[k].step));"
        " return s.data.description.bodies.map(b => { const e = p[b.link].elements; return [0,1,2,3].map(r => [0,1,2,3].map(c => e[c * 4 + r])); }); })()")
    assert np.allclose(served, computed, atol=1e-6)
    assert problems == []
    page.context.close()


def test_hovering_a_cell_shows_its_values_and_then_its_distances(server, browser):
    page, problems = open_page(browser, server)
    page.mouse.move(*section_pixel(page, 10, 5))
    page.wait_for_function("document.getElementById('hover-info').innerText.includes(' mm')")
    info = page.inner_text("#hover-info")
    assert "traverse1 = 20" in info and "elevation1 = 0" in info, info
    assert problems == []
    page.context.close()


def test_moving_a_slider_changes_the_section(server, browser):
    page, problems = open_page(browser, server)
    before = page.evaluate("window.cspaceViewer.state.section.labels.join()")
    picture = page.locator("#section").screenshot()
    slider = page.locator("#slider-3")
    slider.evaluate("(s) => { s.value = 30; s.dispatchEvent(new Event('input')); }")
    page.wait_for_function(f"window.cspaceViewer.state.section.labels.join() !== {json.dumps(before)}")
    assert page.evaluate("window.cspaceViewer.state.cell[3]") == 30
    assert page.locator("#section").screenshot() != picture
    assert problems == []
    page.context.close()


def test_the_path_animation_reaches_the_goal(example, server, browser):
    page, problems = open_page(browser, server)
    page.select_option("#speed", "20")
    page.click("#play")
    page.wait_for_selector("#time[data-done='1']", timeout=60000)
    state = page.evaluate("({sample: window.cspaceViewer.state.sample, n: window.cspaceViewer.state.path.samples.length, posed: window.cspaceViewer.state.posed})")
    assert state["sample"] == state["n"] - 1
    goal = [float(v) for v in GOAL.split(",")]
    assert np.allclose(np.mod(np.array(state["posed"]) - goal + 180, 360) - 180, 0, atol=1e-9)
    assert problems == []
    page.context.close()


def test_errors_show_in_the_page_and_the_server_serves_no_files(server, browser):
    page, problems = open_page(browser, server)
    page.evaluate("window.cspaceViewer.setCell([999, 0, 0, 0], 'bad').catch(e => {})")
    page.wait_for_selector("#error:not([hidden])")
    assert "off the grid" in page.inner_text("#error")
    for url in ["../../etc/passwd", "api/../../Cargo.toml", "viewer.js/../../src/main.rs", "api/section?axes=0,0&at=0,0,0,0"]:
        status = page.evaluate(f"fetch({json.dumps(server + url)}).then(r => r.status)")
        assert status in (400, 404), url
    status = page.evaluate(f"fetch({json.dumps(server + 'api/scene')}, {{method: 'POST'}}).then(r => r.status)")
    assert status == 405
    page.context.close()
    # A browser folds `..` away before sending; a raw request does not.
    host, port = re.match(r"http://([\d.]+):(\d+)/", server).groups()
    for target in ["/../../etc/passwd", "/viewer.js/../Cargo.toml", "/%2e%2e/%2e%2e/etc/passwd"]:
        with socket.create_connection((host, int(port)), timeout=10) as s:
            s.sendall(f"GET {target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
            reply = b""
            while chunk := s.recv(65536):
                reply += chunk
        assert reply.startswith(b"HTTP/1.1 404"), (target, reply[:80])
        assert b"root:" not in reply and b"[package]" not in reply


def test_the_exported_page_works_from_a_file_with_the_network_off(example, browser):
    out = example / "page.html"
    run("view", str(example / "dt" / "task.toml"), "--cspace", str(example / "dt.npz"),
        "--path", str(example / "path.csv"), "--export", str(out), "--sections", "1,2:1,3")
    page, problems = open_page(browser, out.as_uri(), offline=True)
    assert problems == []
    assert page.inner_text("#status") == "exported page (no server)"
    stored = cspace.load(example / "dt.npz")
    at = page.evaluate("window.cspaceViewer.state.cell")
    occupied = np.argwhere(stored.occupancy[:, :, at[2], at[3]] == 1)
    i, j = occupied[0]
    page.mouse.click(*section_pixel(page, i, j))
    page.wait_for_function(f"document.getElementById('cell-info').innerText.includes('[{i}, {j}')")
    assert "blocked by" in page.inner_text("#cell-info")
    page.select_option("#speed", "20")
    page.click("#play")
    page.wait_for_selector("#time[data-done='1']", timeout=60000)
    # The second embedded section, and a section not embedded says so.
    page.select_option("#axis-y", "2")
    page.wait_for_function("window.cspaceViewer.state.section.axes.join() === '0,2'")
    page.select_option("#axis-y", "3")
    page.wait_for_selector("#error:not([hidden])")
    assert "this export holds" in page.inner_text("#error")
    assert problems == []
    page.context.close()


def library_section(stored, axes, at):
    """The occupancy of `stored` over `axes` through the grid cell `at`, as a 2-D array."""
    index = tuple(slice(None) if k in axes else at[k] for k in range(len(at)))
    return stored.occupancy[index]


def test_a_fast_slider_drag_ends_on_the_section_of_the_final_values(example, server, browser):
    """Sliders dragged faster than the server answers: every section request is held back,
    the earliest longest, so replies arrive in reverse order. The page must end showing the
    section of the final slider values (the library's), never a stale one, and say nothing
    of a cell while the section it shows is not that cell's."""
    page, problems = open_page(browser, server)
    delays = iter(range(40, 0, -1))

    def slow(route):
        time.sleep(next(delays, 0) * 0.01)
        route.continue_()

    page.route("**/api/section*", slow)
    page.evaluate("""() => {
        const s2 = document.getElementById('slider-2'), s3 = document.getElementById('slider-3');
        for (let k = 0; k < 20; k++) {
            s2.value = 10 + 7 * k; s2.dispatchEvent(new Event('input'));
            s3.value = k; s3.dispatchEvent(new Event('input'));
        }
    }""")
    final = page.evaluate("window.cspaceViewer.state.cell")
    assert final[2] == 10 + 7 * 19 and final[3] == 19
    page.wait_for_function("!document.getElementById('section').dataset.stale", timeout=60000)
    time.sleep(0.5)  # any reply still on its way would land here
    shown = page.evaluate("({labels: window.cspaceViewer.state.section.labels, at: window.cspaceViewer.state.section.at, shape: window.cspaceViewer.state.section.shape, drawn: document.getElementById('section').dataset.drawn, stale: document.getElementById('section').dataset.stale || ''})")
    assert shown["stale"] == ""
    assert shown["at"][2:] == final[2:], shown["at"]
    assert json.loads(shown["drawn"])["at"][2:] == final[2:]
    stored = cspace.load(example / "dt.npz")
    expected = library_section(stored, [0, 1], final)
    labels = np.array(shown["labels"]).reshape(shown["shape"])
    assert np.array_equal(labels > 0, expected == 1)
    page.wait_for_function("!document.getElementById('cell-info').innerText.includes('loading')")
    occupied = bool(stored.occupancy[tuple(final)])
    info = page.inner_text("#cell-info")
    assert ("occupied" in info.split("\n")[1]) == occupied, info
    assert problems == []
    page.context.close()


def test_an_export_over_every_axis_pair_shows_the_library_s_sections(example, browser):
    """Every pair of the four axes exported, each chosen in turn and compared with the
    library's section; then an export of two pairs, where a pair it lacks is refused and
    the controls, the section and the cell's label stay as they were."""
    pairs = [(a, b) for a in range(4) for b in range(a + 1, 4)]
    out = example / "every.html"
    run("view", str(example / "dt" / "task.toml"), "--cspace", str(example / "dt.npz"),
        "--export", str(out), "--sections", ":".join(f"{a + 1},{b + 1}" for a, b in pairs))
    stored = cspace.load(example / "dt.npz")
    page, problems = open_page(browser, out.as_uri(), offline=True)
    at = page.evaluate("window.cspaceViewer.state.cell")

    def choose(a, b):
        page.evaluate(f"""() => {{
            document.getElementById('axis-x').value = {a};
            const y = document.getElementById('axis-y');
            y.value = {b}; y.dispatchEvent(new Event('change'));
        }}""")

    for a, b in pairs:
        choose(a, b)
        page.wait_for_function(f"window.cspaceViewer.state.section.axes.join() === '{a},{b}'")
        shown = page.evaluate("({labels: window.cspaceViewer.state.section.labels, shape: window.cspaceViewer.state.section.shape})")
        labels = np.array(shown["labels"]).reshape(shown["shape"])
        assert np.array_equal(labels > 0, library_section(stored, [a, b], at) == 1), (a, b)
    assert problems == []
    page.context.close()
    out = example / "two.html"
    run("view", str(example / "dt" / "task.toml"), "--cspace", str(example / "dt.npz"),
        "--export", str(out), "--sections", "1,2:3,4")
    page, problems = open_page(browser, out.as_uri(), offline=True)
    before = page.evaluate("({axes: window.cspaceViewer.state.axes, info: document.getElementById('cell-info').innerText})")
    choose(0, 2)
    page.wait_for_selector("#error:not([hidden])")
    assert "this export holds" in page.inner_text("#error")
    after = page.evaluate("({axes: window.cspaceViewer.state.axes, section: window.cspaceViewer.state.section.axes, x: document.getElementById('axis-x').value, y: document.getElementById('axis-y').value, info: document.getElementById('cell-info').innerText})")
    assert after["axes"] == before["axes"] == after["section"] == [0, 1]
    assert (after["x"], after["y"]) == ("0", "1")
    assert after["info"] == before["info"]
    occupied = bool(stored.occupancy[tuple(at)])
    assert ("occupied" in after["info"].split("\n")[1]) == occupied
    assert problems == []
    page.context.close()


def start_server(*args):
    process = subprocess.Popen([CLI, "view", *map(str, args), "--port", "0"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = process.stdout.readline()
    match = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
    assert match, line + process.stderr.read()
    return process, match.group(1)


def test_the_section_is_labelled_its_pairs_coloured_apart_and_the_page_sharp(example, server, browser):
    """Axis names and ranges beside the section; every pair in the legend a colour of its
    own; the 3-D canvas at the device's pixel ratio; a viewport tag for phones."""
    context = browser.new_context(viewport={"width": 1400, "height": 1100}, device_scale_factor=2)
    page = context.new_page()
    page.goto(server)
    page.wait_for_selector("body[data-ready='1']", timeout=60000)
    joints = page.evaluate("window.cspaceViewer.state.data.axes.map(a => a.joint)")
    assert joints[0] in page.inner_text("#section-x-label") and "°" in page.inner_text("#section-x-label")
    assert joints[1] in page.inner_text("#section-y-label")
    page.select_option("#axis-y", "2")
    page.wait_for_function("window.cspaceViewer.state.section.axes.join() === '0,2'")
    assert joints[2] in page.inner_text("#section-y-label")
    colours = page.evaluate("[...document.querySelectorAll('#legend i')].map(i => getComputedStyle(i).backgroundColor)")
    assert len(colours) >= 2 and len(set(colours)) == len(colours), colours
    ratio = page.evaluate("(() => { const c = document.querySelector('#scene canvas'); return c.width / c.clientWidth; })()")
    assert abs(ratio - 2) < 0.01, ratio
    assert page.evaluate("document.querySelector('meta[name=viewport]') !== null")
    context.close()


def test_a_stopped_server_is_said_and_grid_planners_need_a_stored_c_space(example, browser):
    process, url = start_server(example / "dt" / "task.toml")
    try:
        page, problems = open_page(browser, url)
        offered = page.evaluate("[...document.getElementById('planner').options].map(o => o.value)")
        assert offered and not any(p.startswith("astar") for p in offered), offered
    finally:
        process.kill()
        process.wait()
    page.evaluate("window.cspaceViewer.setCell([1, 0, 0, 0], 'after').catch(() => {})")
    page.wait_for_function("document.getElementById('status').innerText === 'server unreachable'")
    assert "does not answer" in page.inner_text("#error")
    page.context.close()


def test_the_camera_frames_every_body_and_resets(server, browser):
    """Every body's box, corner by corner, projects inside the view, and fills a good part
    of it; after an orbit, reset view frames them again."""
    page, problems = open_page(browser, server)
    inside = """() => {
        const v = window.cspaceViewer.view;
        v.camera.updateMatrixWorld();
        let lo = [1, 1], hi = [-1, -1], all = true;
        for (const b of v.bodies) {
            const box = new THREE.Box3().setFromObject(b.group);
            for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y]) for (const z of [box.min.z, box.max.z]) {
                const p = new THREE.Vector3(x, y, z).project(v.camera);
                all = all && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1;
                lo = [Math.min(lo[0], p.x), Math.min(lo[1], p.y)]; hi = [Math.max(hi[0], p.x), Math.max(hi[1], p.y)];
            }
        }
        return {all, span: Math.max(hi[0] - lo[0], hi[1] - lo[1])};
    }"""
    framed = page.evaluate(inside)
    assert framed["all"] and framed["span"] > 0.6, framed
    page.evaluate("(() => { const v = window.cspaceViewer.view; v.camera.position.multiplyScalar(8); v.controls.update(); })()")
    assert page.evaluate(inside)["span"] < 0.6
    page.click("#reset-view")
    framed = page.evaluate(inside)
    assert framed["all"] and framed["span"] > 0.6, framed
    assert problems == []
    page.context.close()


def test_play_runs_in_the_path_s_time_and_the_controls_follow(example, server, browser):
    """At 10x a path of T seconds plays in about T/10 s, and while it plays the sliders and
    the cell follow the robots; space pauses it."""
    page, problems = open_page(browser, server)
    duration = page.evaluate("window.cspaceViewer.state.path.times.at(-1)")
    before = page.evaluate("window.cspaceViewer.state.cell.slice()")
    page.select_option("#speed", "10")
    started = time.time()
    page.click("#play")
    page.wait_for_function("window.cspaceViewer.state.cell.join() !== " + json.dumps(",".join(map(str, before))), timeout=30000)
    page.wait_for_selector("#time[data-done='1']", timeout=120000)
    took = time.time() - started
    assert 0.7 * duration / 10 <= took <= 1.6 * duration / 10 + 1.5, (took, duration)
    final = page.evaluate("window.cspaceViewer.state.path.samples.at(-1)")
    page.wait_for_timeout(600)
    cell = page.evaluate("window.cspaceViewer.state.cell")
    axes = page.evaluate("window.cspaceViewer.state.data.axes")
    expected = [round((v - a["start"]) / a["step"]) % a["count"] for v, a in zip(final, axes)]
    assert cell == expected, (cell, expected)
    page.select_option("#speed", "1")
    page.locator("#section").click(position={"x": 5, "y": 5})
    page.keyboard.press("Space")
    page.wait_for_function("window.cspaceViewer.state.playing === true")
    page.keyboard.press("Space")
    assert page.evaluate("window.cspaceViewer.state.playing") is False
    assert problems == []
    page.context.close()


def test_a_planned_path_downloads_and_a_shared_url_restores_the_view(example, server, browser, tmp_path):
    """Plan from the page (busy while it runs), download the path as CSV and verify it with
    the CLI; a URL carrying axes and cell opens the page on that view."""
    page, problems = open_page(browser, server)
    page.evaluate("window.cspaceViewer.setCell([20, 5, 80, 8], 'start')")
    page.click("#set-start")
    page.evaluate("window.cspaceViewer.setCell([132, 5, 5, 0], 'goal')")
    page.click("#set-goal")
    page.select_option("#planner", "rrt-connect")
    page.click("#plan")
    # Busy (the button disabled) until the answer is here, then the planned path is shown.
    page.wait_for_function("document.getElementById('plan-info').innerText.startsWith('rrt-connect:')", timeout=60000)
    assert page.evaluate("document.body.dataset.busy") is None
    assert page.evaluate("document.getElementById('plan').disabled") is False
    with page.expect_download() as download:
        page.click("#download-path")
    csv = tmp_path / "planned.csv"
    download.value.save_as(csv)
    text = csv.read_text()
    assert text.startswith("time,traverse1,elevation1,traverse2,elevation2\n"), text[:80]
    verified = run("verify", str(example / "dt" / "task.toml"), str(csv))
    assert "safe" in verified or "clearance" in verified, verified
    url = page.url
    assert "#axes=" in url and "&cell=132,5,5,0" in url, url
    page.context.close()
    page, problems = open_page(browser, server + "#axes=0,2&cell=30,5,60,8")
    state = page.evaluate("({axes: window.cspaceViewer.state.axes, cell: window.cspaceViewer.state.cell, section: window.cspaceViewer.state.section.axes})")
    assert state == {"axes": [0, 2], "cell": [30, 5, 60, 8], "section": [0, 2]}, state
    page.context.close()
    page, problems = open_page(browser, server + "#axes=0,9&cell=1,2")
    assert page.evaluate("window.cspaceViewer.state.axes") == [0, 1]
    assert problems == []
    page.context.close()


def test_the_body_under_the_mouse_is_named(server, browser):
    """Hovering a body in the 3-D view names it: the page's own projection of each body's
    centre is where the mouse goes, and the name shown is that body's."""
    page, problems = open_page(browser, server)
    targets = page.evaluate("""() => {
        const v = window.cspaceViewer.view, r = v.renderer.domElement.getBoundingClientRect();
        v.camera.updateMatrixWorld();
        return v.bodies.map((b, k) => {
            const c = new THREE.Box3().setFromObject(b.group).getCenter(new THREE.Vector3()).project(v.camera);
            return {name: window.cspaceViewer.state.data.description.bodies[k].name,
                    x: r.left + (c.x + 1) / 2 * r.width, y: r.top + (1 - c.y) / 2 * r.height};
        });
    }""")
    named = 0
    for t in targets:
        page.mouse.move(t["x"], t["y"])
        shown = page.inner_text("#body-name")
        assert shown in {b["name"] for b in targets} | {""}, shown
        named += shown == t["name"]
    assert named >= len(targets) // 2, (named, len(targets))
    assert problems == []
    page.context.close()


@pytest.fixture(scope="module")
def long_names(tmp_path_factory):
    """The narrow passage with long link and joint names, two of its four joints the task's
    axes: the other two are joints the task holds, for the free sliders."""
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is missing: install Debian's chromium package")
    d = tmp_path_factory.mktemp("names")
    run("example", "narrow-passage", "--out", str(d))
    urdf = d / "narrow_passage.urdf"
    text = urdf.read_text()
    for short, long in [("ball1", "left_arm_wrist_3_link_of_the_first_robot_in_the_cell"),
                        ("ball2", "right_arm_forearm_link_of_the_second_robot_in_the_cell"),
                        ('"x1"', '"left_arm_shoulder_pan_joint_of_the_first_robot"'),
                        ('"y1"', '"left_arm_shoulder_lift_joint_of_the_first_robot"'),
                        ('"x2"', '"right_arm_shoulder_pan_joint_of_the_second_robot"'),
                        ('"y2"', '"right_arm_shoulder_lift_joint_of_the_second_robot"')]:
        text = text.replace(short, long)
    urdf.write_text(text)
    (d / "task.toml").write_text(
        'robot = "narrow_passage.urdf"\nsafe_distance = 0.0175\npoint_spacing = 0.02\nsampling = "surface"\n'
        '[[axis]]\njoint = "left_arm_shoulder_pan_joint_of_the_first_robot"\nstart = -1\nend = 1\nstep = 0.1\n'
        '[[axis]]\njoint = "left_arm_shoulder_lift_joint_of_the_first_robot"\nstart = -1\nend = 1\nstep = 0.1\n')
    process, url = start_server(d / "task.toml", "--method", "surface")
    yield url
    process.kill()
    process.wait()


def overflowing(page, selector):
    """The elements of `selector` whose text runs past their own box or their panel's."""
    return page.evaluate("""(selector) => [...document.querySelectorAll(selector)].filter(e => {
        const panel = e.closest('section, header').getBoundingClientRect(), box = e.getBoundingClientRect();
        return e.scrollWidth > e.clientWidth + 1 || box.right > panel.right + 0.5 || box.left < panel.left - 0.5;
    }).map(e => e.textContent)""", selector)


def test_long_names_wrap_inside_their_panels(long_names, browser):
    page, problems = open_page(browser, long_names)
    page.evaluate("window.cspaceViewer.setCell([10, 10], 'middle')")
    assert page.locator("#legend span").count() >= 1
    assert "left_arm_wrist_3_link_of_the_first_robot_in_the_cell" in page.inner_text("#legend")
    for selector in ["#legend span", "#sliders label", "#free-sliders label", "#title"]:
        assert overflowing(page, selector) == [], selector
    assert problems == []
    page.context.close()


def test_joints_the_task_holds_have_sliders_that_move_the_robots_and_say_so(long_names, browser):
    """A free slider poses the robot it drives (the body moves in the 3-D view) and the page
    says that the section and distances are the task's; back to the task's values clears it."""
    page, problems = open_page(browser, long_names)
    page.click("#free-joints summary")
    names = page.evaluate("[...document.querySelectorAll('#free-sliders label')].map(l => l.textContent)")
    assert names == ["right_arm_shoulder_pan_joint_of_the_second_robot", "right_arm_shoulder_lift_joint_of_the_second_robot"], names
    where = """() => { const v = window.cspaceViewer, d = v.state.data.description;
        const b = d.bodies.findIndex(b => b.name.startsWith('right_arm_forearm'));
        return new THREE.Vector3().setFromMatrixPosition(v.view.bodies[b].group.matrix).toArray(); }"""
    before = page.evaluate(where)
    slider = page.locator("#free-sliders input").first
    slider.evaluate("(e) => { e.value = 0.5; e.dispatchEvent(new Event('input')); }")
    after = page.evaluate(where)
    assert abs(after[0] - before[0] - 0.5) < 1e-6 and abs(after[1] - before[1]) < 1e-9, (before, after)
    warning = page.inner_text("#free-warning")
    assert "right_arm_shoulder_pan_joint_of_the_second_robot" in warning and "task's values" in warning
    page.click("#free-reset")
    assert page.evaluate(where) == before
    assert page.locator("#free-warning").is_hidden()
    assert problems == []
    page.context.close()


def test_a_phone_viewport_shows_both_panels(server, browser):
    """At 390 x 844 the section and the 3-D view stack, each the width of the screen, and
    nothing scrolls sideways; a tap on the section still picks its cell."""
    context = browser.new_context(viewport={"width": 390, "height": 844}, device_scale_factor=3, is_mobile=True, has_touch=True)
    page = context.new_page()
    page.goto(server)
    page.wait_for_selector("body[data-ready='1']", timeout=60000)
    for selector, height in [("#section", 300), ("#scene canvas", 250), ("#clearance", 40)]:
        box = page.locator(selector).bounding_box()
        assert box["width"] >= 330 and box["x"] >= 0 and box["x"] + box["width"] <= 390 + 0.5, (selector, box)
        assert box["height"] >= height, (selector, box)
    assert page.evaluate("document.documentElement.scrollWidth") <= 390
    ratio = page.evaluate("(() => { const c = document.querySelector('#scene canvas'); return c.width / c.clientWidth; })()")
    assert abs(ratio - 3) < 0.01, ratio
    page.locator("#section").tap(position={"x": 100, "y": 100})
    page.wait_for_function("document.getElementById('cell-info').innerText.startsWith('clicked')")
    context.close()


def test_the_clearance_plot_seeks_the_path_and_marks_its_minimum(server, browser):
    page, problems = open_page(browser, server)
    minimum = page.evaluate("window.cspaceViewer.state.clearanceMinimum")
    distances = page.evaluate("window.cspaceViewer.state.path.min_distance")
    assert distances[minimum["sample"]] == min(distances)
    page.locator("#clearance").scroll_into_view_if_needed()
    box = page.locator("#clearance").bounding_box()
    # The marker is red where the plot says the minimum is (the screenshot in CSS pixels).
    rgb = pixels(page, "#clearance")
    y, x = round(minimum["y"]), round(minimum["x"])
    r, g, b = rgb[y, x]
    assert r > 150 and g < 90 and b < 90, (r, g, b)
    # Hovering seeks: over the marker the path's minimum sample is shown, at the left its start.
    page.mouse.move(box["x"] + minimum["x"], box["y"] + minimum["y"])
    # A pixel of the plot spans several samples: the one shown is within a pixel's time.
    page.wait_for_function("window.cspaceViewer.state.sample > 0")
    times = page.evaluate("window.cspaceViewer.state.path.times")
    layout = page.evaluate("window.cspaceViewer.state.clearanceLayout")
    pixel = layout["end"] / (layout["right"] - layout["left"])
    shown = page.evaluate("window.cspaceViewer.state.sample")
    assert abs(times[shown] - times[minimum["sample"]]) <= 1.5 * pixel, (shown, minimum, pixel)
    assert f"sample {shown + 1}/" in page.inner_text("#time")
    page.mouse.move(box["x"] + 2, box["y"] + box["height"] / 2)
    page.wait_for_function("window.cspaceViewer.state.sample === 0")
    assert problems == []
    page.context.close()


def test_a_running_plan_is_cancelled_from_the_page(example, server, browser):
    """A plan that would run for hours (steps of a millionth of a degree, 10^8 samples: the
    request is rewritten on its way) is busy until cancel stops it on the server; the page
    says so and keeps its path. Cancel names its request: a token that is not one is
    refused, one that is not running says so."""
    page, problems = open_page(browser, server)
    samples = page.evaluate("window.cspaceViewer.state.path.samples.length")
    page.evaluate("window.cspaceViewer.setCell([20, 5, 80, 8], 'start')")
    page.click("#set-start")
    page.evaluate("window.cspaceViewer.setCell([132, 5, 5, 0], 'goal')")
    page.click("#set-goal")
    page.select_option("#planner", "rrt-connect")
    page.route("**/api/plan?*", lambda route: route.continue_(
        url=route.request.url + "&extend=0.000001&max_iterations=100000000"))
    page.click("#plan")
    page.wait_for_selector("#cancel-plan:not([hidden])")
    assert page.evaluate("document.body.dataset.busy") == "1"
    page.wait_for_timeout(500)
    started = time.time()
    page.click("#cancel-plan")
    page.wait_for_function("document.getElementById('plan-info').innerText === 'rrt-connect: cancelled'", timeout=30000)
    assert time.time() - started < 10
    assert page.evaluate("document.body.dataset.busy") is None
    assert page.locator("#cancel-plan").is_hidden()
    assert page.evaluate("window.cspaceViewer.state.path.samples.length") == samples
    import urllib.request
    with urllib.request.urlopen(server + "api/cancel?request=nothing-running") as reply:
        assert json.loads(reply.read()) == {"cancelled": False}
    try:
        urllib.request.urlopen(server + "api/cancel?request=" + "x" * 65)
        raise AssertionError("a token of 65 characters was taken")
    except urllib.error.HTTPError as e:
        assert e.code == 400 and "not a token" in json.loads(e.read())["error"]
    page.fill("#shortcut", "-3")
    page.click("#plan")
    assert "not a whole number" in page.inner_text("#error")
    assert problems == []
    page.context.close()


def test_the_camera_goes_into_the_url_and_a_screenshot_downloads(server, browser, tmp_path):
    page, problems = open_page(browser, server)
    box = page.locator("#scene canvas").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] / 2 + 120, box["y"] + box["height"] / 2 + 40, steps=8)
    page.mouse.up()
    page.wait_for_function("location.hash.includes('camera=')")
    camera = page.evaluate("window.cspaceViewer.view.camera.position.toArray()")
    url = page.url
    with page.expect_download() as download:
        page.click("#screenshot")
    png = tmp_path / "view.png"
    download.value.save_as(png)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == tuple(page.evaluate("(() => { const c = document.querySelector('#scene canvas'); return [c.width, c.height]; })()"))
    page.context.close()
    page, problems = open_page(browser, url)
    restored = page.evaluate("window.cspaceViewer.view.camera.position.toArray()")
    assert all(abs(a - b) < 1e-3 for a, b in zip(camera, restored)), (camera, restored)
    page.click("#reset-view")
    assert "camera=" not in page.evaluate("location.hash")
    assert problems == []
    page.context.close()


SHARED_ROBOTS = os.path.join(ROOT, "..", "shared", "robots")


def body_share(page):
    """The share of the 3-D view's pixels that are not its background."""
    rgb = pixels(page, "#scene canvas")
    background = np.array([0xee, 0xf1, 0xf4])
    return float(np.mean(np.abs(rgb - background).sum(axis=2) > 60))


def screenshot(page, name, tmp_path):
    """The page's screenshot: into CSPACE_SCREENSHOTS when it is set (the README's pictures
    are made so: `CSPACE_SCREENSHOTS=docs pytest tests/browser -k readme`), else a temporary
    directory."""
    where = os.environ.get("CSPACE_SCREENSHOTS") or str(tmp_path)
    os.makedirs(where, exist_ok=True)
    page.screenshot(path=os.path.join(where, name))


def test_the_readme_screenshots_of_the_example(server, browser, tmp_path):
    """The README's pictures of the example: a cell blocked by a gun barrel and an obstacle,
    clicked (the pair red in the 3-D view); the paper's path on the circular section."""
    page, problems = open_page(browser, server)
    page.select_option("#axis-y", "2")
    page.wait_for_function("window.cspaceViewer.state.section.axes.join() === '0,2'")
    page.evaluate(
        "(() => { const v = window.cspaceViewer, s = v.state.section, ny = s.shape[1];"
        " const cells = s.labels.map((l, k) => [l, k]).filter(([l]) => l > 0 && s.names[l - 1].startsWith('g1--o'));"
        " const k = cells[Math.floor(cells.length / 2)][1]; const c = v.state.cell.slice();"
        " c[s.axes[0]] = Math.floor(k / ny); c[s.axes[1]] = k % ny; return v.setCell(c, 'clicked'); })()")
    page.wait_for_function("document.getElementById('cell-info').innerText.includes('nearest pairs')")
    assert "blocked by g1" in page.inner_text("#cell-info")
    assert red_pixels(page) > 200
    screenshot(page, "view-section.png", tmp_path)
    page.check("#circular")
    page.evaluate("window.cspaceViewer.showSample(Math.floor(window.cspaceViewer.state.path.samples.length * 0.45))")
    assert body_share(page) > 0.05
    screenshot(page, "view-path.png", tmp_path)
    assert problems == []
    page.context.close()


def test_the_readme_screenshot_of_the_ur5(browser, tmp_path):
    """The README's picture of a real arm: the UR5 from its xacro and MoveIt SRDF (from
    ../shared/robots, skipped when this clone has none), sections on demand, framed whole."""
    if not os.path.isdir(SHARED_ROBOTS):
        pytest.skip("../shared/robots is not here (a user's clone does not have it)")
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is missing: install Debian's chromium package")
    robots = os.path.realpath(SHARED_ROBOTS)
    task = tmp_path / "task.toml"
    task.write_text(
        f'robot = "{robots}/ur_description/urdf/ur5.xacro"\nsafe_distance = 0.01\npoint_spacing = 0.01\n'
        '[[axis]]\njoint = "shoulder_pan_joint"\nstart = -180\nend = 180\nstep = 10\n'
        '[[axis]]\njoint = "shoulder_lift_joint"\nstart = -180\nend = 0\nstep = 10\n'
        '[[axis]]\njoint = "elbow_joint"\nstart = -180\nend = 180\nstep = 10\n'
        f'[collision]\nsrdf = "{robots}/ur5_moveit_config/config/ur5.srdf"\n')
    process, url = start_server(task, "--package-path", robots, "--method", "surface")
    try:
        page, problems = open_page(browser, url)
        page.select_option("#axis-y", "2")
        page.select_option("#axis-x", "1")
        page.wait_for_function("window.cspaceViewer.state.section.axes.join() === '1,2'")
        # An arm reaching up with its forearm folded back onto the base: the middle cell of
        # that pair's region.
        page.evaluate("(() => { const v = window.cspaceViewer, s = v.state.section, ny = s.shape[1];"
                      " const cells = s.labels.map((l, k) => [l, k]).filter(([l]) => l > 0 && s.names[l - 1] === 'forearm_link--base_link_inertia');"
                      " const k = cells[Math.floor(cells.length * 0.75)][1];"
                      " const c = v.state.cell.slice(); c[1] = Math.floor(k / ny); c[2] = k % ny;"
                      " return v.setCell(c, 'clicked'); })()")
        page.wait_for_function("document.getElementById('cell-info').innerText.includes('nearest pairs')")
        assert "blocked by" in page.inner_text("#cell-info")
        screenshot(page, "view-ur5.png", tmp_path)
        # Framed for wherever the arm goes: it is small when folded, but in view and red.
        assert body_share(page) > 0.015
        assert red_pixels(page) > 100
        assert problems == []
        page.context.close()
    finally:
        process.kill()
        process.wait()


@pytest.fixture(scope="module")
def coordination(tmp_path_factory):
    """The coordination example (three arms), coordinated into a plan, and its page."""
    d = workspace(tmp_path_factory, "coordination")
    run("example", "coordination", "--out", str(d / "cell"))
    run("coordinate", str(d / "cell" / "task.toml"), "--out", str(d / "plan"))
    process, url = start_server(d / "cell" / "task.toml", "--plan", d / "plan")
    yield d, url
    process.terminate()
    process.wait(10)


def test_a_coordination_s_page_shows_its_diagrams_and_schedule_for_the_readme(coordination, browser, tmp_path):
    """The schedule plays as the path (on the schedule's own time), each pair's diagram is
    the plan's factor cell by cell, and a click on a blocked cell poses the two robots there
    with the pair the library names drawn red."""
    d, url = coordination
    plan = np.load(d / "plan" / "coordination.npz")
    page, problems = open_page(browser, url)
    assert page.locator("#coordination-panel").is_visible()
    data = page.evaluate("window.cspaceViewer.state.data.coordination")
    assert [r["name"] for r in data["robots"]] == ["a", "b", "c"]
    assert np.array_equal(np.array(data["schedule"]), plan["schedule"])
    for pair in data["pairs"]:
        name = f"{data['robots'][pair['a']]['name']}--{data['robots'][pair['b']]['name']}"
        assert np.array_equal(np.array(pair["labels"]).reshape(plan[f"labels/{name}"].shape), plan[f"labels/{name}"]), name
    # The path is the schedule, on its own time: it ends at the makespan's slot count.
    times = page.evaluate("window.cspaceViewer.state.path.times")
    assert abs(times[-1] - (len(plan["schedule"]) - 1) * plan["dt"][0]) < 1e-9
    assert "makespan 7.95 s" in page.inner_text("#coordination-info")
    assert "a waits" in page.inner_text("#interlocks") and "until" in page.inner_text("#interlocks")
    # The diagram's pixels: a blocked cell drawn coloured, a free one white.
    labels = plan["labels/a--b"]
    blocked = np.argwhere(labels > 0)
    free = np.argwhere(labels == 0)
    page.locator("#coordination-diagram").scroll_into_view_if_needed()
    box = page.locator("#coordination-diagram").bounding_box()
    nx, ny = labels.shape
    at = lambda i, j: (box["x"] + (i + 0.5) / nx * box["width"], box["y"] + box["height"] - (j + 0.5) / ny * box["height"])
    i, j = blocked[len(blocked) // 2]
    page.mouse.click(*at(i, j))
    hover = page.inner_text("#coordination-hover")
    pair_name = page.evaluate(f"window.cspaceViewer.state.data.pairs[{int(labels[i, j]) - 1}]")
    assert f"a in slot {i + 1}/{nx}, b in slot {j + 1}/{ny}: blocked by {pair_name}" in hover, hover
    assert red_pixels(page) > 50
    rgb = pixels(page, "#coordination-diagram")
    h, w, _ = rgb.shape
    # A free cell away from the schedule drawn through the diagram and its marker.
    route = plan["schedule"][:, :2].astype(float)
    fi, fj = max(free, key=lambda c: np.min(np.abs(route - c).max(axis=1)))
    px = lambda i, j: rgb[min(h - 1, int(h - (j + 0.5) / ny * h)), min(w - 1, int((i + 0.5) / nx * w))]
    assert (px(fi, fj) > 240).all() and not (px(i, j) > 240).all()
    page.mouse.click(*at(fi, fj))
    assert page.inner_text("#coordination-hover").endswith(": free")
    # Playing the schedule moves the marker along the diagram and the timeline's cursor.
    page.evaluate("window.cspaceViewer.showSample(0)")
    first = page.evaluate("window.cspaceViewer.co.marker")
    page.evaluate("window.cspaceViewer.showSample(window.cspaceViewer.state.path.samples.length - 1)")
    last = page.evaluate("window.cspaceViewer.co.marker")
    assert last["x"] > first["x"] and last["y"] < first["y"]
    page.select_option("#coordination-pair", "2")
    assert page.locator("#coordination-legend span").count() > 0
    assert page.inner_text("#coordination-hover").startswith("hover the diagram")
    screenshot(page, "view-coordination.png", tmp_path)
    assert problems == []
    page.context.close()
    # The exported page shows the same, from a file with the network off.
    run("view", str(d / "cell" / "task.toml"), "--plan", str(d / "plan"), "--export", str(tmp_path / "co.html"))
    page, problems = open_page(browser, (tmp_path / "co.html").as_uri(), offline=True)
    assert page.locator("#coordination-panel").is_visible()
    assert "makespan 7.95 s" in page.inner_text("#coordination-info")
    assert page.evaluate("window.cspaceViewer.state.data.coordination.schedule.length") == len(plan["schedule"])
    assert problems == []
    page.context.close()

