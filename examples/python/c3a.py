"""Case C3a (docs/MODELS.md §2.2) by path integration from Python, the run of
`gearpi pi examples/c3a.ini -o c3a.h5`: the same library calls, the same numbers, the same
time but for the interpreter's start-up (docs/PYTHON.md, "Speed").

    PYTHONPATH=build/python python3 examples/python/c3a.py [RESULT.h5]
"""
import os
import sys

import gearpi

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
r = gearpi.pi(gearpi.Case(os.path.join(root, "examples", "c3a.ini")))
if len(sys.argv) > 1:
    r.save(sys.argv[1])
m = r.moments
print(f"C3a at t = {m['t'][-1] / r.period:.6g}T: mass {m['mass'][-1]:.9f}, mean x "
      f"{m['mean_x'][-1]:.6g}, var x {m['var_x'][-1]:.6g}, P(separated) "
      f"{m['separated'][-1]:.4f}; wall {r.wall_seconds:.2f} s")
