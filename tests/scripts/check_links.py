#!/usr/bin/python3
"""Checks that the documentation's links and references resolve, offline.

    check_links.py [ROOT]        check the repository at ROOT (default: the one holding this file)
    check_links.py --self-test   plant broken links in a scratch tree and check that each is found

What is checked, in every committed Markdown file (README.md, docs/*.md, examples/*/README.md,
fuzz/README.md, ...):
  - every relative link and image, `[text](path)`, `[text](path#anchor)`, `[text](#anchor)` and
    `[label]: path`: the path names a committed file or folder inside the repository, and the
    anchor is the slug of one of the target page's headings, made as GitHub makes it (lower case,
    punctuation other than `-` and `_` dropped, each space a `-`, `-1`, `-2`, ... for repeats);
  - every textual reference to a section, in the Markdown files and in the comments and strings
    of the committed sources: `INTERFACES.md "Limits"`, `[results.md](results.md) "Scenario
    files"`, `README "Batch runs"`, `README section "Python"`, `(INTERFACES.md "Command line",
    "Output files")`: the page exists and has a section of that name: a heading whose title is
    the name or begins with its words (`"Binary traces"` for `### Binary traces (--format npy)`),
    or a list item labelled with it (`- Limits: ...`), compared by slug.
  - every mention of a Markdown or LaTeX file by name (`docs/cli.md`, `INTERFACES.md`,
    `notes.tex`) in those files: it names a file of the repository (by its path, its path from the
    mentioning file, or a name only one file has), so that nothing points at a document the
    project does not hold. Files that programs write (under `results/`, `out/`, `build/`, `DIR/`,
    and `metrics.md`) and placeholders in capitals (`FILE.md`) are not checked.
Links to web pages (http:, https:, mailto:) are not fetched. Code spans and fenced code blocks
are skipped in Markdown. Each problem is one line `FILE:LINE:COLUMN: error: link: ...`; the exit
status is 1 when there is any, 0 otherwise, 2 on a usage error.
"""
import os
import re
import subprocess
import sys
import tempfile
import unicodedata

SOURCE_SUFFIXES = (".md", ".hpp", ".cpp", ".h", ".py", ".sh", ".yaml", ".yml", ".txt", ".cmake", ".in")


def committed_files(root):
    """The repository's files (relative to root): committed or new, not ignored by .gitignore, and
    present; every file under root when it is not a git work tree."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
        files = sorted({p for p in out.decode("utf-8").split("\0")
                        if p and os.path.exists(os.path.join(root, p))})
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".") and not d.startswith("build")]
        for name in filenames:
            files.append(os.path.relpath(os.path.join(dirpath, name), root))
    return files


def slug(text):
    """GitHub's anchor for a heading's text (the text as rendered: no backticks or emphasis marks)."""
    text = text.strip().lower()
    out = []
    for ch in text:
        if ch == " ":
            out.append("-")
        elif ch in "-_":
            out.append(ch)
        elif unicodedata.category(ch)[0] in "LNM":
            out.append(ch)
    return "".join(out)


def rendered(heading):
    """A heading's source as GitHub renders its text: links to their text, code and emphasis bare."""
    heading = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    heading = heading.replace("`", "")
    heading = re.sub(r"(\*\*|__|\*)", "", heading)
    heading = re.sub(r"<[^>]+>", "", heading)
    return heading.strip()


def strip_code_spans(line):
    """The line with every `code span` blanked (same length, so columns stay right)."""
    return re.sub(r"(`+)(.+?)\1", lambda m: " " * len(m.group(0)), line)


def markdown_lines(text):
    """(line number, line) of the Markdown text outside fenced code blocks, code spans blanked."""
    fence = None
    for number, line in enumerate(text.split("\n"), 1):
        stripped = line.lstrip()
        m = re.match(r"(`{3,}|~{3,})", stripped)
        if fence is None and m:
            fence = m.group(1)[0] * len(m.group(1))
            continue
        if fence is not None:
            if stripped.startswith(fence):
                fence = None
            continue
        yield number, strip_code_spans(line), line


