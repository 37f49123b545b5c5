"""No leaks: 1000 runs with a progress callback leave the reference counts of the case,
the callback and the result types where they were, Python's allocations (tracemalloc) and
the process's resident memory within a bound far below what one leaked result per run
would add; arrays keep their Result alive after it is dropped and release it after."""
import gc
import sys
import tracemalloc
import unittest

import numpy as np

import gearpi
from gp_testing import TempDirCase, example

TINY = {"grid.x": "-1.8,3.2,8", "grid.v": "-1.8,1.8,6", "display.nx": "8",
        "display.nv": "6", "time.end": "T/6", "time.output": "T/12,T/6", "mc.samples": "64",
        "mc.dt": "T/24"}


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4  # resident pages of 4 KiB


class Leaks(TempDirCase):
    def setUp(self):
        super().setUp()
        self.case = gearpi.Case(example("c3a.ini"), set=TINY)

    def loop(self, n, fn):
        for _ in range(n):
            fn()
        gc.collect()

    def test_refcounts_1000_runs(self):
        calls = []

        def progress(stage, done, total, t, mass):
            calls.append(done)

        def run():
            r = gearpi.pi(self.case, progress=progress, progress_interval=0)
            r.joint()
            r.moments
            r.reliability()
            m = gearpi.mc(self.case, progress=progress, progress_interval=0)
            gearpi.compare(r, m)

        self.loop(20, run)  # warm up: caches, first allocations
        sets = self.case.sets
        counts = (sys.getrefcount(self.case), sys.getrefcount(progress),
                  [sys.getrefcount(s) for s in sets],
                  sys.getrefcount(gearpi.Result), sys.getrefcount(gearpi._gearpi.Result))
        tracemalloc.start()
        before, rss0 = tracemalloc.take_snapshot(), rss_kib()
        calls.clear()
        self.loop(1000, run)
        after, rss1 = tracemalloc.take_snapshot(), rss_kib()
        tracemalloc.stop()
        self.assertGreaterEqual(len(calls), 2000)  # the callback ran in every run
        self.assertEqual(counts, (sys.getrefcount(self.case), sys.getrefcount(progress),
                                  [sys.getrefcount(s) for s in sets],
                                  sys.getrefcount(gearpi.Result),
                                  sys.getrefcount(gearpi._gearpi.Result)))
        grown = sum(s.size_diff for s in after.compare_to(before, "filename"))
        # one leaked result per run would be 1000 x (two frames of 8 x 6 bins, native
        # points, history: > 2 KiB): > 2 MB; the bounds allow allocator noise only
        self.assertLess(grown - 8 * len(calls), 200_000, "Python allocations grew")
        self.assertLess(rss1 - rss0, 1500, "resident memory grew (KiB)")

    def test_errors_do_not_leak(self):
        def bad():
            try:
                gearpi.Case.from_text("[model]\ntype = nosuch\n")
            except gearpi.CaseError:
                pass
            try:
                gearpi.pi(self.case, set={"time.dt": "0.123"}, progress=False)
            except gearpi.InvalidError:
                pass
        self.loop(20, bad)
        rss0 = rss_kib()
        self.loop(1000, bad)
        self.assertLess(rss_kib() - rss0, 1000)

    def test_views_keep_the_result(self):
        r = gearpi.pi(self.case, progress=False)
        core = r._core
        base = sys.getrefcount(core)  # r and core
        x, v, p = r.joint()
        self.assertIs(p.base, core)  # a view of the result's buffer, no copy
        self.assertFalse(p.flags.writeable)
        self.assertGreater(sys.getrefcount(core), base)  # the views hold it
        copy = np.array(p)
        del r  # the Result and its cached frame go; the view p stays
        gc.collect()
        self.assertEqual(sys.getrefcount(core), base)  # core and p
        self.assertTrue(np.array_equal(p, copy))  # still valid
        del p
        gc.collect()
        self.assertEqual(sys.getrefcount(core), base - 1)  # core only
        b = gearpi.basin(self.case.with_set({"basin.nx": "4", "basin.nv": "3"}), progress=False)
        self.assertEqual(type(b.map.base).__name__, "PyCapsule")  # the library's buffer


if __name__ == "__main__":
    unittest.main()
