"""Tests of curvefold.io.meshes: round trips in each format and clear errors."""

import os

import numpy as np
import pytest

from curvefold.io.meshes import read_surface_mesh, write_surface_mesh

RNG = np.random.default_rng(7)
VERTICES = RNG.uniform(-50.0, 50.0, size=(6, 3))
FACES = np.array([[0, 1, 2], [0, 2, 3], [3, 2, 4], [4, 2, 5]])


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".vtu"])
def test_geometry_round_trip(tmp_path, suffix):
    path = write_surface_mesh(tmp_path / f"state{suffix}", VERTICES, FACES)
    vertices, faces, point_data, cell_data = read_surface_mesh(path)
    assert np.allclose(vertices, VERTICES, rtol=0, atol=1e-9)
    assert np.array_equal(faces, FACES)
    assert point_data == {} and cell_data == {}


def test_vtu_keeps_point_and_cell_data(tmp_path):
    point_data = {"energy": RNG.uniform(size=6), "displacement": RNG.uniform(size=(6, 3))}
    cell_data = {"strain": RNG.uniform(size=4), "region": np.array([0, 0, 1, 1])}
    path = write_surface_mesh(tmp_path / "state.vtu", VERTICES, FACES, point_data, cell_data)
    _, _, points, cells = read_surface_mesh(path)
    assert set(points) == set(point_data) and set(cells) == set(cell_data)
    for read, written in [(points, point_data), (cells, cell_data)]:
        for name, values in written.items():
            assert np.array_equal(read[name], values)


def test_ply_keeps_scalar_point_data(tmp_path):
    energy = RNG.uniform(size=6)
    path = write_surface_mesh(tmp_path / "state.ply", VERTICES, FACES, point_data={"energy": energy})
    _, _, points, _ = read_surface_mesh(path)
    assert np.array_equal(points["energy"], energy)


def test_data_a_format_cannot_hold_is_refused(tmp_path):
    with pytest.raises(ValueError, match="cannot hold point data"):
        write_surface_mesh(tmp_path / "a.obj", VERTICES, FACES, point_data={"e": np.zeros(6)})
    with pytest.raises(ValueError, match="cannot hold cell data"):
        write_surface_mesh(tmp_path / "a.ply", VERTICES, FACES, cell_data={"e": np.zeros(4)})
    with pytest.raises(ValueError, match="one value per vertex"):
        write_surface_mesh(tmp_path / "a.ply", VERTICES, FACES, point_data={"e": np.zeros((6, 3))})
    with pytest.raises(ValueError, match=r"point_data\['e'\] must have shape \(6,\)"):
        write_surface_mesh(tmp_path / "a.vtu", VERTICES, FACES, point_data={"e": np.zeros(5)})


def test_bad_paths_and_arrays_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"unsupported file type '\.stl'"):
        write_surface_mesh(tmp_path / "a.stl", VERTICES, FACES)
    with pytest.raises(ValueError, match="does not exist"):
        write_surface_mesh(tmp_path / "missing" / "a.vtu", VERTICES, FACES)
    with pytest.raises(ValueError, match="faces refer"):
        write_surface_mesh(tmp_path / "a.vtu", VERTICES, FACES + 3)
    with pytest.raises(ValueError, match=r"vertices must be \(n, 3\)"):
        write_surface_mesh(tmp_path / "a.vtu", VERTICES[:, :2], FACES)
    with pytest.raises(ValueError, match="no such file"):
        read_surface_mesh(tmp_path / "missing.vtu")
    with pytest.raises(ValueError, match="unsupported file type"):
        read_surface_mesh(tmp_path / "a.msh")


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write to read-only folders")
def test_unwritable_folder_is_refused(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(ValueError, match="not writable"):
            write_surface_mesh(folder / "a.vtu", VERTICES, FACES)
    finally:
        folder.chmod(0o700)
