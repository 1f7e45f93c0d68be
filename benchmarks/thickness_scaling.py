"""Thickness scaling at the stable states of the released handle: U_S, U_B and the pseudocrease band's
width against t over a decade (0.1–1 mm), fitted exponents (the paper: U_B grows slower than t³ and U_S
faster than t, because the pseudocrease widens with t).

Each state (A ≈ 17°, B ≈ 83°: one crease folded; both creases folded ≈ 100°) is found once at
t = 0.5 mm and followed through t on one mesh, from its converged state at the previous t
(:func:`curvefold.studies.thickness.thickness_study`), instead of rerunning the whole path per t. A second,
finer mesh follows the states from 0.5 to 0.1 mm to check the mesh at the thinnest sheet.

    .venv/bin/python benchmarks/thickness_scaling.py [--mesh 1.0] [--check-mesh 0.7] [--write]

`--write` puts the tables into docs/sweeps.md (section "Thickness scaling") and the figure into
docs/figures/sweep_thickness.png; without it the tables are printed only.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from _common import ROOT, markdown_table, save_figure, write_section

DOCS = ROOT / "docs" / "sweeps.md"
THICKNESSES = (0.1, 0.12, 0.15, 0.18, 0.25, 0.35, 0.5, 0.7, 1.0)
# the check follows the states 0.5 → 0.25 → 0.1 mm (a jump straight to 0.1 mm sent the folded state's
# fixed-φ minimiser on a walk of minutes)
CHECK_THICKNESSES = (0.1, 0.25, 0.5)
# the fits: the whole decade and its thin, middle and thick parts (the log–log lines are curved)
RANGES = ((0.1, 1.0), (0.1, 0.25), (0.25, 0.5), (0.5, 1.0))
QUANTITIES = (
    ("stretching", "U_S"),
    ("bending", "U_B"),
    ("energy", "E"),
    ("band_width_mm", "w"),
    ("band_core_width_mm", "w½"),
)


def _study(mesh: float, thicknesses, label: str):
    from curvefold.designs.presets import reference
    from curvefold.studies.thickness import thickness_study

    started = time.perf_counter()

    def progress(s) -> None:
        print(
            f"  [{label} {time.perf_counter() - started:6.0f} s] {s.name:6s} t = {s.thickness:.3g} mm: "
            f"φ* = {s.phi_deg:.3f}°, E = {s.energy:.5g} N·mm, branch {s.branch}",
            flush=True,
        )

    return thickness_study(reference(mesh_size=mesh), thicknesses, on_state=progress)


def _fmt(v: float | None, digits: int = 4) -> str:
    return "—" if v is None or not math.isfinite(v) else f"{v:.{digits}g}"


def _folds(s) -> str:
    ff = s.fold_fractions
    return f"{ff['top_crease']:.3f} / {ff['bottom_crease']:.3f}" if "top_crease" in ff else str(ff)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=1.0, help="the study's mesh size [mm]")
    ap.add_argument("--check-mesh", type=float, default=0.7, help="the finer mesh of the check [mm]; 0: none")
    ap.add_argument("--write", action="store_true", help="write docs/sweeps.md and the figure")
    args = ap.parse_args()

    study = _study(args.mesh, THICKNESSES, f"{args.mesh:g} mm")
    check = _study(args.check_mesh, CHECK_THICKNESSES, f"{args.check_mesh:g} mm") if args.check_mesh else None

    rows = []
    for name, followed in study.states.items():
        for s in followed.states:
            rows.append(
                [
                    name,
                    f"{s.thickness:g}",
                    f"{s.phi_deg:.2f}",
                    _fmt(s.energy),
                    _fmt(s.stretching),
                    _fmt(s.bending),
                    f"{s.stretching / s.energy:.3f}",
                    _fmt(s.band_width_mm, 3),
                    _fmt(s.band_core_width_mm, 3),
                    _fmt(s.stiffness),
                    _folds(s),
                    s.branch,
                ]
            )
    fits = []
    for name, followed in study.states.items():
        for lo, hi in RANGES:
            fits.append(
                [name, f"{lo:g}–{hi:g}"] + [_fmt(followed.exponent(k, (lo, hi)), 3) for k, _ in QUANTITIES]
            )
    lost = [why for f in study.states.values() for why in f.lost]
    substeps = {n: f.substeps for n, f in study.states.items() if f.substeps}

    text = (
        f"Reference design, `t` = {', '.join(f'{v:g}' for v in THICKNESSES)} mm on one "
        f"{study.mesh_size:g} mm mesh ({study.unknowns} unknowns), each state found at "
        f"t = {study.start_thickness:g} mm and followed through t from its converged state at the "
        "previous t (`curvefold.studies.thickness`): released "
        "where M = 0 (Newton on M(φ), each φ solved at fixed φ) and checked stable with φ free (no negative "
        "eigenvalue at fixed φ, dM/dφ > 0). U_S: stretching, U_B: bending, w: the pseudocrease band's width "
        "(`pseudocrease_band`: twice the bending-weighted RMS distance from the band's plane, faces more "
        "than two elements from the creases), w½: the width of the slab about that plane holding half "
        "of that bending energy, folds: the "
        "top / bottom crease's mean fold over its stretch-free fold. "
        f"{study.wall_time_s:.0f} s on this machine.\n\n"
        + markdown_table(
            [
                "state",
                "t [mm]",
                "φ* [deg]",
                "E [N·mm]",
                "U_S",
                "U_B",
                "U_S/E",
                "w [mm]",
                "w½ [mm]",
                "dM/dφ",
                "folds",
                "branch",
            ],
            rows,
        )
        + "\n\nExponents p of a least-squares fit y ∝ t^p over each range of t [mm]:\n\n"
        + markdown_table(["state", "t range", *(f"p({q})" for _, q in QUANTITIES)], fits)
        + "\n\n"
        + (
            "Lost: " + "; ".join(lost) + ".\n\n"
            if lost
            else "Every state was followed to every thickness: none landed on another fold state or lost "
            "its stability.\n\n"
        )
        + (
            "Thicknesses added between the requested ones where a step failed: "
            + "; ".join(f"{n}: {', '.join(f'{t:.3g}' for t in ts)} mm" for n, ts in substeps.items())
            + ".\n\n"
            if substeps
            else ""
        )
        + "".join(
            f"Not found at t = {study.start_thickness:g} mm: {n}: {why}.\n\n"
            for n, why in study.not_found.items()
        )
    )
    if check is not None:
        crows = []
        for name, followed in study.states.items():
            other = {s.thickness: s for s in check.states[name].states} if name in check.states else {}
            for s in followed.states:
                c = other.get(s.thickness)
                if s.thickness not in CHECK_THICKNESSES:
                    continue
                if c is None:
                    crows.append([name, f"{s.thickness:g}", "not followed on the finer mesh", *[""] * 5])
                    continue

                def rel(key, s=s, c=c):
                    a, b = getattr(s, key), getattr(c, key)
                    return "—" if a is None or b is None else f"{(a - b) / b:+.2%}"

                crows.append(
                    [
                        name,
                        f"{s.thickness:g}",
                        f"{s.phi_deg:.2f} / {c.phi_deg:.2f}",
                        f"{_fmt(s.energy)} / {_fmt(c.energy)} ({rel('energy')})",
                        f"{_fmt(s.stretching)} / {_fmt(c.stretching)} ({rel('stretching')})",
                        f"{_fmt(s.bending)} / {_fmt(c.bending)} ({rel('bending')})",
                        f"{_fmt(s.band_width_mm, 3)} / {_fmt(c.band_width_mm, 3)} ({rel('band_width_mm')})",
                        f"{_fmt(s.band_core_width_mm, 3)} / {_fmt(c.band_core_width_mm, 3)} "
                        f"({rel('band_core_width_mm')})",
                    ]
                )
        clost = [why for f in check.states.values() for why in f.lost]
        text += (
            f"Mesh check: the same states on a {check.mesh_size:g} mm mesh ({check.unknowns} unknowns), "
            "found at 0.5 mm and followed to 0.25 and 0.1 mm ("
            f"{check.wall_time_s:.0f} s); each cell {study.mesh_size:g} mm / {check.mesh_size:g} mm "
            f"(the {study.mesh_size:g} mm value's difference from the finer one):\n\n"
            + markdown_table(
                ["state", "t [mm]", "φ* [deg]", "E [N·mm]", "U_S", "U_B", "w [mm]", "w½ [mm]"], crows
            )
            + "\n\n"
            + ("Lost on the finer mesh: " + "; ".join(clost) + ".\n\n" if clost else "")
        )
    text += "![thickness scaling](figures/sweep_thickness.png)"
    print(text)
    if not args.write:
        return
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    markers = {"A": "o", "B": "s", "folded": "^"}
    for name, followed in study.states.items():
        t = followed.values("energy")[0]
        m = markers.get(name, "o")
        axes[0].loglog(t, followed.values("stretching")[1], m + "-", label=name)
        axes[1].loglog(t, followed.values("bending")[1], m + "-", label=name)
        if name != "folded":
            line = axes[2].loglog(t, followed.values("band_width_mm")[1], m + "-", label=f"{name}: w")
            axes[2].loglog(
                t,
                followed.values("band_core_width_mm")[1],
                m + "--",
                color=line[0].get_color(),
                label=f"{name}: w½",
            )
        axes[3].semilogx(t, followed.values("phi_deg")[1], m + "-", label=name)
        if check is not None and name in check.states:
            c = check.states[name]
            ct = c.values("energy")[0]
            axes[0].loglog(ct, c.values("stretching")[1], m, mfc="none", color="k")
            axes[1].loglog(ct, c.values("bending")[1], m, mfc="none", color="k")
            if name != "folded":
                axes[2].loglog(ct, c.values("band_width_mm")[1], m, mfc="none", color="k")
                axes[2].loglog(ct, c.values("band_core_width_mm")[1], m, mfc="none", color="k")
            axes[3].semilogx(ct, c.values("phi_deg")[1], m, mfc="none", color="k")
    tt = np.array([min(THICKNESSES), max(THICKNESSES)])
    for ax, key, p, ref in ((axes[0], "stretching", 1, "∝ t"), (axes[1], "bending", 3, "∝ t³")):
        top = study.states["B"].values(key)[1][-1] if "B" in study.states else 1.0
        ax.loglog(tt, top * (tt / tt[-1]) ** p, "k--", lw=0.8, label=ref)
        ax.loglog(tt, top * (tt / tt[-1]) ** 2.5, "k:", lw=0.8, label="∝ t^2.5")
    labels = ("U_S [N·mm]", "U_B [N·mm]", "band width [mm]", "φ* [deg]")
    for ax, label in zip(axes, labels, strict=True):
        ax.set_xlabel("t [mm]"), ax.set_ylabel(label), ax.grid(alpha=0.3, which="both")
    w0 = study.states["B"].values("band_core_width_mm")[1][-1] if "B" in study.states else 1.0
    axes[2].loglog(tt, w0 * (tt / tt[-1]) ** 0.5, "k:", lw=0.8, label="∝ √t")
    for ax in axes:
        ax.legend(fontsize=7)
    if check is not None:
        axes[2].set_title(f"filled: {study.mesh_size:g} mm mesh, open: {check.mesh_size:g} mm", fontsize=8)
    fig.tight_layout()
    save_figure(fig, "sweep_thickness.png")
    write_section("thickness", text, DOCS, "## Thickness scaling (`benchmarks/thickness_scaling.py`)")


if __name__ == "__main__":
    main()
