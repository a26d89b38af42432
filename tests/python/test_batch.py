"""formation.run_batch against `formation_sim batch`."""
import re

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR, read_csv_columns, run_sim

BATCH = SOURCE_DIR / "tests" / "batch"
BAD = sorted((BATCH / "bad").glob("*.yaml"))


def test_run_batch_equals_the_command_line(sim, work):
    run_sim(sim, "batch", BATCH / "small.yaml", "--out", work / "cli", "--quiet", "--jobs", "2")
    b = formation.run_batch(str(BATCH / "small.yaml"), jobs=2)
    assert b["runs_csv"] == (work / "cli" / "runs.csv").read_text()
    assert b["aggregate_csv"] == (work / "cli" / "aggregate.csv").read_text()
    runs = read_csv_columns(work / "cli" / "runs.csv")
    assert list(b["runs"]) == list(runs)
    assert b["runs"]["run_id"].tolist() == [int(x) for x in runs["run_id"]]
    assert b["runs"]["plant.attitude_coupling"].tolist() == runs["plant.attitude_coupling"]
    assert b["runs"]["leader.center"].tolist() == runs["leader.center"]  # "[0, 0, 5]": a str column
    rmse = np.array([float(x) if x else np.nan for x in runs["rmse_settled"]])
    assert np.array_equal(b["runs"]["rmse_settled"], rmse, equal_nan=True)
    agg = read_csv_columns(work / "cli" / "aggregate.csv")
    assert list(b["aggregate"]) == list(agg)
    assert b["name"] == "small" and len(b["runs"]["run_id"]) == 24 * 2 * 2  # runs x controllers x UAVs


def test_shards_make_up_the_whole():
    whole = formation.run_batch(str(BATCH / "small.yaml"), jobs=1)
    parts = [formation.run_batch(str(BATCH / "small.yaml"), shard="%d/3" % i) for i in (1, 2, 3)]
    assert all(p["aggregate"] is None for p in parts)
    lines = sorted(l for p in parts for l in p["runs_csv"].splitlines()[1:])
    assert lines == sorted(whole["runs_csv"].splitlines()[1:])
    assert formation.run_batch(str(BATCH / "small.yaml"), shard=(2, 3))["runs_csv"] == parts[1]["runs_csv"]
    with pytest.raises(ValueError):
        formation.run_batch(str(BATCH / "small.yaml"), shard="4/3")


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_bad_batch_files_raise_the_cli_error(sim, work, path):
    p = run_sim(sim, "batch", path, "--out", work / "never", "--quiet", expect=(2,))
    with pytest.raises(formation.ScenarioError) as info:
        formation.run_batch(str(path))
    assert str(info.value) == p.stderr.strip().splitlines()[0]
    m = re.match(r"# expect: (\d+):(\d+)", path.read_text())
    if m:
        assert (info.value.line, info.value.column) == (int(m.group(1)), int(m.group(2)))


@pytest.mark.parametrize("name", ["wind_scale_draw_negative", "draw_out_of_range"])
def test_a_refused_draw_names_the_same_run_at_any_thread_count(sim, work, name):
    # Every run that draws is built and checked in run-id order before any runs, as the CLI does:
    # the run named is the first bad one, whatever the jobs and the threads' timing (several runs
    # of these files draw out of range).
    path = BATCH / "bad" / (name + ".yaml")
    expected = run_sim(sim, "batch", path, "--out", work / "never", "--quiet", expect=(2,)).stderr.strip().splitlines()[0]
    for jobs in (1, 2, 8, 16):
        for _ in range(5):
            with pytest.raises(formation.ScenarioError) as info:
                formation.run_batch(str(path), jobs=jobs)
            assert str(info.value) == expected, "jobs=%d" % jobs
