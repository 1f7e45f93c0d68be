"""Linear obstacle course: Scordelis–Lo roof and pinched cylinder (MacNeal–Harder 1985; Belytschko et al.
1985).

Linear response = one Newton step from the rest state: q = −H⁻¹ ∂r/∂λ (the load scaled by λ = 1, H at rest).
Mesh-convergence tables against the reference displacements.

* Scordelis–Lo: R = 25, L = 50, 2 × 40°, t = 0.25, E = 4.32e8, ν = 0, self weight 90 per area; the curved ends
  on rigid diaphragms (u_x = u_z = 0), straight edges free. Whole roof, N × N quads. Vertical displacement at
  the middle of a free edge; reference 0.3024.
* Pinched cylinder: R = 300, L = 600, t = 3, E = 3e6, ν = 0.3, two opposite radial loads P = 1 at mid-length,
  end diaphragms. One octant, N × N quads, symmetry planes as u_n = 0 plus held directors
  (``Model.fix_directors``). Radial displacement under the load; reference 1.8248e-5.

    .venv/bin/python benchmarks/linear_obstacle_course.py [--sizes 8,16,32,64]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _common import markdown_table, reference, save_figure, write_section
from curvefold.mechanics import Material, Model, Shell, factorize, meshes


def linear_response(model: Model) -> np.ndarray:
    """(n, 3) vertex displacements of the linear problem at λ = 1."""
    st = model.initial_state()
    ev = model.evaluate(st, hessian=True, dr_dlam=True)
    st.q = -factorize(ev.hessian).solve(ev.dr_dlam)
    return model.displacements(st)


def scordelis_lo(n: int, prob: dict, pattern: str) -> tuple[float, int]:
    g = prob["geometry"]
    R, L, half = g["R"], g["L"], np.radians(g["half_angle_deg"])
    V, F = meshes.cylinder_patch(R, L, 2 * half, n, n, pattern)
    model = Model(Shell(V, F, prob["thickness"], Material(prob["material"]["E"], prob["material"]["nu"])))
    ends = np.flatnonzero(np.isclose(V[:, 1], 0.0) | np.isclose(V[:, 1], L))
    model.fix(ends, "xz")
    crest_end = np.flatnonzero(np.isclose(V[:, 1], 0.0) & np.isclose(V[:, 0], 0.0))
    model.fix(crest_end, "y")  # axial rigid translation (no reaction: the load is vertical)
    model.add_surface_load([0.0, 0.0, -90.0])
    phi = np.arctan2(V[:, 0], V[:, 2])
    probe = int(np.flatnonzero(np.isclose(phi, half) & np.isclose(V[:, 1], L / 2))[0])
    return -linear_response(model)[probe, 2], model.n_unknowns


def pinched_cylinder(n: int, prob: dict, pattern: str) -> tuple[float, int]:
    g = prob["geometry"]
    R, half_L = g["R"], g["L"] / 2
    V, F = meshes.cylinder_patch(R, half_L, np.pi / 2, n, n, pattern, angle_start=0.0)
    model = Model(Shell(V, F, prob["thickness"], Material(prob["material"]["E"], prob["material"]["nu"])))
    diaphragm = np.flatnonzero(np.isclose(V[:, 1], 0.0))
    middle = np.flatnonzero(np.isclose(V[:, 1], half_L))  # symmetry plane y = L/2
    top = np.flatnonzero(np.isclose(V[:, 0], 0.0))  # symmetry plane x = 0
    side = np.flatnonzero(np.isclose(V[:, 2], 0.0, atol=1e-9 * R))  # symmetry plane z = 0
    model.fix(diaphragm, "xz")
    model.fix(middle, "y").fix_directors(vertices=middle)
    model.fix(top, "x").fix_directors(vertices=top)
    model.fix(side, "z").fix_directors(vertices=side)
    load = int(np.flatnonzero(np.isclose(V[:, 0], 0.0) & np.isclose(V[:, 1], half_L))[0])
    model.add_nodal_force([load], [0.0, 0.0, -0.25])  # P/4 on the octant
    return -linear_response(model)[load, 2], model.n_unknowns


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="8,16,32,64", help="N for N × N quads")
    ap.add_argument("--pattern", default="alternate", choices=meshes.PATTERNS)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    probs = {p["name"]: p for p in reference("linear_obstacle_course.json")["problems"]}
    md, fig_data = [], {}
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for key, fn in (
        ("Scordelis-Lo roof", scordelis_lo),
        ("Pinched cylinder with end diaphragms", pinched_cylinder),
    ):
        prob = probs[key]
        ref = prob["value"]
        rows = []
        for n in sizes:
            t0 = time.perf_counter()
            w, nq = fn(n, prob, args.pattern)
            rows.append([f"{n}×{n}", nq, w, f"{w / ref:.4f}", f"{time.perf_counter() - t0:.1f}"])
            print(f"{key}: {n}x{n}, {nq} unknowns: {w:.6g} (ref {ref:.6g}, ratio {w / ref:.4f})", flush=True)
        fig_data[key] = rows
        ax.semilogx([r[1] for r in rows], [float(r[3]) for r in rows], "o-", label=key)
        what = "whole roof" if "Scordelis" in key else "octant"
        md.append(
            f"**{key}** ({what}, `{args.pattern}` diagonals), reference {ref:g} ({prob['quantity']}):\n\n"
            + markdown_table(["mesh", "unknowns", "displacement", "ratio to ref.", "time s"], rows)
        )
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("unknowns"), ax.set_ylabel("displacement / reference"), ax.legend(), ax.grid(alpha=0.3)
    save_figure(fig, "bench_linear_obstacle_course.png")
    write_section(
        "linear",
        "### Linear obstacle course\n\n"
        + "\n\n".join(md)
        + "\n\n![obstacle course](figures/bench_linear_obstacle_course.png)",
    )


if __name__ == "__main__":
    main()
