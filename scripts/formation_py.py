"""Shared pieces of the project's Python scripts (every scripts/*.py): one-line errors (the
command line's too: ArgumentParser), reading CSV files (regular files only, within limits),
finding an interpreter that has the needed Debian modules, atomic writes of one file or of a
set of files. Standard library only."""

import argparse
import csv
import ctypes
import importlib
import os
import stat
import sys

# Debian's interpreter: the one python3-matplotlib and python3-numpy install into. The python3
# on PATH may be another one (pyenv, a venv) without them.
SYSTEM_PYTHON = "/usr/bin/python3"


# The columns of formation_sim's output files (INTERFACES.md "Output files").
OUTPUT_COLUMNS = {
    "errors.csv": ["controller", "uav", "t", "ex", "ey", "ez", "norm"],
    "disturbance.csv": ["controller", "uav", "t", "dx", "dy", "dz", "dhat_x", "dhat_y", "dhat_z"],
    "states.csv": ["controller", "uav", "t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi",
                   "x_ref", "y_ref", "z_ref", "psi_ref", "ft", "tau_phi", "tau_theta", "tau_psi"],
    "summary.csv": ["controller", "uav", "rmse", "rmse_settled", "max_settled", "dhat_rmse_settled",
                    "diverged_at"],
}


# formation_sim's limits of one series file (src/series_file.hpp, SeriesLimits; INTERFACES.md
# "Limits"): what a script that writes series files (import_flight_log.py) must stay within, so
# that the program does not refuse what it wrote. tests/python/test_import_flight_log_checks.py
# checks that they are the header's.
SERIES_MAX_BYTES = 64 << 20
SERIES_MAX_ROWS = 1000000


class InputError(Exception):
    """Bad input: reported as one line, exit status 2."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse's parser with the scripts' one-line errors: `PROG: error: MESSAGE (usage: ...)`
    on stderr, exit status 2 (argparse prints the usage and the error on two lines)."""

    def error(self, message):
        usage = " ".join(self.format_usage().split())
        if usage.startswith("usage: "):
            usage = usage[len("usage: "):]
        fail(self.prog, f"{message} (usage: {usage})")


def printable(text):
    """`text` with every character that is not printable (control characters, line and
    paragraph separators, which YAML and terminals take as line breaks) escaped as \\n, \\t,
    \\r or \\xNN / \\uNNNN, so that a value quoted in a message or written into a file cannot
    break its line."""
    out = []
    for c in text:
        if c.isprintable():
            out.append(c)
        elif c in "\n\t\r":
            out.append({"\n": "\\n", "\t": "\\t", "\r": "\\r"}[c])
        elif ord(c) < 0x100:
            out.append("\\x%02x" % ord(c))
        else:
            out.append("\\u%04x" % ord(c) if ord(c) < 0x10000 else "\\U%08x" % ord(c))
    return "".join(out)


def csv_header(path, reader, columns):
    """Reads the header row of the CSV `reader` (of the file `path`) and returns {name: index}
    for every column of the header (spaces around a name and a byte-order mark are dropped).
    Raises InputError when the file is empty or the header lacks one of `columns`."""
    try:
        header = [h.strip().lstrip("\ufeff") for h in next(reader)]
    except StopIteration:
        raise InputError(f"{path}: empty file (expected a header row)")
    absent = [c for c in columns if c not in header]
    if absent:
        raise InputError(f"{path}:1: missing column(s) {', '.join(absent)}; "
                         f"expected header {','.join(columns)}")
    return {c: header.index(c) for c in header}


