"""formation: RBF-BSMC formation control of quadrotors in Python.

The C++ library and formation_sim's program level, with the same numbers as the command line
(Bui & Phung, "Radial Basis Function Neural Networks for Formation Control of Unmanned Aerial
Vehicles", Robotica 2024, and its baselines). docs/python.md describes it.

Program level::

    import formation
    sc = formation.load_scenario("config/scenario1.yaml")   # the strict loader; ScenarioError
    sc.gains.rbf.a = 0.1                                    # or sc["gains.rbf.a"] = 0.1
    result = formation.run(sc)                              # GIL released, Ctrl-C stops it
    result.summary["rmse_settled"]                          # summary.csv as numpy arrays
    result.traces("rbf_bsmc", 1)["position"]                # (N, 3); also x, y, z, ex, ... columns

Library level: UavModel(controller) / model.make_data(...) / step(model, data, reference, wind, t),
with QuadrotorParams, PlantOptions, the gains, the leader trajectories, follower_reference and Wind.

The controller apart from the vehicle: Vehicle(scenario, uav) (step, state, measured, reference),
Controller(scenario, name, uav) (position, attitude), fly(scenario, controller, uav) for a
formation.Controller (in C++, formation.run's bits) or your own controller in Python;
formation.rotorpy for RotorPy (github.com/spencerfolk/rotorpy).
"""
import ast as _ast
import copy as _copy
import keyword as _keyword
import re as _re
import warnings as _warnings

import numpy as _np

from ._core import *  # noqa: F401,F403
from ._core import __version__  # noqa: F401
from . import _core

__all__ = [n for n in dir(_core) if not n.startswith("_")] + [
    "UavModel", "UavData", "to_dataframe", "ScenarioKey", "ScenarioArray"]


def UavModel(controller="rbf_bsmc", derive=True, **fields):
    """The closed-loop model of one UAV flown by `controller` (one of known_controllers(): rbf_bsmc,
    bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob), every parameter at its default (paper Tables 1-2), then the
    given fields (vehicle, plant, attitude, position, dt, ground, sensors). Its values left to be
    derived (the robust estimators' bandwidth, the robust attitude loop's) are filled by
    model.make_data(...) before it builds the data, as formation_sim does, unless derive=False
    (then call derive_defaults(model) yourself, or the robust estimators never learn)."""
    try:
        cls = _core.model_types[controller]
    except (KeyError, TypeError):
        raise ValueError("unknown controller %r (known: %s)" % (controller, ", ".join(_core.model_types))) from None
    if not isinstance(derive, bool):
        raise TypeError("UavModel: derive must be True or False, got %s" % type(derive).__name__)
    model = cls()
    for k, v in fields.items():
        setattr(model, k, v)
    model.auto_derive = derive
    if fields:
        model.validate()  # ValueError naming the scenario key, as make_data and step raise
    return model


def UavData(model, initial=None, seed=1):
    """model.make_data(initial, seed): the data of one UAV (state, controller memory)."""
    return model.make_data(initial, seed)


def to_dataframe(columns):
    """A pandas DataFrame of a dict of columns (summary, traces, batch tables). Needs pandas,
    which the module itself never requires. The (N, 3) arrays of Result.traces are left out
    (their numbers are the per-axis columns)."""
    import pandas  # noqa: PLC0415

    return pandas.DataFrame({k: v for k, v in columns.items() if _np.ndim(v) <= 1})


# ---- repr / to_dict of the library structs (their fields are listed in _fields) ------------------
def _fields_repr(self):
    parts = []
    for f in type(self)._fields:
        v = getattr(self, f)
        if hasattr(v, "tolist"):
            v = v.tolist()
        parts.append("%s=%r" % (f, v))
    return "%s(%s)" % (type(self).__name__, ", ".join(parts))


def _fields_dict(self):
    out = {}
    for f in type(self)._fields:
        v = getattr(self, f)
        out[f] = v.to_dict() if hasattr(type(v), "_fields") else v
    return out


for _name in dir(_core):
    _cls = getattr(_core, _name)
    if isinstance(_cls, type) and "_fields" in _cls.__dict__:
        _cls.__repr__ = _fields_repr
        _cls.to_dict = _fields_dict


# ---- attribute-style scenario access: scenario.gains.rbf.a = 0.1 -----------------------------------
def _attribute_key(name):
    """A Python attribute name as a scenario key: `lambda_` is the key `lambda`."""
    return name[:-1] if name.endswith("_") and _keyword.iskeyword(name[:-1]) else name.rstrip("_")


