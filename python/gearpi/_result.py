"""gearpi.Result: the densities, moments and reliability of a path-integration or Monte
Carlo run (the HDF5 result of docs/FORMAT.md in memory). Arrays are numpy views of the
library's buffers (read-only; copy them to change them)."""
import os

import numpy as np

from . import _gearpi

_QUANTITIES = ("mass", "mean_x", "mean_v", "var_x", "cov_xv", "var_v", "back_contact",
               "separated", "drive_contact")
TIME_TOL_PERIODS = 1e-6  # two output times are the same within this many periods (compare)


def frame_or_time(t, n, period):
    """For a result of n frames: (index, None) for t None (the last) or an int frame index,
    else (None, the time t as a number; a string such as "3T/4" parsed with the period)."""
    if t is None:
        return n - 1, None
    if isinstance(t, (int, np.integer)) and not isinstance(t, bool):
        if not -n <= t < n:
            raise IndexError(f"frame {t} of {n}")
        return int(t) % n, None
    return None, _gearpi.parse_time(t, period) if isinstance(t, str) else float(t)


def _quantities(f, se=False):
    s = "_se" if se else ""
    mean, cov, region = f["mean" + s], f["cov" + s], f["region" + s]
    return (f["mass" + s], mean[0], mean[1], cov[0], cov[1], cov[2], region[0], region[1],
            region[2])


