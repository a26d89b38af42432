"""Shared pieces of the project's Python scripts (plot_results.py, metrics_table.py,
analyze_reproduction.py, phases_table.py, envelope_split.py): one-line errors, reading formation_sim's CSV files,
finding an interpreter that has the needed Debian modules, atomic writes. Standard library
only."""

import csv
import os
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


class InputError(Exception):
    """Bad input: reported as one line, exit status 2."""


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


def read_csv(path, columns, optional=()):
    """The data rows of the CSV file `path` whose header names `columns` (in any order, among
    others): yields (line, fields) for each row, `line` its line number (the header is line 1),
    `fields` {column: its text, stripped} for `columns` and for those of `optional` the header
    has (the others are absent from `fields`). Blank lines are skipped. Every problem
    raises InputError with one line naming the file (and the line): the file cannot be read or
    is not text, it is empty, a column is missing, a row has fewer fields than the header, or
    the CSV is malformed. The caller converts the values (and reports a bad one with `line`)."""
    line = 1
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            idx = csv_header(path, reader, columns)
            sel = [(c, idx[c]) for c in list(columns) + [c for c in optional if c in idx]]
            for line, row in enumerate(reader, start=2):
                if len(row) < len(idx):
                    if not row or (len(row) == 1 and not row[0].strip()):
                        continue
                    raise InputError(f"{path}:{line}: {len(row)} fields, expected {len(idx)}")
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
