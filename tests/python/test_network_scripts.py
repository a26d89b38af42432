"""scripts/shape_table.py and scripts/plot_network.py on generated output folders: the shape error
from errors.csv against its value by hand (a lost UAV left out; the samples before the settle
time left out), the time to re-form, the heatmaps' cells (medians over the pairs that did not
diverge) and the one-line errors."""
import math
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

SHAPE_TABLE = SOURCE_DIR / "scripts" / "shape_table.py"
PLOT_NETWORK = SOURCE_DIR / "scripts" / "plot_network.py"


def run(script, *args):
    return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def write_run(folder, errors, lost=(), diverged=None):
    """errors: {(controller, uav): [(t, ex, ey, ez)]}."""
    folder.mkdir(parents=True, exist_ok=True)
    lines = ["controller,uav,t,ex,ey,ez,norm"]
    for (c, u), rows in errors.items():
        lines += [f"{c},{u},{t!r},{x!r},{y!r},{z!r},{math.sqrt(x * x + y * y + z * z)!r}" for t, x, y, z in rows]
    (folder / "errors.csv").write_text("\n".join(lines) + "\n")
    diverged = diverged or {}
    summary = ["controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_separation"]
    summary += [f"{c},{u},1,1,1,,{diverged.get((c, u), '')},1" for c, u in errors]
    (folder / "summary.csv").write_text("\n".join(summary) + "\n")
    formation = ["controller,uav,shape_rmse,shape_max,lost_at,reassigned_at"]
    formation += [f"{c},{u},0,0,{'41' if (c, u) in lost else ''}," for c, u in errors]
    (folder / "formation.csv").write_text("\n".join(formation) + "\n")


def test_shape_table_by_hand(tmp_path):
    # UAV 2 off its slot by 0.3 m along x until t = 45, then by 0.05 m; UAVs 1 and 3 on theirs;
    # UAV 4, lost, far off (left out). Pairs (1,2), (2,3): |e2 - e1| = a, (1,3): 0, so the shape
    # error is a sqrt(2/3) at each sample.
    times = [40 + 0.5 * k for k in range(21)]  # 40 .. 50 s
    a = {t: (0.3 if t < 45 else 0.05) for t in times}
    errors = {("bsmc", 1): [(t, 0.0, 0.0, 0.0) for t in times],
              ("bsmc", 2): [(t, a[t], 0.0, 0.0) for t in times],
              ("bsmc", 3): [(t, 0.0, 0.0, 0.0) for t in times],
              ("bsmc", 4): [(t, 0.0, 9.0, 0.0) for t in times if t <= 41]}
    write_run(tmp_path / "r", errors, lost={("bsmc", 4)})
    p = run(SHAPE_TABLE, tmp_path / "r", "--from", 41, "--threshold", 0.1)
    assert p.returncode == 0, p.stderr
    row = [line for line in p.stdout.splitlines() if line.startswith("| bsmc |")]
    assert len(row) == 1, p.stdout
    cells = [c.strip() for c in row[0].strip("|").split("|")]
    after = [t for t in times if t >= 41]
    shape = [a[t] * math.sqrt(2 / 3) for t in after]
    track = [a[t] for t in after] + [0.0] * (2 * len(after))
    rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))  # noqa: E731
    assert cells[1] == "3 of 4"
    assert cells[2] == f"{1000 * rms(track):.3g} / {1000 * max(track):.3g}"
    assert cells[3] == f"{1000 * rms(shape):.3g} / {1000 * max(shape):.3g}"
    assert cells[4] == "4.00 s"  # 0.3 sqrt(2/3) = 0.245 m above 0.1 m until 45 s
    assert cells[5] == "none"
    # held for 2 s only: the same here; above the threshold at the end: "no"
    assert "| 4.00 s |" in run(SHAPE_TABLE, tmp_path / "r", "--from", 41, "--hold", 2).stdout
    assert "| no |" in run(SHAPE_TABLE, tmp_path / "r", "--from", 41, "--threshold", 0.02).stdout
    assert "| 0.00 s |" in run(SHAPE_TABLE, tmp_path / "r", "--from", 46, "--threshold", 0.1).stdout


def test_shape_table_bad_input_is_one_line(tmp_path):
    p = run(SHAPE_TABLE, tmp_path / "none", "--from", 1)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert p.stderr.startswith("shape_table.py: error: ") and "errors.csv" in p.stderr


