"""The runs: gearpi.pi, mc, compare, det, basin, sweep; each the library calls of the
gearpi command of the same name (docs/PYTHON.md)."""
import os

import numpy as np

from . import _gearpi
from ._case import Case, _sets, _text
from ._progress import Progress
from ._result import Result, Comparison, TIME_TOL_PERIODS
from ._ndresult import NdResult


def _case(case):
    return case if isinstance(case, Case) else Case(case)


def _path(p):
    return None if p is None else os.fspath(p)


def pi(case, steady=False, progress=None, threads=0, checkpoint=None, checkpoint_every=0,
       resume=None, set=None, progress_interval=0.1):
    """Path integration of the case's density (`gearpi pi`): a Result.

    steady=True starts from the periodic steady state (`--steady`: one period with
    outputs at 0, T/4, T/2, 3T/4, T unless time.end or time.output are set).
    checkpoint=FILE keeps the state every checkpoint_every steps (default one period) and
    at a stop (Ctrl-C); resume=FILE continues such a run, bit for bit as one never stopped
    (it goes on checkpointing into FILE; the file is removed when the run completes).
    threads: OpenMP threads (0: all; the numbers do not depend on it). set: more overrides.
    progress: None (a bar on a terminal or in Jupyter), True, False, or a function
    f(stage, done, total, t, mass), called at most every progress_interval seconds (and at
    the end) from the thread that called pi; True from it stops the run (Interrupted).
    A d-dimensional case (docs/MODELS.md §8: C5, C6, type = linear) gives an NdResult
    (steady=True too: the Anderson solve of the period map); checkpoint and resume are the
    program's there.
    """
    case = _case(case)
    sets = _sets(set)
    all_sets = case.sets + sets
    times_given = any(s.split("=", 1)[0].strip() in ("time.end", "time.output")
                      for s in all_sets)
    with Progress(progress, "pi") as cb:
        core = _gearpi.pi(*case._args(sets), progress=cb, threads=threads,
                          checkpoint=_path(checkpoint), checkpoint_every=checkpoint_every,
                          resume=_path(resume), steady=steady, times_given=times_given,
                          interval=progress_interval)
    return NdResult(core) if isinstance(core, dict) else Result(core)


def mc(case, samples=None, seed=None, progress=None, threads=0, checkpoint=None,
       checkpoint_every=0, resume=None, set=None, progress_interval=0.1):
    """Monte Carlo simulation of the case (`gearpi mc`): a Result with standard errors.
    samples and seed override mc.samples and mc.seed; checkpoint / resume as for pi
    (checkpoint_every in blocks, default 16)."""
    case = _case(case)
    extra = list(_sets(set))
    if samples is not None:
        extra.append(f"mc.samples={int(samples)}")
    if seed is not None:
        extra.append(f"mc.seed={int(seed)}")
    with Progress(progress, "mc") as cb:
        core = _gearpi.mc(*case._args(tuple(extra)), progress=cb, threads=threads,
                          checkpoint=_path(checkpoint), checkpoint_every=checkpoint_every,
                          resume=_path(resume), interval=progress_interval)
    return Result(core)


def compare(a, b, time=None):
    """The numbers of `gearpi compare A B [--time TIME]`: a list of Comparison, one per
    output time the results share (within 1e-6 T of A's period), or the one at time."""
    a = a if isinstance(a, Result) else Result(_gearpi.read_h5(os.fspath(a)))
    b = b if isinstance(b, Result) else Result(_gearpi.read_h5(os.fspath(b)))
    tol = TIME_TOL_PERIODS * a.period
    if time is not None:
        t = _gearpi.parse_time(time, a.period) if isinstance(time, str) else float(time)
        ia, ib = a._core.find_frame(t, tol), b._core.find_frame(t, tol)
        if ia < 0 or ib < 0:
            raise KeyError(f"no output time at {time} (t = {t:.10g}, within "
                           f"{TIME_TOL_PERIODS} T) in {'A' if ia < 0 else 'B'}")
        return Comparison(a._core.compare(ia, b._core, ib))
    out = []
    for i, t in enumerate(a.times):
        j = b._core.find_frame(t, tol)
        if j >= 0:
            out.append(Comparison(a._core.compare(i, b._core, j)))
    if not out:
        raise KeyError("the results share no output time")
    return out


class _Record:
    """Attributes from a dict."""

    def __init__(self, d):
        self.__dict__.update(d)

    def __repr__(self):
        return f"<gearpi.{type(self).__name__} {', '.join(sorted(self.__dict__))}>"


