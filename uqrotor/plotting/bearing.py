"""Figures of bearing results: journal locus and coefficients against speed."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_bearing_sweep"]


def plot_bearing_sweep(points, bearing, path=None):
    """Journal locus (x/c, y/c) in the clearance circle and K, B (Lund frame) vs speed.

    Parameters
    ----------
    points : list of OperatingPoint
    bearing : JournalBearing
    path : str, optional
        Write the figure there (PNG/PDF by extension); the Figure is returned either way.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    c = bearing.radial_clearance
    rpm = np.array([op.speed_rpm for op in points])
    xy = np.array([op.position for op in points]) / c
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    ax = axes[0]
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(t), np.sin(t), "k-", lw=0.8, label="clearance circle")
    ax.plot(xy[:, 0], xy[:, 1], "o-", ms=4, label="equilibrium locus")
    for k in (0, len(points) - 1):
        ax.annotate(f"{rpm[k]:.0f} rpm", xy[k], textcoords="offset points", xytext=(5, 5),
                    fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel("x / c (horizontal)")
    ax.set_ylabel("y / c (up)")
    ax.set_title("journal centre locus (load downward)")
    ax.legend(loc="upper right", fontsize=8)
    for ax, letter, title in ((axes[1], "K", "stiffness K c / W"),
                              (axes[2], "B", "damping B c Omega / W")):
        for comp in ("xx", "xy", "yx", "yy"):
            vals = [op.dimensionless[letter + comp] for op in points]
            style = "s--" if comp == "yx" else "o-"  # B_yx = B_xy: keep both visible
            ax.plot(rpm, vals, style, ms=3, label=letter + comp)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("speed [rpm]")
        ax.set_title(f"{title} (Lund frame: x along the load)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(str(bearing), fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
