"""Figures of a rotation study (the paper's Figs. 2E, 3A and 3B, and two diagnostics) from plain records.

The inputs are plain dicts (no curvefold types), so results loaded back from a CSV or JSON file plot the
same as those of a fresh run:

* ``rows``: one dict per equilibrium on the physical path, in path order, with keys ``direction``
  ("load"/"unload"), ``branch`` (str), ``phi_deg``, ``energy``, ``stretching``, ``bending`` (N·mm),
  ``moment`` (N·mm/rad, may be NaN), ``y``, ``z`` (mm, the handle's displacement) and
  ``negative_eigenvalues`` (int). Each function reads only the keys it needs.
* ``jumps``: dicts with ``phi_from_deg``, ``phi_to_deg``, ``from_branch``, ``to_branch``,
  ``energy_before``, ``energy_after``, ``direction``.
* ``stable_states``: dicts with ``phi_deg``, ``energy``, ``branch`` (optionally ``y``, ``z``).

Colour always means the branch (:func:`branch_colors`, the same in every figure), line style the
direction: loading solid with filled markers, unloading dashed with open markers.

Figures are drawn off screen like :mod:`curvefold.viz.states` (a ``Figure`` on an Agg canvas, no
pyplot state) and saved at 150 dpi.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from curvefold.io._paths import output_path

__all__ = [
    "BRANCH_COLORS",
    "branch_colors",
    "plot_branch_catalogue",
    "plot_branches_3d",
    "plot_energy_split",
    "plot_energy_vs_rotation",
    "plot_handle_trace",
    "plot_moment",
]

Record = dict[str, Any]

DPI = 150
SUFFIXES = [".png", ".pdf", ".svg"]
BRANCH_COLORS = {"0": "tab:gray", "1": "tab:blue", "1'": "tab:orange", "2": "tab:green"}
# Colours for other branch names: tab10 without the ones the named branches use.
_SPARE_COLORS = ["tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
COLORMAP = "viridis"
COMPONENT_STYLE = {  # energy split: colours kept clear of the branch colours
    "energy": {"color": "black", "linestyle": "-", "label": r"total $U = U_S + U_B$"},
    "stretching": {"color": "tab:red", "linestyle": "--", "label": r"stretching $U_S$"},
    "bending": {"color": "tab:purple", "linestyle": "-.", "label": r"bending $U_B$"},
    "crease": {"color": "tab:olive", "linestyle": ":", "label": r"crease springs $U_C$"},
}
DIRECTION_STYLE = {
    "load": {"linestyle": "-", "filled": True, "label": "loading"},
    "unload": {"linestyle": "--", "filled": False, "label": "unloading"},
}
_DIRECTIONS = {"load": "load", "loading": "load", "unload": "unload", "unloading": "unload"}

PHI_LABEL = r"rotation $\varphi$ [°]"
ENERGY_LABEL = "energy [N·mm]"
LABEL_SIZE = 12
TICK_SIZE = 10
LEGEND_SIZE = 9
TITLE_SIZE = 13

_ROW_KEYS = ("direction", "branch", "phi_deg")
_JUMP_KEYS = (
    "phi_from_deg",
    "phi_to_deg",
    "from_branch",
    "to_branch",
    "energy_before",
    "energy_after",
    "direction",
)
_STABLE_KEYS = ("phi_deg", "energy", "branch")


def branch_colors(names: Iterable[str]) -> dict[str, str]:
    """A colour per branch name: fixed ones for "0", "1", "1'", "2", the rest of tab10 for others.

    Other names get the spare tab10 colours in sorted order (cycling when there are more than six), so
    every figure drawn from the same rows colours the branches alike.
    """
    colors = {}
    others = sorted({str(name) for name in names} - BRANCH_COLORS.keys())
    for name in {str(name) for name in names} & BRANCH_COLORS.keys():
        colors[name] = BRANCH_COLORS[name]
    for i, name in enumerate(others):
        colors[name] = _SPARE_COLORS[i % len(_SPARE_COLORS)]
    return colors


def plot_energy_vs_rotation(
    path_png: str | os.PathLike[str],
    rows: Sequence[Record],
    jumps: Sequence[Record] = (),
    stable_states: Sequence[Record] = (),
    title: str = "",
) -> Path:
    """Total energy against the handle angle, per branch, with the snaps and the stable states (Fig. 2E).

    Each uninterrupted stretch of one branch in one direction is a marker line (colour: branch; loading
    solid and filled, unloading dashed and open); the physical path joins all rows in order as a thin
    black dotted line; each jump is an arrow from (φ_from, energy before) to (φ_to, energy after); each
    stable state is a large star labelled with its angle. Rows with negative eigenvalues (unstable) are
    crossed out.

    Returns:
        The written path.

    Raises:
        ValueError: on a bad path, no rows or an unknown direction.
        KeyError: naming a missing key.
    """
    target = output_path(path_png, SUFFIXES)
    rows = _checked(rows, "rows", (*_ROW_KEYS, "energy"), needed=True)
    jumps = _checked(jumps, "jumps", _JUMP_KEYS)
    stable_states = _checked(stable_states, "stable_states", _STABLE_KEYS)
    colors = _colors(rows, jumps, stable_states)
    phi, energy = _column(rows, "phi_deg"), _column(rows, "energy")

    fig, ax = _figure((8.0, 5.5))
    _draw_branches(ax, rows, phi, energy, colors)
    ax.plot(phi, energy, color="black", linestyle=":", linewidth=0.9, zorder=4)
    unstable = np.array([int(row.get("negative_eigenvalues", 0) or 0) > 0 for row in rows])
    if unstable.any():
        ax.plot(phi[unstable], energy[unstable], "x", color="tab:red", markersize=8, mew=1.5, zorder=6)
    _draw_jump_arrows(ax, jumps)
    _draw_stable_stars(ax, stable_states, colors, "phi_deg", "energy")
    _style(ax, PHI_LABEL, ENERGY_LABEL, title)
    styles = [
        *_direction_handles(rows),
        Line2D([], [], color="black", linestyle=":", linewidth=0.9, label="physical path"),
    ]
    if jumps:
        styles.append(_arrow_handle("snap (jump)"))
    if stable_states:
        styles.append(_star_handle())
    if unstable.any():
        styles.append(
            Line2D(
                [], [], color="tab:red", marker="x", linestyle="none", label="unstable (negative eigenvalue)"
            )
        )
    _two_legends(ax, _branch_handles(colors), styles)
    return _save(fig, target)


def plot_branch_catalogue(
    path_png: str | os.PathLike[str],
    branch_rows: Sequence[Record],
    path_rows: Sequence[Record] = (),
    jumps: Sequence[Record] = (),
    title: str = "",
) -> Path:
    """Every traced branch's energy against the handle angle, with the physical path over it (Fig. 2E).

    ``branch_rows``: one dict per point of the branch catalogue, in order along each branch, with keys
    ``branch`` (the curve's name), ``fold_state`` ("0", "1", "1'", "2"), ``phi_deg``, ``energy`` and
    ``negative_eigenvalues``. Colour is the fold state, line style the stability (solid stable, dotted
    unstable); the physical path (``path_rows``) is the thin black dashed line and each jump an arrow.

    Returns:
        The written path.
    """
    target = output_path(path_png, SUFFIXES)
    branch_rows = _checked(branch_rows, "branch_rows", ("branch", "fold_state", "phi_deg", "energy"), True)
    path_rows = _checked(path_rows, "path_rows", (*_ROW_KEYS, "energy"))
    jumps = _checked(jumps, "jumps", _JUMP_KEYS)
    colors = branch_colors([str(r["fold_state"]) for r in branch_rows])
    fig, ax = _figure((8.0, 5.5))
    curves: dict[str, list[Record]] = {}
    for r in branch_rows:
        curves.setdefault(r["branch"], []).append(r)
    for points in curves.values():
        for a, b in itertools.pairwise(points):
            unstable = (
                int(a.get("negative_eigenvalues", 0) or 0) > 0
                or int(b.get("negative_eigenvalues", 0) or 0) > 0
            )
            ax.plot(
                [a["phi_deg"], b["phi_deg"]],
                [a["energy"], b["energy"]],
                color=colors[str(b["fold_state"])],
                linestyle=":" if unstable else "-",
                linewidth=1.2 if unstable else 2.2,
            )
    if path_rows:
        ax.plot(
            _column(path_rows, "phi_deg"),
            _column(path_rows, "energy"),
            color="black",
            linestyle="--",
            linewidth=0.8,
            zorder=4,
        )
    _draw_jump_arrows(ax, jumps)
    _style(ax, PHI_LABEL, ENERGY_LABEL, title)
    styles = [
        Line2D([], [], color="black", linewidth=2.2, label="stable"),
        Line2D([], [], color="black", linestyle=":", linewidth=1.2, label="unstable"),
    ]
    if path_rows:
        styles.append(Line2D([], [], color="black", linestyle="--", linewidth=0.8, label="physical path"))
    if jumps:
        styles.append(_arrow_handle("snap (jump)"))
    _two_legends(ax, _branch_handles(colors), styles)
    return _save(fig, target)


def plot_handle_trace(path_png: str | os.PathLike[str], rows: Sequence[Record], title: str = "") -> Path:
    """The handle's y–z trace along the physical path, points coloured by energy (Fig. 3A).

    Points are joined in path order by a thin grey line; loading points are circles, unloading points
    triangles; the first point is marked "start". Equal aspect, so the trace has its true shape.

    Returns:
        The written path.

    Raises:
        ValueError: on a bad path, no rows or an unknown direction.
        KeyError: naming a missing key.
    """
    target = output_path(path_png, SUFFIXES)
    rows = _checked(rows, "rows", ("direction", "y", "z", "energy"), needed=True)
    y, z, energy = _column(rows, "y"), _column(rows, "z"), _column(rows, "energy")
    norm = Normalize(*_value_range(energy))

    fig, ax = _figure((7.0, 6.0))
    ax.plot(y, z, color="0.6", linewidth=0.9, zorder=1)
    handles = []
    for direction, marker in (("load", "o"), ("unload", "^")):
        mask = np.array([row["direction"] == direction for row in rows])
        if mask.any():
            ax.scatter(
                y[mask],
                z[mask],
                c=energy[mask],
                cmap=COLORMAP,
                norm=norm,
                marker=marker,
                s=36,
                edgecolors="black",
                linewidths=0.4,
                zorder=3,
            )
            handles.append(
                Line2D(
                    [],
                    [],
                    marker=marker,
                    color="0.5",
                    markeredgecolor="black",
                    linestyle="none",
                    label=DIRECTION_STYLE[direction]["label"],
                )
            )
    ax.annotate(
        "start",
        (y[0], z[0]),
        xytext=(8, 8),
        textcoords="offset points",
        fontsize=LEGEND_SIZE,
        arrowprops={"arrowstyle": "-", "color": "0.3", "linewidth": 0.8},
    )
    ax.set_aspect("equal", adjustable="datalim")
    _style(ax, "y [mm]", "z [mm]", title)
    ax.legend(handles=handles, fontsize=LEGEND_SIZE, loc="best")
    colorbar = fig.colorbar(ScalarMappable(norm=norm, cmap=COLORMAP), ax=ax, shrink=0.85)
    colorbar.set_label(ENERGY_LABEL, fontsize=LABEL_SIZE)
    colorbar.ax.tick_params(labelsize=TICK_SIZE)
    return _save(fig, target)


def plot_branches_3d(
    path_png: str | os.PathLike[str],
    rows: Sequence[Record],
    stable_states: Sequence[Record] = (),
    title: str = "",
) -> Path:
    """The branches in (y, z, φ) space, with the stable states starred (Fig. 3B).

    Each stretch of one branch in one direction is a line with markers (colour: branch, style:
    direction); the whole trace is shadowed in light grey on the floor (the lowest φ). A stable state is
    placed at its own ``y``, ``z`` if it has them, else at the row of its branch nearest in angle
    (then in energy).

    Returns:
        The written path.

    Raises:
        ValueError: on a bad path, no rows or an unknown direction.
        KeyError: naming a missing key.
    """
    target = output_path(path_png, SUFFIXES)
    rows = _checked(rows, "rows", (*_ROW_KEYS, "y", "z"), needed=True)
    stable_states = _checked(stable_states, "stable_states", _STABLE_KEYS)
    colors = _colors(rows, (), stable_states)
    phi, y, z = _column(rows, "phi_deg"), _column(rows, "y"), _column(rows, "z")

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    floor = float(np.nanmin(phi))
    ax.plot(y, z, np.full_like(phi, floor), color="0.8", linewidth=1.0, zorder=1)
    for branch, direction, index in _runs(rows):
        style = DIRECTION_STYLE[direction]
        ax.plot(
            y[index],
            z[index],
            phi[index],
            color=colors[branch],
            linestyle=style["linestyle"],
            linewidth=1.6,
            marker="o",
            markersize=3.5,
            markerfacecolor=colors[branch] if style["filled"] else "white",
        )
    if stable_states:
        points = np.array([_stable_position(state, rows, y, z, phi) for state in stable_states])
        ax.scatter(
            points[:, 0],
            points[:, 1],
            points[:, 2],
            marker="*",
            s=320,
            c=[colors[str(s["branch"])] for s in stable_states],
            edgecolors="black",
            linewidths=0.8,
            depthshade=False,
            zorder=10,
        )
        for (sy, sz, sphi), state in zip(points, stable_states, strict=True):
            ax.text(sy, sz, sphi, f"  φ = {float(state['phi_deg']):.1f}°", fontsize=LEGEND_SIZE, zorder=11)
    ax.set_xlabel("y [mm]", fontsize=LABEL_SIZE, labelpad=8)
    ax.set_ylabel("z [mm]", fontsize=LABEL_SIZE, labelpad=8)
    ax.set_zlabel(PHI_LABEL, fontsize=LABEL_SIZE, labelpad=8)
    ax.tick_params(labelsize=TICK_SIZE - 1)
    ax.view_init(elev=22.0, azim=-55.0)
    if title:
        ax.set_title(title, fontsize=TITLE_SIZE)
    styles = list(_direction_handles(rows))
    if stable_states:
        styles.append(_star_handle())
    branch_legend = ax.legend(
        handles=_branch_handles(colors),
        title="branch",
        fontsize=LEGEND_SIZE,
        title_fontsize=LEGEND_SIZE,
        loc="upper left",
        bbox_to_anchor=(0.0, 1.0),
    )
    ax.add_artist(branch_legend)
    ax.legend(handles=styles, fontsize=LEGEND_SIZE, loc="upper right", bbox_to_anchor=(1.0, 1.0))
    return _save(fig, target)


def plot_energy_split(
    path_png: str | os.PathLike[str],
    rows: Sequence[Record],
    jumps: Sequence[Record] = (),
    title: str = "",
) -> Path:
    """Stretching U_S, bending U_B and total energy along the physical path, loading and unloading apart.

    Two panels sharing both axes: loading (left) and unloading (right). The curves break between
    branch stretches; the φ range of each stretch is shaded in its branch colour; each jump of that
    direction is a vertical line at its starting angle, labelled "from→to".

    Returns:
        The written path.

    Raises:
        ValueError: on a bad path, no rows or an unknown direction.
        KeyError: naming a missing key.
    """
    target = output_path(path_png, SUFFIXES)
    rows = _checked(rows, "rows", (*_ROW_KEYS, "energy", "stretching", "bending"), needed=True)
    jumps = _checked(jumps, "jumps", _JUMP_KEYS)
    colors = _colors(rows, jumps, ())
    phi = _column(rows, "phi_deg")
    # crease springs: drawn when the rows carry them and they store something
    springs = all("crease" in r for r in rows) and any(r["crease"] != 0 for r in rows)
    components = {k: v for k, v in COMPONENT_STYLE.items() if k != "crease" or springs}
    if springs:
        components["energy"] = {**components["energy"], "label": r"total $U = U_S + U_B + U_C$"}
    values = {key: _column(rows, key) for key in components}

    fig = Figure(figsize=(12.0, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    for ax, direction in zip(axes, ("load", "unload"), strict=True):
        runs = [run for run in _runs(rows) if run[1] == direction]
        sense = "increasing" if direction == "load" else "decreasing"
        _style(
            ax,
            PHI_LABEL,
            ENERGY_LABEL if direction == "load" else "",
            f"{DIRECTION_STYLE[direction]['label']}: φ {sense}",
        )
        if not runs:
            ax.text(
                0.5,
                0.5,
                f"no {DIRECTION_STYLE[direction]['label']} rows",
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=LABEL_SIZE,
                color="0.4",
            )
            continue
        for branch, _, index in runs:
            ax.axvspan(
                np.nanmin(phi[index]),
                np.nanmax(phi[index]),
                color=colors[branch],
                alpha=0.13,
                linewidth=0,
                zorder=0,
            )
        for key, style in components.items():
            x, v = _broken(phi, values[key], [index for _, _, index in runs])
            ax.plot(
                x,
                v,
                color=style["color"],
                linestyle=style["linestyle"],
                linewidth=1.6,
                marker="o",
                markersize=2.5,
                zorder=3,
            )
        for jump in jumps:
            if jump["direction"] != direction:
                continue
            ax.axvline(float(jump["phi_from_deg"]), color="black", linestyle=":", linewidth=1.2, zorder=2)
            ax.annotate(
                f"{jump['from_branch']}→{jump['to_branch']}",
                (float(jump["phi_from_deg"]), 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -4),
                textcoords="offset points",
                ha="left",
                va="top",
                fontsize=LEGEND_SIZE,
                rotation=90,
            )
    handles = [
        Line2D([], [], color=s["color"], linestyle=s["linestyle"], linewidth=1.6, label=s["label"])
        for s in components.values()
    ]
    if jumps:
        handles.append(Line2D([], [], color="black", linestyle=":", linewidth=1.2, label="snap (jump)"))
    bands = [Patch(color=color, alpha=0.25, label=f"branch {name}") for name, color in _ordered(colors)]
    fig.legend(handles=handles + bands, loc="outside right center", fontsize=LEGEND_SIZE)
    if title:
        fig.suptitle(title, fontsize=TITLE_SIZE)
    return _save(fig, target)


def plot_moment(path_png: str | os.PathLike[str], rows: Sequence[Record], title: str = "") -> Path:
    """The driving moment M = dU/dφ against the angle, per branch, with the zero line.

    Stretches of one branch in one direction are marker lines (colour: branch, style: direction); NaN
    moments leave gaps.

    Returns:
        The written path.

    Raises:
        ValueError: on a bad path, no rows or an unknown direction.
        KeyError: naming a missing key.
    """
    target = output_path(path_png, SUFFIXES)
    rows = _checked(rows, "rows", (*_ROW_KEYS, "moment"), needed=True)
    colors = _colors(rows, (), ())
    phi, moment = _column(rows, "phi_deg"), _column(rows, "moment")

    fig, ax = _figure((8.0, 5.0))
    ax.axhline(0.0, color="black", linewidth=0.9, zorder=1)
    _draw_branches(ax, rows, phi, moment, colors)
    if not np.isfinite(moment).any():
        ax.text(
            0.5,
            0.5,
            "no finite moment values",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=LABEL_SIZE,
            color="0.4",
        )
    _style(ax, PHI_LABEL, "driving moment M [N·mm/rad]", title)
    _two_legends(ax, _branch_handles(colors), _direction_handles(rows))
    return _save(fig, target)


# --- input checks -------------------------------------------------------------------------------------


def _checked(
    records: Sequence[Record] | None, name: str, keys: Sequence[str], needed: bool = False
) -> list[Record]:
    """The records as a list, each with ``keys`` present and its direction normalised ("load"/"unload")."""
    records = list(records or [])
    if needed and not records:
        raise ValueError(f"{name} is empty: there is nothing to plot")
    checked = []
    for i, record in enumerate(records):
        for key in keys:
            if key not in record:
                raise KeyError(f"{name}[{i}] has no key {key!r}")
        record = dict(record)
        if "direction" in keys:
            direction = _DIRECTIONS.get(str(record["direction"]).lower())
            if direction is None:
                raise ValueError(
                    f"{name}[{i}]: direction must be 'load' or 'unload', got {record['direction']!r}"
                )
            record["direction"] = direction
        if "branch" in record:
            record["branch"] = str(record["branch"])
        checked.append(record)
    return checked


def _column(rows: Sequence[Record], key: str) -> np.ndarray:
    """One key of every row as floats (None becomes NaN)."""
    return np.array([math.nan if row[key] is None else float(row[key]) for row in rows], dtype=float)


def _colors(rows: Sequence[Record], jumps: Sequence[Record], stable: Sequence[Record]) -> dict[str, str]:
    names = [row["branch"] for row in rows]
    names += [str(j[k]) for j in jumps for k in ("from_branch", "to_branch")]
    names += [str(s["branch"]) for s in stable]
    return branch_colors(names)


def _ordered(colors: dict[str, str]) -> list[tuple[str, str]]:
    named = [name for name in BRANCH_COLORS if name in colors]
    return [(name, colors[name]) for name in named + sorted(colors.keys() - set(named))]


def _runs(rows: Sequence[Record]) -> list[tuple[str, str, np.ndarray]]:
    """Uninterrupted stretches of one (branch, direction) in path order: (branch, direction, indices)."""
    runs: list[tuple[str, str, list[int]]] = []
    for i, row in enumerate(rows):
        if runs and runs[-1][:2] == (row["branch"], row["direction"]):
            runs[-1][2].append(i)
        else:
            runs.append((row["branch"], row["direction"], [i]))
    return [(branch, direction, np.array(index)) for branch, direction, index in runs]


def _broken(x: np.ndarray, v: np.ndarray, indices: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The stretches joined with NaN between them, so a plotted line breaks there."""
    xs, vs = [], []
    for index in indices:
        xs += [x[index], [math.nan]]
        vs += [v[index], [math.nan]]
    return np.concatenate(xs), np.concatenate(vs)


def _value_range(values: np.ndarray) -> tuple[float, float]:
    finite = values[np.isfinite(values)]
    if not len(finite):
        return 0.0, 1.0
    low, high = float(finite.min()), float(finite.max())
    return (low, high) if high > low else (low - 0.5, high + 0.5)


def _stable_position(
    state: Record, rows: Sequence[Record], y: np.ndarray, z: np.ndarray, phi: np.ndarray
) -> tuple[float, float, float]:
    sphi = float(state["phi_deg"])
    if "y" in state and "z" in state:
        return float(state["y"]), float(state["z"]), sphi
    same = np.array([row["branch"] == str(state["branch"]) for row in rows])
    candidates = np.flatnonzero(same) if same.any() else np.arange(len(rows))
    energy = np.array([float(rows[i].get("energy", math.nan)) for i in candidates])
    gap = np.abs(energy - float(state["energy"]))
    order = np.lexsort(
        (np.nan_to_num(gap, nan=np.inf), np.nan_to_num(np.abs(phi[candidates] - sphi), nan=np.inf))
    )
    best = candidates[order[0]]
    return float(y[best]), float(z[best]), sphi


# --- drawing ------------------------------------------------------------------------------------------


def _figure(size: tuple[float, float]) -> tuple[Figure, Axes]:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _style(ax: Axes, xlabel: str, ylabel: str, title: str) -> None:
    ax.set_xlabel(xlabel, fontsize=LABEL_SIZE)
    ax.set_ylabel(ylabel, fontsize=LABEL_SIZE)
    if title:
        ax.set_title(title, fontsize=TITLE_SIZE)
    ax.tick_params(labelsize=TICK_SIZE)
    ax.grid(alpha=0.3)


def _draw_branches(
    ax: Axes, rows: Sequence[Record], phi: np.ndarray, values: np.ndarray, colors: dict[str, str]
) -> None:
    for branch, direction, index in _runs(rows):
        style = DIRECTION_STYLE[direction]
        color = colors[branch]
        ax.plot(
            phi[index],
            values[index],
            color=color,
            linestyle=style["linestyle"],
            linewidth=1.8,
            marker="o",
            markersize=4.5,
            markeredgecolor=color,
            markerfacecolor=color if style["filled"] else "white",
            zorder=3,
        )


def _draw_jump_arrows(ax: Axes, jumps: Sequence[Record]) -> None:
    for jump in jumps:
        start = (float(jump["phi_from_deg"]), float(jump["energy_before"]))
        end = (float(jump["phi_to_deg"]), float(jump["energy_after"]))
        if not all(map(math.isfinite, start + end)):
            continue
        ax.annotate(
            "",
            xy=end,
            xytext=start,
            zorder=5,
            arrowprops={
                "arrowstyle": "-|>",
                "color": "black",
                "linewidth": 1.4,
                "mutation_scale": 16,
                "shrinkA": 0,
                "shrinkB": 2,
            },
        )
        # Keep both ends inside the axes limits (annotations do not count for autoscaling).
        ax.update_datalim([start, end])
    ax.autoscale_view()


def _draw_stable_stars(
    ax: Axes, stable: Sequence[Record], colors: dict[str, str], xkey: str, ykey: str
) -> None:
    for i, state in enumerate(stable):
        x, y = float(state[xkey]), float(state[ykey])
        ax.plot(
            x,
            y,
            marker="*",
            markersize=20,
            color=colors[str(state["branch"])],
            markeredgecolor="black",
            markeredgewidth=0.9,
            linestyle="none",
            zorder=7,
        )
        # Labels alternate above and below, so neighbouring stars do not overwrite each other.
        ax.annotate(
            f"φ = {x:.1f}°",
            (x, y),
            xytext=(0, 14 if i % 2 == 0 else -16),
            textcoords="offset points",
            ha="center",
            va="bottom" if i % 2 == 0 else "top",
            fontsize=LEGEND_SIZE + 1,
            zorder=8,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": "0.7", "alpha": 0.85},
        )


def _branch_handles(colors: dict[str, str]) -> list[Line2D]:
    return [
        Line2D([], [], color=color, marker="o", linewidth=2.0, label=name) for name, color in _ordered(colors)
    ]


def _direction_handles(rows: Sequence[Record]) -> list[Line2D]:
    present = {row["direction"] for row in rows}
    return [
        Line2D(
            [],
            [],
            color="black",
            linestyle=style["linestyle"],
            marker="o",
            linewidth=1.5,
            markerfacecolor="black" if style["filled"] else "white",
            label=style["label"],
        )
        for direction, style in DIRECTION_STYLE.items()
        if direction in present
    ]


def _arrow_handle(label: str) -> Line2D:
    return Line2D(
        [], [], color="black", marker=r"$\rightarrow$", markersize=16, linestyle="none", label=label
    )


def _star_handle() -> Line2D:
    return Line2D(
        [],
        [],
        color="white",
        marker="*",
        markersize=14,
        markeredgecolor="black",
        linestyle="none",
        label="stable state",
    )


def _two_legends(ax: Axes, branches: list[Line2D], styles: list[Line2D]) -> None:
    """Branch colours and line styles as two legends outside the axes on the right."""
    first = ax.legend(
        handles=branches,
        title="branch",
        fontsize=LEGEND_SIZE,
        title_fontsize=LEGEND_SIZE,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
    )
    ax.add_artist(first)
    ax.legend(
        handles=styles, fontsize=LEGEND_SIZE, loc="lower left", bbox_to_anchor=(1.02, 0.0), borderaxespad=0.0
    )


def _save(fig: Figure, target: Path) -> Path:
    fig.savefig(target, dpi=DPI)
    return target
