"""Builds the Python module `formation` for pip (pyproject.toml): the pure-Python part from
python/formation/, the compiled part (formation/_core) and its type stubs by CMake on this
project, for the interpreter that runs pip.

    pip install --no-build-isolation .

Environment: CMAKE_ARGS (more -D options for CMake, split like a shell line),
CMAKE_BUILD_PARALLEL_LEVEL (parallel jobs; default: the CPU count), FORMATION_CMAKE_BUILD_DIR
(CMake's build folder; default build/pip/cmake), FORMATION_BUILD_BASE (setuptools' build and
egg-info folder; default build/pip), FORMATION_CCACHE=0 (do not use ccache, which
is used when it is on PATH and no compiler launcher is given).
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
# setuptools' folders (and egg-info): in build/ beside a CMake build folder's own files.
BUILD_BASE = os.environ.get("FORMATION_BUILD_BASE") or "build/pip"


def project_version():
    """The CMake project's version: the one source of the module's version."""
    m = re.search(r"project\(\s*formation\s+VERSION\s+([0-9][0-9.]*)", (ROOT / "CMakeLists.txt").read_text())
    if not m:
        raise RuntimeError("setup.py: no `project(formation VERSION x.y.z ...)` in CMakeLists.txt")
    return m.group(1)


class CMakeExtension(Extension):
    """An extension CMake builds (no sources for setuptools to compile)."""

    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if not shutil.which("cmake"):
            raise RuntimeError("setup.py: cmake is not on PATH (apt-get install cmake, or bash scripts/install_deps.sh)")
        build_dir = Path(os.environ.get("FORMATION_CMAKE_BUILD_DIR") or Path(ROOT, BUILD_BASE, "cmake")).resolve()
        build_dir.mkdir(parents=True, exist_ok=True)
        extra = shlex.split(os.environ.get("CMAKE_ARGS", ""))
        args = ["-DCMAKE_BUILD_TYPE=Release", "-DPython_EXECUTABLE=%s" % sys.executable,
                "-DFORMATION_BUILD_PYTHON=ON", "-DFORMATION_BUILD_TESTS=OFF", "-DFORMATION_BUILD_BENCHMARKS=OFF",
                "-DFORMATION_INSTALL=OFF"]
        launcher_given = "CMAKE_CXX_COMPILER_LAUNCHER" in os.environ or any("COMPILER_LAUNCHER" in a for a in extra)
        if not launcher_given and os.environ.get("FORMATION_CCACHE", "1") != "0" and shutil.which("ccache"):
            args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), *args, *extra], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(self.parallel or os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "formation_python", "-j", jobs], check=True)
        built = build_dir / "python" / "formation"
        target = Path(self.get_ext_fullpath(ext.name)).resolve()
        source = built / target.name
        if not source.exists():
            raise RuntimeError("setup.py: CMake built no %s in %s (found: %s)" % (
                target.name, built, ", ".join(sorted(p.name for p in built.glob("_core*")))))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
        shutil.copyfile(built / "_core.pyi", target.parent / "_core.pyi")  # the stubs of this build
        # the flight viewer (formation.view): its generator, template and three.js
        shutil.copyfile(built / "_flight_view.py", target.parent / "_flight_view.py")
        shutil.copytree(built / "viewer_files", target.parent / "viewer_files", dirs_exist_ok=True)


def bdist_wheel_available():
    """setuptools builds wheels with its own bdist_wheel from 70.1, with the package `wheel`'s
    before."""
    import importlib.util
    try:
        if importlib.util.find_spec("setuptools.command.bdist_wheel") is not None:
            return True
    except ImportError:
        pass
    return importlib.util.find_spec("wheel") is not None


def require_bdist_wheel():
    """pip builds the wheel with `setup.py bdist_wheel`. Without a bdist_wheel (an interpreter
    with an older setuptools and no `wheel`, under `pip install --no-build-isolation`, which
    builds with what the interpreter has), setuptools' error is `invalid command 'bdist_wheel'`:
    name the cause and the fix instead, in one line."""
    if "bdist_wheel" not in sys.argv[1:] or bdist_wheel_available():
        return
    try:
        import setuptools
        version = setuptools.__version__
    except (ImportError, AttributeError):
        version = "?"
    exe = sys.executable or "python3"
    print("setup.py: error: bdist_wheel: the package `wheel` is not installed for %s, and its setuptools %s "
          "has no bdist_wheel of its own (from setuptools 70.1 it has): `pip install --no-build-isolation` "
          "builds with what this interpreter has, so install it first (%s -m pip install wheel), or let pip "
          "fetch it (pip install . without --no-build-isolation); on Debian, /usr/bin/python3 has it with "
          "python3-wheel (bash scripts/install_deps.sh)" % (exe, version, exe), file=sys.stderr)
    sys.exit(2)


require_bdist_wheel()
Path(ROOT, BUILD_BASE).mkdir(parents=True, exist_ok=True)  # egg_info's folder must exist
setup(
    version=project_version(),
    ext_modules=[CMakeExtension("formation._core")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}},
    zip_safe=False,
)
