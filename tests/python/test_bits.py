"""The package gives the program's numbers bit for bit: the same case run by `gearpi pi`,
`gearpi mc`, `gearpi det`, `gearpi basin`, `gearpi sweep` and `gearpi compare`, and by
gearpi.pi, mc, det, basin, sweep and compare, compared double for double (small grids,
a few seconds in all)."""
import csv
import unittest

import numpy as np

import gearpi
from gp_testing import TempDirCase, example, small_sets, cli_sets, run_cli


class Bits(TempDirCase):
    def test_pi_schemes(self):
        for scheme in ("closed-form", "spline"):
            with self.subTest(scheme=scheme):
                sets = small_sets(pi__scheme=scheme)
                out = self.path(f"{scheme}.h5")
                run_cli("pi", example("c3a.ini"), "-o", out, *cli_sets(sets))
                r = gearpi.pi(gearpi.Case(example("c3a.ini"), set=sets), progress=False)
                cli = gearpi.load(out)
                self.assertResultsBits(r, cli)
                self.assertEqual(r.case_text, cli.case_text)
                self.assertSame(r.reliability()["period"], cli.reliability()["period"])
                # the Result saved and read back: the same again
                r.save(self.path("again.h5"))
                self.assertResultsBits(gearpi.load(self.path("again.h5")), cli)

    def test_pi_steady(self):
        sets = small_sets(pi__scheme="spline")
        del sets["time.end"], sets["time.output"]  # the default steady times: one period
        out = self.path("steady.h5")
        run_cli("pi", example("c3a.ini"), "--steady", "-o", out, *cli_sets(sets))
        r = gearpi.pi(gearpi.Case(example("c3a.ini"), set=sets), steady=True, progress=False)
        cli = gearpi.load(out)
        self.assertResultsBits(r, cli)
        self.assertEqual(len(r), 5)  # 0, T/4, T/2, 3T/4, T after the start
        # the file keeps the first-passage figures of an absorbing solve only
        keep = [k for k in r.steady if k not in ("survival_ratio", "escape_rate",
                                                   "mean_first_passage", "mean_periods")]
        self.assertSame({k: r.steady[k] for k in keep}, {k: cli.steady[k] for k in keep})
        self.assertEqual(r.warnings, cli.warnings)

    def test_mc_and_compare(self):
        sets = small_sets()
        a, b = self.path("pi.h5"), self.path("mc.h5")
        run_cli("pi", example("c3a.ini"), "-o", a, *cli_sets(sets))
        run_cli("mc", example("c3a.ini"), "-o", b, *cli_sets(sets), "--set", "mc.seed=7")
        case = gearpi.Case(example("c3a.ini"), set=sets)
        m = gearpi.mc(case, seed=7, progress=False)
        self.assertResultsBits(m, gearpi.load(b))
        self.assertEqual(m.samples, 4000)
        # `gearpi compare --csv` prints every number with 17 digits: the same doubles
        _, text, _ = run_cli("compare", a, b, "--csv")
        rows = list(csv.DictReader(text.splitlines()))
        ours = gearpi.compare(gearpi.pi(case, progress=False), m)
        self.assertEqual(len(rows), len(ours))
        for row, c in zip(rows, ours):
            self.assertEqual(float(row["t"]), c.t_a)
            for part, key in (("joint", "l1_joint"), ("x", "l1_x"), ("v", "l1_v")):
                self.assertEqual(float(row[key]), c[part]["l1"], key)
                self.assertEqual(float(row["hellinger_" + part]), c[part]["hellinger"])
                self.assertEqual(float(row["l1_noise_" + part]), c[part]["l1_noise"])
            self.assertEqual(float(row["ks_x"]), c.x["ks"])
            for q, value in c.b.items():
                self.assertEqual(float(row[q + "_b"]), value, q)
                self.assertEqual(float(row[q + "_se_b"]), c.se_b[q], q)
        one = gearpi.compare(a, b, time="2T")
        self.assertSame(one.joint, ours[-1].joint)

    def test_det(self):
        case = gearpi.Case(example("c3a.ini"), set=small_sets())
        out = self.path("det")
        run_cli("det", example("c3a.ini"), "-o", out, "--end", "6T", "--samples", "40",
                *cli_sets(small_sets()))
        d = gearpi.det(case, end="6T", samples=40)
        with open(f"{out}/history.csv") as f:
            h = np.array([[float(x) for x in row] for row in list(csv.reader(f))[1:]])
        for k in range(3):
            self.assertBits(d.history[k], h[:, k], "history")
        with open(f"{out}/poincare.csv") as f:
            p = np.array([[float(x) for x in row] for row in list(csv.reader(f))[1:]])
        self.assertBits(d.poincare[0], p[:, 0].astype(int), "k")
        for k in range(1, 4):
            self.assertBits(d.poincare[k], p[:, k], "section")
        _, text, _ = run_cli("det", example("c3a.ini"), "--times", "2.5T,1T,0.25",
                             *cli_sets(small_sets()))
        s = np.array([[float(x) for x in row.split(",")] for row in text.split()[1:]])
        states = gearpi.det(case, times=["2.5T", "1T", 0.25]).states
        for k in range(3):
            self.assertBits(states[k], s[:, k], "states")

    def test_basin(self):
        sets = small_sets(basin__nx="16", basin__nv="12")
        out = self.path("basin")
        run_cli("basin", example("c3b.ini"), "-o", out, *cli_sets(sets))
        b = gearpi.basin(gearpi.Case(example("c3b.ini"), set=sets), progress=False)
        with open(f"{out}/map.csv") as f:
            m = np.array([[int(x) for x in row] for row in csv.reader(f)])
        self.assertBits(b.map, m, "map")
        with open(f"{out}/attractors.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), len(b.attractors))
        self.assertGreaterEqual(len(rows), 1)
        for row, a in zip(rows, b.attractors):
            self.assertEqual((int(row["id"]), int(row["period"])), (a["id"], a["period"]))
            self.assertEqual((float(row["x"]), float(row["v"])), a["point"])
            self.assertEqual(float(row["fraction"]), a["fraction"])

    def test_sweep(self):
        sets = {"grid.x": "-1.8,3.2,20", "grid.v": "-1.8,1.8,14", "display.nx": "20",
                "display.nv": "14"}
        keys = {"sweep.values": "0.7,0.8,0.9", "sweep.search": "6,4", "sweep.steady_tol": "1e-5"}
        out = self.path("sweep.h5")
        run_cli("sweep", example("c3_sweep.ini"), "-o", out, "-q", *cli_sets(sets),
                *cli_sets(keys))
        s = gearpi.sweep(gearpi.Case(example("c3_sweep.ini"), set=sets),
                         values=[0.7, 0.8, 0.9], search="6,4", steady_tol=1e-5,
                         progress=False)
        cli = gearpi.load_sweep(out)
        self.assertEqual(s.params, ["model.omega"])
        self.assertBits(s.values[0], cli.values[0], "values")
        self.assertBits(s.records, cli.records, "records")
        self.assertBits(s.det_up, cli.det_up, "branches up")
        self.assertBits(s.det_down, cli.det_down, "branches down")
        self.assertTrue(np.all(s.done == 1))
        self.assertTrue(np.all(np.isfinite(s.record["rms_x"])))


if __name__ == "__main__":
    unittest.main()
