"""Planes, reflections and rigid motions as 4×4 homogeneous matrices (lengths in mm)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["Plane", "apply", "fit_rigid_motion", "rotation_about_axis", "signed_rotation_angle"]


@dataclass(frozen=True)
class Plane:
    """The plane n·(x − p) = 0 with unit normal n (3,) through point p (3,) [mm]."""

    point: np.ndarray
    normal: np.ndarray

    def __post_init__(self) -> None:
        n = np.asarray(self.normal, float)
        if n.shape != (3,) or np.linalg.norm(n) < 1e-12:
            raise ValueError(f"a plane needs a non-zero normal of shape (3,), got {self.normal!r}")
        object.__setattr__(self, "normal", n / np.linalg.norm(n))
        object.__setattr__(self, "point", np.asarray(self.point, float).reshape(3))

    @classmethod
    def through_points(cls, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> Plane:
        """The plane through three non-collinear points."""
        n = np.cross(np.asarray(b) - a, np.asarray(c) - a)
        if np.linalg.norm(n) < 1e-12 * max(1.0, np.linalg.norm(np.asarray(b) - a)) ** 2:
            raise ValueError("three collinear points do not define a plane")
        return cls(np.asarray(a, float), n)

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        """Signed distances (n,) [mm] of points (n, 3)."""
        return (np.asarray(x) - self.point) @ self.normal

    def reflection(self) -> np.ndarray:
        """The reflection through the plane as a 4×4 matrix (an improper isometry)."""
        n = self.normal
        m = np.eye(4)
        m[:3, :3] -= 2.0 * np.outer(n, n)
        m[:3, 3] = 2.0 * (self.point @ n) * n
        return m


def apply(transform: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Apply a 4×4 affine transform to points (n, 3)."""
    x = np.asarray(x, float)
    return x @ transform[:3, :3].T + transform[:3, 3]


def rotation_about_axis(point: np.ndarray, direction: np.ndarray, angle: float) -> np.ndarray:
    """4×4 rotation by `angle` [rad] (right-handed) about the line through `point` along `direction`."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(angle * d).as_matrix()
    m[:3, 3] = np.asarray(point, float) - m[:3, :3] @ point
    return m


def signed_rotation_angle(transform: np.ndarray, axis: np.ndarray) -> float:
    """Rotation angle [rad] of a proper rigid motion about the oriented direction `axis`, in [0, 2π).

    The rotation part's own axis must be (anti)parallel to `axis`; otherwise a ValueError is raised.
    """
    rotvec = Rotation.from_matrix(transform[:3, :3]).as_rotvec()
    angle = float(np.linalg.norm(rotvec))
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    if angle < 1e-12:
        return 0.0
    alignment = rotvec @ a / angle
    if abs(abs(alignment) - 1.0) > 1e-6:
        raise ValueError(f"the rotation's axis is not parallel to {tuple(a)} (cosine {alignment:.6f})")
    return float(np.mod(np.sign(alignment) * angle, 2 * np.pi))


def fit_rigid_motion(source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares proper rigid motion (Kabsch) taking points (n, 3) onto (n, 3).

    Returns:
        the 4×4 transform and the RMS residual [mm].
    """
    src, tgt = np.asarray(source, float), np.asarray(target, float)
    cs, ct = src.mean(axis=0), tgt.mean(axis=0)
    u, _, vt = np.linalg.svd((src - cs).T @ (tgt - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, ct - r @ cs
    residual = float(np.sqrt(np.mean(np.sum((apply(m, src) - tgt) ** 2, axis=1))))
    return m, residual
