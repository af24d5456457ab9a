"""Python writes the bytes the CLI writes, and python/README.md's examples run as written
(the guide's Python tutorial is run by test_guide.py)."""
import os
import re
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

import cspace

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_python_and_the_cli_write_the_same_bytes(tmp_path):
    cli = os.environ.get("CSPACE_CLI") or shutil.which("cspace")
    if not cli:
        pytest.skip("no cspace binary: set CSPACE_CLI (.ci/run sets it to cargo test's build)")
    task = cspace.write_example(tmp_path / "dt")
    text = open(task).read().replace("step = 2", "step = 10").replace("end = 358", "end = 350")
    open(task, "w").write(text)
    for method in ("point-cloud", "surface"):
        by_cli = tmp_path / f"cli-{method}.npz"
        subprocess.run([cli, "compute", str(task), "--out", str(by_cli), "--method", method, "--quiet"], check=True)
        by_python = tmp_path / f"python-{method}.npz"
        cspace.Scene.load(task).compute(method=method).save(by_python)
        assert by_cli.read_bytes() == by_python.read_bytes(), method
        assert np.array_equal(cspace.load(by_cli).occupancy, cspace.load(by_python).occupancy)


def run_with_tracebacks_on_hang(script, cwd, timeout=120):
    """Runs ``script``; one still running after ``timeout`` s is sent SIGABRT, on which the
    interpreter's fault handler prints every thread's stack, so that a hang fails with where it
    hung (the Dask example hung so twice in CI: a re-entrant wait in ``Oracles::get``, since
    fixed)."""
    env = dict(os.environ, PYTHONFAULTHANDLER="1")
    child = subprocess.Popen([sys.executable, str(script)], cwd=cwd, env=env, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        stdout, stderr = child.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        child.send_signal(signal.SIGABRT)
        stdout, stderr = child.communicate()
        stderr = f"{script.name} still running after {timeout} s; its threads:\n{stderr}"
    return stdout, stderr, child.returncode


def test_the_package_readme_examples_run_as_written(tmp_path):
    """python/README.md's examples, each saved as a script and run by a fresh interpreter as
    a user runs it (its multiprocessing example spawns workers that import the script)."""
    pytest.importorskip("dask.distributed")
    text = open(os.path.join(ROOT, "python", "README.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 4
    outputs = []
    for k, block in enumerate(blocks):
        script = tmp_path / f"example{k}.py"
        script.write_text(block)
        stdout, stderr, returncode = run_with_tracebacks_on_hang(script, tmp_path)
        assert returncode == 0, stderr[-6000:]
        outputs.append(stdout)
    assert "free; closest pair" in outputs[0]
    clearances = eval(outputs[1])
    assert len(clearances) == 4 and all(isinstance(c, float) for c in clearances)
    scene = cspace.Scene.load(cspace.write_example(tmp_path / "again"))
    distances, _ = scene.query([[40, -10, 160, 16], [264, 0, 10, -10], [100, 20, 200, 30], [0, 0, 180, 0]])
    assert clearances == [float(d) for d in distances.min(axis=1)]
    assert outputs[2].startswith("(180, 36, 180, 36)")
    assert outputs[3].startswith("found ") and "(74, 74)" in outputs[3]
