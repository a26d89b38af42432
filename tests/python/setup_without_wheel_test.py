"""ctest python_setup_without_wheel: setup.py under an interpreter that has setuptools but
neither the package `wheel` nor a setuptools with its own bdist_wheel (setuptools < 70.1), as
`pip install --no-build-isolation .` meets it outside Debian. setuptools alone says
`error: invalid command 'bdist_wheel'`; setup.py must name the cause and the fix in one line
(`setup.py: error: bdist_wheel: the package `wheel` is not installed ...`, exit 2), and with
`wheel` there must not refuse (`bdist_wheel --help`: nothing is built either way).

The interpreter without `wheel` is this one run with -S (no site-packages) and PYTHONPATH a
folder holding only links to its setuptools (and pkg_resources, _distutils_hack and
setuptools' metadata). Exits 77 (skipped) when this interpreter has no setuptools, or when its
setuptools has a bdist_wheel of its own (there is then no interpreter to build without one).

    /usr/bin/python3 tests/python/setup_without_wheel_test.py SOURCE_DIR WORK_DIR
"""
import glob
import os
import shutil
import subprocess
import sys


def main():
    source, work = (os.path.abspath(a) for a in sys.argv[1:3])
    try:
        import setuptools
    except ImportError as e:
        print("python_setup_without_wheel: %s has no setuptools (%s): skipped" % (sys.executable, e))
        return 77
    import importlib.util
    if importlib.util.find_spec("setuptools.command.bdist_wheel") is not None:
        print("python_setup_without_wheel: setuptools %s has its own bdist_wheel: skipped" % setuptools.__version__)
        return 77
    shutil.rmtree(work, ignore_errors=True)
    only = os.path.join(work, "site")
    os.makedirs(only)
    site = os.path.dirname(os.path.dirname(os.path.abspath(setuptools.__file__)))
    linked = []
    for pattern in ("setuptools", "pkg_resources", "_distutils_hack", "setuptools-*.dist-info",
                    "setuptools-*.egg-info"):
        for p in glob.glob(os.path.join(site, pattern)):
            os.symlink(p, os.path.join(only, os.path.basename(p)))
            linked.append(os.path.basename(p))
    env = dict(os.environ, PYTHONPATH=only, FORMATION_BUILD_BASE=os.path.join(work, "build"))
    env.pop("PYTHONHOME", None)
    failures = []

    # 1. without wheel: one line naming the cause and the fix, exit 2
    probe = subprocess.run([sys.executable, "-S", "-c", "import setuptools, importlib.util as u; "
                            "print(u.find_spec('wheel') is None)"], env=env, cwd=work,
                           capture_output=True, text=True)
    if probe.stdout.strip() != "True":
        print("python_setup_without_wheel: the interpreter without wheel could not be made (linked %s): %s%s"
              % (linked, probe.stdout, probe.stderr))
        return 1
    p = subprocess.run([sys.executable, "-S", os.path.join(source, "setup.py"), "bdist_wheel", "--help"],
                       env=env, cwd=source, capture_output=True, text=True, timeout=120)
    err = [line for line in p.stderr.splitlines() if line.strip()]
    print("without wheel: exit %d, stderr:\n  %s" % (p.returncode, "\n  ".join(err)))
    if p.returncode != 2:
        failures.append("exit status %d, expected 2" % p.returncode)
    if len(err) != 1:
        failures.append("%d lines on stderr, expected 1" % len(err))
    if "invalid command" in p.stderr:
        failures.append("setuptools' bare `invalid command 'bdist_wheel'`")
    line = err[-1] if err else ""
    for want in ("setup.py: error: bdist_wheel: ", "`wheel` is not installed for", "-m pip install wheel",
                 "--no-build-isolation", "setuptools %s" % setuptools.__version__):
        if want not in line:
            failures.append("the message lacks %r" % want)

    # 2. with this interpreter's own packages (wheel among them, where it has it): no refusal
    if importlib.util.find_spec("wheel") is not None:
        env2 = dict(env)
        env2.pop("PYTHONPATH")
        q = subprocess.run([sys.executable, os.path.join(source, "setup.py"), "bdist_wheel", "--help"],
                           env=env2, cwd=source, capture_output=True, text=True, timeout=120)
        print("with wheel: exit %d" % q.returncode)
        if q.returncode != 0 or "setup.py: error" in q.stderr:
            failures.append("with wheel, setup.py bdist_wheel --help exited %d: %s" % (q.returncode, q.stderr.strip()))
    else:
        print("with wheel: not checked (%s has no wheel)" % sys.executable)

    for f in failures:
        print("python_setup_without_wheel: FAIL: %s" % f)
    if not failures:
        print("python_setup_without_wheel: PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
