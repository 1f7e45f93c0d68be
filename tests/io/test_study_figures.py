"""Tests of curvefold.viz.study_figures on a synthetic two-branch rotation study."""

import math

import numpy as np
import pytest
from matplotlib.image import imread
from PIL import Image

from curvefold.viz.study_figures import (
    BRANCH_COLORS,
    branch_colors,
    plot_branches_3d,
    plot_energy_split,
    plot_energy_vs_rotation,
    plot_handle_trace,
    plot_moment,
)

DEG = math.pi / 180


def energy_parts(branch: str, phi: float) -> tuple[float, float]:
    """(U_S, U_B) in N·mm: branch "0" stiff about φ = 0, branch "1" folded, softer, minimum at 40°."""
    if branch == "0":
        return 40.0 * (phi * DEG) ** 2, 10.0 * (phi * DEG) ** 2
    return 2.0 + 8.0 * ((phi - 40.0) * DEG) ** 2, 3.0 + 4.0 * ((phi - 40.0) * DEG) ** 2


def moment(branch: str, phi: float) -> float:
    """dU/dφ in N·mm/rad."""
    if branch == "0":
        return 100.0 * phi * DEG
    return 24.0 * (phi - 40.0) * DEG


def row(direction: str, branch: str, phi: float, n_neg: int = 0) -> dict:
    stretching, bending = energy_parts(branch, phi)
    fold = 0.0 if branch == "0" else 6.0
    return {
        "direction": direction,
        "branch": branch,
        "phi_deg": phi,
        "energy": stretching + bending,
        "stretching": stretching,
        "bending": bending,
        "moment": moment(branch, phi),
        "y": 30.0 * math.sin(phi * DEG) + fold,
        "z": 30.0 * (1 - math.cos(phi * DEG)) - 0.5 * fold,
        "negative_eigenvalues": n_neg,
    }


@pytest.fixture
def study():
    """Load 0 → 60° (branch "0" up to 20°, then "1"), unload 60 → 0° ("1" down to 10°, then "0")."""
    rows = [row("load", "0", phi) for phi in np.arange(0.0, 20.1, 2.0)]
    rows += [row("load", "1", phi) for phi in np.arange(20.0, 60.1, 4.0)]
    rows += [row("unload", "1", phi) for phi in np.arange(60.0, 9.9, -5.0)]
    rows += [row("unload", "0", phi) for phi in np.arange(10.0, -0.1, -2.0)]
    rows[5]["moment"] = math.nan  # the moment may be missing at some points
    rows[-3]["negative_eigenvalues"] = 1  # and an unstable point is shown, not hidden
    jumps = [
        {
            "phi_from_deg": 20.0,
            "phi_to_deg": 20.0,
            "from_branch": "0",
            "to_branch": "1",
            "energy_before": rows[10]["energy"],
            "energy_after": rows[11]["energy"],
            "direction": "load",
        },
        {
            "phi_from_deg": 10.0,
            "phi_to_deg": 10.0,
            "from_branch": "1",
            "to_branch": "0",
            "energy_before": sum(energy_parts("1", 10.0)),
            "energy_after": sum(energy_parts("0", 10.0)),
            "direction": "unload",
        },
    ]
    stable_states = [
        {"phi_deg": 0.0, "energy": 0.0, "branch": "0"},
        {"phi_deg": 40.0, "energy": sum(energy_parts("1", 40.0)), "branch": "1"},
    ]
    return rows, jumps, stable_states


def assert_paper_png(path, min_bytes: int = 20_000) -> np.ndarray:
    assert path.exists()
    assert path.stat().st_size > min_bytes
    with Image.open(path) as image:
        assert image.info["dpi"] == pytest.approx((150, 150), abs=0.5)
    pixels = imread(path)[..., :3]
    assert np.any(pixels < 0.9, axis=-1).mean() > 0.02  # something is drawn
    assert pixels.std() > 0.05  # and it is not a flat colour
    return pixels


