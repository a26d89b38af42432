"""A fuzz target for scripts/import_flight_log.py's parser and converter (the importer is Python;
atheris is not packaged by Debian): a deterministic mutation fuzzer seeded with the committed
corpus tests/python/import_fuzz_corpus/ (a valid log and the hostile ones: a 401-digit integer,
a time span past the largest float, positions near it, a matrix nested deeper than the recursion
limit, NaN and infinities, a hover throttle near 0). Every mutated log must either convert, with
every number it writes finite and within formation_sim's series limits, or be refused with one
InputError line naming the log or the option; any other exception is a failure, its input saved
beside the test's scratch folder to replay. FORMATION_FUZZ_INPUTS sets the number of inputs (400
by default, a few seconds); FORMATION_FUZZ_SEED the seed."""
import importlib.util
import math
import os
import random
import sys

from conftest import SOURCE_DIR

CORPUS = SOURCE_DIR / "tests" / "python" / "import_fuzz_corpus"
TOKENS = [b"1e308", b"-1.7e308", b"1.7e308", b"NaN", b"Infinity", b"-Infinity", b"1e-320", b"0", b"-0.0", b"[", b"]",
          b"[[", b"]]", b'"', b",", b"\n", b"\r\n", b"\x00", b"\xff", b"1" * 400, b"9" * 30, b"e", b"-", b".", b" ",
          b"true", b"null", b"{}", b"[1, 2]", b"[1, 2, 3, 4]", b"\xe2\x80\xa8"]


def load_importer():
    sys.path.insert(0, str(SOURCE_DIR / "scripts"))
    spec = importlib.util.spec_from_file_location("import_flight_log", SOURCE_DIR / "scripts" / "import_flight_log.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def mutate(rng, data, corpus):
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        kind = rng.randrange(7)
        at = rng.randrange(len(data) + 1)
        if kind == 0 and data:  # flip a byte
            data[min(at, len(data) - 1)] ^= 1 << rng.randrange(8)
        elif kind == 1:  # insert a token
            data[at:at] = rng.choice(TOKENS)
        elif kind == 2 and data:  # delete a range
            del data[at:at + rng.randint(1, 64)]
        elif kind == 3:  # a token in place of a number
            end = at
            while end < len(data) and data[end:end + 1] in (b"0123456789.e-"[i:i + 1] for i in range(13)):
                end += 1
            data[at:end] = rng.choice(TOKENS)
        else:  # whole lines: duplicated, dropped, or spliced from another corpus file
            lines = bytes(data).split(b"\n")
            k = rng.randrange(len(lines))
            if kind == 4:
                lines.insert(k, lines[rng.randrange(len(lines))])
            elif kind == 5 and len(lines) > 1:
                del lines[k]
            else:
                other = rng.choice(corpus).split(b"\n")
                lines[k] = other[rng.randrange(len(other))]
            data = bytearray(b"\n".join(lines))
    return bytes(data[:1 << 16])


def check_output(imp, files):
    for name in ("disturbance.csv", "reference.csv", "recorded.csv"):
        text = files[name]
        assert len(text.encode()) <= imp.formation_py.SERIES_MAX_BYTES
        lines = text.splitlines()
        assert 2 <= len(lines) - 1 <= imp.formation_py.SERIES_MAX_ROWS
        for line in lines[1:]:
            assert all(math.isfinite(float(x)) for x in line.split(",")), (name, line)
    head = files["scenario.yaml"].splitlines()[:3]
    assert head[0].startswith("# Written") and head[1].startswith("# A simulated") and head[2].startswith("name: ")


def test_the_importer_survives_mutated_logs(work):
    imp = load_importer()
    corpus = [p.read_bytes() for p in sorted(CORPUS.glob("*.csv"))]
    assert len(corpus) >= 7
    n = int(os.environ.get("FORMATION_FUZZ_INPUTS", "400"))
    rng = random.Random(int(os.environ.get("FORMATION_FUZZ_SEED", "1")))
    outcomes = {"converted": 0, "refused": 0}
    log = work / "log.csv"
    for k in range(n):
        data = corpus[k] if k < len(corpus) else mutate(rng, rng.choice(corpus), corpus)
        log.write_bytes(data)
        for mass in ("force", "fit", "2.5"):
            try:
                files, printed, warnings = imp.convert(str(log), mass, 0.05)
            except imp.InputError as e:
                message = str(e)
                assert "\n" not in message and (message.startswith(str(log)) or message.startswith("--mass")
                                                or message.startswith("line ")), message
                outcomes["refused"] += 1
                continue
            except Exception:
                (work / ("crash_%d.csv" % k)).write_bytes(data)
                raise
            check_output(imp, files)
            assert all("\n" not in w for w in warnings)
            outcomes["converted"] += 1
    assert outcomes["converted"] > 0 and outcomes["refused"] > 0, outcomes  # both paths exercised
