"""Tests of curvefold.io.pattern: SVG structure and size, DXF round trip, input errors."""

import re
from xml.etree import ElementTree as ET

import ezdxf
import numpy as np
import pytest

from curvefold.io.pattern import (
    INKSCAPE_NS,
    SVG_NS,
    read_pattern_dxf,
    read_pattern_dxf_labels,
    write_pattern_dxf,
    write_pattern_svg,
)

THETA = np.linspace(0.0, np.pi, 301)
# An outline with coordinates that are not round numbers, to check full precision.
OUTLINE = np.array([[0.0, 0.0], [120.0, 0.0], [120.0, 45.0], [0.0, 45.0]]) + np.array([1 / 3, 2 / 7])
CREASES = [
    np.column_stack([10 + 100 * THETA / np.pi, 15 + 8 * np.sin(THETA)]),
    np.column_stack([10 + 100 * THETA / np.pi, 30 - 8 * np.sin(THETA) + 1e-7]),
]
LABELS = [("panel", (60.0, 22.5)), ("handle A", (5.0, 40.0))]


@pytest.fixture
def svg_root(tmp_path):
    path = write_pattern_svg(tmp_path / "pattern.svg", [OUTLINE], CREASES, LABELS, title="test pattern")
    return ET.parse(path).getroot()


def path_points(d: str) -> np.ndarray:
    return np.array([[float(v) for v in pair.split(",")] for pair in re.findall(r"[-\d.]+,[-\d.]+", d)])


def test_svg_has_true_scale_size_in_mm(svg_root):
    width, height = (float(svg_root.get(key).removesuffix("mm")) for key in ("width", "height"))
    assert svg_root.get("width").endswith("mm") and svg_root.get("height").endswith("mm")
    view_box = [float(v) for v in svg_root.get("viewBox").split()]
    assert view_box == [0.0, 0.0, width, height]
    # 120 mm wide outline + 5 mm margins; 45 mm tall + margins + a title line.
    assert width == pytest.approx(130.0)
    assert height > 55.0


def test_svg_has_the_three_layers(svg_root):
    layers = svg_root.findall(f"{{{SVG_NS}}}g")
    assert [g.get("id") for g in layers] == ["cut", "crease", "label"]
    for g in layers:
        assert g.get(f"{{{INKSCAPE_NS}}}groupmode") == "layer"
        assert g.get(f"{{{INKSCAPE_NS}}}label") == g.get("id")
    cut, crease, label = layers
    assert cut.get("stroke") == "#ff0000" and crease.get("stroke") == "#0000ff"
    assert crease.get("stroke-dasharray")
    assert len(cut.findall(f"{{{SVG_NS}}}path")) == 1
    assert all(p.get("d").endswith("Z") for p in cut.findall(f"{{{SVG_NS}}}path"))
    crease_paths = crease.findall(f"{{{SVG_NS}}}path")
    assert len(crease_paths) == 2 and not crease_paths[0].get("d").endswith("Z")
    assert len(path_points(crease_paths[0].get("d"))) == len(THETA)
    assert [t.text for t in label.findall(f"{{{SVG_NS}}}text")] == ["panel", "handle A", "test pattern"]
    assert svg_root.find(f"{{{SVG_NS}}}title").text == "test pattern"
    assert "mountain side" in svg_root.find(f"{{{SVG_NS}}}desc").text


def test_svg_is_not_mirrored(svg_root):
    """y is flipped: a point higher in the pattern is higher on the page (smaller SVG y)."""
    crease = svg_root.find(f"{{{SVG_NS}}}g[@id='crease']/{{{SVG_NS}}}path")
    points = path_points(crease.get("d"))
    middle = len(THETA) // 2
    assert points[middle, 1] < points[0, 1]  # the bump of 15 + 8 sin goes up the page
    assert points[-1, 0] > points[0, 0]  # x keeps its direction
    assert points[middle, 1] - points[0, 1] == pytest.approx(-8.0, abs=1e-5)


