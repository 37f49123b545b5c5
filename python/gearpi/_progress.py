"""Progress of long runs: a tqdm bar when tqdm is installed (tqdm.auto: a widget in
Jupyter), else one plain line on stderr. The library calls back at most ten times a
second, from the thread that holds the run only."""
import sys

_UNITS = {"pi": "steps", "mc": "blocks", "steady": "periods", "basin": "starts",
          "branches": "values", "sweep": "points"}


def _interactive():
    if "ipykernel" in sys.modules:  # Jupyter
        return True
    return hasattr(sys.stderr, "isatty") and sys.stderr.isatty()


class Bar:
    """The callback (stage, done, total, t, mass) of a run; close() ends the line."""

    def __init__(self, label):
        self.label, self.stage, self.bar, self.plain = label, None, None, False
        try:
            from tqdm.auto import tqdm
            self.tqdm = tqdm
        except ImportError:
            self.tqdm = None

    def __call__(self, stage, done, total, t, mass):
        if stage != self.stage:
            self._end()
            self.stage = stage
            if self.tqdm is not None:
                desc = f"gearpi {stage}" if stage == self.label else f"gearpi {self.label}: {stage}"
                self.bar = self.tqdm(total=total, desc=desc,
                                     unit=" " + _UNITS.get(stage, "units"), leave=False)
        if self.bar is not None:
            if total != self.bar.total:
                self.bar.total = total
            self.bar.update(done - self.bar.n)
            if mass == mass:  # not NaN
                self.bar.set_postfix(t=f"{t:.4g}", mass=f"{mass:.6f}")
        else:
            extra = f", mass {mass:.6f}" if mass == mass else ""
            name = stage if stage == self.label else f"{self.label}: {stage}"
            sys.stderr.write(f"\r\033[Kgearpi {name} {done} of {total}{extra}")
            sys.stderr.flush()
            self.plain = True

    def _end(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        if self.plain:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()
            self.plain = False

    def close(self):
        self._end()


class Progress:
    """progress=: None (a bar where someone watches: a terminal or Jupyter), True (a bar),
    False (none), or a function f(stage, done, total, t, mass) that may return True to stop
    the run (gearpi.Interrupted) or raise."""

    def __init__(self, progress, label):
        self.bar = None
        if progress is None:
            progress = _interactive()
        if callable(progress):
            self.callback = progress
        elif progress:
            self.bar = Bar(label)
            self.callback = self.bar
        else:
            self.callback = None

    def __enter__(self):
        return self.callback

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        return False
