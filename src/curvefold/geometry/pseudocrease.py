"""The sharp-pseudocrease model of an intermediate stable state (the paper's Fig. 3C).

The panel between a folded crease F and an unfolded crease U is assumed to bend only along a sharp
"pseudocrease": the curve where a plane P through both ends of U cuts the designed surface. The sliver
between U and the pseudocrease keeps its designed shape; the rest of the panel is reflected through P,
and the handle beyond F is reflected through F's plane relative to it. Built from reflections, the
state is stretch-free except at the crease ends.

Among the planes through the ends of U (a one-parameter family: rotations about the line through the
ends) whose curve stays inside the panel, the model picks the one that minimises ∫ ρ² ds, with
ρ = 2·arccos|n·p| the fold angle along the pseudocrease (n the surface normal, p the plane normal; a
plane normal to the sheet folds it flat back onto itself). Bending energy at a sharp fold grows with
ρ², and the paper finds the pseudocrease "minimises the fold angle". The plane through the ends of U
and the centre of F, where the paper sees the energy band, is reported beside it for comparison: on
the reference the optimum sits at that plane, where the pseudocrease just touches F.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.spatial.transform import Rotation

from curvefold.geometry.creases import Crease, InvalidCreaseError, planar_crease
from curvefold.geometry.rigid import Plane, apply
from curvefold.geometry.surfaces import DevelopableSurface

__all__ = ["PseudocreaseState", "pseudocrease_state"]


@dataclass(frozen=True)
class PseudocreaseState:
    """An intermediate state predicted by the sharp-pseudocrease model.

    Attributes:
        folded: name of the crease that is folded.
        plane: the pseudocrease plane.
        rotation_about_ends: its rotation [rad] about the line through U's ends from the plane through U's
            ends and F's centre (0 means the two coincide).
        pseudocrease: the pseudocrease curve (flat, designed 3D) between U's ends.
        fold_angle: ρ along the pseudocrease samples (n,) [rad].
        panel_points: panel vertices in this state (p, 3) [mm].
        handle_pose: 4×4 rigid motion of the driven (upper) handle from its designed pose.
    """

    folded: str
    plane: Plane
    rotation_about_ends: float
    pseudocrease: Crease
    fold_angle: np.ndarray
    panel_points: np.ndarray
    handle_pose: np.ndarray


def _fold_along(surface: DevelopableSurface, curve: Crease) -> np.ndarray:
    normals = surface.normal(curve.flat)
    # a reflection reverses orientation, so the reflected sheet leaves the curve at π − 2·asin|n·p|
    return 2.0 * np.arccos(np.clip(np.abs(normals @ curve.plane.normal), 0.0, 1.0))


def pseudocrease_state(
    surface: DevelopableSurface,
    lower: Crease,
    upper: Crease,
    folded: str,
    panel_flat: np.ndarray,
    search_range: float = np.radians(80.0),
) -> PseudocreaseState:
    """The sharp-pseudocrease intermediate state with crease `folded` ("lower"/"upper") folded.

    Args:
        surface: the designed surface; lower, upper: the planar creases (lower is held fixed).
        folded: which crease is folded; the pseudocrease plane passes through the other one's ends.
        panel_flat: flat panel points (p, 2) [mm] to place in the state (e.g. mesh vertices).
        search_range: half-width [rad] of the rotations about U's ends searched for the best plane.

    Returns:
        The state, with the driven (upper) handle's pose.
    """
    if folded not in ("lower", "upper"):
        raise ValueError(f"folded must be 'lower' or 'upper', got {folded!r}")
    if lower.plane is None or upper.plane is None:
        raise ValueError("the sharp-pseudocrease model needs planar creases")
    fold, keep = (lower, upper) if folded == "lower" else (upper, lower)
    end_a, end_b = keep.xyz[0], keep.xyz[-1]
    centre = fold.xyz[len(fold.xyz) // 2]
    through_centre = Plane.through_points(end_a, end_b, centre)
    axis = (end_b - end_a) / np.linalg.norm(end_b - end_a)

    def plane_at(angle: float) -> Plane:
        n = Rotation.from_rotvec(angle * axis).apply(through_centre.normal)
        return Plane(end_a, n)

    def curve_at(angle: float) -> Crease | None:
        try:
            curve = planar_crease(surface, plane_at(angle), "pseudocrease", samples=401)
        except InvalidCreaseError:
            return None
        u = curve.u
        v_curve = curve.v_at(surface, u)
        v_low, v_high = lower.v_at(surface, u), upper.v_at(surface, u)
        tol = 1e-9 * (v_high - v_low).max()
        if np.any(v_curve < v_low - tol) or np.any(v_curve > v_high + tol):
            return None
        return curve

    def cost(angle: float) -> float:
        curve = curve_at(angle)
        if curve is None:
            return 1e6 + abs(angle)
        rho = _fold_along(surface, curve)
        ds = np.linalg.norm(np.diff(curve.xyz, axis=0), axis=1)
        return float(np.sum(0.5 * (rho[1:] ** 2 + rho[:-1] ** 2) * ds))

    grid = np.linspace(-search_range, search_range, 81)
    costs = np.array([cost(a) for a in grid])
    if np.all(costs >= 1e6):
        raise InvalidCreaseError(
            "no plane through the ends of the unfolded crease cuts the panel between the creases: the "
            "sharp-pseudocrease model does not apply to this design"
        )
    j = int(np.argmin(costs))
    bracket = (grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)])
    best = minimize_scalar(cost, bounds=bracket, method="bounded", options={"xatol": 1e-10})
    angle = float(best.x)
    plane, curve = plane_at(angle), curve_at(angle)

    u, v = surface.ruling_coordinates(np.asarray(panel_flat, float))
    v_pseudo = curve.v_at(surface, u)
    designed = surface.to_3d(panel_flat)
    R_fold, R_pseudo = fold.plane.reflection(), plane.reflection()
    if folded == "upper":
        # the sliver above the lower crease stays; the rest folds about the pseudocrease
        moved = v > v_pseudo
        points = np.where(moved[:, None], apply(R_pseudo, designed), designed)
        pose = R_pseudo @ R_fold
    else:
        # folded at the lower crease; the part beyond the pseudocrease follows rigidly
        beyond = v > v_pseudo
        points = np.where(beyond[:, None], apply(R_fold @ R_pseudo, designed), apply(R_fold, designed))
        pose = R_fold @ R_pseudo
    return PseudocreaseState(fold.name, plane, angle, curve, _fold_along(surface, curve), points, pose)