def check_regular_file(path, max_bytes=None):
    """Raises InputError unless `path` is a regular file (a FIFO would block the reader for
    ever, /dev/zero never ends) of at most `max_bytes` bytes when given."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise InputError(f"{printable(str(path))}: cannot read: {e.strerror}")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{printable(str(path))}: not a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise InputError(f"{printable(str(path))}: {st.st_size} bytes, above the limit of {max_bytes}")


class _BoundedLines:
    """The lines of the text file `f`, each at most `limit` characters (InputError past it, before
    more is read: a file of one endless line is not held in memory)."""

    def __init__(self, f, path, limit):
        self.f, self.path, self.limit, self.line = f, path, limit, 0

    def __iter__(self):
        return self

    def __next__(self):
        text = self.f.readline(self.limit + 1)
        if not text:
            raise StopIteration
        self.line += 1
        if len(text) > self.limit and not text.endswith("\n"):
            raise InputError(f"{printable(str(self.path))}:{self.line}: a line longer than {self.limit} characters")
        return text


def read_csv(path, columns, optional=(), max_rows=None, max_line=1 << 20):
    """The data rows of the CSV file `path` whose header names `columns` (in any order, among
    others): yields (line, fields) for each row, `line` its line number (the header is line 1),
    `fields` {column: its text, stripped} for `columns` and for those of `optional` the header
    has (the others are absent from `fields`). Blank lines are skipped. Every problem
    raises InputError with one line naming the file (and the line): the file cannot be read or
    is not text, it is empty, a column is missing, a row has fewer fields than the header, or
    the CSV is malformed. The caller converts the values (and reports a bad one with `line`).
    The file must be a regular file (check_regular_file); a line of more than `max_line`
    characters and, when `max_rows` is given, more than `max_rows` data rows are an InputError
    raised as soon as they are met (nothing past them is read)."""
    line = 1
    check_regular_file(path)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(_BoundedLines(f, path, max_line))
            idx = csv_header(path, reader, columns)
            sel = [(c, idx[c]) for c in list(columns) + [c for c in optional if c in idx]]
            rows = 0
            for line, row in enumerate(reader, start=2):
                if len(row) < len(idx):
                    if not row or (len(row) == 1 and not row[0].strip()):
                        continue
                    raise InputError(f"{path}:{line}: {len(row)} fields, expected {len(idx)}")
                rows += 1
                if max_rows is not None and rows > max_rows:
                    raise InputError(f"{path}:{line}: more than {max_rows} rows of samples")
                yield line, {c: row[k].strip() for c, k in sel}
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}")
    except csv.Error as e:
        raise InputError(f"{path}:{line}: {e}")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file")


def fail(prog, msg, status=2):
    """Prints `PROG: error: MSG` as one line on stderr and exits with `status`."""
    print(f"{prog}: error: {' '.join(str(msg).split())}", file=sys.stderr)
    sys.exit(status)


def importable(*modules):
    """A try_import for ensure_modules: True when every one of `modules` imports."""
    def try_import():
        try:
            for m in modules:
                importlib.import_module(m)
            return True
        except ImportError:
            return False
    return try_import


def ensure_modules(prog, script, try_import, what, guard):
    """Returns when try_import() succeeds. Otherwise re-runs `script` with the same arguments
    under Debian's python3 (once: the environment variable `guard` stops a loop), and when
    that is not possible fails with one line naming `what` and how to install it."""
    if try_import():
        return
    here = os.path.realpath(sys.executable) if sys.executable else ""
    if (os.environ.get(guard) != "1" and os.path.isfile(SYSTEM_PYTHON)
            and os.access(SYSTEM_PYTHON, os.X_OK) and os.path.realpath(SYSTEM_PYTHON) != here):
        env = dict(os.environ)
        env[guard] = "1"
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            os.execve(SYSTEM_PYTHON, [SYSTEM_PYTHON, os.path.abspath(script)] + sys.argv[1:], env)
        except OSError:
            pass
    fail(prog, f"{what} is not available to {sys.executable or 'this python'}; "
               f"install it with: sudo bash scripts/install_deps.sh --plots")


def write_atomically(path, data):
    """Writes `data` (str or bytes) to `path` through a temporary file and a rename, creating
    the parent folder. Raises OSError."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    mode, kwargs = ("wb", {}) if isinstance(data, bytes) else ("w", {"encoding": "utf-8"})
    with open(tmp, mode, **kwargs) as f:
        f.write(data)
    os.replace(tmp, path)


def _exchange(a, b):
    """Swaps the folders a and b in one step (Linux renameat2 RENAME_EXCHANGE); False where the
    system or the file system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0


def write_set(folder, files):
    """Writes `files` ({name: str}) into `folder` as one set, as formation_sim writes its output
    folder: into a staging folder `.NAME.staging-PID` beside it, then swapped in for the folder
    in one step (two renames where the file system cannot), the folder's other entries (e.g. a
    results/ folder) carried over. A write error (a full disk) leaves the old set as it was and
    no staging folder. Raises OSError."""
    folder = os.path.abspath(folder)
    parent, name = os.path.dirname(folder), os.path.basename(folder)
    os.makedirs(parent, exist_ok=True)
    staging = os.path.join(parent, f".{name}.staging-{os.getpid()}")
    old = os.path.join(parent, f".{name}.old-{os.getpid()}")
    import shutil  # noqa: PLC0415

    shutil.rmtree(staging, ignore_errors=True)
    swapped = False
    try:
        os.mkdir(staging)
        for f, text in files.items():
            with open(os.path.join(staging, f), "w", encoding="utf-8") as out:
                out.write(text)
                out.flush()
                os.fsync(out.fileno())
        if not os.path.isdir(folder):
            os.rename(staging, folder)
            return
        if _exchange(staging, folder):
            prev = staging  # the old set now
        else:
            os.rename(folder, old)
            os.rename(staging, folder)
            prev = old
        swapped = True
        for entry in os.listdir(prev):  # the folder's other entries, into the new set
            if entry not in files:
                os.rename(os.path.join(prev, entry), os.path.join(folder, entry))
        shutil.rmtree(prev, ignore_errors=True)
    except OSError:
        if not swapped:
            shutil.rmtree(staging, ignore_errors=True)
        raise


def emit_text(prog, text, out, what):
    """Writes `text` to stdout, or atomically to the file `out` and says so (`what` describes
    the content, e.g. "12 rows"); a write error is one line, exit 1."""
    if not out:
        sys.stdout.write(text)
        return
    try:
        write_atomically(out, text)
    except OSError as e:
        fail(prog, f"{out}: cannot write: {e.strerror}", 1)
    print(f"{prog}: wrote {out} ({what})")
