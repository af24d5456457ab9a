"""The README's Python examples run as written, and Python writes the bytes the CLI writes."""
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import cspace

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def readme_blocks():
    text = open(os.path.join(ROOT, "README.md")).read()
    section = text[text.index("## From Python") :]
    section = section[: section.index("\n## ", 1)]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_the_readme_examples_run_as_written(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    blocks = readme_blocks()
    assert len(blocks) == 2
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    assert os.path.getsize("section.png") > 1000 and os.path.exists("dt.npz")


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
