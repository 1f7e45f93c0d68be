"""Benchmark a: cantilever strip under end shear (Sze, Liu & Lo 2004, 3.1).

L = 10, b = 1, t = 0.1, E = 1.2e6, ν = 0; clamped at x = 0; shear P = 4 (EI/L² = 1) on the free end as a dead
line load P/b. Compares tip −U and W at the 20 tabulated load levels (Abaqus S4R, 16×1) and the exact elastica
at P = 4.

    .venv/bin/python benchmarks/a_cantilever_end_shear.py [--mesh 32x2] [--pattern right]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _common import markdown_table, reference, save_figure, table_by_level, write_section
from curvefold.mechanics import Material, Model, Probe, Shell, load_control, meshes


def tip_displacement(point, tip) -> tuple[float, float]:
    """(−U, W) averaged over the tip edge."""
    return (
        -float(np.mean([point.probes[f"x{v}"] for v in tip])),
        float(np.mean([point.probes[f"z{v}"] for v in tip])),
    )


def run(nx: int, ny: int, pattern: str):
    ref = reference("a_cantilever_end_shear.json")
    g, mat = ref["geometry"], ref["material"]
    L, b = g["L"], g["b"]
    V, F = meshes.rectangle(L, b, nx, ny, pattern)
    model = Model(Shell(V, F, ref["thickness"], Material(mat["E"], mat["nu"])))
    model.clamp(vertices=np.flatnonzero(np.isclose(V[:, 0], 0.0)))
    tip = np.flatnonzero(np.isclose(V[:, 0], L))
    model.add_edge_load([0.0, 0.0, ref["load"]["Pmax"] / b], vertices=tip)
    probes = [Probe(f"{c}{v}", vertex=int(v), component=c) for v in tip for c in "xz"]
    levels = table_by_level(ref)
    lams = sorted(k for k in levels if k > 0)
    t0 = time.perf_counter()
    path = load_control(model, lams, probes)
    elapsed = time.perf_counter() - t0
    rows, worst, passed = [], 0.0, []
    for p in path.points[1:]:
        U, W = tip_displacement(p, tip)
        r = levels[round(p.lam, 6)]
        eu = (U - r["-U (axial)"]) / r["-U (axial)"]
        ew = (W - r["W (transverse)"]) / r["W (transverse)"]
        worst = max(worst, abs(eu), abs(ew))
        # pass: within 1 % or within the table's rounding (3 decimals: ±0.0005)
        ok = all(
            abs(v - rv) <= 0.01 * abs(rv) + 0.0005
            for v, rv in ((U, r["-U (axial)"]), (W, r["W (transverse)"]))
        )
        passed.append(ok)
        rows.append(
            [
                f"{p.lam:.2f}",
                r["-U (axial)"],
                U,
                f"{100 * eu:+.2f}",
                r["W (transverse)"],
                W,
                f"{100 * ew:+.2f}",
                p.inertia.negative,
            ]
        )
    return path, rows, worst, elapsed, model.n_unknowns, tip, all(passed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="32x2", help="nx x ny quads (each split in two triangles)")
    ap.add_argument("--pattern", default="right", choices=meshes.PATTERNS)
    args = ap.parse_args()
    nx, ny = (int(s) for s in args.mesh.split("x"))
    path, rows, worst, elapsed, n, tip, ok = run(nx, ny, args.pattern)
    header = ["P/Pmax", "−U ref", "−U", "err %", "W ref", "W", "err %", "neg. eig."]
    table = markdown_table(header, rows)
    print(f"mesh {args.mesh} ({args.pattern}), {n} unknowns, {elapsed:.1f} s\n{table}")
    verdict = "yes" if ok else "NO"
    print(
        f"largest relative error vs the table: {100 * worst:.2f} %; every level within 1 % "
        f"(or the table's ±0.0005 rounding): {verdict}"
    )
    U, W = tip_displacement(path.points[-1], tip)
    print(
        f"exact elastica at P = 4: W = 6.6996 (here {W:.4f}, {100 * (W / 6.6996 - 1):+.2f} %), "
        f"−U = 3.2894 (here {U:.4f}, {100 * (U / 3.2894 - 1):+.2f} %)"
    )
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    lam = [0.0] + [float(r[0]) for r in rows]
    ax.plot([0.0] + [r[2] for r in rows], lam, "-", color="C0", label="−U curvefold")
    ax.plot([0.0] + [r[5] for r in rows], lam, "-", color="C1", label="W curvefold")
    ax.plot([0.0] + [r[1] for r in rows], lam, "o", mfc="none", color="C0", label="−U Sze et al. (S4R)")
    ax.plot([0.0] + [r[4] for r in rows], lam, "s", mfc="none", color="C1", label="W Sze et al. (S4R)")
    ax.set_xlabel("tip displacement"), ax.set_ylabel("P / Pmax"), ax.legend(), ax.grid(alpha=0.3)
    ax.set_title(f"Cantilever under end shear, mesh {args.mesh}")
    save_figure(fig, "bench_a_cantilever_end_shear.png")
    write_section(
        "a",
        f"### a. Cantilever under end shear (Sze et al. 3.1)\n\nMesh {args.mesh} quads × 2 triangles "
        f"(`{args.pattern}` diagonals), {n} unknowns, {elapsed:.1f} s (2 cores). Tip displacements are "
        f"averaged over the tip edge. Largest error vs the table: {100 * worst:.2f} % (at the smallest load, "
        f"where the table's 3 decimals are ±2 %); every level within 1 % or the table's rounding: "
        f"**{verdict}**. Exact elastica "
        f"at P = 4: W = 6.6996 (here {W:.4f}), −U = 3.2894 (here {U:.4f}).\n\n{table}\n\n"
        "![cantilever end shear](figures/bench_a_cantilever_end_shear.png)",
    )


if __name__ == "__main__":
    main()
