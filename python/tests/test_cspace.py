"""The Python package as a user drives it: the paper's example at a coarse grid, computed,
saved, loaded and queried, and the errors a user meets. Run with pytest after
`pip install ./python`."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import tomllib

import numpy as np
import pytest

import cspace
from conftest import coarse_example

COARSE = {"step = 2": "step = 10", "end = 358": "end = 350"}


@pytest.fixture(scope="module")
def task(tmp_path_factory):
    """The double-turret example, its axes at 10 degrees (36 x 8 x 36 x 8 cells)."""
    return coarse_example(tmp_path_factory.mktemp("example"), COARSE)


@pytest.fixture(scope="module")
def scene(task):
    return cspace.Scene.load(task)


@pytest.fixture(scope="module")
def computed(scene):
    return scene.compute()


def test_the_scene_describes_axes_bodies_and_pairs(scene):
    assert [a["joint"] for a in scene.axes] == ["traverse1", "elevation1", "traverse2", "elevation2"]
    assert [a["count"] for a in scene.axes] == [36, 8, 36, 8]
    names = {b["name"] for b in scene.bodies}
    assert {"h1", "g1", "h2", "g2", "o1"} <= names
    assert all(a in names and b in names for a, b in scene.pairs)
    assert f"{len(scene.pairs)} pairs" in repr(scene) and "traverse1" in repr(scene)


def test_occupancy_is_a_read_only_view_equal_to_the_reference(scene, computed):
    occupancy = computed.occupancy
    assert occupancy.shape == (36, 8, 36, 8) and occupancy.dtype == np.uint8
    assert not occupancy.flags.writeable
    with pytest.raises(ValueError):
        occupancy[0, 0, 0, 0] = 1
    # Each access is a view of the same memory: no copy.
    assert np.shares_memory(occupancy, computed.occupancy)
    assert 0 < occupancy.mean() < 1
    reference = scene.compute(engine="reference")
    assert np.array_equal(reference.occupancy, occupancy)
    assert computed.meta["engine"] == "fast" and reference.meta["engine"] != "fast"


def test_factors_combine_into_the_occupancy(scene, computed):
    factors = computed.factors
    assert len(factors) == len(scene.pairs)
    combined = np.zeros(computed.shape, dtype=bool)
    for meta in computed.meta["factors"]:
        cells = factors[f"{meta['a']}--{meta['b']}"].astype(bool)
        # Broadcast each factor over the axes it does not depend on.
        shape = [computed.shape[k] if k in meta["axes"] else 1 for k in range(4)]
        combined |= cells.reshape(shape)
    assert np.array_equal(combined, computed.occupancy.astype(bool))


def test_blocking_names_the_pairs_of_an_occupied_cell(scene, computed):
    occupied = np.argwhere(computed.occupancy == 1)[0]
    free = np.argwhere(computed.occupancy == 0)[0]
    value = lambda index: [a["start"] + i * a["step"] for a, i in zip(scene.axes, index)]
    assert computed.blocking(value(occupied))
    assert computed.blocking(value(free)) == []
    with pytest.raises(cspace.ConfigError, match="config"):
        computed.blocking([1.5, 0, 0, 0])


def test_query_agrees_with_the_grid(scene, computed):
    rng = np.random.default_rng(3)
    index = np.stack([rng.integers(0, n, 40) for n in computed.shape], axis=1)
    configs = np.array([[a["start"] + i * a["step"] for a, i in zip(scene.axes, row)] for row in index])
    # The C-space was computed by point clouds: its cells are what that method says.
    distances, collides = scene.query(configs, method="point-cloud")
    assert distances.shape == collides.shape == (40, len(scene.pairs))
    assert collides.dtype == bool and np.all(distances >= 0)
    expected = computed.occupancy[tuple(index.T)].astype(bool)
    assert np.array_equal(collides.any(axis=1), expected)
    # By default the exact surfaces, as verify and plan check.
    one_distances, one_collides = scene.query(configs[0])
    assert one_distances.shape == (len(scene.pairs),)
    assert np.array_equal(one_distances, scene.query(configs[0], method="surface")[0])


def test_any_array_layout_reads_as_the_configurations_it_holds(scene, computed):
    """A Fortran-ordered array (Q.T of a (4, n) array), a sliced view, a read-only or
    integer array: each is read as the configurations it shows, the same answers as a C
    array; what no array of numbers can be is refused with the argument named."""
    rng = np.random.default_rng(5)
    index = np.stack([rng.integers(0, n, 12) for n in computed.shape], axis=1)
    configs = np.array([[a["start"] + i * a["step"] for a, i in zip(scene.axes, row)] for row in index])
    expected_d, expected_c = scene.query(configs)
    wide = np.zeros((12, 9))
    wide[:, ::2][:, :4] = configs
    readonly = configs.copy()
    readonly.flags.writeable = False
    layouts = {
        "fortran": np.asfortranarray(configs),
        "transposed": np.ascontiguousarray(configs.T).T,
        "sliced": wide[:, ::2][:, :4],
        "reversed rows": configs[::-1][::-1],
        "read-only": readonly,
        "list": configs.tolist(),
    }
    for name, array in layouts.items():
        distances, collides = scene.query(array)
        assert np.array_equal(distances, expected_d), name
        assert np.array_equal(collides, expected_c), name
    path = configs[:3]
    assert scene.verify(np.asfortranarray(path)) == scene.verify(path)
    times, positions = scene.profile(np.asfortranarray(path), dt=0.05)
    assert np.array_equal(positions, scene.profile(path, dt=0.05)[1])
    for bad in [[["a", 0, 0, 0]], np.zeros((2, 3)), np.zeros((2, 4, 1)), {"x": 1}]:
        with pytest.raises(cspace.ConfigError, match="configs"):
            scene.query(bad)


def test_save_and_load_give_the_same_c_space(computed, tmp_path):
    path = tmp_path / "dt.npz"
    computed.save(path)
    loaded = cspace.load(path)
    assert np.array_equal(loaded.occupancy, computed.occupancy)
    assert loaded.meta["input_hash"] == computed.meta["input_hash"]
    # numpy reads the same file.
    with np.load(path) as z:
        assert np.array_equal(z["occupancy"], computed.occupancy)


def test_a_scene_from_a_dict_equals_the_file(task, computed):
    with open(task, "rb") as f:
        data = tomllib.load(f)
    scene = cspace.Scene.from_dict(data, base_dir=os.path.dirname(task))
    assert np.array_equal(scene.compute().occupancy, computed.occupancy)


def test_progress_is_reported_and_its_exceptions_stop_the_work(scene):
    calls = []
    scene.compute(method="surface", progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1][0] == calls[-1][1] > 0
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))

    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop()

    with pytest.raises(Stop):
        scene.compute(engine="reference", progress=stop)


def test_long_work_releases_the_gil(scene):
    ticks = []
    worker = threading.Thread(target=lambda: scene.compute(engine="reference"))
    worker.start()
    while worker.is_alive():
        ticks.append(1)
        time.sleep(0.005)
    worker.join()
    assert len(ticks) > 10


def test_ctrl_c_interrupts_a_compute_within_a_second(task, tmp_path):
    script = tmp_path / "long.py"
    script.write_text(textwrap.dedent(f"""
        import cspace, time
        scene = cspace.Scene.load({task!r})
        print("ready", flush=True)
        try:
            scene.compute(engine="reference", threads=1)
            scene.compute(engine="reference", threads=1)
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    """))
    child = subprocess.Popen(
        [sys.executable, str(script)],
        stdout=subprocess.PIPE,
        text=True,
        # As a terminal leaves it: a child of a non-interactive shell may ignore SIGINT.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert child.stdout.readline().strip() == "ready"
    time.sleep(0.3)
    child.send_signal(signal.SIGINT)
    sent = time.monotonic()
    out = child.stdout.read().strip()
    child.wait(timeout=30)
    assert out == "interrupted"
    assert time.monotonic() - sent < 1.0


# Bad input: each kind of error, with what is at fault in its message.
def test_a_missing_task_is_a_file_error(tmp_path):
    with pytest.raises(cspace.FileError, match="nothing.toml"):
        cspace.Scene.load(tmp_path / "nothing.toml")


def test_a_bad_field_names_the_field(task, tmp_path):
    with open(task, "rb") as f:
        data = tomllib.load(f)
    data["safe_distance"] = -1
    with pytest.raises(cspace.TaskError, match="safe_distance"):
        cspace.Scene.from_dict(data, base_dir=os.path.dirname(task))
    data = {"not a task": True}
    with pytest.raises(cspace.TaskError):
        cspace.Scene.from_dict(data)
    with pytest.raises(cspace.CspaceError):
        cspace.Scene.from_dict({"robot": None})


def test_bad_options_are_refused(scene):
    with pytest.raises(ValueError, match="method"):
        scene.compute(method="lidar")
    with pytest.raises(ValueError, match="engine"):
        scene.compute(engine="gpu")
    with pytest.raises(ValueError, match="paper_literal"):
        scene.compute(paper_literal=True)
    with pytest.raises(ValueError, match="solid"):
        scene.compute(solid=True)
    with pytest.raises(cspace.SettingError, match="threads"):
        scene.compute(threads=0)


def test_bad_configurations_are_refused(scene):
    with pytest.raises(cspace.ConfigError, match="shape"):
        scene.query(np.zeros((3, 2)))
    with pytest.raises(cspace.ConfigError, match="configuration 1"):
        scene.query([[np.nan, 0, 0, 0]])
    with pytest.raises(cspace.ConfigError, match="configuration 2"):
        scene.query([[0, 0, 0, 0], [0, 500, 0, 0]])
    with pytest.raises((ValueError, TypeError)):
        scene.query([["a", 0, 0, 0]])


def test_bad_c_space_files_and_outputs_are_refused(task, computed, tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(cspace.CspaceError, match="junk.npz"):
        cspace.load(junk)
    with pytest.raises(cspace.OutputError):
        computed.save(task)
    with pytest.raises(cspace.OutputError):
        computed.save(tmp_path / "no such directory" / "dt.npz")


START, GOAL = [40, -10, 160, 10], [260, 0, 10, -10]


def test_grid_planners_find_a_path_that_verifies(scene, computed):
    status, path = scene.plan(START, GOAL, cspace=computed)
    assert status["status"] == "found" and status["expanded"] > 0
    # The path starts at the start as given and ends at the goal, a whole turn away on a
    # circular axis where it crosses the seam: positions are unwrapped, as in the CLI's CSV.
    assert path.shape[1] == 4 and list(path[0]) == START
    periods = [a["count"] * a["step"] if a["wraps"] else None for a in scene.axes]
    for end, goal, period in zip(path[-1], GOAL, periods):
        turns = round((end - goal) / period) if period else 0
        assert end == goal + turns * (period or 0)
    assert np.all(np.abs(np.diff(path[:, 0])) <= scene.axes[0]["step"]), "no move jumps a period"
    # Every cell of the path is free in the C-space it was planned on.
    index = [[round((v - a["start"]) / a["step"]) % a["count"] if a["wraps"]
              else round((v - a["start"]) / a["step"]) for v, a in zip(row, scene.axes)] for row in path]
    assert not computed.occupancy[tuple(np.array(index).T)].any()
    status, decomposed = scene.plan(START, GOAL, cspace=computed, planner="astar-2d2d", order=[[0, 1], [2, 3]])
    assert status["status"] in ("found", "infeasible")
    clearance = scene.verify(path)
    assert set(clearance) >= {"safe", "distance", "a", "b", "config", "samples"}
    assert clearance["samples"] >= len(path)


def test_a_continuous_planner_certifies_its_path(scene):
    status, path = scene.plan(START, GOAL, planner="rrt-connect", method="surface", seed=3, time_limit=60)
    assert status["status"] == "found"
    assert 0 < status["shortcut_rounds"] <= 200 and status["shortcut_checks"] <= status["shortcut_rounds"]
    # Three seeds at once from seed 3: seed 3 finds this path alone, so it wins with it.
    raced, same = scene.plan(START, GOAL, planner="rrt-connect", method="surface", seed=3, seeds=3)
    assert raced["seed"] == 3 and np.array_equal(same, path)
    with pytest.raises(cspace.SettingError, match="seeds"):
        scene.plan(START, GOAL, planner="rrt-connect", seeds=0)
    assert scene.verify(path, method="surface")["safe"]
    # A goal set, one configuration per row: the path ends at one of them.
    other = [240, 0, 30, 0]
    status, to_set = scene.plan(START, np.array([GOAL, other]), planner="rrt-connect", seed=3)
    assert status["status"] == "found"
    # (A whole turn away on the traverses, which wrap: the path is unwrapped.)
    turns = (to_set[-1] - np.array([GOAL, other])) / [360, 1, 360, 1]
    assert any(np.allclose(t, np.round(t)) and np.allclose(t[[1, 3]], 0) for t in turns)
    assert scene.verify(to_set)["safe"]
    with pytest.raises(ValueError, match="goal: 0 values given"):
        scene.plan(START, np.zeros((0, 4)), planner="rrt-connect")
    with pytest.raises(cspace.SettingError, match="goal set"):
        scene.plan(START, [GOAL, other], planner="astar")
    # Corners passed where their blends are certified free: sooner, and still safe.
    blended_times, blended = scene.profile(path, max_speed=[30.0], max_accel=[600.0], dt=0.002, blend=True)
    stopping_times, _ = scene.profile(path, max_speed=[30.0], max_accel=[600.0], dt=0.002)
    assert blended_times[-1] < stopping_times[-1]
    assert np.allclose(blended[0], path[0]) and np.allclose(blended[-1], path[-1])
    assert scene.verify(blended)["safe"]
    times, positions = scene.profile(path, max_speed=[30.0], max_accel=[60.0])
    assert times.shape == (len(positions),) and positions.shape[1] == 4
    assert np.all(np.diff(times) > 0) and np.allclose(positions[0], START)


def test_a_start_may_be_a_named_state_of_the_srdf(tmp_path):
    task = cspace.write_example(tmp_path / "dt")
    (tmp_path / "dt" / "states.srdf").write_text(
        '<robot name="double_turret"><group_state name="rest" group="turrets">'
        '<joint name="traverse1" value="0.6981317"/><joint name="elevation1" value="-0.1745329"/>'
        '<joint name="traverse2" value="2.7925268"/><joint name="elevation2" value="0.1745329"/>'
        "</group_state></robot>"
    )
    with open(task, "a") as f:
        f.write('\n[collision]\nsrdf = "states.srdf"\n')
    scene = cspace.Scene.load(task)
    status, path = scene.plan("rest", GOAL, planner="rrt-connect", seed=3)
    assert status["status"] == "found"
    assert np.allclose(path[0], [40, -10, 160, 10], atol=1e-5)
    with pytest.raises(cspace.ConfigError, match="named state of the SRDF \\(rest\\)"):
        scene.plan("nowhere", GOAL, planner="rrt-connect")


def test_free_and_motion_free_answer_as_the_planners_decide(scene, computed):
    """A validity checker and a certified motion validator for a planner of one's own: a
    configuration is free when no pair is within delta, the grid's free cells among them,
    and a motion the planner's path makes is certified free."""
    rng = np.random.default_rng(5)
    value = lambda cell: [a["start"] + i * a["step"] for a, i in zip(scene.axes, cell)]
    cells = np.concatenate([np.argwhere(computed.occupancy == k) for k in (0, 1)])
    configs = [value(c) for c in cells[rng.choice(len(cells), 60, replace=False)]]
    _, collides = scene.query(configs, method="surface")
    answers = scene.free(configs)
    assert answers.dtype == np.bool_ and answers.shape == (60,)
    assert list(answers) == list(~collides.any(axis=1))
    assert 0 < answers.sum() < 60
    assert scene.free(START) is True and scene.free(GOAL) is True
    status, path = scene.plan(START, GOAL, planner="rrt-connect", method="surface", seed=3)
    assert all(scene.motion_free(list(a), list(b)) for a, b in zip(path[:-1], path[1:]))
    assert scene.motion_free(START, START)
    # Into a configuration that is not free: blocked.
    blocked = configs[int(np.argmin(answers))]
    assert not scene.motion_free(START, blocked)
    with pytest.raises(cspace.ConfigError, match="configuration 2"):
        scene.free([[0, 0, 0, 0], [0, 500, 0, 0]])
    with pytest.raises(cspace.ConfigError, match="shape"):
        scene.free(np.zeros((3, 2)))
    with pytest.raises(cspace.ConfigError, match="^b"):
        scene.motion_free(START, [np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="method"):
        scene.free(START, method="lidar")


def test_a_blocked_start_names_its_pairs(scene, computed):
    occupied = np.argwhere(computed.occupancy == 1)[0]
    config = [a["start"] + i * a["step"] for a, i in zip(scene.axes, occupied)]
    with pytest.raises(cspace.BlockedError, match="in collision") as error:
        scene.plan(config, GOAL, cspace=computed)
    a, b = computed.blocking(config)[0]
    assert f"{a}--{b}" in str(error.value)
    assert (a, b) in error.value.pairs
    with pytest.raises(cspace.BlockedError, match="start") as error:
        scene.plan(config, GOAL, planner="rrt-connect")
    assert error.value.pairs, "a continuous planner's blocked start names its pairs too"
    # A C-space without factors: the pairs are found at the cell from the scene.
    alone = scene.compute(occupancy_only=True)
    with pytest.raises(cspace.BlockedError, match="in collision") as error:
        scene.plan(config, GOAL, cspace=alone)
    assert error.value.pairs == computed.blocking(config)


def test_bad_planning_input_is_refused(task, scene, computed):
    with pytest.raises(ValueError, match="cspace"):
        scene.plan(START, GOAL)
    with pytest.raises(ValueError, match="planner"):
        scene.plan(START, GOAL, planner="dijkstra", cspace=computed)
    with pytest.raises(ValueError, match="order"):
        scene.plan(START, GOAL, cspace=computed, planner="astar-2d2d", order=[[0, 1], [1, 3]])
    with pytest.raises(ValueError, match="speeds"):
        scene.plan(START, GOAL, cspace=computed, speeds=[1.0, -2.0, 1.0, 1.0])
    with pytest.raises(cspace.ConfigError, match="start"):
        scene.plan([1.5, -10, 160, 10], GOAL, cspace=computed)
    with pytest.raises(cspace.ConfigError, match="goal"):
        scene.plan(START, [0, 0, 0, 900], cspace=computed)
    with pytest.raises(ValueError, match="dt"):
        scene.profile([START, GOAL], dt=0)
    with pytest.raises(cspace.ConfigError, match="path"):
        scene.verify(np.zeros((3, 5)))
    with pytest.raises(cspace.ConfigError, match="path row 2"):
        scene.verify([START, [0, 0, 0, np.inf]])
    # A C-space of another task is refused.
    with open(task, "rb") as f:
        data = tomllib.load(f)
    other = cspace.Scene.from_dict({**data, "safe_distance": 0.02}, base_dir=os.path.dirname(task))
    with pytest.raises(cspace.CSpaceFileError, match="another task"):
        other.plan(START, GOAL, cspace=computed)



def test_a_section_labels_each_cell_with_its_first_blocking_pair(scene, computed):
    at = [a["start"] for a in scene.axes]
    labels, names = computed.section([0, 2], at)
    assert labels.shape == (36, 36) and labels.dtype == np.uint16
    assert names == [f"{a}--{b}" for a, b in scene.pairs]
    held = computed.occupancy[:, 0, :, 0]
    assert np.array_equal(labels != 0, held == 1)
    for i, j in np.argwhere(labels != 0)[:20]:
        config = [scene.axes[0]["start"] + i * scene.axes[0]["step"], at[1],
                  scene.axes[2]["start"] + j * scene.axes[2]["step"], at[3]]
        a, b = computed.blocking(config)[0]
        assert names[labels[i, j] - 1] == f"{a}--{b}"
    # Axes in the order asked: the transpose.
    swapped, _ = computed.section([2, 0], at)
    assert np.array_equal(swapped, labels.T)
    with pytest.raises(cspace.SettingError, match="axes"):
        computed.section([0, 0], at)
    with pytest.raises(cspace.SettingError, match="axes"):
        computed.section([0, 7], at)
    with pytest.raises(cspace.ConfigError, match="at"):
        computed.section([0, 2], at[:3])
    with pytest.raises(cspace.ConfigError, match="at"):
        computed.section([0, 2], [at[0], 1.5, at[2], at[3]])


def test_reuse_and_checkpoints_give_the_same_bytes(scene, computed, tmp_path):
    reused = scene.compute(reuse=computed)
    assert reused.meta["stats"]["reused_factors"], "every factor is unchanged"
    assert np.array_equal(reused.occupancy, computed.occupancy)
    checkpoint = tmp_path / "checkpoint"
    first = scene.compute(checkpoint=checkpoint)
    saved = [p for p in checkpoint.rglob("*") if p.is_file()]
    assert len(saved) >= len(scene.pairs), "every finished factor is saved"
    resumed = scene.compute(checkpoint=checkpoint)
    assert np.array_equal(first.occupancy, computed.occupancy)
    assert np.array_equal(resumed.occupancy, computed.occupancy)
    first.save(tmp_path / "first.npz")
    resumed.save(tmp_path / "resumed.npz")
    assert (tmp_path / "first.npz").read_bytes() == (tmp_path / "resumed.npz").read_bytes()
    with pytest.raises(cspace.SettingError, match="reuse"):
        scene.compute(engine="reference", reuse=computed)


def test_occupancy_only_gives_the_same_occupancy_without_factors(task, scene, computed):
    alone = scene.compute(occupancy_only=True)
    assert np.array_equal(alone.occupancy, computed.occupancy)
    assert alone.meta["factors"] == [] and computed.meta["factors"]
    assert alone.meta["stats"]["exact_checks"] < computed.meta["stats"]["exact_checks"]
    with pytest.raises(cspace.SettingError, match="occupancy_only"):
        scene.compute(engine="reference", occupancy_only=True)
    # Its blocking pairs come from the scene, cell for cell those of the factors.
    value = lambda index: [a["start"] + i * a["step"] for a, i in zip(scene.axes, index)]
    cells = [np.argwhere(computed.occupancy == v)[0] for v in (1, 0)]
    for config in map(value, cells):
        assert alone.blocking(config, scene=scene) == computed.blocking(config)
    assert computed.blocking(value(cells[0]))
    with pytest.raises(cspace.SettingError, match="scene="):
        alone.blocking(value(cells[0]))
    # Its sections too, given the scene; without it the pairs are unknown.
    for axes in ([0, 2], [1, 3]):
        labels, names = alone.section(axes, value(cells[0]), scene=scene)
        want_labels, want_names = computed.section(axes, value(cells[0]))
        assert np.array_equal(labels, want_labels) and names == want_names
    labels, _ = alone.section([0, 2], value(cells[0]))
    assert (labels == 65535).any()
    # The scene must be the one it was computed for: another grid is refused.
    other = cspace.Scene.load(task, steps=[20, 10, 20, 10])
    with pytest.raises(cspace.CSpaceFileError, match="another task"):
        alone.blocking(value(cells[0]), scene=other)
    with pytest.raises(cspace.CSpaceFileError, match="another task"):
        alone.section([0, 2], value(cells[0]), scene=other)


def test_compare_counts_the_differing_cells(task, scene, computed):
    surface = scene.compute(method="surface")
    comparison = cspace.compare(computed, surface)
    assert comparison["cells"] == computed.occupancy.size
    assert comparison["only_first"] == int(np.sum((computed.occupancy == 1) & (surface.occupancy == 0)))
    assert comparison["only_second"] == int(np.sum((computed.occupancy == 0) & (surface.occupancy == 1)))
    assert cspace.compare(computed, computed)["only_first"] == 0
    with open(task, "rb") as f:
        data = tomllib.load(f)
    data["axis"][0]["step"] = 20.0
    coarse = cspace.Scene.from_dict(data, base_dir=os.path.dirname(task))
    with pytest.raises(cspace.MismatchError, match="compare"):
        cspace.compare(computed, coarse.compute())


def test_steps_load_the_task_at_the_grid_of_compute_step(tmp_path):
    full = cspace.write_example(tmp_path / "full")
    steps = [20, 10, 20, 10]
    coarse = cspace.Scene.load(full, steps=steps)
    assert [a["step"] for a in coarse.axes] == steps
    assert [a["count"] for a in coarse.axes] == [18, 8, 18, 8]
    assert [a["count"] for a in cspace.Scene.load(full, steps=10).axes] == [36, 8, 36, 8]
    c = coarse.compute()
    ends = [40, -10, 160, 10], [260, 0, 0, -10]
    status, path = coarse.plan(*ends, cspace=c)
    assert status["status"] == "found" and len(path) > 1
    # The C-space is refused by the task at its own steps: another grid.
    with pytest.raises(cspace.CSpaceFileError, match="another task"):
        cspace.Scene.load(full).plan(*ends, cspace=c)
    # One computed by the command line with --step is this scene's, byte for byte.
    cli = os.environ.get("CSPACE_CLI")
    if cli:
        out = tmp_path / "cli.npz"
        subprocess.run([cli, "compute", str(full), "--step", "20,10,20,10", "--out", str(out), "--quiet"], check=True)
        assert np.array_equal(cspace.load(out).occupancy, c.occupancy)
        assert coarse.plan(*ends, cspace=cspace.load(out))[0]["status"] == "found"
    for bad, says in ((0, "positive"), ([20, 10], "steps"), (float("nan"), "step"), (7, "steps")):
        with pytest.raises(cspace.CspaceError, match=says):
            cspace.Scene.load(full, steps=bad)


def public_docs():
    """Every public name of the package, and every public member of Scene and CSpace, with
    its docstring."""
    docs = {}
    for name in cspace.__all__:
        if name == "__version__":
            continue
        obj = getattr(cspace, name)
        docs[name] = (obj.__doc__ or "").strip()
        if name in ("Scene", "CSpace"):
            for attr in dir(obj):
                if not attr.startswith("_"):
                    docs[f"{name}.{attr}"] = (getattr(obj, attr).__doc__ or "").strip()
    return docs


def test_each_public_name_has_a_docstring_of_its_own():
    """No public function, class, method or property goes without a docstring, and no two
    share one (help(cspace.compare) once showed write_example's)."""
    docs = public_docs()
    assert len(docs) >= 40, sorted(docs)
    assert [name for name, doc in docs.items() if not doc] == []
    owners = {}
    for name, doc in docs.items():
        owners.setdefault(doc, []).append(name)
    assert [names for names in owners.values() if len(names) > 1] == []
    assert "differ" in cspace.compare.__doc__ and "example" not in cspace.compare.__doc__
    assert "example" in cspace.write_example.__doc__
    assert issubclass(cspace.SettingError, ValueError) and issubclass(cspace.SettingError, cspace.CspaceError)
    assert issubclass(cspace.BlockedError, cspace.ConfigError) and issubclass(cspace.ConfigError, ValueError)


def test_every_error_class_survives_pickling():
    """Dask and multiprocessing carry a worker's exception back pickled: each class must be
    found again by its module and name (it was `_cspace.X`, which no import finds)."""
    import pickle

    classes = [v for v in vars(cspace).values()
               if isinstance(v, type) and issubclass(v, Exception) and v.__module__ == "cspace"]
    assert len(classes) >= 14, classes
    for cls in classes:
        again = pickle.loads(pickle.dumps(cls("a message")))
        assert type(again) is cls and str(again) == "a message", cls


def _query_in_a_worker(args):
    task, config = args
    scene = cspace.Scene.load(task)
    return scene.query(config)[1].tolist()


def _query_a_pickled_scene(args):
    scene, config = args
    return scene.query(config)[1].tolist()


@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_a_pool_of_four_workers_gives_the_answers_of_one_process(task, scene, computed, start):
    """A multiprocessing Pool, forked after the parent ran parallel work (which hung a forked
    child: rayon's threads are not in it) or spawned, maps queries over 4 workers; the
    scene itself travels pickled, and so do C-spaces and every error."""
    import multiprocessing
    import pickle

    rng = np.random.default_rng(9)
    configs = [[a["start"] + rng.integers(0, a["count"]) * a["step"] for a in scene.axes] for _ in range(8)]
    expected = [scene.query(c)[1].tolist() for c in configs]
    context = multiprocessing.get_context(start)
    with context.Pool(4) as pool:
        assert pool.map(_query_in_a_worker, [(task, c) for c in configs], chunksize=1) == expected
        assert pool.map(_query_a_pickled_scene, [(scene, c) for c in configs], chunksize=1) == expected
    again = pickle.loads(pickle.dumps(computed))
    assert np.array_equal(again.occupancy, computed.occupancy) and again.meta == computed.meta
    assert isinstance(computed.shape, tuple)


def test_errors_are_python_s_own_where_python_code_catches_them(computed, tmp_path):
    assert issubclass(cspace.FileError, OSError) and issubclass(cspace.OutputError, OSError)
    assert issubclass(cspace.ConfigError, ValueError) and issubclass(cspace.SettingError, ValueError)
    with pytest.raises(OSError):
        cspace.load(tmp_path / "missing.npz")
    for name in ["x.zarr", "x.npy", "x"]:
        with pytest.raises(cspace.OutputError, match="ending in .npz"):
            computed.save(tmp_path / name)
        assert not (tmp_path / name).exists()


def test_the_package_installs_the_cspace_command(task, tmp_path):
    """One install gives the module and the `cspace` command, served by the same extension:
    its output is the binary's, byte for byte."""
    script = os.path.join(os.path.dirname(sys.executable), "cspace")
    assert os.path.exists(script), "pip install ./python installs the cspace command"
    version = subprocess.run([script, "--version"], capture_output=True, text=True, check=True)
    assert version.stdout.strip() == f"cspace {cspace.__version__}"
    ours, theirs = tmp_path / "script.npz", tmp_path / "binary.npz"
    subprocess.run([script, "compute", task, "--out", str(ours), "--quiet"], check=True)
    binary = os.environ.get("CSPACE_CLI")
    if binary:
        subprocess.run([binary, "compute", task, "--out", str(theirs), "--quiet"], check=True)
        assert ours.read_bytes() == theirs.read_bytes()
    failed = subprocess.run([script, "info", str(tmp_path / "missing.toml")], capture_output=True, text=True)
    assert failed.returncode == 1 and failed.stderr.startswith("error:"), failed.stderr