def test_dxf_round_trip(tmp_path):
    path = write_pattern_dxf(tmp_path / "pattern.dxf", [OUTLINE], CREASES, LABELS, title="test pattern")
    doc = ezdxf.readfile(path)
    assert doc.header["$INSUNITS"] == 4
    assert doc.layers.get("CUT").color == 1
    assert doc.layers.get("CREASE").color == 5
    assert doc.layers.get("CREASE").dxf.linetype == "DASHED"
    assert doc.layers.get("LABEL").color == 7

    layers = read_pattern_dxf(path)
    assert set(layers) == {"CUT", "CREASE"}
    (outline,) = layers["CUT"]
    assert np.array_equal(outline[0], outline[-1])  # closed
    assert np.abs(outline[:-1] - OUTLINE).max() < 1e-9
    assert len(layers["CREASE"]) == 2
    for read, written in zip(layers["CREASE"], CREASES, strict=True):
        assert read.shape == written.shape  # full curve resolution, open
        assert np.abs(read - written).max() < 1e-9
    assert all(e.closed for e in doc.modelspace().query("LWPOLYLINE[layer=='CUT']"))
    assert not any(e.closed for e in doc.modelspace().query("LWPOLYLINE[layer=='CREASE']"))

    labels = read_pattern_dxf_labels(path)
    assert [text for text, _ in labels] == ["panel", "handle A", "test pattern"]
    for (_, read), (_, written) in zip(labels, LABELS, strict=False):
        assert np.allclose(read, written, atol=1e-9)
    assert labels[-1][1][1] > OUTLINE[:, 1].max()  # the title sits above the pattern


def test_closing_point_is_optional(tmp_path):
    closed = np.vstack([OUTLINE, OUTLINE[:1]])
    path = write_pattern_dxf(tmp_path / "closed.dxf", [closed], [], [])
    (outline,) = read_pattern_dxf(path)["CUT"]
    assert len(outline) == len(OUTLINE) + 1


def test_reader_rejects_other_units_and_non_dxf(tmp_path):
    doc = ezdxf.new("R2010", units=1)  # inches
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0)])
    doc.saveas(tmp_path / "inch.dxf")
    with pytest.raises(ValueError, match="INSUNITS"):
        read_pattern_dxf(tmp_path / "inch.dxf")
    (tmp_path / "junk.dxf").write_text("not a dxf")
    with pytest.raises(ValueError, match="not a readable DXF"):
        read_pattern_dxf(tmp_path / "junk.dxf")
    with pytest.raises(ValueError, match="no such file"):
        read_pattern_dxf(tmp_path / "missing.dxf")


@pytest.mark.parametrize("writer", [write_pattern_svg, write_pattern_dxf])
def test_writers_reject_bad_input(tmp_path, writer):
    suffix = ".svg" if writer is write_pattern_svg else ".dxf"
    with pytest.raises(ValueError, match="does not exist"):
        writer(tmp_path / "missing" / f"p{suffix}", [OUTLINE], CREASES, LABELS)
    with pytest.raises(ValueError, match="unsupported file type"):
        writer(tmp_path / "p.txt", [OUTLINE], CREASES, LABELS)
    with pytest.raises(ValueError, match=r"cut\[0\]"):
        writer(tmp_path / f"p{suffix}", [OUTLINE[:2]], CREASES, LABELS)
    with pytest.raises(ValueError, match=r"creases\[1\]"):
        writer(tmp_path / f"p{suffix}", [OUTLINE], [CREASES[0], np.zeros((3, 3))], LABELS)
    with pytest.raises(ValueError, match=r"labels\[0\]"):
        writer(tmp_path / f"p{suffix}", [OUTLINE], CREASES, [("x", (1.0, 2.0, 3.0))])
    with pytest.raises(ValueError, match="neither"):
        writer(tmp_path / f"p{suffix}", [], [], LABELS)


def test_reader_accepts_polylines_and_lines_from_other_programs(tmp_path):
    doc = ezdxf.new("R2010", units=4)
    model = doc.modelspace()
    model.add_polyline2d([(0, 0), (10, 0), (10, 5)], close=True, dxfattribs={"layer": "CUT"})
    model.add_line((1, 1), (9, 1), dxfattribs={"layer": "CREASE"})
    doc.saveas(tmp_path / "other.dxf")
    layers = read_pattern_dxf(tmp_path / "other.dxf")
    assert np.array_equal(layers["CUT"][0], [[0, 0], [10, 0], [10, 5], [0, 0]])
    assert np.array_equal(layers["CREASE"][0], [[1, 1], [9, 1]])
