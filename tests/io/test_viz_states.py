"""Tests of curvefold.viz.states (kept with the io tests: both write files for people to look at)."""

import numpy as np
import pytest
from matplotlib.image import imread

from curvefold.geometry.meshing import mesh_flat_region
from curvefold.viz.states import plot_pattern, plot_states


def strip(width: float, length: float, y0: float) -> tuple[np.ndarray, np.ndarray]:
    corners = np.array([[0, y0], [length, y0], [length, y0 + width], [0, y0 + width]], dtype=float)
    mesh = mesh_flat_region([("outline", np.vstack([corners, corners[:1]]))], target_edge=4.0)
    return mesh.vertices, mesh.faces


def bent(vertices_2d: np.ndarray, radius: float) -> np.ndarray:
    """Roll the flat points onto a cylinder of axis y (radius ∞ would be flat)."""
    angle = vertices_2d[:, 0] / radius
    return np.column_stack([radius * np.sin(angle), vertices_2d[:, 1], radius * (1 - np.cos(angle))])


def assert_non_trivial_png(path, min_bytes: int = 20_000) -> np.ndarray:
    assert path.stat().st_size > min_bytes
    image = imread(path)[..., :3]
    non_white = np.any(image < 0.9, axis=-1)
    assert non_white.mean() > 0.02  # something is drawn
    assert image.std() > 0.05  # and it is not a flat colour
    return image


def test_plot_states_writes_a_picture(tmp_path):
    panel_2d, panel_faces = strip(40.0, 60.0, 0.0)
    handle_2d, handle_faces = strip(15.0, 60.0, 40.0)
    states = [
        {
            "name": name,
            "panel": (bent(panel_2d, radius), panel_faces),
            "handles": [(bent(handle_2d, radius), handle_faces)],
            "face_values": np.linspace(0.0, 1.0, len(panel_faces)) * k,
        }
        for k, (name, radius) in enumerate([("state A", 1e6), ("state B", 40.0), ("state C", 25.0)])
    ]
    path = plot_states(tmp_path / "states.png", states, "three states", value_label="energy (mJ/mm²)")
    image = assert_non_trivial_png(path)
    # 150 dpi: three 4-inch subplots plus the colour bar are more than 1800 px wide.
    assert image.shape[1] >= 1800
    without_values = [{k: v for k, v in s.items() if k != "face_values"} for s in states[:2]]
    assert_non_trivial_png(plot_states(tmp_path / "plain.png", without_values, "two states"))


def test_plot_pattern_writes_a_picture(tmp_path):
    theta = np.linspace(0.0, np.pi, 100)
    cut = [np.array([[0, 0], [120, 0], [120, 50], [0, 50]], dtype=float)]
    creases = [np.column_stack([10 + 100 * theta / np.pi, 20 + 8 * np.sin(theta)])]
    path = plot_pattern(tmp_path / "pattern.png", cut, creases, [("panel", (60.0, 35.0))], title="pattern")
    assert_non_trivial_png(path, min_bytes=10_000)


def test_bad_input_is_refused(tmp_path):
    vertices, faces = strip(10.0, 10.0, 0.0)
    panel = (np.column_stack([vertices, np.zeros(len(vertices))]), faces)
    with pytest.raises(ValueError, match="at least one state"):
        plot_states(tmp_path / "s.png", [], "none")
    with pytest.raises(ValueError, match="unsupported file type"):
        plot_states(tmp_path / "s.jpg", [{"name": "a", "panel": panel}], "x")
    with pytest.raises(ValueError, match="face_values"):
        plot_states(tmp_path / "s.png", [{"name": "a", "panel": panel, "face_values": np.zeros(3)}], "x")
    with pytest.raises(ValueError, match="needs a 'name'"):
        plot_states(tmp_path / "s.png", [{"panel": panel}], "x")
    with pytest.raises(ValueError, match="neither"):
        plot_pattern(tmp_path / "p.png", [], [], [])
