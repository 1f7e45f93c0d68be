"""The figures of a hinge study's results folder, drawn from its rows, summary and path."""

from __future__ import annotations

from pathlib import Path

from curvefold.studies.hinge import HingeModel
from curvefold.studies.physical_path import PhysicalPath

__all__ = ["nearest_row", "write_figures"]


def nearest_row(rows: list[dict], state: dict) -> int:
    """Index of the path point on the state's branch nearest to it in φ."""
    return min(
        range(len(rows)),
        key=lambda k: (rows[k]["branch"] != state["branch"], abs(rows[k]["phi_deg"] - state["phi_deg"])),
    )


def write_figures(
    out: Path, hinge: HingeModel, path: PhysicalPath, rows: list[dict], summary: dict, branch_rows: list[dict]
) -> None:
    from curvefold.viz import study_figures as fig
    from curvefold.viz.states import plot_states

    title = f"curvefold {hinge.design.name}"
    jumps, stable = summary["jumps"], summary["stable_states"]
    fig.plot_energy_vs_rotation(out / "energy_vs_rotation.png", rows, jumps, stable, title)
    if branch_rows:
        fig.plot_branch_catalogue(out / "branch_catalogue.png", branch_rows, rows, jumps, title)
    fig.plot_handle_trace(out / "handle_trace.png", rows, title)
    fig.plot_branches_3d(out / "branches_3d.png", rows, stable, title)
    fig.plot_energy_split(out / "energy_split.png", rows, jumps, title)
    fig.plot_moment(out / "moment.png", rows, title)
    pictures = []
    for s in summary["distinct_stable_states"]:
        i = nearest_row(rows, s)
        fe = hinge.model.face_energies(path.points[i].state)
        pictures.append(
            {
                "name": f"branch {s['branch']}: φ* = {s['phi_deg']:.1f}°",
                "panel": (hinge.model.positions(path.points[i].state), hinge.model.shell.faces),
                "face_values": fe.stretching_density + fe.bending_density,
            }
        )
    if pictures:
        plot_states(
            out / "stable_states.png",
            pictures,
            f"{title}: stable states",
            value_label="energy density [N·mm/mm²]",
        )
