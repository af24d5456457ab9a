"""The guide's Python API reference is generated from the package's docstrings and
signatures, and the guide's Python tutorial runs as written. ``UPDATE_GUIDE=1 pytest
python/tests/test_guide.py`` rewrites the reference; the test fails when it is stale."""
import inspect
import os
import re

import pytest

import cspace
import cspace.distributed

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REFERENCE = os.path.join(ROOT, "docs", "src", "reference", "python-api.md")


def signature(name, obj):
    text = getattr(obj, "__text_signature__", None)
    if text:
        return name + text.replace("($self, ", "(").replace("($self)", "()").replace("($cls, ", "(")
    try:
        return name + str(inspect.signature(obj))
    except (TypeError, ValueError):
        return name


def doc(obj):
    return inspect.cleandoc(obj.__doc__ or "(undocumented)")


def entry(heading, name, obj):
    return f"{heading} `{signature(name, obj)}`\n\n{doc(obj)}\n"


def reference():
    parts = [
        "# The Python API\n",
        "Generated from the package's docstrings and signatures (`python/tests/test_guide.py`"
        " fails when this page is stale; `UPDATE_GUIDE=1` rewrites it). The tutorial is"
        " [Python and notebooks](../tutorials/python.md).\n",
        f"## Module `cspace`\n\n{doc(cspace)}\n",
    ]
    functions = [n for n in dir(cspace) if not n.startswith("_") and inspect.isbuiltin(getattr(cspace, n))]
    for name in sorted(functions):
        parts.append(entry("###", f"cspace.{name}", getattr(cspace, name)))
    for cls in (cspace.Scene, cspace.CSpace):
        parts.append(f"## Class `cspace.{cls.__name__}`\n\n{doc(cls)}\n")
        for name in sorted(n for n in vars(cls) if not n.startswith("_")):
            member = getattr(cls, name)
            if inspect.isdatadescriptor(member) or isinstance(member, property):
                parts.append(f"### `{cls.__name__}.{name}` (attribute)\n\n{doc(member)}\n")
            else:
                parts.append(entry("###", f"{cls.__name__}.{name}", member))
    errors = sorted(n for n in dir(cspace) if n.endswith("Error"))
    parts.append("## Errors\n\nEvery error is a subclass of `CspaceError`; each names the file, line or field at fault.\n")
    for name in errors:
        err = getattr(cspace, name)
        bases = ", ".join(b.__name__ for b in err.__bases__)
        parts.append(f"### `cspace.{name}({bases})`\n\n{doc(err)}\n")
    parts.append(f"## Module `cspace.distributed`\n\n{doc(cspace.distributed)}\n")
    for name in cspace.distributed.__all__:
        parts.append(entry("###", f"cspace.distributed.{name}", getattr(cspace.distributed, name)))
    return "\n".join(parts)


def test_the_python_reference_is_the_package_s_docstrings():
    page = reference()
    if os.environ.get("UPDATE_GUIDE"):
        with open(REFERENCE, "w") as f:
            f.write(page)
    with open(REFERENCE) as f:
        assert f.read() == page, "docs/src/reference/python-api.md is stale: UPDATE_GUIDE=1 rewrites it"


def test_the_guide_s_python_tutorial_runs_as_written(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    text = open(os.path.join(ROOT, "docs", "src", "tutorials", "python.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 2
    for block in blocks:
        exec(compile(block, "python.md", "exec"), {})
    assert os.path.getsize("section.png") > 1000 and os.path.exists("dt.npz")
