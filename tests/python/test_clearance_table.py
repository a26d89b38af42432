"""scripts/clearance_table.py: the table equals the one of the quadratic algorithm it replaced on
generated data (ties, missing cells, penetrations, empty rows), it reads clearance.csv in one pass
and keeps no row (it streams: the rows it was given are freed as it goes), a row with only one of
min_clearance and t_min is one line and exit 2."""
import importlib.util
import random
import subprocess
import sys
import weakref

import pytest

from conftest import SOURCE_DIR

SCRIPT = SOURCE_DIR / "scripts" / "clearance_table.py"


def load():
    sys.path.insert(0, str(SOURCE_DIR / "scripts"))
    spec = importlib.util.spec_from_file_location("clearance_table", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def quadratic_table(rows):
    """The algorithm clearance_table.py had: every row scanned per box and per UAV."""
    boxes, ctrls = [], []
    for r in rows:
        if r["box"] not in boxes:
            boxes.append(r["box"])
        if r["controller"] not in ctrls:
            ctrls.append(r["controller"])
    head = ["controller"] + boxes + ["clearance <= 0 (UAV: box t_min)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in ctrls:
        mine = [r for r in rows if r["controller"] == c and r["min_clearance"] is not None]
        cells = [c]
        for b in boxes:
            sel = [r for r in mine if r["box"] == b]
            if not sel:
                cells.append("-")
                continue
            m = min(sel, key=lambda r: (r["min_clearance"], r["t_min"]))
            cells.append(f"{m['min_clearance']:.3f} (UAV {m['uav']}, {m['t_min']:.1f} s)")
        touched = []
        for u in sorted({r["uav"] for r in mine}):
            hit = sorted((r for r in mine if r["uav"] == u and r["min_clearance"] <= 0), key=lambda r: r["t_min"])
            if hit:
                touched.append(f"{u}: " + ", ".join(f"{r['box']} {r['t_min']:.2f} s" for r in hit))
        cells.append("; ".join(touched) if touched else "none")
        lines.append("| " + " | ".join(cells) + " |")
    return ("smallest clearance to each box over the UAVs, m (the UAV, the time it was reached); "
            "negative = penetration\n\n" + "\n".join(lines) + "\n")


def generated(seed):
    rng = random.Random(seed)
    rows = []
    ctrls = ["c%d" % k for k in range(rng.randint(1, 4))]
    boxes = ["b%d" % k for k in range(rng.randint(1, 6))]
    for c in ctrls:
        for u in range(1, rng.randint(1, 5) + 1):
            for b in boxes:
                if rng.random() < 0.15:
                    continue  # a (controller, box) cell some UAVs lack
                if rng.random() < 0.1:
                    rows.append({"controller": c, "uav": u, "box": b, "min_clearance": None, "t_min": None})
                    continue
                m = rng.choice([-0.5, 0.0, 0.25, 0.25, 1.0, round(rng.uniform(-1, 3), 2)])  # ties on purpose
                t = rng.choice([1.0, 2.0, round(rng.uniform(0, 20), 1)])
                rows.append({"controller": c, "uav": u, "box": b, "min_clearance": m, "t_min": t})
    rng.shuffle(rows)
    return rows


@pytest.mark.parametrize("seed", range(60))
def test_the_table_equals_the_quadratic_algorithms(seed):
    ct = load()
    rows = generated(seed)
    text, n_ctrls, n_boxes = ct.table(iter([dict(r) for r in rows]))
    assert text == quadratic_table(rows)
    assert n_ctrls == len({r["controller"] for r in rows}) and n_boxes == len({r["box"] for r in rows})


class Row(dict):
    """A dict that can be watched (weakref) to see whether the table keeps it."""


def test_the_table_streams_its_rows():
    """Given a one-shot iterator, the table consumes it once, and no row it was given is alive
    while it reads the next one (a table that held every row would have 20,000 alive at the end)."""
    ct = load()
    rows = generated(7) * 400
    count = {"alive": 0, "most": 0}

    def freed():
        count["alive"] -= 1

    def rows_once():
        for r in rows:
            row = Row(r)
            count["alive"] += 1
            weakref.finalize(row, freed)
            yield row
            del row
            count["most"] = max(count["most"], count["alive"])

    it = rows_once()
    text, _, _ = ct.table(it)
    assert next(it, None) is None  # consumed
    assert count["most"] <= 2, count["most"]
    assert text == quadratic_table(rows)


def test_the_script_reads_the_file_once(work, monkeypatch):
    ct = load()
    (work / "clearance.csv").write_text("controller,uav,box,min_clearance,t_min\n"
                                        "bsmc,1,a,0.5,1.0\nbsmc,2,a,-0.1,2.0\nsmc,1,b,0.2,3.0\n")
    opened = []
    real = ct.formation_py.read_csv

    def counting(path, *a, **k):
        opened.append(path)
        return real(path, *a, **k)

    monkeypatch.setattr(ct.formation_py, "read_csv", counting)
    monkeypatch.setattr(sys, "argv", ["clearance_table.py", str(work), "--out", str(work / "table.out")])
    ct.main()
    assert opened == [str(work / "clearance.csv")]
    assert "| bsmc | -0.100 (UAV 2, 2.0 s) | - | 2: a 2.00 s |" in (work / "table.out").read_text()


@pytest.mark.parametrize("row", ["bsmc,1,b,0.5,", "bsmc,1,b,,1.0"])
def test_one_of_min_clearance_and_t_min_empty_is_one_line_exit_2(work, row):
    (work / "clearance.csv").write_text("controller,uav,box,min_clearance,t_min\n" + row + "\nbsmc,2,b,0.5,1.0\n")
    p = subprocess.run([sys.executable, str(SCRIPT), str(work)], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, (p.returncode, p.stderr)
    assert p.stderr.startswith("clearance_table.py: error: ") and "clearance.csv:2: min_clearance and t_min" in p.stderr