class Det(_Record):
    """The deterministic response (`gearpi det`): history = (t, x, v) sampled `samples`
    times per period over [t0, t1], poincare = (k, t, x, v) the stroboscopic section at
    t = kT, states = (t, x, v) at the times asked (or None)."""

    def plot(self, **kw):
        from . import _plot
        return _plot.plot_det(self, **kw)


class Basin(_Record):
    """Domains of attraction (`gearpi basin`): x, v the start states (cell centres), map
    [iv, ix] the attractor id (0 none), attractors (id, period, point, cycle, count,
    fraction), unsettled, escaped, failed counts."""

    def plot(self, **kw):
        from . import _plot
        return _plot.plot_basin(self, **kw)


def det(case, start=None, end=None, samples=100, times=None):
    """The deterministic (noise-free) response from start (x, v; default the initial
    mean) at [time] start to end (default [time] end; a number or "60T")."""
    case = _case(case)
    end = None if end is None else (end if isinstance(end, str) else repr(float(end)))
    times = None if times is None else [t if isinstance(t, str) else repr(float(t))
                                        for t in times]
    return Det(_gearpi.det(*case._args(), start=start, end=end, samples=samples, times=times))


def basin(case, threads=0, transient=None, progress=None):
    """Basins of attraction over the grid box ([basin] nx, nv start states)."""
    case = _case(case)
    with Progress(progress, "basin") as cb:
        d = _gearpi.basin(*case._args(), threads=threads,
                          transient=-1 if transient is None else int(transient), progress=cb)
    return Basin(d)


class Sweep:
    """A sweep (`gearpi sweep`): params, values (one array per parameter), record[name]
    (an array over the points, in index order i2 * n1 + i1; reshape(n2, n1) for two
    parameters), done, status, messages, the deterministic branches det_up / det_down
    [row, value, branch, column] with det_names; save(path), plot()."""

    def __init__(self, core):
        self._core = core
        info, arrays = core.info(), core.arrays()
        self.params, self.values = info["params"], info["values"]
        self.record_names, self.det_names = info["record_names"], info["det_names"]
        self.messages, self.case_name = info["messages"], info["case_name"]
        self.records = arrays["record"]
        self.record = {n: self.records[:, k] for k, n in enumerate(self.record_names)}
        self.done, self.status = arrays["done"], arrays["status"]
        self.evaluations = arrays["evaluations"]  # times each point was computed
        self.det_up, self.det_down = arrays["det_up"], arrays["det_down"]

    def save(self, path):
        """Write the sweep file (HDF5, the layout of `gearpi sweep -o`)."""
        self._core.save(os.fspath(path))

    def plot(self, quantity=None, ax=None, **kw):
        """The frequency response, as `gearpi plot SWEEP.h5` draws it: the random mean ±
        RMS over the periodic solutions' range, swept up and down, and the RMS of x; or
        one record quantity (e.g. "p_separated") against the first parameter."""
        from . import _plot
        return _plot.plot_sweep(self, quantity=quantity, ax=ax, **kw)

    def __repr__(self):
        return (f"<gearpi.Sweep {' x '.join(self.params)}: {len(self.records)} points, "
                f"{int(np.sum(self.done))} done>")


def _values(v):
    if isinstance(v, str):
        return v
    return ", ".join(repr(float(x)) for x in np.asarray(v, dtype=float).ravel())


def sweep(case, param=None, values=None, param2=None, values2=None, threads=0, progress=None,
          out=None, restart=False, set=None, **options):
    """The random frequency response over param (e.g. "model.omega") at values (an array,
    or "0.5:1.5:0.01"), and optionally param2 x values2 (`gearpi sweep`). options are the
    other sweep keys (steady=0, search_nx=16, ...: docs/SWEEP.md); the case file's [sweep]
    section is read too. out=FILE keeps the sweep in FILE after every point and continues
    a sweep already there (restart=True starts over). A Sweep."""
    case = _case(case)
    keys = []
    for k, v in (("param", param), ("values", values), ("param2", param2),
                 ("values2", values2)):
        if v is not None:
            keys.append(f"{k}={_values(v) if k.startswith('values') else v}")
    keys += [f"{k}={_text(v)}" for k, v in options.items()]
    with Progress(progress, "sweep") as cb:
        core = _gearpi.sweep(*case._args(_sets(set)), keys, threads=threads, progress=cb,
                             out=_path(out), restart=restart)
    return Sweep(core)


def load_sweep(path):
    """Read a sweep file (`gearpi sweep -o`, Sweep.save)."""
    return Sweep(_gearpi.read_sweep(os.fspath(path)))
