"""Regenerate the documentation figures: `python docs/make_figures.py` (writes docs/figures/).

`python docs/make_figures.py --run` instead copies the figures of a default `curvefold run reference` to
docs/figures/run_reference_*.png: from the results folder given by `--from FOLDER` (what
`curvefold run reference --out FOLDER` wrote), else from a fresh run (2–7 minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from curvefold.designs.export import write_design
from curvefold.designs.presets import reference
from curvefold.studies.run import run_study
from curvefold.studies.run_options import RunOptions

FIGURES = Path(__file__).parent / "figures"


def conventions_figure(path: Path) -> None:
    """Side view (y–z) and top view (x–y) of the reference sample with its axes, planes and hinge axis."""
    d = reference()
    R, th, g = 55.0, math.radians(65.0), 6.0
    fig = Figure(figsize=(11, 5))
    FigureCanvasAgg(fig)
    top, side = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    s = np.linspace(-30, 30, 200)
    top.plot(R * np.sin(s / R), R * np.cos(s / R), "b-", lw=2, label="directrix arc (z = 0)")
    top.plot(0, R, "ko")
    top.annotate("apex (0, R, 0)", (0, R), (5, R + 3))
    top.plot(0, 0, "k+")
    top.annotate("cylinder axis (z)", (0, 0), (3, 2))
    top.annotate("", (25, 8), (0, 8), arrowprops=dict(arrowstyle="->"))
    top.text(12, 9.5, "x (chord)")
    top.set_aspect("equal")
    top.set_xlabel("x (mm)")
    top.set_ylabel("y (mm)")
    top.set_title("top view")
    top.legend(loc="lower center")
    for crease, colour in ((d.lower, "tab:red"), (d.upper, "tab:green")):
        side.plot(crease.xyz[:, 1], crease.xyz[:, 2], color=colour, lw=2, label=crease.name)
    y = np.linspace(40, R + g / math.tan(th) + 8, 10)
    side.plot(y, g + (R - y) * math.tan(th), "g:", label="top crease plane (+θ)")
    side.plot(y, -g - (R - y) * math.tan(th), "r:", label="bottom crease plane (−θ)")
    axis_y = R + g / math.tan(th)
    side.plot(axis_y, 0, "ks")
    side.annotate("hinge axis ∥ −x\n(rotation φ about it)", (axis_y, 0), (axis_y + 1, -12))
    side.annotate("2g", (R, 0), (R - 6, 0))
    side.plot([R, R], [-g, g], "k-", lw=1)
    side.set_xlabel("y (mm)")
    side.set_ylabel("z (mm)")
    side.set_title("side view: creases and crease planes")
    side.legend(loc="upper left", fontsize=8)
    side.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=130)


# a run's figure → its name in docs/figures/
RUN_FIGURES = {
    "energy_vs_rotation.png": "run_reference_energy.png",
    "branch_catalogue.png": "run_reference_branches.png",
    "handle_trace.png": "run_reference_handle_trace.png",
    "branches_3d.png": "run_reference_branches_3d.png",
    "state_b_vs_pseudocrease.png": "run_reference_state_b.png",
    "stable_states.png": "run_reference_stable_states.png",
    "energy_split.png": "run_reference_energy_split.png",
}


def run_figures(results: Path | None) -> None:
    """Copy the figures of a default reference run (from `results`, else a fresh run) into docs/figures."""
    with tempfile.TemporaryDirectory() as tmp:
        if results is None:
            results = Path(tmp)
            run_study(RunOptions(), results)
        missing = [name for name in RUN_FIGURES if not (results / name).is_file()]
        if missing:
            raise SystemExit(f"{results} has no {', '.join(missing)}: is it a curvefold run's folder?")
        for name, target in RUN_FIGURES.items():
            shutil.copy(results / name, FIGURES / target)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="only the figures of a default reference run")
    parser.add_argument("--from", dest="results", type=Path, help="that run's results folder (else run it)")
    args = parser.parse_args()
    FIGURES.mkdir(exist_ok=True)
    if args.run:
        run_figures(args.results)
        return
    conventions_figure(FIGURES / "conventions.png")
    with tempfile.TemporaryDirectory() as tmp:
        write_design(reference(), Path(tmp))
        shutil.copy(Path(tmp) / "design.png", FIGURES / "reference_states.png")
        shutil.copy(Path(tmp) / "pattern.png", FIGURES / "reference_pattern.png")


if __name__ == "__main__":
    main()
