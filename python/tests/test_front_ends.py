"""The same requests through the three front ends — the `cspace` command, this package and the
viewer's HTTP API — give the same paths, byte for byte, and the same clearance: each is a thin
layer over the library's one planning entry point and its one verifier."""
import json
import os
import re
import shutil
import subprocess
import urllib.request

import numpy as np
import pytest

import cspace
from conftest import coarse_example

CLI = os.environ.get("CSPACE_CLI") or shutil.which("cspace")
pytestmark = pytest.mark.skipif(CLI is None, reason="no cspace command (set CSPACE_CLI)")

PLANNERS = ["astar", "astar-2d2d", "rrt-connect", "rrt-star", "prm"]
SEED = 5

SIX_AXES = """
safe_distance = 0.005
point_spacing = 0.005
sampling = "surface"

[[robot]]
description = "double_turret.urdf"
prefix = "a_"

[[robot]]
description = "double_turret.urdf"
prefix = "b_"
base = { xyz = [0, 0, 1.2] }
""" + "".join(
    f'\n[[axis]]\njoint = "{joint}"\n' + (
        "start = 0\nend = 330\nstep = 30\n" if "traverse" in joint else "start = -10\nend = 60\nstep = 35\n")
    for joint in ["a_traverse1", "a_elevation1", "a_traverse2", "a_elevation2", "b_traverse1", "b_elevation1"])


def run(*args, ok=True):
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 or not ok, f"{args}: {done.stdout}{done.stderr}"
    return done