def headings_of(text):
    """The source text of every heading of a page, ATX (`## Title`) and setext (underlined)."""
    previous = None
    for _, _, raw in markdown_lines(text):
        m = re.match(r" {0,3}(#{1,6})\s+(.*?)\s*#*\s*$", raw)
        if m:
            yield m.group(2)
        elif previous is not None and previous.strip() and re.match(r" {0,3}(=+|-+)\s*$", raw) \
                and not re.match(r"\s*([-*+|]|\d+[.)])\s", previous):
            yield previous.strip()
        previous = raw


def sections_of(text):
    """The slugs of a page's section names: its headings, and the labels of `- Label:` list items."""
    names = [slug(rendered(h)) for h in headings_of(text)]
    for _, _, raw in markdown_lines(text):
        m = re.match(r"\s*[-*]\s+([^:`]{1,60}):", raw)
        if m:
            names.append(slug(rendered(m.group(1))))
    return names


def names_section(sections, name):
    """Whether a section is called name: the whole title, or its first words."""
    want = slug(rendered(name))
    return any(s == want or (s.startswith(want + "-") and want) for s in sections)


def anchors_of(text):
    """Every anchor of a page: its headings' slugs (`-1`, `-2`, ... on repeats), explicit ids."""
    anchors, seen = set(), {}
    for heading in headings_of(text):
        base = slug(rendered(heading))
        n = seen.get(base, 0)
        anchors.add(base if n == 0 else "%s-%d" % (base, n))
        seen[base] = n + 1
    for _, _, raw in markdown_lines(text):
        anchors.update(re.findall(r"<a\s+(?:name|id)=\"([^\"]+)\"", raw))
    return anchors


