"""gearpi.Case: a case as the gearpi program reads it (docs/CASEFILE.md)."""
import os

from . import _gearpi


def _text(value):
    """A case-file value: numbers exactly (repr), lists joined by commas, flags 1/0."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(_text(v) for v in value)
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return _text(value.tolist())
    return str(value)


def _sets(set):
    """--set overrides from a dict {"section.key": value} or "section.key=value" strings."""
    if set is None:
        return ()
    if isinstance(set, str):
        return (set,)
    if isinstance(set, dict):
        return tuple(f"{k}={_text(v)}" for k, v in set.items())
    return tuple(str(s) for s in set)


class Case:
    """A case: a case file (or text, or dict) with its --set overrides, read and checked.

    Case(path, set={"pi.scheme": "spline", "model.omega": 0.8}) reads path as
    `gearpi ... --set` does; a bad case raises CaseError naming the file, the line and the
    key (e.file, e.line, e.key). The case is immutable: with_set() makes a new one.
    """

    def __init__(self, path, set=None):
        path = os.fspath(path)
        sets = _sets(set)
        info = _gearpi.case_load(path, sets)  # the program's reader and messages
        with open(path, "rb") as f:
            source = f.read()
        self._init(source, path, sets, info)

    def _init(self, source, name, sets, info):
        self._source, self._name, self._sets, self._info = source, name, tuple(sets), info

    @classmethod
    def from_text(cls, text, name="(text)", set=None):
        """A case from the text of a case file (str or bytes); name stands for the file."""
        source = text.encode() if isinstance(text, str) else bytes(text)
        sets = _sets(set)
        case = cls.__new__(cls)
        case._init(source, name, sets, _gearpi.case_parse(source, name, sets))
        return case

    @classmethod
    def from_dict(cls, d, name="(dict)", set=None):
        """A case from a dict of sections, {"model": {"type": "piecewise", ...}, ...}, or
        of "section.key" entries, {"model.type": "piecewise", ...}: the keys of the case
        file, no file needed. Messages name the line of the text made from it."""
        sections = {}
        for k, v in d.items():
            if isinstance(v, dict):
                sections.setdefault(k, {}).update(v)
            else:
                section, _, key = k.partition(".")
                if not key:
                    raise ValueError(f"case key '{k}': expected section.key")
                sections.setdefault(section, {})[key] = v
        lines = []
        for section, keys in sections.items():
            lines.append(f"[{section}]")
            lines.extend(f"{k} = {_text(v)}" for k, v in keys.items())
        return cls.from_text("\n".join(lines) + "\n", name, set)

    def with_set(self, set=None, **keys):
        """The same case with more overrides (later ones win); keys may be given as
        section__key=value too."""
        more = _sets(set) + _sets({k.replace("__", "."): v for k, v in keys.items()})
        case = Case.__new__(Case)
        sets = self._sets + more
        case._init(self._source, self._name, sets,
                   _gearpi.case_parse(self._source, self._name, sets))
        return case

    # what the runs hand to the library: the source, its name and the overrides
    def _args(self, extra=()):
        return self._source, self._name, self._sets + tuple(extra)

    @property
    def text(self):
        """The canonical case text after the overrides (what `gearpi case` prints)."""
        return self._info["text"]

    @property
    def name(self):
        return self._info["name"]

    @property
    def path(self):
        return self._name

    @property
    def sets(self):
        return self._sets

    @property
    def period(self):
        """The period T of the model (dimensionless time)."""
        return self._info["period"]

    @property
    def model(self):
        return self._info["model"]

    @property
    def outputs(self):
        """The output times of [time] output."""
        return list(self._info["outputs"])

    @property
    def info(self):
        """The case's main values: model, period, D, times, grid, display, mc options."""
        return dict(self._info)

    def time(self, t):
        """A time: a number, or text such as "40T", "T/12", "3T/4" (multiples of T)."""
        if isinstance(t, str):
            return _gearpi.parse_time(t, self.period)
        return float(t)

    def __repr__(self):
        sets = f", set={list(self._sets)!r}" if self._sets else ""
        return f"gearpi.Case({self._name!r}{sets})"
