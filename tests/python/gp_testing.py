"""What the Python tests share: the paths (GP_SOURCE_DIR, GEARPI: the program, set by
ctest), small overrides of the example cases, the program run into a temporary folder,
and exact comparisons of arrays (NaN equal to NaN)."""
import os
import subprocess
import tempfile
import unittest

import numpy as np

SOURCE = os.environ.get("GP_SOURCE_DIR",
                        os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
GEARPI = os.environ.get("GEARPI", os.path.join(SOURCE, "build", "gearpi"))
EXAMPLES = os.path.join(SOURCE, "examples")

# C3a on a coarse grid for two periods: a few hundredths of a second per run
SMALL = {"grid.x": "-1.8,3.2,24", "grid.v": "-1.8,1.8,18", "display.nx": "24",
         "display.nv": "18", "time.end": "2T", "time.output": "1T,2T", "mc.samples": "4000",
         "mc.dt": "T/200"}


def example(name):
    return os.path.join(EXAMPLES, name)


def small_sets(**more):
    d = dict(SMALL)
    d.update({k.replace("__", "."): v for k, v in more.items()})
    return d


def cli_sets(d):
    args = []
    for k, v in d.items():
        args += ["--set", f"{k}={v}"]
    return args


def run_cli(*args, check=True):
    """The program with args; returns (returncode, stdout, stderr)."""
    p = subprocess.run([GEARPI, *map(str, args)], capture_output=True, text=True,
                       env=dict(os.environ, OMP_WAIT_POLICY="passive"))
    if check and p.returncode != 0:
        raise AssertionError(f"gearpi {' '.join(map(str, args))}: status {p.returncode}: "
                             f"{p.stderr}")
    return p.returncode, p.stdout, p.stderr


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="gearpi-py-")
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)

    def assertBits(self, a, b, what=""):
        """Equal bit for bit: same shape, same doubles (NaN where NaN)."""
        a, b = np.asarray(a), np.asarray(b)
        self.assertEqual(a.shape, b.shape, what)
        if a.dtype.kind == "f":
            same = (a.view(np.uint64) == b.astype(a.dtype).view(np.uint64)) if a.dtype == np.float64 \
                else (a == b)
            self.assertTrue(np.all(same | (np.isnan(a) & np.isnan(b))),
                            f"{what}: differ at {np.argwhere(~same)[:5].tolist()}")
        else:
            self.assertTrue(np.array_equal(a, b), what)

    def assertSame(self, a, b, what=""):
        """Equal values in nested dicts, lists, tuples and arrays, NaN equal to NaN."""
        if isinstance(a, dict):
            self.assertEqual(sorted(a), sorted(b), what)
            for k in a:
                self.assertSame(a[k], b[k], f"{what}.{k}")
        elif isinstance(a, (list, tuple, np.ndarray)):
            self.assertBits(np.asarray(a, dtype=float), np.asarray(b, dtype=float), what)
        elif isinstance(a, float):
            self.assertTrue(a == b or (a != a and b != b), f"{what}: {a!r} != {b!r}")
        else:
            self.assertEqual(a, b, what)

    def assertResultsBits(self, r, s):
        """Two results with the same frames, densities, moments, history, reliability."""
        self.assertEqual(len(r), len(s))
        self.assertBits(r.times, s.times, "times")
        for i in range(len(r)):
            fr, fs = r.frame(i), s.frame(i)
            for k in ("joint", "marginal_x", "marginal_v", "native", "joint_se",
                      "impact_speed", "impact_speed_hi"):
                if fr[k] is None or fs[k] is None:
                    self.assertIs(fr[k], fs[k], k)
                else:
                    self.assertBits(fr[k], fs[k], f"frame {i} {k}")
            for k in ("mass", "mean", "cov", "region", "mass_se", "mean_se", "cov_se"):
                self.assertBits(fr[k], fs[k], f"frame {i} {k}")
            self.assertSame(fr["reliability"], fs["reliability"], "reliability")
        for a, b in zip(r.history, s.history):
            self.assertBits(a, b, "history")
        for k, v in r.moments.items():
            self.assertBits(v, s.moments[k], k)
