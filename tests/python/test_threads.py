"""Threads behave: runs release the GIL (another Python thread runs meanwhile), two runs in
two threads at once give the bits of the same runs one after the other, and the progress
callback is called only on the thread that holds its run, never on an OpenMP worker."""
import threading
import time
import unittest

import gearpi
from gp_testing import TempDirCase, example, small_sets


class Threads(TempDirCase):
    def test_concurrent_runs(self):
        cases = [gearpi.Case(example("c3a.ini"), set=small_sets(pi__scheme=s))
                 for s in ("closed-form", "spline")]
        serial = [gearpi.pi(c, progress=False) for c in cases]
        serial_mc = gearpi.mc(cases[0], progress=False)
        out, seen, errors = [None, None, None], [set(), set(), set()], []

        def work(i):
            def progress(stage, done, total, t, mass):
                seen[i].add(threading.get_ident())
            try:
                if i < 2:
                    out[i] = gearpi.pi(cases[i], progress=progress, progress_interval=0)
                else:
                    out[i] = gearpi.mc(cases[0], progress=progress, progress_interval=0)
                seen[i].discard(threading.get_ident())  # what is left: another thread
            except BaseException as e:  # reported below
                errors.append(e)
        threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(errors, [])
        for r, s in zip(out, serial + [serial_mc]):
            self.assertResultsBits(r, s)
        self.assertEqual(seen, [set(), set(), set()])  # only the run's own thread called

    def test_gil_released(self):
        """A thread counting in Python gets on while a run computes."""
        case = gearpi.Case(example("c3a.ini"), set=small_sets(pi__scheme="spline",
                                                               time__end="6T"))
        count, stop = [0], threading.Event()

        def counter():
            while not stop.is_set():
                count[0] += 1
                time.sleep(0.001)
        t = threading.Thread(target=counter)
        t.start()
        before = count[0]
        gearpi.pi(case, progress=False, progress_interval=10)
        during = count[0] - before
        stop.set()
        t.join()
        # With the GIL held through the run the counter could not run at all (at most the
        # iteration under way when the run took the GIL: 1). Released, it runs every
        # millisecond or so of a run of a few tenths of a second, whatever the load:
        # a count, not a timing.
        self.assertGreaterEqual(during, 3)

if __name__ == "__main__":
    unittest.main()
