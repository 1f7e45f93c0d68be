"""Figures of the virtual test rig (paper Fig. 4B): force against crosshead displacement, loading and
unloading, the machine's jumps at fixed displacement, the hysteresis loop shaded; the shapes at the
force peaks (:func:`curvefold.viz.states.plot_states`).

Drawn off screen (matplotlib's Agg canvas), like every curvefold figure.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from curvefold.io._paths import output_path
from curvefold.studies.rig import RigPath

__all__ = ["plot_force_displacement"]

DPI = 150
COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")


def plot_force_displacement(
    path_png: str | os.PathLike[str],
    samples: Sequence[tuple[str, RigPath]],
    title: str,
    *,
    shade: bool = True,
) -> Path:
    """F–u curves of one or more samples on one axes, saved as a 150 dpi PNG.

    Per sample (a label and its :class:`~curvefold.studies.rig.RigPath`): the loading path solid, the
    unloading path dotted (as in the paper's Fig. 4B), the machine's jumps at fixed u as thin vertical
    lines with a marker at the force before each, the snap-backs traced through (equilibria the machine
    jumps over) thin and dashed, and the area between loading and unloading shaded (the loop's area is
    the work the machine does over the cycle, which the snaps dissipate).

    Raises:
        ValueError: on a bad path or no samples.
    """
    target = output_path(path_png, [".png"])
    if not samples:
        raise ValueError("plot_force_displacement needs at least one sample")
    fig = Figure(figsize=(7.5, 4.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for k, (label, path) in enumerate(samples):
        color = COLORS[k % len(COLORS)]
        visited = path.visited()
        if not visited:
            raise ValueError(f"sample {label!r} has no equilibrium to draw")
        u = np.array([p.u for p in visited])
        f = np.array([p.force for p in visited])
        loading = np.array([p.direction == "load" for p in visited])
        if shade and (~loading).any():
            ax.fill(u, f, color=color, alpha=0.12, lw=0)
        # each leg of the path as one line: solid while loading, dotted while unloading
        start = 0
        for i in range(1, len(visited) + 1):
            if i == len(visited) or loading[i] != loading[start]:
                stop = min(i + 1, len(visited))
                ax.plot(
                    u[start:stop],
                    f[start:stop],
                    color=color,
                    ls="-" if loading[start] else ":",
                    lw=1.8,
                    label=label if start == 0 else None,
                )
                start = i
        _plot_traced(ax, path, color)
        for s in path.snaps:
            ax.plot([s.u, s.u_after], [s.force_before, s.force_after], color=color, lw=0.8)
            ax.plot([s.u], [s.force_before], marker="v" if s.direction == "load" else "^", color=color, ms=6)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("crosshead displacement u [mm]")
    ax.set_ylabel("force F [N] (compression > 0)")
    ax.set_title(title, fontsize=11)
    handles, labels = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="0.3", ls="-", lw=1.8),
        Line2D([], [], color="0.3", ls=":", lw=1.8),
        Line2D([], [], color="0.3", ls="--", lw=0.7),
        Line2D([], [], color="0.3", marker="v", ls="none"),
    ]
    labels += ["loading", "unloading", "snap-back traced (not visited)", "snap (jump at fixed u)"]
    ax.legend(handles, labels, fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(target, dpi=DPI)
    return target


def _plot_traced(ax, path: RigPath, color: str) -> None:
    """The traced, not visited, equilibria: one thin dashed line per run of consecutive ones, joined to
    the visited point before the run."""
    run: list = []
    previous = None
    for p in path.points:
        if not p.visited:
            if not run and previous is not None:
                run.append(previous)
            run.append(p)
            continue
        if run:
            ax.plot([q.u for q in run], [q.force for q in run], color=color, ls="--", lw=0.7, alpha=0.7)
            run = []
        previous = p
    if run:
        ax.plot([q.u for q in run], [q.force for q in run], color=color, ls="--", lw=0.7, alpha=0.7)
