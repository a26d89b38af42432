#!/usr/bin/env python3
"""List the C++ functions longer than N lines, longest first.

    scripts/dev/function_lengths.py [--over N] [--exclude PATH ...] PATH...

PATH is a file or a folder (its .cpp, .hpp, .h and .cc files, recursively). A function is a body
`{ ... }` that follows a parameter list `)` at namespace or class scope; its length counts the
lines from the line of its name to the line of its closing brace. Lambdas and local classes count
towards the function that holds them. Comments, strings and character literals are skipped, so a
brace inside them does not count. A line per function: `LINES  FILE:LINE  NAME`; the exit code is
0 (a listing, not a check), 2 on a bad argument.
"""

import argparse
import os
import re
import sys

EXTENSIONS = (".cpp", ".hpp", ".h", ".cc")
SCOPE_WORDS = ("namespace", "class", "struct", "union", "enum")


def strip(text):
    """The text with comments, strings and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator (1'000)
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(first line, last line, name) of each function body in the file."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = strip(f.read())
    found = []
    stack = []  # per open brace: True where it is a scope that may hold functions
    start = 0   # where the current declaration began (after the last ; { or } at this level)
    i = 0
    while i < len(text):
        c = text[i]
        if c == "{":
            head = text[start:i]
            in_scope = all(stack)
            kind = "other"
            if in_scope:
                words = re.findall(r"[A-Za-z_]\w*", head)
                if re.search(r"\)\s*(const|noexcept|override|final|mutable|->[^{;]*|:[^;{]*|\s)*$", head) and \
                        not (words and words[0] in SCOPE_WORDS) and not re.search(r"=\s*$", head) and \
                        not re.match(r"\s*(if|for|while|switch|catch)\b", head):
                    kind = "function"
                elif any(w in SCOPE_WORDS for w in words) or 'extern' in words:
                    kind = "scope"
            if kind == "function":
                m = re.search(r"([~\w:<>=!+\-*/\[\]&|^%]+)\s*\(", head)
                name = m.group(1) if m else "?"
                name_at = start + (m.start(1) if m else len(head) - len(head.lstrip()))
                first = text.count("\n", 0, name_at) + 1
                depth, j = 1, i + 1
                while j < len(text) and depth:
                    if text[j] == "{":
                        depth += 1
                    elif text[j] == "}":
                        depth -= 1
                    j += 1
                last = text.count("\n", 0, j - 1) + 1
                found.append((first, last, name))
                i = j
                start = j
                continue
            stack.append(kind == "scope")
            start = i + 1
        elif c == "}":
            if stack:
                stack.pop()
            start = i + 1
        elif c == ";" or (c == "#" and (i == 0 or text[i - 1] == "\n")):
            if c == "#":  # a preprocessor line ends the declaration before it
                j = text.find("\n", i)
                i = len(text) if j < 0 else j
            start = i + 1
        i += 1
    return found


def files(paths):
    """The C++ files of `paths`: each file as given, each folder's recursively, in name order."""
    for p in paths:
        if os.path.isdir(p):
            for root, _, names in os.walk(p):
                for name in sorted(names):
                    if name.endswith(EXTENSIONS):
                        yield os.path.join(root, name)
        else:
            yield p


def main(argv):
    parser = argparse.ArgumentParser(description="List the C++ functions longer than N lines, longest first.")
    parser.add_argument("--over", type=int, default=120, help="list the functions over this many lines (120)")
    parser.add_argument("--exclude", action="append", default=[], help="a file to leave out (repeatable)")
    parser.add_argument("paths", nargs="+", help="files or folders")
    args = parser.parse_args(argv)
    if args.over < 0:
        parser.error("--over takes a whole number from 0")
    excluded = {os.path.normpath(e) for e in args.exclude}
    rows = []
    for path in files(args.paths):
        if os.path.normpath(path) in excluded:
            continue
        if not os.path.isfile(path):
            parser.error(f"{path}: no such file or folder")
        for first, last, name in functions(path):
            length = last - first + 1
            if length > args.over:
                rows.append((length, path, first, name))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, path, first, name in rows:
        print(f"{length:5d}  {path}:{first}  {name}")
    print(f"{len(rows)} function(s) over {args.over} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
