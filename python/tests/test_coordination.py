"""`cspace.coordinate`: robots on their own paths, from Python, paths from files or arrays."""
import os
import shutil
import subprocess

import numpy as np
import pytest

import cspace

A_PATH = np.array([[-60, 110], [-15, 20], [15, -20], [60, -110]], float)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    return cspace.write_coordination_example(tmp_path_factory.mktemp("cell") / "cell")


def test_the_example_is_scheduled_safe_and_faster_than_one_after_another(example):
    r = cspace.coordinate(example)
    assert r["status"] == "found"
    assert r["together_collides"] and r["makespan"] < r["sequential"]
    assert set(r["factors"]) == {"a--b", "a--c", "b--c"}
    slots = [robot["slots"] for robot in r["robots"]]
    assert r["factors"]["a--b"].shape == (slots[0], slots[1]) and r["factors"]["a--b"].dtype == np.uint8
    schedule = r["schedule"]
    assert (schedule[0] == 0).all() and list(schedule[-1]) == slots
    steps = np.diff(schedule, axis=0)
    assert ((steps == 0) | (steps == 1)).all() and (steps.sum(axis=1) > 0).all()
    # Every slot's boxes free in every pair's factor: a moving robot's slot ahead, a waiting
    # one's box ahead of it too (its last at its end).
    for before, after in zip(schedule[:-1], schedule[1:]):
        boxes = [p if q > p else min(p, s - 1) for p, q, s in zip(before, after, slots)]
        for name, factor in r["factors"].items():
            a, b = ("abc".index(name[0]), "abc".index(name[-1]))
            assert factor[boxes[a], boxes[b]] == 0, (name, before, after)
    assert r["clearance"]["safe"] and r["clearance"]["distance"] > 0.01
    assert r["configs"].shape == (len(r["times"]), len(r["axes"]))
    assert any(lock["for_robot"] for lock in r["interlocks"])


def test_a_path_given_as_an_array_is_the_path_of_the_file(example):
    by_file = cspace.coordinate(example)
    by_array = cspace.coordinate(example, paths={"a.csv": (["a_shoulder", "a_elbow"], A_PATH)})
    assert by_array["makespan"] == by_file["makespan"]
    assert np.array_equal(by_array["schedule"], by_file["schedule"])
    for name, factor in by_file["factors"].items():
        assert np.array_equal(by_array["factors"][name], factor), name


@pytest.mark.parametrize("paths, error, says", [
    ({"z.csv": (["a_shoulder", "a_elbow"], A_PATH)}, cspace.TaskError, "no axis names it"),
    ({"a.csv": (["a_shoulder", "a_elbow"], A_PATH[:1])}, cspace.ConfigError, "a path needs two or more"),
    ({"a.csv": (["a_shoulder", "a_elbow"], A_PATH[:, :1])}, cspace.ConfigError, "a column a joint"),
    ({"a.csv": (["a_shoulder", "a_elbow"], A_PATH * 3)}, cspace.ConfigError, "outside the joint's limits"),
    ({"a.csv": (["a_shoulder", "a_elbow"], np.full((2, 2), np.nan))}, cspace.ConfigError, "not a finite number"),
])
def test_bad_paths_are_refused_with_the_path_named(example, paths, error, says):
    with pytest.raises(error, match=says):
        cspace.coordinate(example, paths=paths)


def test_the_console_script_exits_as_the_binary_does(tmp_path):
    """An infeasible coordination exits 2 from the package's `cspace` command, as from the
    binary, and a bad task 1."""
    import os
    import subprocess
    import sys

    script = os.path.join(os.path.dirname(sys.executable), "cspace")
    if not os.path.exists(script):
        pytest.skip("the package's console script is not installed beside this Python")
    task = cspace.write_coordination_example(tmp_path / "cell", arms=2)
    for name in ["a", "b"]:
        (tmp_path / "cell" / f"{name}.csv").write_text(f"{name}_shoulder,{name}_elbow\n-60,110\n0,0\n")
    done = subprocess.run([script, "coordinate", str(task)], capture_output=True, text=True)
    assert done.returncode == 2 and "infeasible" in done.stderr, done.stderr
    done = subprocess.run([script, "coordinate", str(tmp_path / "nothing.toml")], capture_output=True, text=True)
    assert done.returncode == 1 and done.stderr.startswith("error:"), done.stderr


def test_out_writes_the_plan_the_cli_writes(example, tmp_path):
    r = cspace.coordinate(example, out=tmp_path / "plan")
    assert r["status"] == "found"
    written = sorted(p.name for p in (tmp_path / "plan").iterdir())
    assert "coordination.npz" in written and "timeline.png" in written and "diagram-a--c.png" in written
    plan = np.load(tmp_path / "plan" / "coordination.npz")
    assert np.array_equal(plan["schedule"], r["schedule"])
    assert np.array_equal(plan["pair/a--b"], r["factors"]["a--b"])
    cli = os.environ.get("CSPACE_CLI") or shutil.which("cspace")
    if cli:
        subprocess.run([cli, "coordinate", str(example), "--out", str(tmp_path / "by-cli")],
                       check=True, capture_output=True)
        for name in written:
            assert (tmp_path / "plan" / name).read_bytes() == (tmp_path / "by-cli" / name).read_bytes(), name


def test_an_out_that_cannot_be_a_plan_is_refused_before_any_work(example, tmp_path):
    (tmp_path / "a-file").write_text("x")
    with pytest.raises(cspace.OutputError, match="is a file: give a directory"):
        cspace.coordinate(example, out=tmp_path / "a-file")
    with pytest.raises(cspace.OutputError, match="does not exist"):
        cspace.coordinate(example, out=tmp_path / "nowhere" / "plan")
