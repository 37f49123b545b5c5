"""The figures of `make demo` from Python (docs/PYTHON.md): case C3b (docs/MODELS.md §2.2,
Omega = 0.75, two coexisting periodic solutions): the basins of attraction (50 x 36 start
states), the density at 30T by path integration (spline, 100 x 72 cells) and by Monte
Carlo (1e6 samples), their comparison, and the joint, marginal and basin figures.

    PYTHONPATH=build/python python3 examples/python/demo.py [OUTDIR]   (default out/python)
"""
import os
import sys

import matplotlib
matplotlib.use("Agg")  # files, no window

import gearpi  # noqa: E402

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
out = sys.argv[1] if len(sys.argv) > 1 else "out/python"
os.makedirs(out, exist_ok=True)
case = gearpi.Case(os.path.join(root, "examples", "c3b.ini"))

print("-- deterministic attractors and their basins (50 x 36 start states)")
basin = gearpi.basin(case.with_set({"basin.nx": 50, "basin.nv": 36}))
for a in basin.attractors:
    print(f"  attractor {a['id']}: period {a['period']}T at {a['point']}, "
          f"{100 * a['fraction']:.1f}% of the start states")

print("-- path integration, spline, 100 x 72 cells, to 30T")
grid = {"pi.scheme": "spline", "grid.x": "-1.8,3.2,100", "grid.v": "-1.8,1.8,72",
        "display.nx": 100, "display.nv": 72}
r = gearpi.pi(case.with_set(grid))
print("-- Monte Carlo, 1e6 samples, to 30T")
m = gearpi.mc(case, samples=1_000_000)

c = gearpi.compare(r, m, time="30T")
print(f"-- at 30T: joint L1 {c.joint['l1']:.4g} (Monte Carlo noise floor "
      f"{c.joint['l1_noise']:.4g}), Hellinger {c.joint['hellinger']:.4g}; "
      f"mean x {c.a['mean_x']:.6g} (PI) {c.b['mean_x']:.6g} (MC)")

marks = [tuple(p) for a in basin.attractors for p in a["cycle"]]
figures = {
    "c3b-joint.png": r.plot("30T", kind="joint", marks=marks),
    "c3b-marginals.png": r.plot("30T", kind="marginals", other=m),
    "basin-map.png": basin.plot(),
}
for name, fig in figures.items():
    fig.savefig(os.path.join(out, name), dpi=110)
    print(os.path.join(out, name))
