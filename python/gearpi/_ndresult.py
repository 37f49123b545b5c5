"""gearpi.NdResult: a d-dimensional path-integration run (docs/MODELS.md §8, docs/NDIM.md)
in memory: per output time the mass, the mean vector and covariance matrix, every 1-D and
2-D marginal and the reliability per mesh, as numpy arrays (copies, owned by the result),
with the names of `gearpi export` for a d-dimensional result."""
import numpy as np

from ._result import TIME_TOL_PERIODS, frame_or_time


class NdResult:
    """r.times, r.coords, r.moments["var_x1"], r.marginal("x1", t), r.marginal("x1,v1", t),
    r.reliability()["mesh1"]["p_drive"], r.steady (the --steady solve's figures or None)."""

    def __init__(self, core):
        self._d = core
        for a in (core["times"], core["mass"], core["mean"], core["cov"]):
            a.setflags(write=False)

    d = property(lambda self: self._d["d"], doc="the dimension")
    coords = property(lambda self: list(self._d["coords"]), doc="coordinate names, in order")
    method = property(lambda self: self._d["method"])
    scheme = property(lambda self: self._d["scheme"])
    model = property(lambda self: self._d["model"])
    period = property(lambda self: self._d["period"], doc="T")
    dt = property(lambda self: self._d["dt"], doc="the step h")
    case_text = property(lambda self: self._d["case_text"])
    times = property(lambda self: self._d["times"], doc="the output times")
    mass = property(lambda self: self._d["mass"], doc="probability in the box, per time")
    mean = property(lambda self: self._d["mean"], doc="[frames][d]")
    cov = property(lambda self: self._d["cov"], doc="[frames][d][d]")

    @property
    def steady(self):
        """What the --steady solve found (periods, residual, lambda1, depth, fell_back,
        stepped_periods), or None."""
        s = self._d["steady"]
        return None if s is None else dict(s)

    def __len__(self):
        return len(self.times)

    def points(self, coord):
        """The grid nodes of a coordinate."""
        return self._d["points"][coord]

    def index(self, t=None):
        """The index of output time t (a number or "3T/4"; within 1e-6 T; None: the last)."""
        k, t = frame_or_time(t, len(self), self.period)
        if k is not None:
            return k
        k = int(np.argmin(np.abs(self.times - t)))
        if abs(self.times[k] - t) > TIME_TOL_PERIODS * self.period:
            raise KeyError(f"no output time at {t:.10g}; the result has "
                           f"{', '.join(f'{x:.10g}' for x in self.times)}")
        return k

    @property
    def moments(self):
        """The columns of `gearpi export --what moments`: t, mass, mean_C, var_C, cov_A_B
        (arrays over the output times)."""
        out = {"t": self.times, "mass": self.mass}
        c = self.coords
        for a, name in enumerate(c):
            out["mean_" + name] = self.mean[:, a]
        for a, name in enumerate(c):
            out["var_" + name] = self.cov[:, a, a]
        for a in range(len(c)):
            for b in range(a + 1, len(c)):
                out[f"cov_{c[a]}_{c[b]}"] = self.cov[:, a, b]
        return out

    def marginal(self, axes, t=None):
        """The 1-D marginal of coordinate "C" (nodes, p) or the 2-D marginal of a pair
        "A,B" (nodes of A, nodes of B, p[iB, iA]) at output time t."""
        k = self.index(t)
        names = [s.strip() for s in axes.split(",")] if isinstance(axes, str) else list(axes)
        c = self.coords
        for n in names:
            if n not in c:
                raise KeyError(f"no coordinate {n!r}; the result has {', '.join(c)}")
        if len(names) == 1:
            return self.points(names[0]), self._d["marginal1"][names[0]][k]
        if len(names) != 2 or names[0] == names[1]:
            raise ValueError("axes: one coordinate or a pair of two")
        a, b = names
        if c.index(a) < c.index(b):
            return self.points(a), self.points(b), self._d["marginal2"][f"{a},{b}"][k]
        return self.points(a), self.points(b), self._d["marginal2"][f"{b},{a}"][k].T

    def reliability(self):
        """Per mesh (mesh1, mesh2; mesh), the columns of `gearpi export --what reliability`
        over the output times: p_drive, p_separated, p_back, rate_separation, ..., and t."""
        return {m: dict(cols, t=self.times) for m, cols in self._d["reliability"].items()}

    def __repr__(self):
        return (f"<gearpi.NdResult {self.model}, d = {self.d} ({', '.join(self.coords)}), "
                f"{len(self)} output times>")
