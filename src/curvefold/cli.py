"""The curvefold command line."""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

app = typer.Typer(
    help="Design, simulate and fabricate multistable curved-crease origami shells.",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode="rich",
)
console = Console()
err_console = Console(stderr=True)

PRESET_NAMES = ("reference", "long-hinge", "cone-hinge")


def _fail(message: str) -> None:
    err_console.print(f"[bold red]error:[/] {message}")
    raise typer.Exit(code=2)


@app.callback()
def main() -> None:
    """curvefold: lengths in mm, angles in degrees, moduli in MPa."""


@app.command()
def design(
    preset: Annotated[str, typer.Argument(help=f"Preset design: {', '.join(PRESET_NAMES)}.")] = "reference",
    R: Annotated[float | None, typer.Option("--R", help="Radius of the directrix arcs R [mm].")] = None,
    theta: Annotated[float | None, typer.Option("--theta", help="Crease plane inclination θ [deg].")] = None,
    s0: Annotated[float | None, typer.Option("--s0", help="Half arc length s0 [mm].")] = None,
    g: Annotated[
        float | None, typer.Option("--g", help="Half gap between the creases at the apex [mm].")
    ] = None,
    t: Annotated[float | None, typer.Option("--t", help="Sheet thickness t [mm].")] = None,
    handle_width: Annotated[
        float | None, typer.Option(help="Handle tab width beyond each crease [mm].")
    ] = None,
    E: Annotated[
        float | None, typer.Option("--E", help="Young's modulus [MPa] (polypropylene 1500).")
    ] = None,
    nu: Annotated[float | None, typer.Option("--nu", help="Poisson's ratio (polypropylene 0.4).")] = None,
    mesh_size: Annotated[float | None, typer.Option(help="Target mesh edge length [mm].")] = None,
    n_arcs: Annotated[int | None, typer.Option(help="long-hinge: number of joined arcs.")] = None,
    apex_depth: Annotated[
        float | None, typer.Option(help="cone-hinge: apex depth below the arc [mm].")
    ] = None,
    clearance: Annotated[float, typer.Option(help="Slot clearance over the sheet thickness [mm].")] = 0.2,
    handle_thickness: Annotated[float, typer.Option(help="Printed handle thickness [mm].")] = 4.0,
    slot_depth: Annotated[
        float | None, typer.Option(help="Slot depth into the handle [mm] (default 0.8 × handle width).")
    ] = None,
    out: Annotated[Path | None, typer.Option(help="Output folder (default: design-<preset>).")] = None,
) -> None:
    """Predict a design's stretch-free states and write its fabrication files.

    Writes pattern.svg/.dxf (laser-cut crease pattern, true scale), the handle STLs (printable, slotted),
    state meshes (OBJ, VTU), design.png and design.json into the output folder.
    """
    from curvefold.designs.export import FabricationOptions, write_design
    from curvefold.designs.presets import PRESETS, DesignParameterError
    from curvefold.geometry.creases import InvalidCreaseError
    from curvefold.geometry.isometry import InfeasibleStateError

    if preset not in PRESETS:
        _fail(f"unknown preset '{preset}'; choose one of: {', '.join(PRESETS)}")
    builder = PRESETS[preset]
    given = dict(
        R=R,
        theta=theta,
        s0=s0,
        g=g,
        t=t,
        handle_width=handle_width,
        E=E,
        nu=nu,
        mesh_size=mesh_size,
        n_arcs=n_arcs,
        apex_depth=apex_depth,
    )
    accepted = inspect.signature(builder).parameters
    for name, value in given.items():
        if value is not None and name not in accepted:
            _fail(f"option --{name.replace('_', '-')} does not apply to preset '{preset}'")
    kwargs = {k: v for k, v in given.items() if v is not None}
    folder = out if out is not None else Path(f"design-{preset}")
    try:
        with console.status(f"building {preset} ..."):
            d = builder(**kwargs)
            record = write_design(d, folder, FabricationOptions(clearance, handle_thickness, slot_depth))
    except (DesignParameterError, InvalidCreaseError, InfeasibleStateError, ValueError) as err:
        _fail(str(err))

    table = Table(title=f"curvefold design [bold]{preset}[/]", show_header=True)
    table.add_column("parameter")
    table.add_column("value", justify="right")
    for name, entry in record["parameters"].items():
        if name != "preset":
            table.add_row(name, f"{entry['value']:g} {entry['unit']}".strip(" -"))
    console.print(table)
    for state in record["states"]:
        console.print(
            f"state [bold]{state['name']}[/]: driven-handle rotation φ = "
            f"[bold cyan]{state['handle_rotation_deg']:.3f}°[/] ({state['route']})"
        )
    if "theta" in record["parameters"]:
        theta_deg = record["parameters"]["theta"]["value"]
        console.print(f"  closed form 2·(180° − 2θ) = {math.fmod(2 * (180 - 2 * theta_deg), 360):.3f}°")
    for v in record["verdicts"]:
        mark = "[green]ok[/]" if v["ok"] else "[bold red]FAIL[/]"
        console.print(f"{mark}  {v['check']}: {v['detail']}")
    console.print(f"wrote {len(record['files'])} files to [bold]{folder}[/]: {', '.join(record['files'])}")
    if not all(v["ok"] for v in record["verdicts"]):
        raise typer.Exit(code=1)


if __name__ == "__main__":
    app()
