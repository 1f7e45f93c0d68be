"""The generalisations' figures and numbers: `python docs/gen_figures.py [nonplanar|strip|...]`.

Writes docs/figures/gen_*.png and prints the tables quoted in docs/generalisations.md.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import shapely
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from curvefold.designs.presets import bump_crease
from curvefold.geometry.isometry import InfeasibleStateError
from curvefold.studies.generalisations import relax_one_handle

FIGURES = Path(__file__).parent / "figures"


def nonplanar(path: Path = FIGURES / "gen_nonplanar.png") -> None:
    """Fig. 5E: how far a bump of the fixed crease moves the folded state, and the one-handle relaxation."""
    width = 20.0
    planar = bump_crease(bump_amplitude=0.0, mesh_size=2.0)
    flat = planar.panel_mesh.vertices
    planar_folded = planar.states[1].panel_points
    amplitudes = np.array([-1.0, -0.5, -0.3, -0.1, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0])
    print(f"bump a·exp(−(s/{width:g})²) on the reference's bottom crease (2 mm mesh)")
    # the designed state is the same cylinder for every a: only the crease moves on it, by up to |a|
    print(" a [mm]  folded panel moves [mm]  ratio to |a|  φ (top handle fit) [deg]  verdict")
    rows, shown = [], {}
    for a in amplitudes:
        d = bump_crease(bump_amplitude=float(a), bump_width=width, mesh_size=2.0)
        inside = shapely.contains_xy(d.panel.polygon, flat[:, 0], flat[:, 1])
        try:
            folded = d.panel_map("folded")(flat[inside])
        except InfeasibleStateError as err:
            print(f"{a:7.2f}  {'—':>23}  {'—':>12}  {'—':>24}  {err}")
            rows.append((a, math.nan))
            continue
        move = np.linalg.norm(folded - planar_folded[inside], axis=1).max()
        phi = math.degrees(d.states[1].handle_rotation)
        print(f"{a:7.2f}  {move:23.3f}  {move / abs(a):12.2f}  {phi:24.2f}  ok")
        rows.append((a, move))
        if a == 1.0:
            shown[a] = (d, folded, inside)

    fig = Figure(figsize=(13, 4.6))
    FigureCanvasAgg(fig)
    ax_side, ax_move, ax_t = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    d1, folded1, inside1 = shown[1.0]
    move1 = np.linalg.norm(folded1 - planar_folded[inside1], axis=1)
    dots = ax_side.scatter(flat[inside1, 0], flat[inside1, 1], s=9, c=move1, cmap="viridis")
    ax_side.plot(*planar.lower.flat.T, "k--", lw=1, label="planar bottom crease")
    ax_side.plot(*d1.lower.flat.T, "r-", lw=1, label="bumped by a = 1 mm")
    fig.colorbar(dots, ax=ax_side, label="folded state moves (mm)")
    ax_side.set_aspect("equal")
    ax_side.set_xlabel("s (mm)")
    ax_side.set_ylabel("z (mm)")
    ax_side.set_title("flat pattern, a = 1 mm, w = 20 mm")
    ax_side.legend(loc="upper center", fontsize=8)
    r = np.array(rows)
    ok = np.isfinite(r[:, 1])
    ax_move.plot(r[:, 0], np.abs(r[:, 0]), "k--", label="the crease moves (|a|)")
    ax_move.plot(r[ok, 0], r[ok, 1], "o-", c="tab:red", label="the folded panel moves")
    for a in r[~ok, 0]:
        ax_move.axvspan(a - 0.1, a + 0.1, color="0.85")
    ax_move.set_xlabel("bump amplitude a (mm), width 20 mm")
    ax_move.set_ylabel("largest displacement from the planar-crease state (mm)")
    ax_move.set_title("grey: infeasible (rulings cross)")
    ax_move.legend(fontsize=8)

    d = bump_crease(bump_amplitude=0.5, bump_width=width, mesh_size=3.0)
    thicknesses = [0.5, 0.25, 0.125, 0.0625]
    print("\none-handle shell, a = 0.5 mm, folded state relaxed (3 mm mesh)")
    print(" t [mm]  max dist [mm]  RMS dist [mm]  U_S [N·mm]  U_B [N·mm]  stable")
    rms = []
    for t in thicknesses:
        s = relax_one_handle(d, "folded", t)
        rms.append(s.rms_distance)
        print(
            f"{t:7.4f}  {s.max_distance:13.3f}  {s.rms_distance:13.3f}  {s.stretching:10.4g}  "
            f"{s.bending:10.4g}  {s.stable}"
        )
    slope = np.polyfit(np.log(thicknesses), np.log(rms), 1)[0]
    print(f"RMS distance ∝ t^{slope:.2f}")
    ax_t.loglog(thicknesses, rms, "o-")
    ax_t.set_xlabel("thickness t (mm)")
    ax_t.set_ylabel("RMS distance relaxed − stretch-free (mm)")
    ax_t.set_title(f"a = 0.5 mm, bottom handle only: ∝ t^{slope:.2f}")
    fig.suptitle("non-planar fixed crease (bump-crease preset): a small bump, a different second state")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def strip(path: Path = FIGURES / "gen_strip.png") -> None:
    """Fig. 5D: strips designed to snap into a heart and the letters P and U (300 mm)."""
    from curvefold.designs.strip import design_strip, heart, letter_p, letter_u
    from curvefold.viz.strip import plot_strip_shapes

    bowl = 375.0 + (np.arange(5) + 0.5) * math.pi * 75.0 / 5  # five hinges round a bowl of radius 75 mm
    strips = [
        design_strip(heart(300.0), 13),
        design_strip(letter_p(300.0), positions=np.concatenate([[300.0], bowl])),
        design_strip(letter_u(300.0), positions=bowl - 150.0),
    ]
    print("target  length [mm]  hinges (snapped)  θ of the snapped hinges [deg]  max / RMS error [mm]")
    for st in strips:
        thetas = " ".join(f"{x:.2f}" for x in st.theta[st.snapped])
        print(
            f"{st.target.name:6}  {st.target.length:11.1f}  {len(st.theta):6} ({st.snapped.sum():2})  "
            f"{thetas:>40}  {st.max_error:.2f} / {st.rms_error:.2f}"
        )
    plot_strip_shapes(
        path, [st.picture() for st in strips], "strips of bistable hinges, all snapped hinges folded"
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    for name in sys.argv[1:] or ["nonplanar"]:
        globals()[name]()
