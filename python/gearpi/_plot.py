"""Figures with matplotlib (imported only when a plot is asked for): the joint density,
the marginals (PI over MC), moments, time histories and Poincaré sections, basin maps and
the frequency response of a sweep; the figures of `gearpi plot`."""
import numpy as np


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError("gearpi: the figures need matplotlib (python3-matplotlib)") from e
    return plt


def _label(r, t):
    f = r.frame(t)
    return f"t = {f['t'] / r.period:.4g}T"


def plot_joint(r, t=None, ax=None, marks=(), log=False):
    """The joint density p(x, v) as a map on the display bins."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.2))
    x, v, p = r.joint(t)
    nx, nv, x_lo, x_hi, v_lo, v_hi = r.display
    z = np.log10(np.maximum(p, 1e-12)) if log else p
    im = ax.imshow(z, origin="lower", extent=(x_lo, x_hi, v_lo, v_hi), aspect="auto",
                   cmap="viridis", interpolation="nearest")
    ax.figure.colorbar(im, ax=ax, label="log10 p(x, v)" if log else "p(x, v)")
    for mx, mv in marks:
        ax.plot(mx, mv, "w+", ms=10, mew=2)
    for edge in (-1.0, 1.0):  # the backlash edges
        ax.axvline(edge, color="w", lw=0.6, ls=":")
    ax.set_xlabel("x (displacement)")
    ax.set_ylabel("v (velocity)")
    ax.set_title(f"{r.method.upper()} ({r.scheme}), {_label(r, t)}")
    return ax


def plot_marginals(r, t=None, other=None, axes=None, labels=None, log=False):
    """The marginal densities of x and v, with other's (e.g. Monte Carlo) on top."""
    plt = _pyplot()
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    labels = labels or [f"{r.method.upper()} ({r.scheme})",
                        other and f"{other.method.upper()} ({other.scheme})"]
    for ax, axis in zip(axes, ("x", "v")):
        xs, px = r.marginal(axis, t)
        ax.plot(xs, px, lw=1.8, label=labels[0])
        if other is not None:
            t_other = r.frame(t)["t"]
            xo, po = other.marginal(axis, t_other)
            ax.step(xo, po, where="mid", lw=1.0, label=labels[1])
        if log:
            ax.set_yscale("log")
        ax.set_xlabel(axis)
        ax.set_ylabel(f"p({axis})")
        ax.legend()
        ax.set_title(f"marginal of {axis}, {_label(r, t)}")
    return axes


def plot_moments(r, axes=None):
    """Mean and variance of x and the region probabilities over the output times."""
    plt = _pyplot()
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    m = r.moments
    tT = m["t"] / r.period
    axes[0].plot(tT, m["mean_x"], "o-", label="E x")
    axes[0].plot(tT, m["var_x"], "s-", label="var x")
    axes[0].set_xlabel("t / T")
    axes[0].legend()
    for q in ("drive_contact", "separated", "back_contact"):
        axes[1].plot(tT, m[q], "o-", label=q)
    axes[1].set_xlabel("t / T")
    axes[1].set_ylabel("probability")
    axes[1].legend()
    return axes


def plot_result(r, t=None, kind="all", other=None, ax=None, marks=(), log=False):
    plt = _pyplot()
    if kind == "joint":
        return plot_joint(r, t, ax=ax, marks=marks, log=log).figure
    if kind == "marginals":
        return plot_marginals(r, t, other=other, axes=ax, log=log)[0].figure
    if kind == "moments":
        return plot_moments(r, axes=ax)[0].figure
    if kind != "all":
        raise ValueError("kind: 'joint', 'marginals', 'moments' or 'all'")
    fig = plt.figure(figsize=(11, 7.5))
    grid = fig.add_gridspec(2, 2)
    plot_joint(r, t, ax=fig.add_subplot(grid[0, 0]), marks=marks, log=log)
    plot_marginals(r, t, other=other,
                   axes=[fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 0])], log=log)
    ax = fig.add_subplot(grid[1, 1])
    h_t, h_m = r.history
    ax.plot(h_t / r.period, h_m)
    ax.set_xlabel("t / T")
    ax.set_ylabel("mass in the box")
    fig.tight_layout()
    return fig


def plot_det(d, axes=None):
    """The time history x(t) and the phase plot with the Poincaré section."""
    plt = _pyplot()
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    t, x, v = d.history
    axes[0].plot(t / d.period, x, lw=0.8)
    axes[0].set_xlabel("t / T")
    axes[0].set_ylabel("x")
    axes[1].plot(x, v, lw=0.5, color="0.6")
    _, _, px, pv = d.poincare
    axes[1].plot(px, pv, "r.", ms=4, label="Poincaré section (t = kT)")
    axes[1].set_xlabel("x")
    axes[1].set_ylabel("v")
    axes[1].legend()
    return axes[0].figure


