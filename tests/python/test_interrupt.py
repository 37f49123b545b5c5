"""Interrupt and resume: a run stopped by its progress callback (gearpi.Interrupted) or by
SIGINT (KeyboardInterrupt, as Ctrl-C) leaves its checkpoint, the interpreter goes on, and
the run resumed from the checkpoint gives the bits of a run never stopped (path
integration and Monte Carlo)."""
import os
import signal
import threading
import unittest

import gearpi
from gp_testing import TempDirCase, example, small_sets


class Interrupt(TempDirCase):
    def setUp(self):
        super().setUp()
        self.case = gearpi.Case(example("c3a.ini"), set=small_sets(time__end="4T",
                                                                    time__output="2T,4T"))

    def stop_after(self, n, calls):
        def progress(stage, done, total, t, mass):
            calls.append((stage, done, total))
            return done >= n
        return progress

    def test_pi_callback_stop_and_resume(self):
        whole = gearpi.pi(self.case, progress=False)
        ck = self.path("pi.ckpt")
        calls = []
        with self.assertRaises(gearpi.Interrupted) as cm:
            gearpi.pi(self.case, checkpoint=ck, checkpoint_every=5,
                      progress=self.stop_after(17, calls), progress_interval=0)
        self.assertIn("stopped at", str(cm.exception))
        self.assertEqual(calls[-1][1], 17)
        self.assertLess(calls[-1][1], calls[-1][2])  # stopped before the end
        self.assertTrue(os.path.exists(ck))
        resumed = gearpi.pi(self.case, resume=ck, progress=False)
        self.assertResultsBits(resumed, whole)
        self.assertFalse(os.path.exists(ck))  # removed once the run completed, as the program

    def test_pi_steady_resume(self):
        sets = {"pi.scheme": "spline", "time.end": "3T", "time.output": "1T,3T"}
        whole = gearpi.pi(self.case, steady=True, set=sets, progress=False)
        ck = self.path("steady.ckpt")
        with self.assertRaises(gearpi.Interrupted):
            gearpi.pi(self.case, steady=True, set=sets, checkpoint=ck, checkpoint_every=4,
                      progress=lambda stage, done, total, t, m: stage == "pi" and done >= 20,
                      progress_interval=0)
        resumed = gearpi.pi(self.case, steady=True, set=sets, resume=ck, progress=False)
        self.assertResultsBits(resumed, whole)
        self.assertEqual(resumed.steady["residual"], whole.steady["residual"])

    def test_mc_callback_stop_and_resume(self):
        sets = {"mc.samples": "20000"}  # 20 blocks of 1024
        whole = gearpi.mc(self.case, set=sets, progress=False)
        ck = self.path("mc.ckpt")
        with self.assertRaises(gearpi.Interrupted):
            gearpi.mc(self.case, set=sets, checkpoint=ck, checkpoint_every=2,
                      progress=self.stop_after(6, []), progress_interval=0, threads=1)
        self.assertTrue(os.path.exists(ck))
        resumed = gearpi.mc(self.case, set=sets, resume=ck, progress=False)
        self.assertResultsBits(resumed, whole)

    def test_ctrl_c(self):
        """SIGINT while the run holds no GIL (sent 50 ms after its first progress report):
        KeyboardInterrupt at the next report, a checkpoint written, and the resumed run
        equal to an uninterrupted one."""
        case = self.case.with_set({"time.end": "160T", "time.output": "80T,160T"})
        ck = self.path("ctrl-c.ckpt")
        timers, reports = [], []

        def progress(stage, done, total, t, mass):
            reports.append(done)
            if not timers:
                timers.append(threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)))
                timers[0].start()
        try:
            with self.assertRaises(KeyboardInterrupt):
                gearpi.pi(case, checkpoint=ck, checkpoint_every=12, progress=progress)
        finally:
            for t in timers:
                t.cancel()
        self.assertLess(reports[-1], 160 * 12)  # stopped before the end
        self.assertTrue(os.path.exists(ck))
        resumed = gearpi.pi(case, resume=ck, progress=False)
        self.assertResultsBits(resumed, gearpi.pi(case, progress=False))

    def test_sweep_continues_its_file(self):
        """A sweep stopped after its first point keeps it in its file; called again it
        computes the rest only, and the records equal those of a sweep never stopped."""
        case = gearpi.Case(example("c3_sweep.ini"), set={"grid.x": "-1.8,3.2,16",
                                                         "grid.v": "-1.8,1.8,12"})
        keys = dict(values=[0.7, 0.9], search="4,3", steady_tol=1e-5)
        whole = gearpi.sweep(case, progress=False, **keys)
        out = self.path("sweep.h5")
        with self.assertRaises(gearpi.Interrupted):
            gearpi.sweep(case, out=out, **keys,
                         progress=lambda stage, done, total, t, m: stage == "sweep" and done >= 1)
        part = gearpi.load_sweep(out)
        self.assertEqual(list(part.done), [1, 0])
        rest = gearpi.sweep(case, out=out, progress=False, **keys)
        self.assertEqual(list(rest.evaluations), [1, 1])  # point 0 came from the file
        self.assertBits(rest.records, whole.records, "records")
        self.assertBits(gearpi.load_sweep(out).records, whole.records, "file")

    def test_exception_in_callback(self):
        def bad(stage, done, total, t, mass):
            raise ValueError("from the callback")
        with self.assertRaisesRegex(ValueError, "from the callback"):
            gearpi.pi(self.case, progress=bad, progress_interval=0)
        with self.assertRaisesRegex(ValueError, "from the callback"):
            gearpi.basin(self.case.with_set({"basin.nx": "8", "basin.nv": "6"}), threads=1,
                         progress=bad)
        self.assertEqual(len(gearpi.pi(self.case, progress=False)), 2)


if __name__ == "__main__":
    unittest.main()
