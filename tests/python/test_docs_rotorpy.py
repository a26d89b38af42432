"""docs/python.md's RotorPy section: its snippet is complete (every name it uses is imported or
assigned in it: no `scenario` from nowhere) and, where RotorPy can be imported
(FORMATION_ROTORPY=<checkout> or PYTHONPATH), runs from the checkout's root as printed, flying
the whole scenario. And examples/python/rotorpy_compare.py names RotorPy's exit status as it
is (TIMEOUT is its "Simulation end time reached": the whole duration flown), from the status."""
import ast
import builtins
import contextlib
import enum
import importlib.util
import io
import re
import warnings

import pytest

import formation
import formation.rotorpy as frp
from conftest import SOURCE_DIR


def snippet():
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    section = text[text.index("\n## RotorPy\n"):]
    m = re.search(r"```python\n(.*?)```", section, re.S)
    assert m, "docs/python.md: no python block in the RotorPy section"
    return m.group(1)


def undefined_names(code):
    """Names the code reads that it neither imports nor assigns (nor are builtins)."""
    tree = ast.parse(code)
    bound = set(dir(builtins))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for a in node.names:
                bound.add((a.asname or a.name).split(".")[0])
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            bound.add(node.id)
    return sorted({n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)
                   and n.id not in bound})


def test_the_rotorpy_snippet_defines_every_name_it_uses():
    assert undefined_names(snippet()) == []


def test_undefined_names_finds_a_name_from_nowhere():
    assert undefined_names("import formation\ntraces = formation.fly(scenario, theirs, uav=1)\n") == \
        ["scenario", "theirs"]


def test_the_rotorpy_snippet_runs_with_rotorpy(monkeypatch):
    try:
        frp.import_rotorpy()
    except ImportError as e:
        pytest.skip("RotorPy is not importable (%s); FORMATION_ROTORPY=<checkout> runs this test" % e)
    monkeypatch.chdir(SOURCE_DIR)
    names = {}
    out = io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(out):
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        exec(compile(snippet(), "docs/python.md (RotorPy)", "exec"), names)
    traces, scenario = names["traces"], names["scenario"]
    dt = scenario["dt"]
    assert traces["t"][-1] >= scenario["duration"] - 1.5 * dt  # flew the whole scenario
    assert traces["norm"][traces["t"] >= 2.0].mean() < 1.0
    t_end, mean = (float(x) for x in out.getvalue().split())
    assert t_end == pytest.approx(traces["t"][-1])
    assert isinstance(names["ours"], frp.Controller) and isinstance(names["theirs"], frp.FromRotorPy)
    assert type(names["vehicle"]).__name__ == "Multirotor"


# ---- examples/python/rotorpy_compare.py: the exit status in RotorPy's own words ------------------

class ExitStatus(enum.Enum):
    """RotorPy's rotorpy.simulate.ExitStatus (the members the example can meet), as it defines them."""
    COMPLETE = "Success: End reached."
    TIMEOUT = "Timeout: Simulation end time reached."
    OVER_SPEED = "Failure: Your quadrotor is out of control; it is going faster than 100 m/s."


def example():
    spec = importlib.util.spec_from_file_location("rotorpy_compare",
                                                  SOURCE_DIR / "examples" / "python" / "rotorpy_compare.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_example_says_timeout_is_the_whole_duration_flown():
    text = example().exit_meaning(ExitStatus.TIMEOUT, 20.0, 20.0)
    assert "Timeout: Simulation end time reached." in text and "the whole 20 s flown" in text
    assert "end reached" not in text.replace("end time reached", "")


def test_the_example_says_a_failure_and_where_it_stopped():
    text = example().exit_meaning(ExitStatus.OVER_SPEED, 4.37, 20.0)
    assert "a failure" in text and "t = 4.37 s" in text and "faster than 100 m/s" in text
    assert "whole" not in text


def test_the_example_says_complete_is_the_trajectory_end():
    text = example().exit_meaning(ExitStatus.COMPLETE, 12.0, 20.0)
    assert "Success: End reached." in text and "trajectory's end" in text


def test_the_docs_table_gives_the_status_the_example_prints():
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    table = text[text.index("| start | controller | mean error |"):]
    table = table[:table.index("\n\n")]
    rows = [r for r in table.splitlines()[2:] if r.startswith("|")]
    assert rows and all(r.rstrip(" |").split("|")[-1].strip().startswith("TIMEOUT") for r in rows), rows
