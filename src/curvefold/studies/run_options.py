"""What defines a `curvefold run`: its options, their defaults, and their validation.

:class:`RunOptions` holds every option of a run (a TOML configuration or the command line give the
same keys); :func:`validated` checks them all in one place (types strictly, ranges, the options that
depend on each other, the design parameters' names), with messages that name the option, its value and
what is allowed (:data:`ALLOWED`). :meth:`RunOptions.key` hashes the validated options and the version:
a checkpoint is reused only under the same key.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from curvefold import __version__
from curvefold.designs.presets import PRESETS
from curvefold.studies.branch_names import FOLDED_FRACTION
from curvefold.studies.hinge import Supports

__all__ = [
    "ALLOWED",
    "CATALOGUE_POINTS",
    "MAX_BRANCH_POINTS",
    "MAX_CATALOGUE_POINTS",
    "MAX_STEP_DEG",
    "QUICK_MESH_MM",
    "RUN_MESH_MM",
    "RunOptions",
    "toml_value",
    "validated",
]


# the run's default mesh: its φ* are within 0.2° and its barriers within 3.1 % of a 1 mm mesh
# (docs/study.md), and the whole study (path and branch catalogue) fits in 5 minutes on 2 cores even
# when the machine is slow (205 s, when a 2 mm run took 300 s)
RUN_MESH_MM = 2.25
REFERENCE_GAP_MM = 6.0  # the run's meshes are these sizes at this gap g, in proportion to g elsewhere
QUICK_MESH_MM = 3.0
# the largest steps along a branch [deg] and step budget per direction that a run accepts
MAX_STEP_DEG = 10.0
MAX_BRANCH_POINTS = 1000
# the branch catalogue's budget of traced points (the reference's default run traces 363): a design whose
# branches wind far more (the long hinge: over 2 400 traced in 35 minutes) gets a catalogue said to be
# incomplete, with the seeds it left, instead of a run without end
CATALOGUE_POINTS = 1000
MAX_CATALOGUE_POINTS = 100_000


@dataclass
class RunOptions:
    """Everything that defines a run (angles deg, lengths mm).

    Attributes:
        preset: design preset name; design: its parameter overrides (e.g. {"theta": 70}).
        phi_max_deg: the handle is driven from 0 to this angle and back to 0.
        max_step_deg, phi_tol_deg: largest step along a branch; accuracy of each snap angle.
        rest, attachment, handle, crease_stiffness, crease_rest_deg: how the panel is held
            (:class:`curvefold.studies.hinge.Supports`): "designed" or "flat" rest shape; "pinned" or
            "clamped" creases; a "planar" handle (the paper's: y, z free) or a "free" one (all six DOFs
            but the driven rotation); a crease spring [N/rad] and its rest fold [deg].
        fold_fraction: a crease counts as folded when its mean fold exceeds this fraction of its
            stretch-free fold (branch names).
        branches: also trace the branch catalogue (:mod:`curvefold.studies.landscape`): every branch
            through the path's snaps, the stretch-free folded state and the pseudocrease models, both
            ways through its limit points, with branch switching at bifurcations. Default (None): on,
            except with `quick`.
        branch_step_deg, branch_points: largest φ step and step budget per direction of that tracing
            (None: renewed while the branch keeps moving, :mod:`curvefold.studies.landscape`).
        catalogue_points: the whole catalogue's budget of traced points (mirror images not counted): no
            further seed is traced once it is spent, and the summary lists the seeds left untraced.
        deflation: also search, by deflated Newton, for other equilibria at the angle of each stable
            state (:func:`curvefold.studies.landscape.deflated_equilibria`); slow, off by default.
        perturbations: temporary forces on the driven handle, each a table ``{phi_deg, direction,
            force}`` (force [N], 3 components): applied when the path reaches phi_deg in that direction,
            then removed (:func:`curvefold.studies.physical_path.perturb`).
        quick: a coarse mesh (3 mm), 4° steps and no branch catalogue unless asked, for a look at the
            physical path in about a minute (default mesh: 2.25 mm).
    """

    preset: str = "reference"
    design: dict = field(default_factory=dict)
    phi_max_deg: float = 110.0
    max_step_deg: float = 2.0
    phi_tol_deg: float = 0.05
    rest: str = "designed"
    attachment: str = "pinned"
    handle: str = "planar"
    crease_stiffness: float = 0.0
    crease_rest_deg: float = 0.0
    fold_fraction: float = FOLDED_FRACTION
    branches: bool | None = None
    branch_step_deg: float = 5.0
    branch_points: int | None = None
    catalogue_points: int = CATALOGUE_POINTS
    deflation: bool = False
    perturbations: list = field(default_factory=list)
    quick: bool = False

    def resolved(self) -> RunOptions:
        """The options actually used: the run's mesh unless given explicitly — 2.25 mm (--quick: 3 mm,
        with 4° steps and snaps released 0.1° past their critical point) for the reference's size (its
        gap g = 6 mm), in proportion to the preset's default g for a preset of another size (the 20×
        bench gets a 20× mesh)."""
        branches = (not self.quick) if self.branches is None else self.branches
        size = self._size_scale()
        if not self.quick:
            return dataclasses.replace(
                self, design={"mesh_size": RUN_MESH_MM * size, **self.design}, branches=branches
            )
        design = {"mesh_size": QUICK_MESH_MM * size, **self.design}
        steps = {"max_step_deg": max(self.max_step_deg, 4.0), "phi_tol_deg": max(self.phi_tol_deg, 0.1)}
        return dataclasses.replace(self, design=design, branches=branches, **steps)

    def _size_scale(self) -> float:
        """The preset's default gap g over the reference's: the size of the sample the preset makes (1
        for a preset without g, or an unknown preset: the checks name it later). The given g is not
        used, so that a sweep over g keeps one mesh."""
        preset = PRESETS.get(self.preset) if isinstance(self.preset, str) else None
        default = inspect.signature(preset).parameters.get("g") if preset is not None else None
        return 1.0 if default is None else float(default.default) / REFERENCE_GAP_MM

    def key(self) -> str:
        """Hash of the options (as validated: numbers as floats) and version: a checkpoint is reused only
        under the same key."""
        text = json.dumps(validated(self.resolved()), sort_keys=True) + __version__
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_toml(self) -> str:
        lines = []
        for k, v in dataclasses.asdict(self).items():
            if k != "design" and v is not None:  # None: the default, which TOML cannot write
                lines.append(f"{k} = {toml_value(v)}")
        lines.append("\n[design]")
        lines += [f"{k} = {toml_value(v)}" for k, v in self.design.items()]
        return "\n".join(lines) + "\n"

    @classmethod
    def from_toml(cls, path: Path) -> RunOptions:
        """The options of a TOML run configuration, validated (:meth:`check`); ValueError naming the file,
        the key, its value and what is allowed."""
        try:
            data = tomllib.loads(Path(path).read_text())
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
            raise ValueError(f"cannot read the run configuration {path}: {err}") from err
        return cls(**validated(data, source=str(path)))

    def supports(self) -> Supports:
        return Supports(self.rest, self.attachment, self.handle, self.crease_stiffness, self.crease_rest_deg)

    def check(self) -> None:
        """Validate every option (types, ranges, the design parameters' names and types, the supports);
        ValueError naming the option, its value and what is allowed. The design parameters' ranges are
        the preset's to check (:mod:`curvefold.designs.presets`), when the run builds the design."""
        validated(self)

    def targets(self) -> tuple[list[float], dict[int, np.ndarray]]:
        """The angles the handle is driven through [deg], and the perturbation force at each target
        index that has one: loading perturbations, φ_max, unloading perturbations, 0."""
        self.check()
        loading = sorted(
            (p for p in self.perturbations if p["direction"] == "load"), key=lambda p: p["phi_deg"]
        )
        unloading = sorted(
            (p for p in self.perturbations if p["direction"] == "unload"), key=lambda p: -p["phi_deg"]
        )
        angles = [float(p["phi_deg"]) for p in loading] + [self.phi_max_deg]
        angles += [float(p["phi_deg"]) for p in unloading] + [0.0]
        forces = {i: np.asarray(p["force"], float) for i, p in enumerate(loading)}
        forces |= {len(loading) + 1 + j: np.asarray(p["force"], float) for j, p in enumerate(unloading)}
        return angles, forces


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    return repr(float(v)) if isinstance(v, np.floating) else repr(v)


# ---------------------------------------------------------------------------------- the schema
# Every option of a run, TOML key or command-line option, is validated here and only here: its type
# (strict: "yes" is not a boolean, 5 is not a table), its range, and the options that depend on others.
_Finite = Annotated[float, Field(allow_inf_nan=False)]


def _number(**bounds) -> object:
    return Annotated[float, Field(allow_inf_nan=False, **bounds)]


class _PerturbationSchema(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    phi_deg: _number(gt=0.0, lt=360.0)
    direction: Literal["load", "unload"]
    force: Annotated[list[_Finite], Field(min_length=3, max_length=3)]


class _RunSchema(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    preset: str = "reference"
    design: dict[str, int | float] = {}
    phi_max_deg: _number(gt=0.0, lt=360.0) = 110.0
    max_step_deg: _number(gt=0.0, le=MAX_STEP_DEG) = 2.0
    phi_tol_deg: _number(gt=0.0) = 0.05
    rest: Literal["designed", "flat"] = "designed"
    attachment: Literal["pinned", "clamped"] = "pinned"
    handle: Literal["planar", "free"] = "planar"
    crease_stiffness: _number(ge=0.0) = 0.0
    crease_rest_deg: _number(gt=-180.0, lt=180.0) = 0.0
    fold_fraction: _number(gt=0.0, lt=1.0) = FOLDED_FRACTION
    branches: bool | None = None
    branch_step_deg: _number(gt=0.0, le=MAX_STEP_DEG) = 5.0
    branch_points: Annotated[int, Field(ge=1, le=MAX_BRANCH_POINTS)] | None = None
    catalogue_points: Annotated[int, Field(ge=1, le=MAX_CATALOGUE_POINTS)] = CATALOGUE_POINTS
    deflation: bool = False
    perturbations: list[_PerturbationSchema] = []
    quick: bool = False


#: what each option may be, as the messages say it
ALLOWED = {
    "preset": f"one of: {', '.join(PRESETS)}",
    "design": "a table of the preset's design parameters, e.g. [design] theta = 70.0",
    "phi_max_deg": "a number in (0, 360) [deg]",
    "max_step_deg": f"a number in (0, {MAX_STEP_DEG:g}] [deg]",
    "phi_tol_deg": "a number in (0, max_step_deg) [deg]",
    "rest": "'designed' or 'flat'",
    "attachment": "'pinned' or 'clamped'",
    "handle": "'planar' or 'free'",
    "crease_stiffness": "≥ 0 [N/rad], a finite number",
    "crease_rest_deg": "a number in (−180, 180) [deg]",
    "fold_fraction": "a number in (0, 1) (a fraction of the stretch-free fold)",
    "branches": "true or false",
    "branch_step_deg": f"a number in (0, {MAX_STEP_DEG:g}] [deg]",
    "branch_points": f"an integer in [1, {MAX_BRANCH_POINTS}] (steps per direction)",
    "catalogue_points": f"an integer in [1, {MAX_CATALOGUE_POINTS}] (traced points in the whole catalogue)",
    "deflation": "true or false",
    "perturbations": "a list of tables {phi_deg, direction, force}",
    "quick": "true or false",
    "phi_deg": "a number in (0, phi_max_deg) [deg]",
    "direction": "'load' or 'unload'",
    "force": "3 finite numbers [N], e.g. [0.0, 0.0, -2.0]",
}
_PERTURBATION_EXAMPLE = '{phi_deg = 40.0, direction = "load", force = [0.0, 0.0, -2.0]}'


def _where(loc: tuple) -> str:
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _message(error: dict, data: dict, known: list[str]) -> str:
    """One validation error as a sentence naming the option, its value and what is allowed."""
    loc, kind = error["loc"], error["type"]
    if kind == "extra_forbidden" and len(loc) == 1:
        return f"unknown options: {loc[0]}; known: {', '.join(known)}"
    if len(loc) >= 2 and loc[0] == "perturbations" and isinstance(loc[1], int):
        table = _where(loc[:2])
        if len(loc) == 2:
            return f"{table} must be a table with phi_deg, direction and force, e.g. {_PERTURBATION_EXAMPLE}"
        if kind == "missing":
            return (
                f"{table} must be a table with phi_deg, direction and force (missing: {loc[2]}), e.g. "
                f"{_PERTURBATION_EXAMPLE}"
            )
        if kind == "extra_forbidden":
            return f"{table} has an unknown key {loc[2]!r}: a perturbation has phi_deg, direction and force"
        # the whole value given (for the force, the list, not the element that is wrong)
        return f"{_where(loc[:3])} must be {ALLOWED[loc[2]]}, got {_item(data, loc[:3])!r}"
    if loc and loc[0] == "design" and len(loc) >= 2:
        return f"design.{loc[1]} must be a number, got {_item(data, loc[:2])!r}"
    return f"{loc[0]} must be {ALLOWED.get(str(loc[0]), 'valid')}, got {_item(data, loc[:1])!r}"


def validated(options: RunOptions | dict, source: str | None = None) -> dict:
    """The options as validated plain data (numbers as floats, design parameters as the preset takes
    them), or ValueError naming each bad option (prefixed with `source`, the configuration file)."""
    data = _python(dataclasses.asdict(options) if isinstance(options, RunOptions) else options)
    prefix = f"{source}: " if source else ""
    if not isinstance(data, dict):
        raise ValueError(f"{prefix}the run configuration must be a table of options")
    try:
        checked = _RunSchema.model_validate(data)
    except ValidationError as err:
        known = list(_RunSchema.model_fields)
        messages = dict.fromkeys(_message(e, data, known) for e in err.errors())
        raise ValueError(prefix + "; ".join(messages)) from None
    try:
        _check_relations(checked)
    except ValueError as err:
        raise ValueError(prefix + str(err)) from None
    return checked.model_dump()


def _python(value):
    """`value` with numpy scalars as the Python numbers they hold (np.int64(3) is the integer 3)."""
    if isinstance(value, dict):
        return {k: _python(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_python(v) for v in value]
    return value.item() if isinstance(value, np.generic) else value


def _item(data, loc: tuple):
    """The value at `loc` in the data as given."""
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _check_relations(o: _RunSchema) -> None:
    """What one option allows of another: the preset's design parameters, φ_tol below the step,
    perturbations within φ_max, and the supports (:meth:`curvefold.studies.hinge.Supports.check`)."""
    if o.preset not in PRESETS:
        raise ValueError(f"preset must be {ALLOWED['preset']}, got {o.preset!r}")
    accepted = inspect.signature(PRESETS[o.preset]).parameters
    for name, value in o.design.items():
        if name not in accepted:
            raise ValueError(
                f"design.{name} is not a parameter of preset '{o.preset}'; its parameters: "
                f"{', '.join(accepted)}"
            )
        if isinstance(accepted[name].default, int):
            if not isinstance(value, int):
                raise ValueError(f"design.{name} must be an integer, got {value!r}")
        else:
            if not math.isfinite(value):
                raise ValueError(f"design.{name} must be a finite number, got {value!r}")
            o.design[name] = float(value)
    if not o.phi_tol_deg < o.max_step_deg:
        raise ValueError(
            f"phi_tol_deg must be smaller than max_step_deg = {o.max_step_deg:g} [deg], got {o.phi_tol_deg!r}"
        )
    for i, p in enumerate(o.perturbations):
        if not p.phi_deg < o.phi_max_deg:
            raise ValueError(
                f"perturbations[{i}].phi_deg must be in (0, phi_max_deg) = (0, {o.phi_max_deg:g}) [deg], "
                f"got {p.phi_deg!r}"
            )
    Supports(o.rest, o.attachment, o.handle, o.crease_stiffness, o.crease_rest_deg).check()
