"""Cantilever strip under end shear (Sze, Liu & Lo 2004, problem 3.1), solved with curvefold.mechanics."""

import numpy as np

from curvefold.mechanics import Material, Model, Probe, Shell, load_control, meshes


def main(nx: int = 32, ny: int = 2) -> dict[str, float]:
    vertices, faces = meshes.rectangle(length=10.0, width=1.0, nx=nx, ny=ny)
    shell = Shell(vertices, faces, thickness=0.1, material=Material(E=1.2e6, nu=0.0))
    root = np.flatnonzero(vertices[:, 0] == 0.0)
    tip = np.flatnonzero(np.isclose(vertices[:, 0], 10.0))
    model = Model(shell).clamp(vertices=root).add_edge_load([0.0, 0.0, 4.0], vertices=tip)  # P = 4 N on b = 1
    probes = [Probe("U", vertex=tip[0], component="x"), Probe("W", vertex=tip[0], component="z")]
    path = load_control(model, np.linspace(0.05, 1.0, 20), probes)
    for p in path.points:
        print(
            f"P/Pmax = {p.lam:4.2f}   -U = {-p.probes['U']:6.3f}   W = {p.probes['W']:6.3f}   "
            f"U_S = {p.stretching:.3e}   U_B = {p.bending:.3e}   stable = {p.stable}"
        )
    return {"U": -path.points[-1].probes["U"], "W": path.points[-1].probes["W"]}


if __name__ == "__main__":
    main()