class Viewer:
    """`cspace view` serving on a free port of this machine, stopped on exit."""

    def __init__(self, *args):
        self.process = subprocess.Popen([CLI, "view", *map(str, args), "--port", "0"],
                                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.process.stdout.readline()
        found = re.search(r"http://[0-9.:]+/", line)
        if not found:
            self.process.kill()
            raise AssertionError(f"the viewer did not start: {line}{self.process.stderr.read()}")
        self.url = found.group(0)

    def get(self, route):
        try:
            with urllib.request.urlopen(self.url.rstrip("/") + route, timeout=600) as answer:
                return json.loads(answer.read())
        except urllib.error.HTTPError as e:
            return json.loads(e.read())

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.process.kill()
        self.process.wait()


def csv_rows(path):
    """A path CSV's configurations, as the floats its text spells."""
    lines = [l for l in open(path).read().splitlines() if l and not l.startswith("#")]
    return [[float(v) for v in l.split(",")[1:]] for l in lines[1:]]


def spelled(path):
    """A path as the text of its floats (Python's repr, the shortest that reads back the same
    float): equal spellings are equal bytes."""
    return [[repr(float(v)) for v in row] for row in path]


def free_ends(c):
    """A start and a goal on free cells far apart: the first and last free cells."""
    free = np.argwhere(np.asarray(c.occupancy) == 0)
    return free[0], free[-1]


@pytest.fixture(scope="module", params=["example", "six-axis"])
def case(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(request.param)
    if request.param == "example":
        task = coarse_example(directory, {"end = 358\nstep = 2": "end = 350\nstep = 10",
                                          "end = 60\nstep = 2": "end = 60\nstep = 10"})
    else:
        cspace.write_example(directory)
        task = str(directory / "six.toml")
        with open(task, "w") as f:
            f.write(SIX_AXES)
    stored = directory / "c.npz"
    run("compute", task, "--out", stored, "--quiet")
    c = cspace.load(str(stored))
    scene = cspace.Scene.load(task)
    start, goal = free_ends(c)
    if request.param == "example":
        # The paper's path, whose ends are free at these steps.
        values = [[40, -10, 160, 10], [260, 0, 10, -10]]
        start, goal = [[round((v - a["start"]) / a["step"]) for v, a in zip(vs, scene.axes)] for vs in values]
    value = lambda cell: [a["start"] + i * a["step"] for i, a in zip(cell, scene.axes)]
    return {"task": task, "stored": stored, "cspace": c, "scene": scene, "directory": directory,
            "cells": (list(map(int, start)), list(map(int, goal))), "values": (value(start), value(goal))}


def test_every_planner_gives_the_same_path_through_each_front_end(case):
    scene, c, directory = case["scene"], case["cspace"], case["directory"]
    (start, goal), (start_cell, goal_cell) = case["values"], case["cells"]
    shown = lambda v: ",".join(repr(float(x)) for x in v)
    found = 0
    with Viewer(case["task"], "--cspace", case["stored"]) as viewer:
        for planner in PLANNERS:
            out = directory / f"{planner}.csv"
            said = run("plan", case["task"], "--cspace", case["stored"], f"--start={shown(start)}",
                       f"--goal={shown(goal)}", "--planner", planner, "--seed", SEED, "--out", out, ok=False)
            status, path = scene.plan(start, goal, planner=planner, cspace=c, seed=SEED)
            answer = viewer.get(f"/api/plan?start={','.join(map(str, start_cell))}"
                                f"&goal={','.join(map(str, goal_cell))}&planner={planner}&seed={SEED}")
            if status["status"] != "found":
                assert said.returncode != 0 and "error" in answer, (planner, said.stdout, answer)
                continue
            found += 1
            assert said.returncode == 0, said.stderr
            cli_path = csv_rows(out)
            assert spelled(path) == spelled(cli_path), f"{planner}: Python and the CLI differ"
            assert "configs" in answer, f"{planner}: {answer}"
            assert spelled(answer["configs"]) == spelled(cli_path), f"{planner}: the viewer and the CLI differ"
            assert cli_path[0] == [float(v) for v in start], "the path starts at the start as given"
    assert found >= 4, "the grid A* and the three sampling planners find a path on both tasks"


def test_verify_gives_the_same_clearance_by_the_same_default_method(case):
    scene, directory = case["scene"], case["directory"]
    path = directory / "verified.csv"
    (start, goal) = case["values"]
    run("plan", case["task"], "--cspace", case["stored"], f"--start={','.join(map(str, start))}",
        f"--goal={','.join(map(str, goal))}", "--out", path)
    said = run("verify", case["task"], path, ok=False).stdout
    by_python = scene.verify(csv_rows(path))
    with Viewer(case["task"], "--cspace", case["stored"], "--path", path) as viewer:
        page = viewer.get("/api/scene")["path"]
    by_viewer = page["clearance"]
    assert page["clearance_method"] == "surface" and "(surface method" in said
    assert by_viewer == by_python, "the viewer and Python verify alike"
    assert f"minimum clearance {by_python['distance'] * 1e3:.4f} mm between {by_python['a']} and {by_python['b']}" in said


BAD_QUERIES = [
    ("/api/section?axes=0,0&at=0,0,0,0", "axes"),
    ("/api/section?axes=0,9&at=0,0,0,0", "axes"),
    ("/api/section?axes=0,1", "at"),
    ("/api/section?axes=0,1&at=0,0,0", "at"),
    ("/api/section?axes=0,1&at=0,0,0,999", "at"),
    ("/api/section?axes=0,1&at=0,0,-1,0", "at"),
    ("/api/section?axes=a,b&at=0,0,0,0", "axes"),
    ("/api/section?axes=0,1,2&at=0,0,0,0", "axes"),
    ("/api/cell?at=0,0,0", "at"),
    ("/api/cell?at=0,0,0,nan", "at"),
    ("/api/cell", "at"),
    ("/api/plan?start=0,0,0,0", "goal"),
    ("/api/plan?start=0,0,0,0&goal=0,0,0,999", "goal"),
    ("/api/plan?start=0,0,0,0&goal=1,1,1,1&planner=teleport", "planner"),
    ("/api/plan?start=0,0,0,0&goal=1,1,1,1&max_cells=-5", "max_cells"),
    ("/api/plan?start=0,0,0,0&goal=1,1,1,1&seed=x", "seed"),
]


def test_the_viewer_api_refuses_bad_queries_and_altered_stores(case, tmp_path):
    """Every malformed or off-grid query of the page's HTTP API is a 400 with the parameter
    named, never a section or a cell; a viewer over an altered store refuses the section
    that reads the altered chunk rather than drawing it free."""
    if case["directory"].name.startswith("six"):
        pytest.skip("one case is enough for the API's refusals")
    with Viewer(case["task"], "--cspace", case["stored"]) as viewer:
        for route, says in BAD_QUERIES:
            answer = viewer.get(route)
            assert set(answer) == {"error"}, (route, answer)
            assert says in answer["error"], (route, answer)
    store = tmp_path / "s.zarr"
    run("compute", case["task"], "--out", store, "--chunks", "1,7,36,7", "--quiet")
    zarr = pytest.importorskip("zarr")
    z = zarr.open(str(store), mode="r+")
    occupied = next(i for i in range(36) if np.asarray(case["cspace"].occupancy)[i].any())
    z["occupancy"][occupied] = np.roll(z["occupancy"][occupied], 1)
    with Viewer(case["task"], "--cspace", store) as viewer:
        answer = viewer.get(f"/api/section?axes=2,3&at={occupied},0,0,0")
        assert "the store was altered" in answer.get("error", ""), answer
        answer = viewer.get(f"/api/cell?at={occupied},0,0,0")
        assert "error" in answer or answer["occupied"] == bool(np.asarray(case["cspace"].occupancy)[occupied, 0, 0, 0]), answer
