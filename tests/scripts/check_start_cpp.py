#!/usr/bin/python3
"""Runs docs/start_cpp.md as a reader would, and checks that its program prints what the page says.

    check_start_cpp.py SOURCE_DIR WORK_DIR

From the page: the files of its project (each code block after a line "`hover/NAME`:"), every
`cmake` command of its shell blocks in their order (the library configured from SOURCE_DIR
instead of `.`, installed under WORK_DIR/home as `$HOME`), then the program; its output must be
the block after the line "It prints:", line for line. The `apt-get` line is not run (the test
machine has the packages). Exit 1 on any difference or failed command.
"""
import os
import re
import shutil
import subprocess
import sys


def blocks(text):
    """(the line before the block, the block's language, its text) for every fenced block."""
    out = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"```(\w*)\s*$", lines[i])
        if m:
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            before = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
            out.append((before.strip(), m.group(1), "\n".join(lines[i + 1:j]) + "\n"))
            i = j
        i += 1
    return out


def main(argv):
    if len(argv) != 3:
        print("usage: check_start_cpp.py SOURCE_DIR WORK_DIR", file=sys.stderr)
        return 2
    src, work = os.path.abspath(argv[1]), os.path.abspath(argv[2])
    with open(os.path.join(src, "docs", "start_cpp.md"), encoding="utf-8") as f:
        page = blocks(f.read())
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "home"))
    files, commands, expected = 0, [], None
    for before, lang, body in page:
        m = re.match(r"`(hover/[\w.]+)`:$", before)
        if m:
            path = os.path.join(work, m.group(1))
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(body)
            files += 1
        elif lang == "sh":
            commands += [c for c in body.split("\n") if c.startswith(("cmake ", "./"))]
        elif before == "It prints:":
            expected = body
    if files != 2 or not commands or expected is None:
        print("FAIL: docs/start_cpp.md: expected the two files of hover/, shell commands and the block "
              "after 'It prints:' (found %d files, %d commands)" % (files, len(commands)))
        return 1
    env = dict(os.environ, HOME=os.path.join(work, "home"))
    output = None
    for c in commands:
        c = c.replace("cmake -S . ", "cmake -S '%s' " % src)
        print("+ " + c, flush=True)
        r = subprocess.run(["bash", "-c", c], cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        text = r.stdout.decode("utf-8", "replace")
        if r.returncode != 0:
            print(text)
            print("FAIL: exit status %d" % r.returncode)
            return 1
        output = text
    if output != expected:
        print("FAIL: the program printed\n%sand the page says\n%s" % (output, expected))
        return 1
    print(output, end="")
    print("PASS: docs/start_cpp.md's commands run and its program prints what the page shows")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
