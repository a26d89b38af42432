"""docs/start_python.md works as printed: each of its Python blocks runs, from the repository's
root, with the module under test, and a block followed by "It prints:" prints exactly the block
shown there (the PD law that holds a hover, and the robust controller on the same flight)."""
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def page_blocks():
    """(language, text, the printed block after it or None) for the page's fenced blocks."""
    text = (SOURCE_DIR / "docs" / "start_python.md").read_text(encoding="utf-8")
    found = [(m.group(1), m.group(2), text[:m.start()].rstrip().rsplit("\n", 1)[-1].strip())
             for m in re.finditer(r"^```(\w*)\n(.*?)^```\n", text, re.S | re.M)]
    out = []
    for i, (lang, body, _) in enumerate(found):
        printed = found[i + 1][1] if i + 1 < len(found) and found[i + 1][2] == "It prints:" else None
        if lang == "python":
            out.append((body, printed))
    return out


def test_every_python_block_runs_and_prints_what_the_page_shows():
    blocks = page_blocks()
    assert len(blocks) >= 2 and any(p is not None for _, p in blocks)
    for body, printed in blocks:
        r = subprocess.run([sys.executable, "-c", body], cwd=SOURCE_DIR, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        if printed is not None:
            assert r.stdout == printed, "printed:\n%s\nthe page shows:\n%s" % (r.stdout, printed)
