#!/usr/bin/env python3
"""compare_pages.py A.html B.html: the two viewer pages hold the same data (their JSON parsed
equal: same numbers, same strings, same base64 arrays) and are byte-identical outside it (the
same template, licence comment and three.js). Exit 0 when so, 1 naming the first difference."""
import json
import sys

OPEN = '<script type="application/json" id="formation-data">'


def split(path):
    with open(path, encoding="utf-8") as f:
        s = f.read()
    a = s.index(OPEN) + len(OPEN)
    b = s.index("</script>", a)
    return s[:a], json.loads(s[a:b]), s[b:]


def main():
    a, b = split(sys.argv[1]), split(sys.argv[2])
    if a[0] != b[0] or a[2] != b[2]:
        print("FAIL: the pages differ outside their data (template, licence or three.js)")
        return 1
    if a[1] != b[1]:
        keys = [k for k in set(a[1]) | set(b[1]) if a[1].get(k) != b[1].get(k)]
        print("FAIL: the pages' data differ in %s" % sorted(keys))
        return 1
    print("same page: %s and %s (%d controllers, %d UAVs)" % (sys.argv[1], sys.argv[2], len(a[1]["controllers"]), a[1]["uavs"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