def plot_basin(b, ax=None):
    """The basin map: each start state coloured by the attractor it reaches."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.2))
    x, v = b.x, b.v
    hx, hv = (x[1] - x[0]) / 2 if len(x) > 1 else 0.5, (v[1] - v[0]) / 2 if len(v) > 1 else 0.5
    cmap = plt.get_cmap("tab10", max(len(b.attractors) + 1, 2))
    ax.imshow(b.map, origin="lower", extent=(x[0] - hx, x[-1] + hx, v[0] - hv, v[-1] + hv),
              aspect="auto", cmap=cmap, vmin=-0.5, vmax=cmap.N - 0.5, interpolation="nearest")
    for a in b.attractors:
        cx, cv = zip(*a["cycle"])
        ax.plot(cx, cv, "k*", ms=10)
        ax.annotate(f"{a['id']}: period {a['period']}T, {100 * a['fraction']:.1f}%",
                    a["point"], color="k", xytext=(5, 5), textcoords="offset points")
    ax.set_xlabel("x(t0)")
    ax.set_ylabel("v(t0)")
    ax.set_title("basins of attraction")
    return ax.figure


def _branches(s, column):
    """The deterministic branches' column over the first row, swept up and down: a list of
    (direction, branch, values with NaN where the branch is not periodic)."""
    c = s.det_names.index(column)
    out = []
    for det, name in ((s.det_up, "up"), (s.det_down, "down")):
        status = det[0, :, :, 0]
        y = np.where(status != 0, det[0, :, :, c], np.nan)
        out += [(name, b, y[:, b]) for b in range(y.shape[1]) if np.any(np.isfinite(y[:, b]))]
    return out


def plot_sweep(s, quantity=None, ax=None):
    """The frequency response as `gearpi plot SWEEP.h5` draws it (the first row of a
    two-parameter sweep): (a) the random mean with a band of +- its RMS over the range
    [x_min, x_max] of the deterministic periodic solutions swept up and down; (b) the RMS
    of x about the mean, random (total, and its random part sd_x) against the periodic
    solutions. quantity (a record name) draws that one alone, on ax."""
    plt = _pyplot()
    n1 = len(s.values[0])
    w = s.values[0]
    rec = {k: v[:n1] for k, v in s.record.items()}
    style = {"up": dict(color="k", ls="-"), "down": dict(color="#d62728", ls="--")}
    if quantity is not None:
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.2))
        ax.plot(w, rec[quantity], "o-", ms=3, label=f"random: {quantity}")
        ax.set_xlabel(s.params[0])
        ax.set_ylabel(quantity)
        ax.legend()
        return ax.figure
    fig, (a, b) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    a.fill_between(w, rec["mean_x"] - rec["rms_x"], rec["mean_x"] + rec["rms_x"],
                   color="#1f77b4", alpha=0.25, label="random: mean ± RMS")
    a.plot(w, rec["mean_x"], "o-", ms=3, color="#1f77b4", label="random: mean")
    seen = set()
    for col in ("x_min", "x_max"):
        for name, _, y in _branches(s, col):
            a.plot(w, y, lw=1.3, label=None if name in seen else f"periodic, swept {name}: "
                   "min, max", **style[name])
            seen.add(name)
    for edge in (-1.0, 1.0):
        a.axhline(edge, color="0.5", lw=0.7, ls=":")
    a.set_ylabel("displacement x")
    a.set_title("(a) random mean ± RMS over the range of the periodic solutions", fontsize=10)
    a.legend(fontsize=8)
    b.plot(w, rec["rms_x"], "o-", ms=3, lw=2, color="#1f77b4", label="random: RMS")
    b.plot(w, rec["sd_x"], ":", lw=1.2, color="#1f77b4", label="random part (sd)")
    seen = set()
    for name, _, y in _branches(s, "x_rms"):
        b.plot(w, y, "o" if name == "up" else "s", ms=4, mfc="none" if name == "down" else None,
               color=style[name]["color"], label=None if name in seen else f"periodic, {name}")
        seen.add(name)
    b.set_xlabel(s.params[0])
    b.set_ylabel("RMS of x")
    b.set_title("(b) RMS about the mean: random (total and random part) and periodic",
                fontsize=10)
    b.legend(fontsize=8)
    fig.tight_layout()
    return fig
