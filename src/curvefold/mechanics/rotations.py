"""Rotation matrices in JAX, safe (and twice differentiable) at zero rotation."""

from __future__ import annotations

import jax.numpy as jnp


def skew(w):
    """(3, 3) cross-product matrix of w (3,)."""
    return jnp.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rotation_vector_to_matrix(w):
    """Rodrigues: R = I + (sin θ/θ) W + ((1 − cos θ)/θ²) W², θ = |w|; Taylor series near θ = 0."""
    t2 = w @ w
    small = t2 < 1e-8
    t2s = jnp.where(small, 1.0, t2)
    t = jnp.sqrt(t2s)
    a = jnp.where(small, 1.0 - t2 / 6.0 + t2**2 / 120.0, jnp.sin(t) / t)
    b = jnp.where(small, 0.5 - t2 / 24.0 + t2**2 / 720.0, (1.0 - jnp.cos(t)) / t2s)
    W = skew(w)
    return jnp.eye(3) + a * W + b * (W @ W)


def axis_angle_matrix(axis, angle):
    """Rotation by ``angle`` [rad] about unit ``axis`` (3,)."""
    W = skew(axis)
    return jnp.eye(3) + jnp.sin(angle) * W + (1.0 - jnp.cos(angle)) * (W @ W)
