#!/usr/bin/env python3
"""The longest functions of the C++ files under the given folders (default: src/ and python/src/).

  scripts/dev/function_lengths.py [--top N] [--max LINES] [DIR...]

A function is a definition that starts at the start of a line (no indent: a free function or a
method defined outside its class) and ends at the line of its closing brace at the same indent;
its length is the count of lines from the first to the last. With --max, exits 1 when one is
longer (the check of "no function over 120 lines")."""
import argparse
import pathlib
import re
import sys

START = re.compile(r'^(?![#/ }]|namespace\b|struct\b|class\b|enum\b|template\s*<[^>]*>\s*(struct|class)\b)'
                   r'[A-Za-z_].*\)\s*(const)?\s*(noexcept)?\s*(->\s*[^{]+)?\{\s*$')


def functions(path):
    lines = path.read_text(encoding='utf-8', errors='replace').splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        head = line
        if START.match(line) or (re.match(r'^[A-Za-z_]', line) and not line.rstrip().endswith(';')
                                 and i + 1 < len(lines) and re.match(r'^\s+.*\)\s*(const)?\s*\{\s*$', lines[i + 1])
                                 and '(' in line and not line.startswith(('namespace', 'struct', 'class'))):
            start = i
            # the closing brace at column 0
            j = i + (0 if line.rstrip().endswith('{') else 1)
            while j < len(lines) and not lines[j].startswith('}'):
                j += 1
            name = re.sub(r'\s*\(.*', '', head).split()[-1] if '(' in head else head.strip()
            yield name, path, start + 1, j - start + 1
            i = j + 1
            continue
        i += 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('dirs', nargs='*', default=['src', 'python/src'])
    ap.add_argument('--top', type=int, default=10)
    ap.add_argument('--max', type=int, default=0)
    a = ap.parse_args()
    found = []
    for d in a.dirs:
        for p in sorted(pathlib.Path(d).glob('*.[ch]pp')):
            found.extend(functions(p))
    found.sort(key=lambda f: -f[3])
    for name, path, line, n in found[:a.top]:
        print(f'{n:5d}  {name}  {path}:{line}')
    if a.max and found and found[0][3] > a.max:
        print(f'function_lengths: {found[0][0]} is {found[0][3]} lines, over {a.max}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
