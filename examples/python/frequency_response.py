"""The random frequency response of C3 (examples/c3_sweep.ini: the piecewise backlash model
at the noise of C3b) over the mesh frequency Omega, as `gearpi sweep` computes it: the
steady mean and RMS displacement of the random response per Omega over the deterministic
periodic solutions swept up and down (the jump hysteresis around Omega = 0.75), as
`gearpi plot SWEEP.h5` draws it, and the separation probability and rate, with matplotlib.

    PYTHONPATH=build/python python3 examples/python/frequency_response.py [OUTDIR] [VALUES]

VALUES: "a:b:step" (default 0.5:1.5:0.05, the case's; about a minute on 2 cores at the
coarse 30 x 22 grid used here). The sweep is kept in OUTDIR/c3-sweep.h5 after every point:
run again to continue a stopped sweep.
"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gearpi  # noqa: E402

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
out = sys.argv[1] if len(sys.argv) > 1 else "out/python"
values = sys.argv[2] if len(sys.argv) > 2 else "0.5:1.5:0.05"
os.makedirs(out, exist_ok=True)
case = gearpi.Case(os.path.join(root, "examples", "c3_sweep.ini"),
                   set={"grid.x": "-1.8,3.2,30", "grid.v": "-1.8,1.8,22"})
s = gearpi.sweep(case, param="model.omega", values=values,
                 out=os.path.join(out, "c3-sweep.h5"))

fig = s.plot()  # (a) mean ± RMS over the periodic solutions, (b) RMS of x
path = os.path.join(out, "frequency-response.png")
fig.savefig(path, dpi=110)
print(path)
fig, ax = plt.subplots(figsize=(7, 3.8))
w = s.values[0]
ax.plot(w, s.record["p_separated"], "o-", ms=3, label="P(separated)")
ax.plot(w, s.record["rate_separation"] * 2 * 3.141592653589793 / w, "s-", ms=3,
        label="tooth separations per period T = 2 pi / Omega")
ax.set_xlabel("Omega (model.omega)")
ax.legend()
fig.tight_layout()
path = os.path.join(out, "separation.png")
fig.savefig(path, dpi=110)
print(path)
