"""ctest driver: runs one pytest file with this interpreter (Debian's /usr/bin/python3, the one
the module is built for). Without pytest it says so and exits 77, which ctest reports as skipped."""
import sys

try:
    import pytest
except ImportError:
    print("pytest is not installed for %s: skipped (apt-get install python3-pytest)" % sys.executable)
    sys.exit(77)

sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "-rs"] + sys.argv[1:]))