def test_energy_vs_rotation(tmp_path, study):
    rows, jumps, stable_states = study
    path = plot_energy_vs_rotation(tmp_path / "energy.png", rows, jumps, stable_states, title="Fig. 2E")
    assert path == tmp_path / "energy.png"
    pixels = assert_paper_png(path)
    assert pixels.shape[1] >= 1000  # 8 in at 150 dpi
    # Without jumps and stable states (both optional) it still draws.
    assert_paper_png(plot_energy_vs_rotation(tmp_path / "bare.png", rows))


def test_handle_trace(tmp_path, study):
    rows, _, _ = study
    assert_paper_png(plot_handle_trace(tmp_path / "trace.png", rows, title="Fig. 3A"))


def test_branches_3d(tmp_path, study):
    rows, _, stable_states = study
    assert_paper_png(plot_branches_3d(tmp_path / "branches.png", rows, stable_states, title="Fig. 3B"))
    # A stable state with its own y, z is placed there (and a branch no row has gets a colour).
    extra = [*stable_states, {"phi_deg": 30.0, "energy": 1.0, "branch": "2", "y": 5.0, "z": 1.0}]
    assert_paper_png(plot_branches_3d(tmp_path / "extra.png", rows, extra))


def test_energy_split(tmp_path, study):
    rows, jumps, _ = study
    assert_paper_png(plot_energy_split(tmp_path / "split.png", rows, jumps, title="U_S and U_B"))
    # Loading only: the unloading panel says so instead of failing.
    loading = [r for r in rows if r["direction"] == "load"]
    assert_paper_png(plot_energy_split(tmp_path / "loading.png", loading, jumps[:1]))
    # crease springs: their energy is a fourth curve, which changes the picture
    with_springs = [{**r, "crease": 0.1 * r["bending"]} for r in rows]
    without = assert_paper_png(
        plot_energy_split(tmp_path / "none.png", [{**r, "crease": 0.0} for r in rows], jumps)
    )
    springs = assert_paper_png(plot_energy_split(tmp_path / "springs.png", with_springs, jumps))
    assert without.shape == springs.shape and np.abs(without - springs).max() > 0


def test_moment(tmp_path, study):
    rows, _, _ = study
    assert_paper_png(plot_moment(tmp_path / "moment.png", rows, title="driving moment"))
    no_moment = [{**r, "moment": math.nan} for r in rows]
    assert_paper_png(plot_moment(tmp_path / "nan.png", no_moment))


def test_branch_colours_are_fixed_and_distinct():
    colors = branch_colors(["2", "0", "1'", "1", "3", "A"])
    for name, color in BRANCH_COLORS.items():
        assert colors[name] == color
    assert len(set(colors.values())) == len(colors)
    # Unknown names do not depend on the order they are met in.
    assert branch_colors(["A", "3", "0"]) == {k: colors[k] for k in ("A", "3", "0")}


def test_bad_input_is_refused(tmp_path, study):
    rows, jumps, stable_states = study
    calls = [
        lambda p, r: plot_energy_vs_rotation(p, r, jumps, stable_states),
        lambda p, r: plot_handle_trace(p, r),
        lambda p, r: plot_branches_3d(p, r, stable_states),
        lambda p, r: plot_energy_split(p, r, jumps),
        lambda p, r: plot_moment(p, r),
    ]
    for call in calls:
        with pytest.raises(ValueError, match="rows is empty"):
            call(tmp_path / "x.png", [])
        with pytest.raises(ValueError, match="unsupported file type"):
            call(tmp_path / "x.jpg", rows)
    assert not (tmp_path / "x.png").exists()
    with pytest.raises(KeyError, match="energy"):
        plot_energy_vs_rotation(
            tmp_path / "x.png", [{k: v for k, v in r.items() if k != "energy"} for r in rows]
        )
    with pytest.raises(KeyError, match="energy_after"):
        plot_energy_vs_rotation(
            tmp_path / "x.png", rows, [{k: v for k, v in jumps[0].items() if k != "energy_after"}]
        )
    with pytest.raises(ValueError, match="direction must be"):
        plot_moment(tmp_path / "x.png", [{**rows[0], "direction": "sideways"}])
