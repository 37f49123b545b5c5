#!/usr/bin/python3
"""Benchmark 4 of docs/PERFORMANCE.md, the comparison row: Monte Carlo of C3a
(docs/MODELS.md §2.2) as a vectorised numpy Euler-Maruyama loop over all samples at once,

    x' = v,  v' = f0 + f1 cos(Omega t) - alpha v - kappa(t) g(x) + xi(t),
    g(x) = x - clip(x, -1, 1),  kappa = kappa1 on [kT, kT + T/2), kappa2 after,

D = 2 pi 0.0009 (S0 = r), step T/1000, from the initial Gaussian of C3a. This is the
usual way to write such a simulation in Python (one array operation per term, buffers
reused, numpy's PCG64 normals); it is cruder than gearpi mc (order 1 instead of weak
order 2, no located crossings), so the comparison favours numpy. Prints one line:
    numpy_euler SAMPLES STEPS WALL_S CPU_S SAMPLE_STEPS_PER_WALL_S SAMPLE_STEPS_PER_CPU_S
Run by bench/run.sh with Debian's python3-numpy; not part of the build or the tests.
usage: numpy_euler.py [SAMPLES [STEPS]]"""
import math
import sys
import time

import numpy as np


def main():
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    alpha, f0, f1, omega, kappa1, kappa2 = 0.1, 0.4, 0.1, 0.85, 1.2, 0.8
    D = 2.0 * math.pi * 0.0009
    T = 2.0 * math.pi / omega
    dt = T / 1000.0
    rng = np.random.default_rng(1)
    x = 1.1 + 0.2 * rng.standard_normal(samples)
    v = 0.2 * rng.standard_normal(samples)
    a = np.empty(samples)
    g = np.empty(samples)
    noise = np.empty(samples)
    sq = math.sqrt(D * dt)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        t = k * dt
        kappa = kappa1 if math.fmod(t, T) < 0.5 * T else kappa2
        np.clip(x, -1.0, 1.0, out=g)
        np.subtract(x, g, out=g)              # g(x)
        np.multiply(v, -alpha, out=a)         # a = -alpha v - kappa g + f(t)
        a -= kappa * g
        a += f0 + f1 * math.cos(omega * t)
        rng.standard_normal(out=noise)
        x += dt * v                           # Euler: x with the old v
        v += dt * a
        v += sq * noise
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    if not np.all(np.isfinite(x)):
        print("numpy_euler: the samples are not finite", file=sys.stderr)
        return 1
    n = float(samples) * steps
    print("numpy_euler %d %d %.3f %.3f %.4g %.4g" % (samples, steps, wall, cpu, n / wall, n / cpu))
    return 0


if __name__ == "__main__":
    sys.exit(main())
