"""Bad input raises Python exceptions that carry the library's messages, the same text the
program prints after "gearpi CMD: ": the bad case files of tests/cli_robust.sh and
tests/cli_case_errors.sh (file, line and key as attributes), bad overrides, bad result
files; and the interpreter goes on after each."""
import os
import unittest

import gearpi
from gp_testing import TempDirCase, example, small_sets, run_cli

BASE = """[model]
type = piecewise
alpha = 0.1
f0 = 0.4
f1 = 0.1
omega = 0.85
kappa1 = 1.2
kappa2 = 0.8
[noise]
S0 = 0.0009
[initial]
mean = 1.1, 0
var = 0.04, 0.04
[grid]
x = -1.8, 3.2, 50
v = -1.8, 1.8, 36
[time]
dt = T/12
end = 40T
"""


class Errors(TempDirCase):
    def program_message(self, *args):
        """The program's message for args (after "gearpi convert: ")."""
        status, _, err = run_cli(*args, check=False)
        self.assertNotEqual(status, 0)
        line = err.strip().splitlines()[0]
        return line.split(": ", 1)[1]

    def bad_files(self):
        files = {}
        b = bytes(i for _ in range(12) for i in range(1, 256))
        files["bytes.ini"] = b  # line 1 = \001..\011: a syntax error
        files["binary.ini"] = b + bytes(16) + b
        files["empty.ini"] = b""
        for n, text in files.items():
            with open(self.path(n), "wb") as f:
                f.write(text)
        os.mkdir(self.path("directory.ini"))
        files["directory.ini"] = None
        files["missing.ini"] = None
        lines = BASE.splitlines()
        for name, line, repl in (("omega", 6, "omega = -1"), ("alpha", 3, "alpha = x"),
                                 ("mean", 12, "mean = 1.1"), ("grid", 15, "x = 3, 1, 10")):
            text = "\n".join(repl if i + 1 == line else s for i, s in enumerate(lines)) + "\n"
            with open(self.path(name + ".ini"), "w") as f:
                f.write(text)
            files[name + ".ini"] = line
        return files

    def test_case_files(self):
        for name, what in self.bad_files().items():
            path = self.path(name)
            with self.subTest(file=name):
                want = self.program_message("convert", path)
                with self.assertRaises(gearpi.Error) as cm:
                    gearpi.Case(path)
                e = cm.exception
                self.assertEqual(str(e), want)
                self.assertIn(path, str(e))
                self.assertIn(e.status, ("GP_ERR_CASE", "GP_ERR_IO"))
                self.assertIsInstance(e, gearpi.CaseError if e.status == "GP_ERR_CASE"
                                      else gearpi.FileError)
                if isinstance(what, int):  # the line of the bad key, and the key
                    self.assertEqual((e.file, e.line), (path, what))
                    self.assertRegex(e.key, r"^\w+\.\w+$")
                    self.assertIn(e.key, str(e))
                # the same text, from the text itself
                if isinstance(what, int) or name == "bytes.ini":
                    with open(path, "rb") as f:
                        text = f.read()
                    with self.assertRaises(gearpi.CaseError) as cm2:
                        gearpi.Case.from_text(text, name=path)
                    self.assertEqual(str(cm2.exception), want)

    def test_overrides(self):
        for sets in ({"model.omega": "-2"}, {"nosuch.key": "1"}, {"model.omega": "x"},
                     {"pi.scheme": "nosuch"}):
            with self.subTest(sets=sets):
                k, v = next(iter(sets.items()))
                want = self.program_message("convert", example("c3a.ini"), "--set", f"{k}={v}")
                with self.assertRaises(gearpi.CaseError) as cm:
                    gearpi.Case(example("c3a.ini"), set=sets)
                self.assertEqual(str(cm.exception), want)
        # from_dict: the same keys as the file, errors name the dict's line and key
        d = {"model": {"type": "piecewise", "alpha": 0.1, "f0": 0.4, "f1": 0.1,
                       "omega": 0.85, "kappa1": 1.2, "kappa2": 0.8},
             "noise.S0": 0.0009, "initial.mean": (1.1, 0), "initial.var": (0.04, 0.04),
             "grid.x": (-1.8, 3.2, 50), "grid.v": (-1.8, 1.8, 36), "time.dt": "T/12",
             "time.end": "40T"}
        ok = gearpi.Case.from_dict(d)
        self.assertEqual(ok.text, gearpi.Case.from_text(BASE, name="(dict)").text)
        d["model"]["omega"] = -1.0
        with self.assertRaises(gearpi.CaseError) as cm:
            gearpi.Case.from_dict(d)
        self.assertEqual((cm.exception.file, cm.exception.key), ("(dict)", "model.omega"))
        self.assertEqual(cm.exception.line, 6)  # [model], type, alpha, f0, f1, omega

    def test_runs(self):
        case = gearpi.Case(example("c3a.ini"), set=small_sets())
        with self.assertRaises(gearpi.InvalidError):  # the program refuses it too
            gearpi.pi(case, set={"time.dt": "0.123"}, progress=False)
        with self.assertRaises(gearpi.FileError):
            gearpi.pi(case, resume=self.path("missing.ckpt"), progress=False)
        with self.assertRaises(KeyError):
            gearpi.pi(case, progress=False).frame("3T")
        with self.assertRaises(gearpi.CaseError):
            gearpi.sweep(case, param="model.omega", values="1:0:0", progress=False)
        self.assertGreater(len(gearpi.pi(case, progress=False)), 0)  # goes on

    def test_result_files(self):
        good = self.path("good.h5")
        gearpi.pi(gearpi.Case(example("c3a.ini"), set=small_sets()), progress=False).save(good)
        with open(good, "rb") as f:
            data = f.read()
        bad = {"half.h5": data[:len(data) // 2], "four-bytes.h5": data[:4], "empty.h5": b"",
               "text.h5": BASE.encode()}
        for name, text in bad.items():
            with open(self.path(name), "wb") as f:
                f.write(text)
        os.mkdir(self.path("directory.h5"))
        for name in list(bad) + ["directory.h5", "missing.h5"]:
            path = self.path(name)
            with self.subTest(file=name):
                want = self.program_message("export", path, "--what", "moments")
                with self.assertRaises(gearpi.Error) as cm:
                    gearpi.load(path)
                self.assertEqual(str(cm.exception), want)
                with self.assertRaises(gearpi.Error):
                    gearpi.compare(good, path)
        with self.assertRaises(gearpi.FileError):
            gearpi.load(good).save(self.path("no/such/dir/r.h5"))


if __name__ == "__main__":
    unittest.main()