def _key_names(keys):
    """Scenario keys as attribute names (for dir and Tab completion): `lambda` is `lambda_`."""
    return [k + "_" if _keyword.iskeyword(k) else k for k in keys if k.isidentifier() or _keyword.iskeyword(k)]


def _is_numeric(value):
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return isinstance(value, list) and len(value) > 0 and all(_is_numeric(v) for v in value)


class ScenarioArray(_np.ndarray):
    """A numeric list of a scenario (formation.offsets, leader.center, a wind amplitude, ...) as a
    read-only float64 numpy array. Item assignment on it, `sc.formation.offsets[1] = [0, 1, 2]`,
    sets the key (validated by the loader, as every edit) and then updates the array; anything
    else that would write into it (views of it, in-place arithmetic) raises, so it never differs
    from the scenario silently. Arithmetic on it gives plain numpy arrays."""

    def __new__(cls, values, scenario=None, key=None):
        a = _np.array(values, dtype=float).view(cls)
        a._scenario, a._key = scenario, key
        a.flags.writeable = False
        return a

    def __array_finalize__(self, obj):
        self._scenario = None
        self._key = None

    def __array_wrap__(self, obj, context=None):
        return obj.view(_np.ndarray) if isinstance(obj, _np.ndarray) else obj

    def __getitem__(self, index):
        return self.view(_np.ndarray)[index]

    def __setitem__(self, index, value):
        if self._scenario is None:  # a copy (copy.copy, pickle): an ordinary array
            _np.ndarray.__setitem__(self, index, value)
            return
        new = _np.array(self, dtype=float)
        new[index] = value
        self._scenario.set(self._key, new)
        self.flags.writeable = True
        try:
            _np.ndarray.__setitem__(self, index, value)
        finally:
            self.flags.writeable = False

    def __reduce__(self):  # a plain array: the link to the scenario does not travel
        return _np.array, (self.view(_np.ndarray).copy(),)

    def __copy__(self):
        return self.view(_np.ndarray).copy()

    def __deepcopy__(self, memo):
        return self.view(_np.ndarray).copy()


class ScenarioKey:
    """A dotted prefix of a Scenario's keys (a mapping or a list of the file): attributes and
    items read and set the keys below it (scenario.gains.rbf.a reads get("gains.rbf.a");
    assigning sets it and validates; scenario.wind[0].amplitude). Numeric lists read as
    ScenarioArray, mappings and other lists as ScenarioKey, single values as they are.
    dir() lists the keys below; a missing one is an AttributeError (hasattr works). copy.copy
    gives another view of the same scenario, copy.deepcopy one of a copy of the scenario."""

    __slots__ = ("_scenario", "_key")

    def __init__(self, scenario, key):
        object.__setattr__(self, "_scenario", scenario)
        object.__setattr__(self, "_key", key)

    def _child(self, name):
        return "%s.%s" % (self._key, name)

    def __getattr__(self, name):
        if name.startswith("_"):  # dunder and private names are never keys (copy, pickle, IPython)
            raise AttributeError(name)
        try:
            return _scenario_item(self._scenario, self._child(_attribute_key(name)))
        except KeyError:
            raise AttributeError("no key %r in the scenario" % self._child(_attribute_key(name))) from None

    def __setattr__(self, name, value):
        if name.startswith("_"):
            raise AttributeError("%r: scenario keys do not start with '_'" % name)
        self._scenario.set(self._child(_attribute_key(name)), value)

    def __delattr__(self, name):
        self._scenario.unset(self._child(_attribute_key(name)))

    def _index(self, index):
        if isinstance(index, bool):
            raise TypeError("a scenario key's index is an int or a str, not a bool")
        if isinstance(index, int) and index < 0:
            value = self.value()
            if isinstance(value, list):
                index += len(value)
        return index

    def __getitem__(self, index):
        key = self._child(self._index(index))
        try:
            return _scenario_item(self._scenario, key)
        except KeyError:
            if isinstance(index, int):
                raise IndexError("no item %s in the scenario list %r" % (index, self._key)) from None
            raise

    def __setitem__(self, index, value):
        self._scenario.set(self._child(self._index(index)), value)

    def __delitem__(self, index):
        self._scenario.unset(self._child(self._index(index)))

    def __len__(self):
        return len(self.value())

    def __iter__(self):
        value = self.value()
        if isinstance(value, dict):
            return iter(value)
        return (self[i] for i in range(len(value)))

    def __contains__(self, item):
        return item in self.value()  # a mapping's keys, a list's items

    def __eq__(self, other):
        if isinstance(other, ScenarioKey):
            return self.value() == other.value()
        return self.value() == other

    __hash__ = None

    def __dir__(self):
        return sorted(set(_key_names(self._scenario.keys(self._key))) | {"value", "keys"})

    def keys(self):
        """The keys directly below (a mapping's; empty for a list)."""
        return self._scenario.keys(self._key)

    def value(self):
        """The value under this key (nested dicts and lists)."""
        return self._scenario.get(self._key)

    def __copy__(self):
        return ScenarioKey(self._scenario, self._key)

    def __deepcopy__(self, memo):
        return ScenarioKey(_copy.deepcopy(self._scenario, memo), self._key)

    def __reduce__(self):
        return ScenarioKey, (self._scenario, self._key)

    def __repr__(self):
        return "<formation.ScenarioKey %s = %r>" % (self._key, self.value())