class Checker:
    def __init__(self, root):
        self.root = os.path.realpath(root)
        self.files = committed_files(self.root)
        self.file_set = set(self.files)
        self.dir_set = set()
        for f in self.files:
            d = os.path.dirname(f)
            while d:
                self.dir_set.add(d)
                d = os.path.dirname(d)
        self.anchor_cache = {}
        self.section_cache = {}
        self.problems = []

    def error(self, path, line, column, what):
        self.problems.append("%s:%d:%d: error: link: %s" % (path, line, column, what))

    def anchors(self, rel):
        if rel not in self.anchor_cache:
            with open(os.path.join(self.root, rel), encoding="utf-8") as f:
                self.anchor_cache[rel] = anchors_of(f.read())
        return self.anchor_cache[rel]

    def sections(self, rel):
        if rel not in self.section_cache:
            with open(os.path.join(self.root, rel), encoding="utf-8") as f:
                self.section_cache[rel] = sections_of(f.read())
        return self.section_cache[rel]

    def resolve(self, source, target):
        """The repository path a relative link of source names, or None when it leaves the tree."""
        if target.startswith("/"):
            joined = target.lstrip("/")
        else:
            joined = os.path.join(os.path.dirname(source), target)
        norm = os.path.normpath(joined)
        if norm == ".":
            return ""
        if norm.startswith(".."):
            return None
        return norm

    def check_link(self, source, line, column, target):
        target = target.strip()
        if target.startswith("<") and target.endswith(">"):
            target = target[1:-1]
        target = re.sub(r"\s+\"[^\"]*\"$", "", target)  # a link title
        if re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", target):
            return  # a web page or mail address
        path, _, anchor = target.partition("#")
        if path:
            rel = self.resolve(source, path)
            if rel is None:
                self.error(source, line, column, "'%s' points outside the repository" % target)
                return
            if rel not in self.file_set and rel not in self.dir_set and rel != "":
                self.error(source, line, column, "'%s': no committed file or folder %s" % (target, rel))
                return
        else:
            rel = source
        if anchor:
            if not rel.endswith(".md") or rel not in self.file_set:
                self.error(source, line, column, "'%s': an anchor into %s, which is not a Markdown page"
                           % (target, rel or "the repository's root"))
            elif anchor not in self.anchors(rel):
                self.error(source, line, column, "'%s': %s has no heading with anchor #%s" % (target, rel, anchor))

    def find_page(self, source, name):
        """The page a textual reference names: NAME.md next to source, at the root, or in docs/."""
        if name == "README":
            name = "README.md"
        candidates = [os.path.normpath(os.path.join(os.path.dirname(source), name)), name,
                      os.path.join("docs", name)]
        if name == "README.md":
            candidates = ["README.md"]
        for c in candidates:
            if c in self.file_set:
                return c
        base = os.path.basename(name)
        matches = [f for f in self.files if os.path.basename(f) == base]
        return matches[0] if len(matches) == 1 else None

    # `NAME.md "Heading"`, `[x](NAME.md) "Heading"`, `README section "Heading"`, with further
    # `, "Heading"` after the first. A heading may wrap onto the next comment line.
    REFERENCE = re.compile(
        r"(?:\[[^\]\n]*\]\((?P<linked>[^)\s#]+\.md)\)|"
        r"(?P<page>(?:[\w./-]*/)?[\w.-]+\.md|\bREADME)(?:\]\([^)\s]*\))?)(?:'s)?(?: sections?)? "
        r"(?P<names>\"[^\"]+\"(?:,\s+\"[^\"]+\")*)")

    def check_references(self, source, text, markdown):
        if markdown:
            lines = [(n, line) for n, line, _ in markdown_lines(text)]
            joined = "\n".join(line for _, line in lines)
            numbers = [n for n, _ in lines]
        else:
            joined = text
            numbers = list(range(1, text.count("\n") + 2))
        starts = [0]
        for m in re.finditer("\n", joined):
            starts.append(m.end())
        # A reference wrapped across comment lines: join the continuation's comment prefix away.
        flat = re.sub(r"\n[ \t]*(?://+|#+|///|\*)?[ \t]*", lambda m: " " * len(m.group(0)), joined)
        for m in self.REFERENCE.finditer(flat):
            page = m.group("linked") or m.group("page")
            index = max(i for i, s in enumerate(starts) if s <= m.start())
            line, column = numbers[index], m.start() - starts[index] + 1
            rel = self.find_page(source, page if page != "README" else "README.md")
            if rel is None:
                self.error(source, line, column, "%s: no such page in the repository" % page)
                continue
            sections = self.sections(rel)
            for name in re.findall(r"\"([^\"]+)\"", m.group("names")):
                name = re.sub(r"\s+", " ", name)
                if not names_section(sections, name):
                    self.error(source, line, column, "%s \"%s\": %s has no such section" % (page, name, rel))

    MENTION = re.compile(r"(?<![\w./-])(?:\.\./|/)?(?:[\w.-]+/)*[\w-]+(?:\.[\w-]+)*\.(?:md|tex)\b(?![\w/-])")
    OUTPUT_PREFIXES = ("results/", "out/", "build/", "DIR/")
    GENERATED = {"metrics.md"}
    PLACEHOLDERS = {"FILE", "NAME"}

    def check_mentions(self, source, text):
        """Every Markdown or LaTeX file named in text is one of the repository's."""
        for m in self.MENTION.finditer(text):
            name = m.group(0)
            if name.startswith(self.OUTPUT_PREFIXES) or os.path.basename(name) in self.GENERATED:
                continue
            stem = os.path.basename(name).rsplit(".", 1)[0]
            if stem in self.PLACEHOLDERS:
                continue
            rel = self.resolve(source, name)
            if rel is not None and rel in self.file_set:
                continue
            if name.lstrip("/") in self.file_set:
                continue
            if "/" not in name.lstrip("/") and self.find_page(source, name) is not None:
                continue
            line = text.count("\n", 0, m.start()) + 1
            column = m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
            here = "%s:%d:" % (source, line)
            if any(p.startswith(here) and name in p for p in self.problems):
                continue  # already reported as a broken link or reference
            self.error(source, line, column, "%s: no such file in the repository" % name)

    def run(self):
        for rel in sorted(self.files):
            if not rel.endswith(SOURCE_SUFFIXES) and os.path.basename(rel) != "CMakeLists.txt":
                continue
            if rel.startswith("tests/scripts/") and os.path.basename(rel) == "check_links.py":
                continue  # its own examples
            path = os.path.join(self.root, rel)
            if not os.path.isfile(path):
                continue
            try:
                with open(path, encoding="utf-8") as f:
                    text = f.read()
            except UnicodeDecodeError:
                continue
            markdown = rel.endswith(".md")
            if markdown:
                previous = ""
                for number, line, _ in markdown_lines(text):
                    for m in re.finditer(r"!?\[[^\]]*\]\(([^)\s]+(?:\s+\"[^\"]*\")?)\)", line):
                        self.check_link(rel, number, m.start(1) + 1, m.group(1))
                    # `[label]: path`, which cannot continue a paragraph
                    m = re.match(r" {0,3}\[[^\]]+\]:\s+(\S+)", line)
                    if m and (not previous.strip() or re.match(r" {0,3}\[[^\]]+\]:", previous)):
                        self.check_link(rel, number, m.start(1) + 1, m.group(1))
                    previous = line
            self.check_references(rel, text, markdown)
            self.check_mentions(rel, text)
        return self.problems


