"""gearpi from Python: the random response of a spur gear pair by path integration, Monte
Carlo and the deterministic response, over the C library libgearpi (docs/PYTHON.md).

    import gearpi
    case = gearpi.Case("examples/c3a.ini", set={"pi.scheme": "spline"})
    r = gearpi.pi(case)                 # a Result: numpy arrays, no copies
    m = gearpi.mc(case, samples=100_000, seed=1)
    gearpi.compare(r, m)                # the numbers of `gearpi compare`

Every run makes the same library calls as the gearpi program, so the numbers are the
program's bit for bit. Errors raise gearpi.Error subclasses with the library's message
(CaseError: file, line and key). Runs release the GIL, show progress (tqdm if installed),
and stop cleanly on Ctrl-C (KeyboardInterrupt), after a checkpoint if one was asked for.
"""
import os as _os

# OpenMP threads that wait by spinning take the processor from threads that another process
# has preempted: on a shared machine a run then takes several times as long. libgomp reads
# its wait policy once, when it is loaded (with the extension, just below), so the package
# chooses passive waiting as the gearpi program does, unless the user chose a policy
# (docs/PERFORMANCE.md, "OpenMP waiting"; docs/PYTHON.md).
if "OMP_WAIT_POLICY" not in _os.environ and "GOMP_SPINCOUNT" not in _os.environ:
    _os.environ["OMP_WAIT_POLICY"] = "passive"

from ._gearpi import (Error, CaseError, InvalidError, FileError, NumericError, OutOfMemory,
                      UnsupportedError, Interrupted, version as __version__)
from ._case import Case
from ._result import Result, Comparison, load
from ._ndresult import NdResult
from ._runs import pi, mc, compare, det, basin, sweep, load_sweep, Det, Basin, Sweep
from . import _gearpi

__all__ = ["Case", "Result", "NdResult", "Comparison", "Det", "Basin", "Sweep", "pi", "mc", "compare",
           "det", "basin", "sweep", "load", "load_sweep", "schemes", "Error", "CaseError",
           "InvalidError", "FileError", "NumericError", "OutOfMemory", "UnsupportedError",
           "Interrupted"]


def schemes():
    """The registered path-integration schemes (pi.scheme), the default first."""
    return _gearpi.schemes()