class _BuilderKey(ScenarioKey):
    """The keys `leader` and `wind`, also callable as the methods leader() and wind(): calling
    them builds the trajectory or the wind (deprecated: use leader_trajectory() and
    wind_model())."""

    __slots__ = ()
    _builders = {"leader": "leader_trajectory", "wind": "wind_model"}

    def __call__(self):
        new = self._builders[self._key]
        _warnings.warn("Scenario.%s() is now Scenario.%s() (scenario.%s is the key)" % (self._key, new, self._key),
                       DeprecationWarning, stacklevel=2)
        return getattr(self._scenario, new)()

    def __copy__(self):
        return _BuilderKey(self._scenario, self._key)

    def __deepcopy__(self, memo):
        return _BuilderKey(_copy.deepcopy(self._scenario, memo), self._key)

    def __reduce__(self):
        return _BuilderKey, (self._scenario, self._key)


def _scenario_item(scenario, key):
    value = scenario.get(key)
    if key in _BuilderKey._builders:
        return _BuilderKey(scenario, key)
    if _is_numeric(value) and isinstance(value, list):
        try:
            return ScenarioArray(value, scenario, key)
        except ValueError:  # a ragged list of lists
            return ScenarioKey(scenario, key)
    if isinstance(value, (dict, list)):
        return ScenarioKey(scenario, key)
    return value


_scenario_attributes = {n for n in dir(_core.Scenario) if not n.startswith("__")}


def _scenario_getattr(self, name):
    if name.startswith("_"):
        raise AttributeError(name)
    try:
        return _scenario_item(self, _attribute_key(name))
    except KeyError:
        raise AttributeError("no key or attribute %r in the scenario" % name) from None


def _scenario_setattr(self, name, value):
    key = _attribute_key(name)
    if name.startswith("_") or (name in _scenario_attributes and key not in self.keys()):
        raise AttributeError("%r is a read-only attribute of Scenario; scenario keys are set with set()" % name)
    self.set(key, value)


def _scenario_delattr(self, name):
    self.unset(_attribute_key(name))


def _scenario_dir(self):
    return sorted(set(object.__dir__(self)) | set(_key_names(self.keys())))


_core.Scenario.__getattr__ = _scenario_getattr
_core.Scenario.__setattr__ = _scenario_setattr
_core.Scenario.__delattr__ = _scenario_delattr
_core.Scenario.__dir__ = _scenario_dir


# ---- signatures: inspect.signature and help() for the compiled functions ---------------------------
def _outside_quotes(text):
    """(index, character, bracket depth after it) of each character of `text` outside quotes
    (the quotes' own marks left out)."""
    depth, quote = 0, None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote and text[i - 1] != "\\":
                quote = None
        elif ch in "'\"":
            quote = ch
        else:
            if ch in "([{":
                depth += 1
            elif ch in ")]}":
                depth -= 1
            yield i, ch, depth


def _split_top(text, sep=","):
    """`text` split at `sep` outside brackets and quotes."""
    parts, start = [], 0
    for i, ch, depth in _outside_quotes(text):
        if depth == 0 and ch not in "([{)]}" and text.startswith(sep, i):
            parts.append(text[start:i])
            start = i + len(sep)
    parts.append(text[start:])
    return parts


def _parenthesised(text):
    """What is inside the parentheses `text` starts with (brackets and quotes skipped), or None."""
    for i, ch, depth in _outside_quotes(text):
        if depth == 0 and ch in ")]}":
            return text[1:i]
    return None


def _literal(text):
    try:
        _ast.literal_eval(text)
        return True
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return False


