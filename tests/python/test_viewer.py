"""The flight viewer from Python: formation.view(result) is the page formation_sim --view writes
for the same scenario (the same data, the same template and three.js), formation.view(folder)
too; bad arguments; Result.show() in a notebook executed by nbconvert (skipped without it)."""
import html
import json
import os

import pytest

import formation
from conftest import SOURCE_DIR, run_sim

FIVE = SOURCE_DIR / "tests" / "scripts" / "five_uavs.yaml"
OPEN = '<script type="application/json" id="formation-data">'


def split(page):
    a = page.index(OPEN) + len(OPEN)
    b = page.index("</script>", a)
    return page[:a], json.loads(page[a:b]), page[b:]


def three_available():
    return os.path.isfile(os.path.join(os.path.dirname(formation.__file__), "viewer_files", "three.min.js")) or \
        os.path.isfile("/usr/share/javascript/three/three.min.js")


needs_three = pytest.mark.skipif(not three_available(), reason="no three.js (Debian: libjs-three)")


@needs_three
def test_view_of_a_result_is_the_program_page(sim, work):
    run_sim(sim, FIVE, "--out", work / "cli", "--quiet", "--view")
    with open(work / "cli" / "flight.html", encoding="utf-8") as f:
        cli = split(f.read())
    r = formation.run(formation.load_scenario(FIVE))
    v = formation.view(r)
    assert isinstance(v, formation.FlightView)
    mine = split(v.html)
    assert mine[0] == cli[0] and mine[2] == cli[2]  # the same template and three.js, byte for byte
    assert mine[1] == cli[1]  # the same data: every position, angle, slot and error sample
    assert mine[1]["controllers"] == ["rbf_bsmc", "smc"] and mine[1]["uavs"] == 5
    # of the folder: the same page again
    assert split(formation.view(work / "cli").html)[1] == cli[1]
    assert split(formation.view(str(work / "cli")).html)[1] == cli[1]
    # shown inline as an iframe holding the whole page
    frame = v._repr_html_()
    assert frame.startswith("<iframe srcdoc=\"") and html.unescape(frame.split('"')[1]) == v.html
    v.save(work / "saved.html")
    assert (work / "saved.html").read_text(encoding="utf-8") == v.html


def test_view_bad_arguments(work):
    with pytest.raises(FileNotFoundError, match="no such folder"):
        formation.view(work / "nothing")
    (work / "empty").mkdir()
    with pytest.raises(ValueError, match="no scenario.yaml"):
        formation.view(work / "empty")
    with pytest.raises(TypeError, match="expected a formation.Result or an output folder"):
        formation.view(42)


NOTEBOOK_CELLS = [
    "import formation\n"
    "sc = formation.load_scenario(%r)\n"
    "result = formation.run(sc)",
    "result.show()",
    "formation.view(%r)",
]


@needs_three
def test_result_show_in_a_notebook(sim, work):
    nbformat = pytest.importorskip("nbformat", reason="Jupyter's nbformat is not installed (Debian: python3-nbformat)")
    nbconvert = pytest.importorskip("nbconvert", reason="Jupyter's nbconvert is not installed (Debian: python3-nbconvert)")
    pytest.importorskip("ipykernel", reason="no IPython kernel (Debian: python3-ipykernel)")
    run_sim(sim, FIVE, "--out", work / "cli", "--quiet", "--view")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(NOTEBOOK_CELLS[0] % str(FIVE)),
                nbformat.v4.new_code_cell(NOTEBOOK_CELLS[1]),
                nbformat.v4.new_code_cell(NOTEBOOK_CELLS[2] % str(work / "cli"))]
    from nbconvert.preprocessors import ExecutePreprocessor
    ep = ExecutePreprocessor(timeout=300, kernel_name="python3")
    ep.preprocess(nb, {"metadata": {"path": str(work)}})
    with open(work / "cli" / "flight.html", encoding="utf-8") as f:
        want = split(f.read())[1]
    for cell in nb.cells[1:]:
        shown = [o for o in cell.outputs if o.get("output_type") in ("display_data", "execute_result")]
        assert len(shown) == 1, cell.outputs
        frame = shown[0]["data"]["text/html"]
        assert frame.startswith("<iframe srcdoc=")
        page = html.unescape(frame.split('"')[1])
        assert split(page)[1] == want  # the notebook shows the run's own data
    assert not [o for c in nb.cells for o in c.outputs if o.get("output_type") == "error"]
    nbformat.write(nb, str(work / "executed.ipynb"))
    assert os.path.getsize(work / "executed.ipynb") > 1e5


@needs_three
def test_view_without_pyyaml(sim, work, monkeypatch):
    # without PyYAML the generator reads scenario.yaml through formation.load_scenario: the same page
    run_sim(sim, SOURCE_DIR / "config" / "missions" / "bridge_inspection.yaml", "--out", work / "cli", "--quiet",
            "--view", "--controllers", "bsmc")
    with open(work / "cli" / "flight.html", encoding="utf-8") as f:
        want = split(f.read())[1]
    monkeypatch.setitem(__import__("sys").modules, "yaml", None)  # import yaml raises ImportError
    got = split(formation.view(work / "cli").html)[1]
    assert got == want and len(got["boxes"]) == 6 and got["wind"] == [0.5, 0.3, 0.0]