class Result:
    """A run's result. r.times, r.moments["mean_x"], r.joint(t), r.marginal("x", t),
    r.reliability(), r.survival(), r.save(path), r.plot()."""

    def __init__(self, core):
        self._core = core
        self._info = core.info()
        self._frames = [None] * self._info["n_frames"]

    # ---- scalars ----
    def __getattr__(self, name):
        info = self.__dict__.get("_info")
        if info is not None and name in info:
            return info[name]
        raise AttributeError(name)

    @property
    def info(self):
        """Every scalar of the result: method, scheme, D, period, dt, display, samples,
        seed, case_text, version, warnings, steady, ..."""
        return dict(self._info)

    @property
    def warnings(self):
        """The run's warnings, one string each."""
        w = self._info["warnings"]
        return [line for line in w.split("\n") if line] if w else []

    @property
    def times(self):
        """The output times (dimensionless; divide by r.period for multiples of T)."""
        return self._core.times()

    def __len__(self):
        return len(self._frames)

    def frame(self, t=None):
        """The frame (a dict of the output time: t, mass, mean, cov, region, joint,
        marginal_x, marginal_v, native, standard errors, reliability) at time t (a number
        or "40T"; None: the last), or of index t if t is an int."""
        return self._frame_at(self.index(t))

    def _frame_at(self, i):
        if self._frames[i] is None:
            self._frames[i] = self._core.frame(i)
        return self._frames[i]

    def index(self, t=None):
        """The index of the output time t (within 1e-6 T; None: the last; an int: itself)."""
        n = len(self._frames)
        if n == 0:
            raise IndexError("the result has no output times")
        k, t = frame_or_time(t, n, self.period)
        if k is not None:
            return k
        i = self._core.find_frame(t, TIME_TOL_PERIODS * self.period)
        if i < 0:
            have = ", ".join(f"{x / self.period:.10g}T" for x in self.times)
            raise KeyError(f"no output time at t = {t:.10g} ({t / self.period:.10g}T); "
                           f"the result has {have}")
        return i

    # ---- densities ----
    @property
    def x(self):
        """Display bin centres along x."""
        nx, _, x_lo, x_hi, _, _ = self.display
        return x_lo + (np.arange(nx) + 0.5) * ((x_hi - x_lo) / nx)

    @property
    def v(self):
        """Display bin centres along v."""
        _, nv, _, _, v_lo, v_hi = self.display
        return v_lo + (np.arange(nv) + 0.5) * ((v_hi - v_lo) / nv)

    def joint(self, t=None):
        """x, v, p: bin centres and the joint density p[iv, ix] on the display bins."""
        return self.x, self.v, self.frame(t)["joint"]

    def marginal(self, axis, t=None):
        """xs, px: the marginal density of axis "x" or "v" at t on the display bins."""
        if axis not in ("x", "v"):
            raise ValueError("axis must be 'x' or 'v'")
        return (self.x if axis == "x" else self.v), self.frame(t)["marginal_" + axis]

    def native(self):
        """x, v, w: the native points of path integration and their quadrature weights."""
        return self._core.native()

    @property
    def history(self):
        """t, mass: the mass in the box after every step (PI) or output (MC)."""
        return self._core.history()

    # ---- moments, reliability ----
    @property
    def moments(self):
        """Per output time: mass, mean_x, mean_v, var_x, cov_xv, var_v, back_contact,
        separated, drive_contact (and the same with _se for Monte Carlo) as arrays, and t."""
        rows = [_quantities(self._frame_at(i)) for i in range(len(self))]
        m = {"t": self.times}
        a = np.array(rows, dtype=float).reshape(len(self), len(_QUANTITIES))
        m.update({q: a[:, k] for k, q in enumerate(_QUANTITIES)})
        if self.method == "mc":
            rows = [_quantities(self._frame_at(i), se=True) for i in range(len(self))]
            a = np.array(rows, dtype=float).reshape(len(self), len(_QUANTITIES))
            m.update({q + "_se": a[:, k] for k, q in enumerate(_QUANTITIES)})
        return m

    def reliability(self):
        """The reliability table of `gearpi pi` / `gearpi mc` (docs/RELIABILITY.md):
        {"t": times, "drive_contact", "separated", "back_contact", "rate_separation",
        "rate_recontact", "rate_back_impact", "mean_back_speed", "rate_wall",
        "mean_wall_speed" (rattle: per wall, shape (n, 2)) as arrays per output time,
        "_se" ones for Monte Carlo, and "period": the same averaged over the last whole
        period with its bounds "period_t"}; None for a result without them."""
        if not self.has_reliability:
            return None

        def table(rels):
            out = {}
            region = np.array([r["region"] for r in rels]).reshape(len(rels), 3)
            out["back_contact"], out["separated"], out["drive_contact"] = region.T
            for k in ("rate_separation", "rate_recontact", "rate_back_impact",
                      "mean_back_speed"):
                out[k] = np.array([r[k] for r in rels])
            for k in ("rate_wall", "mean_wall_speed"):
                out[k] = np.array([r[k] for r in rels]).reshape(len(rels), 2)
            return out

        frames = [self._frame_at(i) for i in range(len(self))]
        t = table([f["reliability"] for f in frames])
        t["t"] = self.times
        if self.method == "mc":
            t.update({k + "_se": v for k, v in table([f["reliability_se"]
                                                      for f in frames]).items()})
        if "period_reliability" in self._info:
            p = {k: v[0] for k, v in table([self._info["period_reliability"]]).items()}
            if self.method == "mc":
                p.update({k + "_se": v[0] for k, v in
                          table([self._info["period_reliability_se"]]).items()})
            t["period"] = p
            t["period_t"] = self._info["period_window"]
        return t

    def survival(self):
        """First passage ([reliability] absorb): {"t", "survival", "first_passage"} (and
        "_se" for Monte Carlo), or None."""
        return self._core.survival()

    # ---- files, figures ----
    def save(self, path):
        """Write the result as HDF5 (atomically), as `gearpi pi -o` does."""
        self._core.save(os.fspath(path))

    def plot(self, t=None, kind="all", other=None, ax=None, **kw):
        """Figures with matplotlib: kind "joint" (the density map), "marginals" (with
        other, e.g. a Monte Carlo result, on top), "moments", "all". Returns the figure."""
        from . import _plot
        return _plot.plot_result(self, t=t, kind=kind, other=other, ax=ax, **kw)

    def __repr__(self):
        return (f"<gearpi.Result {self.method} ({self.scheme}), {len(self)} output times, "
                f"{self.display[0]} x {self.display[1]} bins>")


class Comparison(dict):
    """The numbers of `gearpi compare` at one time: t_a, t_b, resampled, joint / x / v
    distances ({"l1", "hellinger", "ks", "l1_noise"}) and the quantities of each result
    ("a", "b") with their standard errors ("se_a", "se_b"). Also attributes."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def load(path):
    """Read a result file written by `gearpi pi`, `gearpi mc` or Result.save."""
    return Result(_gearpi.read_h5(os.fspath(path)))