def _text_signature(name, line, method):
    """The text signature `(a, b=1)` of pybind11's signature line `name(a: T, b: U = 1) -> R`,
    or None (an overload set, or a default that is not a literal)."""
    if not line.startswith(name + "("):
        return None
    inner = _parenthesised(line[len(name):])
    if inner is None:
        return None
    params = []
    for i, p in enumerate(x.strip() for x in _split_top(inner) if x.strip()):
        if p.startswith("*"):
            params.append(p.split(":")[0])
            continue
        name_part, _, rest = p.partition(":")
        pieces = _split_top(rest, " = ")
        pname = name_part.strip()
        if i == 0 and method and pname == "self":
            params.append("self")  # not `$self`: a pybind11 function's __self__ is its record, so
            continue               # inspect would take a `$self` as already bound
        if not pname.isidentifier():
            return None
        if len(pieces) > 1:
            default = pieces[1].strip()
            if not _literal(default):
                return None
            params.append("%s=%s" % (pname, default))
        else:
            params.append(pname)
    if method and params and params[0] == "self" and len(params) > 1 and not params[1].startswith("*"):
        params.insert(1, "/")
    return "(%s)" % ", ".join(params)


def _add_text_signature(function, name, method):
    name = getattr(function, "__name__", name)  # the doc starts with the function's own name
    doc = function.__doc__
    if not doc or getattr(function, "__text_signature__", None):
        return
    first, _, rest = doc.partition("\n")
    if first.endswith("(*args, **kwargs)") and rest.startswith("Overloaded function."):
        sig = "(self, /, *args, **kwargs)" if method else "(*args, **kwargs)"
    else:
        sig = _text_signature(name, first, method)
    if sig is None:
        return
    typed = _re.sub(r"\bformation\._core\.", "", first)
    _core._set_internal_doc(function, "%s%s\n--\n\n%s\n%s" % (name, sig, typed, rest))


def _add_text_signatures():
    for fname in dir(_core):
        obj = getattr(_core, fname)
        if type(obj).__name__ == "builtin_function_or_method" and not fname.startswith("_"):
            _add_text_signature(obj, fname, False)
        elif isinstance(obj, type) and obj.__module__ == "formation._core":
            for aname, attr in list(vars(obj).items()):
                kind = type(attr).__name__
                if kind == "instancemethod":
                    _add_text_signature(attr.__func__, aname, True)
                elif kind == "staticmethod" and type(attr.__func__).__name__ == "builtin_function_or_method":
                    _add_text_signature(attr.__func__, aname, False)


_add_text_signatures()
del _name, _cls

from . import rotorpy  # noqa: E402  (the RotorPy adapters; RotorPy itself is imported only when used)


# ---- the flight viewer: the run's 3-D replay inline in Jupyter (docs/viewer.md) ----------
class FlightView:
    """The 3-D replay of a run (scripts/flight_view.py's page): shown inline by Jupyter (an
    iframe), `html` the self-contained page, `save(path)` writes it."""

    def __init__(self, html, height=640):
        self.html = html
        self.height = int(height)

    def _repr_html_(self):
        import html as _html
        return ('<iframe srcdoc="%s" style="width:100%%;height:%dpx;border:1px solid #ccc" '
                'sandbox="allow-scripts"></iframe>' % (_html.escape(self.html, quote=True), self.height))

    def save(self, path):
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.html)

    def __repr__(self):
        return "<formation.FlightView: %.2f MB of HTML; save(path) writes it>" % (len(self.html) / 1e6)


def view(result_or_folder, height=640):
    """The flight viewer of a formation.run Result or of an output folder of formation_sim
    (a path): a FlightView, which Jupyter shows inline. The same page as
    `scripts/flight_view.py RESULTS_DIR` and `formation_sim --view` (docs/viewer.md)."""
    import os
    import tempfile
    from . import _flight_view
    if isinstance(result_or_folder, (str, bytes, os.PathLike)):
        folder = os.fsdecode(result_or_folder)
        if not os.path.isdir(folder):
            raise FileNotFoundError("formation.view: no such folder: %s" % folder)
        try:
            return FlightView(_flight_view.html(_flight_view.load(folder)), height)
        except _flight_view.InputError as e:
            raise ValueError("formation.view: %s" % e) from None
    if not hasattr(result_or_folder, "write"):
        raise TypeError("formation.view: expected a formation.Result or an output folder, got %s"
                        % type(result_or_folder).__name__)
    with tempfile.TemporaryDirectory(prefix="formation-view-") as tmp:
        result_or_folder.write(tmp)
        return FlightView(_flight_view.html(_flight_view.load(tmp)), height)


def _result_show(self, height=640):
    """Shows the run's 3-D replay inline in Jupyter (formation.view(self)); returns None."""
    try:
        from IPython.display import display
    except ImportError:
        raise RuntimeError("Result.show() needs IPython (a Jupyter notebook); "
                           "formation.view(result).save('flight.html') writes the page") from None
    display(view(self, height))


Result.show = _result_show  # noqa: F405  (Result is the compiled part's)
__all__ += ["FlightView", "view"]