def write_campaign(folder):
    """runs.csv and each run's traces (errors.csv, scenario.yaml with settle_time 1): 2 latencies x
    2 losses x 2 runs, 2 controllers, 3 UAVs; the tracking error is 1 + 10 latency + loss +
    run / 100; UAV 2 is off its slot by s = 2 loss + run / 10 along x from t = 1 s on (and by 5 m
    before: the transient, left out), the others on theirs, so the settled shape error is s for
    UAV 2 (|e_2 - e_1| = |e_2 - e_3| = s) and s / sqrt(2) for UAVs 1 and 3 (partners s and 0);
    run 7's bsmc UAV 1 diverged."""
    header = ("run_id,network.leader.latency,network.leader.loss,controller,uav,rmse,rmse_settled,max_settled,"
              "dhat_rmse_settled,diverged_at,min_separation")
    rows, rid = [header], 0
    for lat in (0, 0.2):
        for loss in (0, 0.5):
            for r in range(2):
                run = folder / "runs" / str(rid)
                run.mkdir(parents=True)
                (run / "scenario.yaml").write_text("name: x\nsettle_time: 1\n")
                errors = ["controller,uav,t,ex,ey,ez,norm"]
                for c in ("bsmc", "bsmc_dob"):
                    for u in (1, 2, 3):
                        e = 1 + 10 * lat + loss + r / 100
                        div = "3.5" if (rid, c, u) == (7, "bsmc", 1) else ""
                        rows.append(f"{rid},{lat},{loss},{c},{u},{e!r},{e!r},{e!r},,{div},1")
                        for k in range(6):
                            t = 0.5 * k
                            x = 0.0 if u != 2 else (5.0 if t < 1 else 2 * loss + r / 10)
                            errors.append(f"{c},{u},{t!r},{x!r},0,0,{abs(x)!r}")
                (run / "errors.csv").write_text("\n".join(errors) + "\n")
                rid += 1
    (folder / "runs.csv").write_text("\n".join(rows) + "\n")


def test_plot_network_cells(tmp_path):
    pytest.importorskip("matplotlib")
    write_campaign(tmp_path / "camp")
    p = run(PLOT_NETWORK, tmp_path / "camp", "--out", tmp_path / "fig", "--name", "nl")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "fig" / "nl.png").stat().st_size > 10000
    lines = (tmp_path / "fig" / "nl.csv").read_text().splitlines()
    assert lines[0] == "latency_s,loss,controller,pairs,diverged,median_rmse_settled_m,median_shape_settled_m"
    cells = {(float(f[0]), float(f[1]), f[2]): f[3:] for f in (line.split(",") for line in lines[1:])}
    assert len(cells) == 8
    med = lambda v: v[len(v) // 2] if len(v) % 2 else (v[len(v) // 2 - 1] + v[len(v) // 2]) / 2  # noqa: E731
    for (lat, loss, c), (pairs, diverged, rmse, shape) in cells.items():
        div = int(lat == 0.2 and loss == 0.5 and c == "bsmc")
        assert (int(pairs), int(diverged)) == (6, div)
        # the medians over the pairs left: runs r = 0 and 1 of the cell, UAVs 1 to 3
        kept = {(r, u): 1 + 10 * lat + loss + r / 100 for r in (0, 1) for u in (1, 2, 3)}
        kept_shape = {(r, u): (2 * loss + r / 10) / (1 if u == 2 else math.sqrt(2)) for r in (0, 1) for u in (1, 2, 3)}
        if div:  # run 7 (r = 1) UAV 1 left out
            del kept[(1, 1)], kept_shape[(1, 1)]
        assert float(rmse) == pytest.approx(med(sorted(kept.values())), rel=1e-12)
        assert float(shape) == pytest.approx(med(sorted(kept_shape.values())), rel=1e-12)


def test_plot_network_needs_the_traces(tmp_path):
    write_campaign(tmp_path / "camp")
    (tmp_path / "camp" / "runs" / "3" / "errors.csv").unlink()
    p = run(PLOT_NETWORK, tmp_path / "camp", "--out", tmp_path / "fig")
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "runs/3/errors.npy: no such file, nor errors.csv" in p.stderr and "--traces" in p.stderr
    assert not (tmp_path / "fig").exists()
