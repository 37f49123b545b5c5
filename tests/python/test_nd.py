"""gearpi.pi for a d-dimensional case (docs/MODELS.md §8): an NdResult whose moments,
marginals, reliability per mesh and steady-state figures are those of `gearpi pi` on the
same case, read back through `gearpi export` (17 significant digits: the same doubles).
 - the linear oscillator x'' + 0.2 x' + x = xi (type = linear, dof 1: d = 2 on the
   d-dimensional engine, 48 x 48 nodes, h = T/32) with steady=True: the default times
   0, T/4, T/2, 3T/4, T, the figures of `export --what steady`, the variances at the exact
   stationary 0.36 within the split's O(h^2) (1.5 (w h)^2 / 4);
 - C6 (examples/c6.ini, d = 3) on a coarse grid for 2 periods: the moments, every 1-D and
   2-D marginal and the reliability of its mesh.
About 2 s."""
import csv
import io
import unittest

try:
    import numpy as np
    import gearpi
except ImportError:  # the package needs numpy; without it there is nothing to test
    np = None

from gp_testing import TempDirCase, example, cli_sets, run_cli

OSC = """[model]
type = linear
dof  = 1
C = 0.2
K = 1.0
f = 0.0
[noise]
D = 0.144
[initial]
mean = 0.8, -0.3
var  = 0.1, 0.2
[grid]
x1 = -4.2, 4.2, 47
v1 = -4.2, 4.2, 47
[time]
dt  = T/32
end = 2T
output = 2T
"""

C6_SMALL = {"grid.x": "-1.8,3.2,40", "grid.v": "-1.8,1.8,40", "grid.eta": "-0.27,0.27,12",
            "time.dt": "T/32", "time.end": "2T", "time.output": "1T,2T"}


def table(*args, skip=0):
    """The CSV of `gearpi export ARGS`: its header and its numbers (after `skip` text
    columns, given as NaN)."""
    _, out, _ = run_cli("export", *args)
    rows = list(csv.reader(io.StringIO(out)))
    return rows[0], np.array([[np.nan] * skip + [float(x) for x in r[skip:]]
                              for r in rows[1:]])


@unittest.skipIf(np is None, "numpy is not installed")
class Nd(TempDirCase):
    def check_moments(self, r, path):
        head, rows = table(path, "--what", "moments")
        m = r.moments
        self.assertEqual(head, [h for h in head if h in m])
        for j, h in enumerate(head):
            self.assertBits(m[h], rows[:, j], h)

    def check_marginals(self, r, path):
        for k, t in enumerate(r.times):
            tt = repr(float(t))
            for a, ca in enumerate(r.coords):
                _, rows = table(path, "--what", "marginal", "--axes", ca, "--time", tt)
                x, p = r.marginal(ca, k)
                self.assertBits(x, rows[:, 0], ca)
                self.assertBits(p, rows[:, 1], f"p({ca}) at {t}")
                for cb in r.coords[a + 1:]:
                    _, rows = table(path, "--what", "marginal", "--axes", f"{ca},{cb}",
                                    "--time", tt)
                    xa, xb, p2 = r.marginal(f"{ca},{cb}", k)
                    self.assertEqual(p2.shape, (len(xb), len(xa)))
                    self.assertBits(p2.ravel(), rows[:, 2], f"p({ca},{cb}) at {t}")
                    _, _, q2 = r.marginal(f"{cb},{ca}", k)
                    self.assertBits(q2, p2.T, "the pair reversed")

    def test_oscillator_steady(self):
        case_path = self.path("osc.ini")
        with open(case_path, "w") as f:
            f.write(OSC)
        out = self.path("osc.h5")
        run_cli("pi", case_path, "--steady", "-o", out)
        r = gearpi.pi(gearpi.Case(case_path), steady=True, progress=False)
        self.assertIsInstance(r, gearpi.NdResult)
        self.assertEqual((r.d, r.coords), (2, ["x1", "v1"]))
        T = r.period
        self.assertBits(r.times, np.array([0, 8, 16, 24, 32]) * (T / 32), "the steady times")
        self.check_moments(r, out)
        self.check_marginals(r, out)
        head, rows = table(out, "--what", "steady")
        s = r.steady
        self.assertEqual(head, ["periods", "residual", "lambda1", "depth", "fell_back",
                                "stepped_periods"])
        self.assertEqual([s[h] for h in head], [rows[0, 0], rows[0, 1], rows[0, 2],
                                                 rows[0, 3], bool(rows[0, 4]), rows[0, 5]])
        self.assertLessEqual(s["residual"], 1e-10)
        self.assertFalse(s["fell_back"])
        h = T / 32
        for name in ("var_x1", "var_v1"):
            self.assertTrue(np.all(np.abs(r.moments[name] / 0.36 - 1) < 1.5 * h * h / 4), name)
        self.assertEqual(r.reliability(), {})
        # without steady: the case's times, no figures
        p = gearpi.pi(gearpi.Case(case_path), progress=False)
        self.assertIsNone(p.steady)
        self.assertBits(p.times, np.array([2 * T]), "the case's times")

    def test_c6_reliability(self):
        out = self.path("c6.h5")
        run_cli("pi", example("c6.ini"), "-o", out, *cli_sets(C6_SMALL))
        r = gearpi.pi(gearpi.Case(example("c6.ini"), set=C6_SMALL), progress=False)
        self.assertEqual(r.coords, ["x", "v", "eta"])
        self.check_moments(r, out)
        self.check_marginals(r, out)
        head, rows = table(out, "--what", "reliability", skip=1)
        rel = r.reliability()
        self.assertEqual(list(rel), ["mesh"])
        for j, h in enumerate(head[2:], start=2):
            self.assertBits(rel["mesh"][h], rows[:, j], h)
        self.assertBits(rel["mesh"]["t"], rows[:, 1], "t")
        with self.assertRaises(NotImplementedError):
            gearpi.pi(gearpi.Case(example("c6.ini"), set=C6_SMALL), progress=False,
                      checkpoint=self.path("c.ckpt"))


if __name__ == "__main__":
    unittest.main()