SELF_TEST_FILES = {
    "README.md": "# Demo\n\n## Batch runs\n\nSee [the page](docs/page.md#a-b_c---d), [cli](docs/cli.md),\n"
                 "[gone](docs/gone.md) and [a section](#batch-runs), [no section](#python).\n"
                 "![fig](docs/fig.png) [outside](../outside/notes.md) [web](https://example.org/x#y)\n"
                 "`[in code](docs/page.md#nope)`\n\n```\n[in a fence](docs/page.md#nope)\n```\n",
    "docs/page.md": "# Page\n\n## A `b_c` -> d\n\n## Twice\n\n## Twice\n\n"
                    "[first](#twice) [second](#twice-1) [third](#twice-2) [up](../README.md#demo)\n"
                    "README \"Batch runs\" and README section \"Python\"; cli.md \"Usage\".\n"
                    "[page](page.md) \"Twice\", \"Thrice\".\n",
    "docs/cli.md": "# cli\n\nUsage\n-----\n\n[bad anchor](page.md#nope)\n\n### Binary traces (`--format npy`)\n\n"
                   "- Limits: at most 4 MiB.\n\nSee \"Binary traces\", cli.md \"Binary\", cli.md \"Limits\", "
                   "cli.md \"Binary trace\".\n",
    "docs/fig.png": "",
    "scripts/y.py": "# from the notes (FILE.md is a placeholder; notes/REFERENCE.md, paper/p.tex)\n"
                    "# docs/page.md, page.md, ../README.md and results/metrics.md are fine\n",
    "src/x.hpp": "// The limits (cli.md \"Usage\"); the files (page.md \"A b_c ->\n// d\"), page.md \"Gone\".\n"
                 "# the format (docs/cli.md \"Limits\", \"Binary traces\"), nowhere.md \"X\"\n",
}

SELF_TEST_EXPECTED = [
    "README.md:6:8: error: link: 'docs/gone.md': no committed file or folder docs/gone.md",
    "README.md:6:65: error: link: '#python': README.md has no heading with anchor #python",
    "README.md:7:32: error: link: '../outside/notes.md' points outside the repository",
    "docs/cli.md:6:14: error: link: 'page.md#nope': docs/page.md has no heading with anchor #nope",
    "docs/page.md:9:44: error: link: '#twice-2': docs/page.md has no heading with anchor #twice-2",
    "docs/page.md:10:25: error: link: README \"Python\": README.md has no such section",
    "docs/page.md:11:1: error: link: page.md \"Thrice\": docs/page.md has no such section",
    "scripts/y.py:1:45: error: link: notes/REFERENCE.md: no such file in the repository",
    "scripts/y.py:1:65: error: link: paper/p.tex: no such file in the repository",
    "src/x.hpp:2:9: error: link: page.md \"Gone\": docs/page.md has no such section",
    "src/x.hpp:3:55: error: link: nowhere.md: no such page in the repository",
    "docs/cli.md:12:56: error: link: cli.md \"Binary trace\": docs/cli.md has no such section",
]


def self_test():
    with tempfile.TemporaryDirectory() as root:
        for rel, text in SELF_TEST_FILES.items():
            os.makedirs(os.path.join(root, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
                f.write(text)
        got = sorted(Checker(root).run())
    expected = sorted(SELF_TEST_EXPECTED)
    if got != expected:
        print("FAIL: the planted tree's problems differ from the expected ones")
        for line in expected:
            if line not in got:
                print("  missed:     " + line)
        for line in got:
            if line not in expected:
                print("  unexpected: " + line)
        return 1
    print("PASS: the %d planted broken links and references are found, and only they" % len(expected))
    return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) > 2 or (len(argv) == 2 and argv[1].startswith("-")):
        print("usage: check_links.py [ROOT] | --self-test", file=sys.stderr)
        return 2
    root = argv[1] if len(argv) == 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    checker = Checker(root)
    problems = checker.run()
    for p in problems:
        print(p)
    if problems:
        return 1
    print("PASS: every relative link, anchor and section reference resolves")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
