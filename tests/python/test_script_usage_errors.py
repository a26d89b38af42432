"""Every script of scripts/ that takes arguments (argparse) reports a usage error as its
docstring promises: one line on stderr, `PROG: error: MESSAGE (usage: ...)`, exit status 2
(argparse's own is two lines: the usage, then the error). One parser does it for all of them:
formation_py.ArgumentParser."""
import os
import re
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

SCRIPTS = sorted(p.name for p in (SOURCE_DIR / "scripts").glob("*.py")
                 if "ArgumentParser(" in p.read_text() and p.name != "formation_py.py")


def test_the_scripts_with_arguments_are_found():
    assert {"import_flight_log.py", "clearance_table.py", "plot_results.py", "metrics_table.py",
            "bench_python.py"} <= set(SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS)
def test_a_usage_error_is_one_line_exit_2(script):
    text = (SOURCE_DIR / "scripts" / script).read_text()
    assert "argparse.ArgumentParser(" not in text, script
    assert "formation_py.ArgumentParser(" in text or "from formation_py import ArgumentParser" in text, script
    env = dict(os.environ, FORMATION_PLOT_REEXEC="1", FORMATION_ANALYZE_REEXEC="1")
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / script), "--no-such-option"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 2, (script, p.returncode, p.stderr)
    assert p.stderr.count("\n") == 1, (script, p.stderr)
    assert re.fullmatch(re.escape(script) + r": error: .+ \(usage: " + re.escape(script) + r".*\)\n", p.stderr), p.stderr


def test_a_bad_value_is_one_line_too():
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / "import_flight_log.py"), "x.csv", "--out", "o",
                        "--settle-time", "x"], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert p.stderr.startswith("import_flight_log.py: error: argument --settle-time: invalid float value: 'x' (usage: ")
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / "clearance_table.py")], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "the following arguments are required: results_dir" in p.stderr
