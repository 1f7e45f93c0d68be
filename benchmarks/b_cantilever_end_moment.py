"""Benchmark b: cantilever strip rolled into a full circle by an end moment (Sze, Liu & Lo 2004, 3.2).

L = 12, b = 1, t = 0.1, E = 1.2e6, ν = 0; clamped at x = 0. The moment M = λ·Mmax, Mmax = 2π EI/L, acts
through a planar rigid body (rotation about the width axis y, translations in the xz-plane free) clamped to
the tip edge, with the conservative potential −M ψ. Closed form: θ = 2π M/Mmax, −U = L − (L/θ) sin θ, W =
(L/θ)(1 − cos θ).

    .venv/bin/python benchmarks/b_cantilever_end_moment.py [--mesh 64x2] [--pattern right]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _common import markdown_table, reference, save_figure, write_section
from curvefold.mechanics import Material, Model, PlanarRigidBody, Probe, Shell, load_control, meshes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="64x2")
    ap.add_argument("--pattern", default="right", choices=meshes.PATTERNS)
    args = ap.parse_args()
    nx, ny = (int(s) for s in args.mesh.split("x"))
    ref = reference("b_cantilever_end_moment.json")
    L, b, t = ref["geometry"]["L"], ref["geometry"]["b"], ref["thickness"]
    mat = Material(ref["material"]["E"], ref["material"]["nu"])
    EI = mat.E * b * t**3 / 12
    Mmax = 2 * np.pi * EI / L
    V, F = meshes.rectangle(L, b, nx, ny, args.pattern)
    model = Model(Shell(V, F, t, mat)).clamp(vertices=np.flatnonzero(np.isclose(V[:, 0], 0.0)))
    tip = np.flatnonzero(np.isclose(V[:, 0], L))
    handle = model.attach(PlanarRigidBody(axis=[0, 1, 0], center=[L, b / 2, 0]), tip, clamp=True)
    handle.add_moment(-Mmax)  # about −y: rolls the strip up towards +z
    probes = [
        Probe("u", body=handle, dof="u1"),
        Probe("w", body=handle, dof="u2"),
        Probe("psi", body=handle, dof="psi"),
    ]
    lams = np.round(np.arange(1, 21) * 0.05, 6)
    t0 = time.perf_counter()
    path = load_control(model, lams, probes)
    elapsed = time.perf_counter() - t0
    rows, worst = [], 0.0
    e1, e2 = handle.e1, handle.e2
    for p in path.points[1:]:
        disp = (
            p.probes["u"] * e1 + p.probes["w"] * e2
        )  # the body's reference point = mid-width of the tip edge
        th = 2 * np.pi * p.lam
        U_ex, W_ex = L - L / th * np.sin(th), L / th * (1 - np.cos(th))
        err = np.hypot(-disp[0] - U_ex, disp[2] - W_ex) / L
        worst = max(worst, err)
        rows.append(
            [
                f"{p.lam:.2f}",
                U_ex,
                -disp[0],
                W_ex,
                disp[2],
                -p.probes["psi"] / th - 1 if th else 0.0,
                f"{100 * err:.3f}",
                p.inertia.negative,
            ]
        )
    header = ["M/Mmax", "−U exact", "−U", "W exact", "W", "rel. err ψ", "tip error / L %", "neg. eig."]
    table = markdown_table(header, rows)
    print(f"mesh {args.mesh} ({args.pattern}), {model.n_unknowns} unknowns, {elapsed:.1f} s\n{table}")
    print(f"largest tip position error / L: {100 * worst:.3f} %")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(9, 3.5))
    lam = [0.0] + [float(r[0]) for r in rows]
    for k, (i_ex, i_num, lbl) in enumerate([(1, 2, "−U"), (3, 4, "W")]):
        ax.plot([0.0] + [r[i_num] for r in rows], lam, "-", color=f"C{k}", label=f"{lbl} curvefold")
        ax.plot(
            [0.0] + [r[i_ex] for r in rows], lam, "o", mfc="none", color=f"C{k}", label=f"{lbl} closed form"
        )
    ax.set_xlabel("tip displacement"), ax.set_ylabel("M / Mmax"), ax.legend(), ax.grid(alpha=0.3)
    edge = np.flatnonzero(np.isclose(V[:, 1], 0.0))
    edge = edge[np.argsort(V[edge, 0])]
    shown = path.points[::4] if len(path.points) % 4 == 1 else [*path.points[::4], path.points[-1]]
    for p in shown:
        x = model.positions(p.state)[edge]
        ax2.plot(x[:, 0], x[:, 2], "-", lw=1, label=f"M/Mmax = {p.lam:.2f}")
    ax2.legend(fontsize=6)
    ax2.set_aspect("equal"), ax2.set_title("deformed shapes (edge y = 0)"), ax2.grid(alpha=0.3)
    save_figure(fig, "bench_b_cantilever_end_moment.png")
    write_section(
        "b",
        f"### b. Strip rolled up by an end moment (Sze et al. 3.2)\n\nMesh {args.mesh} "
        f"(`{args.pattern}`), {model.n_unknowns} unknowns, {elapsed:.1f} s. The moment acts through a planar "
        "rigid body clamped to the tip edge; displacements are those of the body's reference point (tip "
        f"edge mid-width). Largest tip position error / L: **{100 * worst:.3f} %** (closed form, up to the "
        f"full circle).\n\n{table}\n\n![end moment](figures/bench_b_cantilever_end_moment.png)",
    )


if __name__ == "__main__":
    main()
