"""Bed and structure profiles from files (reference.geometry_import) and the profile bed
(reference.bed.ProfileBed, ``[bed] shape = "profile"`` in a scene).

Tolerances. The CSV and envelope cases copy or compare the numbers typed in, so they are exact
(``==``) except where an x is shifted by an offset (one addition: ``TOL = 1e-12`` m, a factor
~1000 above the ulp of metres-sized x, 9 orders below a misplaced corner). gmsh returns the
coordinates of the drawn points; the issue asks for the corners to 1e-9 m (``GMSH_TOL``), and a
STEP file goes through a unit conversion (mm in the file, m here), still far inside it.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from reference.bed import ProfileBed, checked_profile
from reference.errors import InputError
from reference.geometry_import import load_profile, read_profile, upper_envelope
from reference.scene import Channel, Gate, Inflow, Scene, case_from_dict, load_case

ROOT = Path(__file__).resolve().parents[2]
GEOMETRY = ROOT / "data" / "geometry"
SCENES = ROOT / "data" / "scenes"
TOL = 1e-12
GMSH_TOL = 1e-9
# the sill of data/geometry/end_sill.*: 0.10 m long, 0.05 m high, upstream face at x = 0
SILL = np.array([[0.0, 0.0], [0.0, 0.05], [0.1, 0.05], [0.1, 0.0]])
BAFFLES = np.array([[0.0, 0.0], [0.0, 0.04], [0.04, 0.04], [0.04, 0.0], [0.12, 0.0],
                    [0.12, 0.04], [0.16, 0.04], [0.2, 0.0]])


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def csv_of(rows: np.ndarray | list, header: str = "x,z\n") -> str:
    return header + "".join(f"{x!r},{z!r}\n" for x, z in rows)


def rect(x0: float, x1: float, z0: float, z1: float) -> list[list[float]]:
    """The four edges of a closed rectangle as segments [xa, za, xb, zb]."""
    return [[x0, z0, x1, z0], [x1, z0, x1, z1], [x1, z1, x0, z1], [x0, z1, x0, z0]]


# --------------------------------------------------------------------------------------------
# CSV (no gmsh)
# --------------------------------------------------------------------------------------------


def test_csv_examples_read_as_written() -> None:
    pts, curved = read_profile(GEOMETRY / "baffle_blocks.csv")
    assert np.array_equal(pts, BAFFLES)
    assert curved.shape == (7,) and not curved.any()
    assert np.array_equal(load_profile(GEOMETRY / "end_sill.csv"), SILL)


def test_csv_without_header_reversed_with_duplicates_and_collinear_points(tmp_path) -> None:
    # written downstream to upstream, no header, a repeated vertex, a vertex in mid-floor
    rows = [[0.3, 0.0], [0.2, 0.0], [0.1, 0.0], [0.1, 0.0], [0.1, 0.05], [0.0, 0.05]]
    text = "# a comment line\n\n" + csv_of(rows, header="")
    pts = load_profile(write(tmp_path, "p.csv", text))
    assert np.array_equal(pts, [[0.0, 0.05], [0.1, 0.05], [0.1, 0.0], [0.3, 0.0]])


@pytest.mark.parametrize(
    ("rows", "pattern"),
    [
        # the crest leans upstream over the upstream face: x goes back from 0.1 to 0.05
        ([[0.0, 0.0], [0.1, 0.0], [0.1, 0.05], [0.05, 0.05], [0.05, 0.1], [0.2, 0.1]],
         r"x decreases from \(0\.1, 0\.05\) to \(0\.05, 0\.05\) m .*overhang"),
        # a plate: up the face and straight back down at one x
        ([[0.0, 0.0], [0.1, 0.0], [0.1, 0.05], [0.1, 0.0], [0.2, 0.0]],
         r"face at x = 0\.1 m goes to z = 0\.05 m and back.*zero thickness"),
        ([[0.1, 0.0], [0.1, 0.05]], r"no length along x"),
        ([[0.0, 0.0]], r"at least 2 points"),
    ],
)
def test_csv_profiles_that_are_not_a_bed_are_rejected(tmp_path, rows, pattern) -> None:
    path = write(tmp_path, "bad.csv", csv_of(rows))
    with pytest.raises(InputError, match=pattern) as info:
        load_profile(path)
    assert str(info.value).startswith(f"{path}: ")


@pytest.mark.parametrize(
    ("name", "text", "pattern"),
    [
        ("empty.csv", "", r"holds no profile points"),
        ("header_only.csv", "x,z\n# nothing\n", r"holds no profile points"),
        ("three.csv", "x,z\n0,0,1\n", r"line 2 has 3 columns"),
        ("text.csv", "x,z\n0,0\nabc,1\n", r"line 3: 'abc,1' is not two numbers"),
        ("nan.csv", "0,0\nnan,1\n", r"line 2: x, z must be finite"),
        ("sill.dxf", "0,0\n", r"unsupported file type '\.dxf'"),
        ("sill", "0,0\n", r"unsupported file type '\(no suffix\)'"),
    ],
)
def test_bad_files_give_one_line_messages(tmp_path, name, text, pattern) -> None:
    path = write(tmp_path, name, text)
    with pytest.raises(InputError, match=pattern) as info:
        load_profile(path, name="the file")
    assert str(info.value).startswith("the file: ") and "\n" not in str(info.value)


def test_missing_file_and_missing_gmsh(tmp_path, monkeypatch) -> None:
    with pytest.raises(InputError, match=r"nope\.csv: no such file"):
        load_profile(tmp_path / "nope.csv")
    geo = write(tmp_path, "sill.geo", "Point(1) = {0, 0, 0};\n")
    monkeypatch.setitem(sys.modules, "gmsh", None)  # import gmsh then raises ImportError
    hint = r"needs gmsh; install the optional extra: pip install -e '\.\[gmsh\]'"
    with pytest.raises(InputError, match=hint):
        load_profile(geo)
    # a CSV never needs it
    assert np.array_equal(load_profile(GEOMETRY / "end_sill.csv"), SILL)


# --------------------------------------------------------------------------------------------
# which curve is the bed: the upper envelope
# --------------------------------------------------------------------------------------------


def test_envelope_of_a_closed_sill_on_a_drawn_floor() -> None:
    # floor from -0.5 to 0.6 and the sill drawn as a closed rectangle standing on it
    segs = [[-0.5, 0.0, 0.6, 0.0], *rect(0.0, 0.1, 0.0, 0.05)]
    pts, curved = upper_envelope(segs)
    pts, _ = checked_profile(pts, curved)
    assert np.array_equal(pts, [[-0.5, 0.0], [0.0, 0.0], [0.0, 0.05], [0.1, 0.05], [0.1, 0.0],
                                [0.6, 0.0]])


def test_envelope_of_overlapping_and_separate_shapes() -> None:
    # two separate blocks (floor z = 0 in the gap) and a ramp over the second one, rising from
    # (0.3, 0) to (0.5, 0.08): it passes the block top z = 0.04 at x = 0.4
    segs = [*rect(0.0, 0.1, -0.02, 0.05), *rect(0.3, 0.5, 0.0, 0.04),
            [0.3, 0.0, 0.5, 0.08], [0.5, 0.0, 0.5, 0.08]]
    pts, curved = checked_profile(*upper_envelope(segs))
    expected = [[0.0, 0.0], [0.0, 0.05], [0.1, 0.05], [0.1, 0.0], [0.3, 0.0], [0.3, 0.04],
                [0.4, 0.04], [0.5, 0.08], [0.5, 0.0]]
    assert np.allclose(pts, expected, rtol=0.0, atol=TOL)  # 0.4: one division
    assert not curved.any()


@pytest.mark.parametrize(
    ("segs", "pattern"),
    [
        # a block floating 0.02 above the floor: nothing drawn between z = 0 and 0.02
        (rect(0.0, 0.1, 0.02, 0.05), r"overhang at x = 0 m: .*between z = 0 and 0\.02 m"),
        # a T: cap 0.0-0.3 (z 0.04-0.05) on a stem 0.1-0.2
        ([[0.0, 0.04, 0.1, 0.04], [0.1, 0.04, 0.1, 0.0], [0.1, 0.0, 0.2, 0.0],
          [0.2, 0.0, 0.2, 0.04], [0.2, 0.04, 0.3, 0.04], [0.3, 0.04, 0.3, 0.05],
          [0.3, 0.05, 0.0, 0.05], [0.0, 0.05, 0.0, 0.04]],
         r"overhang at x = 0 m: .*between z = 0 and 0\.04 m"),
        # a block leaning downstream: its downstream face overhangs the floor
        ([[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.15, 0.05], [0.15, 0.05, 0.05, 0.05],
          [0.05, 0.05, 0.0, 0.0]], r"overhang at x = 0\.15 m"),
        # a thin plate drawn as one vertical line on a floor
        ([[0.0, 0.0, 0.2, 0.0], [0.1, 0.0, 0.1, 0.05]], r"zero thickness at x = 0\.1 m"),
    ],
)
def test_envelope_rejects_overhangs_floating_shapes_and_plates(segs, pattern) -> None:
    with pytest.raises(InputError, match=pattern):
        upper_envelope(segs)


def test_envelope_keeps_curved_flags() -> None:
    th = np.linspace(math.pi, 0.0, 33)
    arc = np.column_stack([0.05 + 0.05 * np.cos(th), 0.05 * np.sin(th)])
    segs = np.hstack([arc[:-1], arc[1:]])
    pts, curved = upper_envelope(np.vstack([segs, [[-0.1, 0.0, 0.2, 0.0]]]),
                                 np.concatenate([np.ones(32, bool), [False]]))
    pts, curved = checked_profile(pts, curved)
    assert np.array_equal(pts[[0, 1, -2, -1]], [[-0.1, 0.0], [0.0, 0.0], [0.1, 0.0],
                                                [0.2, 0.0]])
    assert curved.tolist() == [False, *[True] * 32, False]


# --------------------------------------------------------------------------------------------
# ProfileBed
# --------------------------------------------------------------------------------------------


def baffles(start: float = 1.0) -> ProfileBed:
    return ProfileBed(points=BAFFLES, start=start)


def test_profile_bed_elevation_against_hand_values() -> None:
    bed = baffles()
    assert bed.shape == "profile" and not bed.is_smooth
    assert (bed.start, bed.end, bed.height, bed.depth, bed.relief) == (1.0, 1.2, 0.04, 0.0, 0.04)
    x = np.array([0.5, 1.0, 1.02, 1.04, 1.05, 1.12, 1.14, 1.16, 1.18, 1.2, 1.5])
    # at a vertical face the top of the face; the 45-degree slope 1.16-1.2 from 0.04 to 0
    z = np.array([0.0, 0.04, 0.04, 0.04, 0.0, 0.04, 0.04, 0.04, 0.02, 0.0, 0.0])
    assert np.allclose(bed.elevation(x), z, rtol=0.0, atol=TOL)
    assert bed.elevation(x.reshape(1, -1)).shape == (1, 11)
    with pytest.raises(InputError, match="NaN or inf"):
        bed.elevation([np.nan])


def test_profile_bed_profile_keeps_corners_and_clips() -> None:
    bed = baffles()
    full = bed.profile(0.0, 2.0, 0.01)
    assert np.allclose(full, [[0.0, 0.0], *(BAFFLES + [1.0, 0.0]), [2.0, 0.0]], rtol=0.0,
                       atol=TOL)
    assert np.all(np.diff(full[:, 0]) >= 0.0)
    # straight segments are not subdivided (polyline_walls spaces the particles itself)
    assert len(full) == len(BAFFLES) + 2
    # clipped inside the first crest and on the slope
    part = bed.profile(1.02, 1.18, 0.01)
    assert np.allclose(part, [[1.02, 0.04], [1.04, 0.04], [1.04, 0.0], [1.12, 0.0],
                              [1.12, 0.04], [1.16, 0.04], [1.18, 0.02]], rtol=0.0, atol=TOL)
    # x0 on a vertical face: the surface downstream of it; x1 on one: upstream of it
    assert np.allclose(bed.profile(1.04, 1.12, 0.01), [[1.04, 0.0], [1.12, 0.0]], atol=TOL)
    assert np.array_equal(bed.profile(1.5, 2.0, 0.01), [[1.5, 0.0], [2.0, 0.0]])
    with pytest.raises(InputError, match="x0 = 2 m must be < x1 = 1 m"):
        bed.profile(2.0, 1.0, 0.01)
    with pytest.raises(InputError, match="max_spacing = 0 must be > 0"):
        bed.profile(0.0, 1.0, 0.0)


def test_profile_bed_adds_faces_to_the_floor_at_its_ends() -> None:
    # a raised apron that starts and ends 0.02 above the bed: vertical faces at both ends
    bed = ProfileBed(points=[[0.5, 0.02], [0.7, 0.02]])
    assert np.array_equal(bed.profile(0.0, 1.0, 0.01),
                          [[0.0, 0.0], [0.5, 0.0], [0.5, 0.02], [0.7, 0.02], [0.7, 0.0],
                           [1.0, 0.0]])
    assert bed.elevation([0.5, 0.7]).tolist() == [0.02, 0.02]


def test_profile_bed_resamples_curved_runs_at_the_spacing() -> None:
    # a semicircular hump of radius 0.05 m read as 400 fine chords
    n = 400
    th = np.linspace(math.pi, 0.0, n + 1)
    arc = np.column_stack([0.05 + 0.05 * np.cos(th), 0.05 * np.sin(th)])
    bed = ProfileBed(points=arc, curved=(True,) * n)
    arc_len = n * 2 * 0.05 * math.sin(math.pi / (2 * n))  # of the stored chords
    for ds in (0.01, 0.003):
        p = bed.profile(-0.1, 0.2, ds)
        chords = np.hypot(*np.diff(p[1:-1], axis=0).T)
        assert len(chords) == math.ceil(arc_len / ds)
        # equal arcs along the stored chords: each chord <= its arc <= ds, and the arcs are
        # equal, so the chords differ only by the curvature (sagitta terms, < 1e-3 relative)
        assert chords.max() <= ds and chords.min() > 0.99 * arc_len / len(chords)
        assert np.array_equal(p[[0, 1, -2, -1]], [[-0.1, 0.0], [0.0, 0.0], [0.1, 0.0],
                                                  [0.2, 0.0]])
        r = np.hypot(p[1:-1, 0] - 0.05, p[1:-1, 1])
        # on the circle to the sagitta of a stored chord, r (1 - cos(pi / 2n)) = 3.9e-7 m
        assert np.all(np.abs(r - 0.05) <= 0.05 * (1.0 - math.cos(math.pi / (2 * n))) + TOL)
    # finer than the stored chords: the stored vertices
    assert len(bed.profile(-0.1, 0.2, 1e-5)) == n + 3


def test_profile_bed_moves_with_replace_as_flume_from_case_does() -> None:
    bed = baffles(start=1.0)
    moved = dataclasses.replace(bed, start=bed.start - 0.4, end=bed.end - 0.4)
    assert moved.start == pytest.approx(0.6, abs=TOL) and moved.end == pytest.approx(0.8,
                                                                                    abs=TOL)
    assert np.allclose(np.array(moved.points), BAFFLES + [0.6, 0.0], rtol=0.0, atol=TOL)
    with pytest.raises(InputError, match="end = 1.2 m must be start \\+ profile"):
        dataclasses.replace(bed, start=0.6)
    with pytest.raises(InputError, match="flat .*shape = 'smooth'"):
        ProfileBed(points=[[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(InputError, match="curved must hold one boolean per segment"):
        ProfileBed(points=BAFFLES, curved=(True,))


def test_flume_from_case_shifts_a_profile_bed_to_the_gate() -> None:
    from sph.scenarios.flume import flume_from_case

    d = load_case(SCENES / "end_sill_f4.toml").to_dict()
    d["gate"]["position"] = 0.5
    d["control"]["target_toe"] = 1.5
    fl = flume_from_case(case_from_dict(d))
    assert isinstance(fl.bed, ProfileBed)
    assert np.allclose(np.array(fl.bed.points), SILL + [3.0, 0.0], rtol=0.0, atol=TOL)


# --------------------------------------------------------------------------------------------
# the scene: [bed] shape = "profile"
# --------------------------------------------------------------------------------------------


def test_end_sill_scene_loads_and_round_trips() -> None:
    case = load_case(SCENES / "end_sill_f4.toml")
    bed = case.scene.bed
    assert isinstance(bed, ProfileBed)
    assert np.allclose(np.array(bed.points), SILL + [3.5, 0.0], rtol=0.0, atol=TOL)
    d = case.to_dict()
    assert d["bed"] == {"shape": "profile", "points": [list(p) for p in bed.points]}
    again = case_from_dict(d)
    assert again == case and again.key() == case.key()
    # the key is the geometry's: moving the sill changes it
    d["bed"]["points"][0][0] += 0.01
    d["bed"]["points"][1][0] += 0.01
    assert case_from_dict(d).key() != case.key()
    with pytest.raises(InputError, match="flat bed, not shape = 'profile'"):
        case.jump_scene()


SCENE = {
    "name": "p",
    "channel": {"length": 6.0},
    "inflow": {"y1": 0.1, "F1": 4.0},
    "gate": {"position": 0.5, "opening": 0.1},
    "bed": {"shape": "profile", "points": [[0.0, 0.0], [0.0, 0.05], [0.1, 0.05], [0.1, 0.0]],
            "offset": 3.5},
}


def scene_with(**bed: object) -> dict:
    """SCENE with the [bed] keys changed (None removes one)."""
    d = copy.deepcopy(SCENE)
    d["bed"] = {k: v for k, v in {**d["bed"], **bed}.items() if v is not None}
    return d


def test_inline_points_with_offset() -> None:
    bed = case_from_dict(SCENE).scene.bed
    assert np.allclose(np.array(bed.points), SILL + [3.5, 0.0], rtol=0.0, atol=TOL)


@pytest.mark.parametrize(
    ("bed", "pattern"),
    [
        ({"file": "nope.csv", "points": None}, r"\[bed\] file = 'nope\.csv': no such file"),
        ({"file": "sill.dxf", "points": None}, r"\[bed\] file = 'sill\.dxf': unsupported file"),
        ({"file": "x.csv"}, r"\[bed\] give exactly one of file, points, got file, points"),
        ({"points": None}, r"\[bed\] give exactly one of file, points, got none"),
        ({"amplitude": 0.05}, r"\[bed\] shape = 'profile' takes no amplitude"),
        ({"offset": "3"}, r"\[bed\] offset = '3' must be a real number \(m\)"),
        ({"offset": 0.2}, r"\[bed\] the profile starts at x = 0\.2 m, upstream of the gate"),
        ({"offset": 5.95}, r"\[bed\] the profile ends at x = 6\.05 m, beyond \[channel\] length"),
        ({"points": [[0.0, 0.0], [0.1, 0.0], [0.05, 0.05]]}, r"\[bed\] points: x decreases"),
        ({"points": [[0.0, 0.0], [0.1]]}, r"\[bed\] points = .* must be a list of \[x, z\]"),
        ({"points": [[0.0, 0.0], [0.1, "a"]]}, r"\[bed\] points = 'a' must be a real number"),
        ({"curved": [1, 0, 1]}, r"\[bed\] curved = \[1, 0, 1\] must be a list of booleans"),
        ({"curved": [True]}, r"\[bed\] points: curved must hold one boolean per segment \(3\)"),
        ({"group": "bed"}, r"\[bed\] group goes with file"),
        ({"points": [[0.0, 0.0], [0.1, 0.0]]}, r"\[bed\] the profile is flat"),
    ],
)
def test_scene_errors_name_the_key(bed, pattern) -> None:
    with pytest.raises(InputError, match=pattern) as info:
        case_from_dict(scene_with(**bed), source="scene.toml", base_dir=GEOMETRY)
    assert str(info.value).startswith("scene.toml: ")


def test_scene_cross_checks() -> None:
    only = r"\[bed\] file applies only to shape = 'profile'"
    with pytest.raises(InputError, match=only):
        case_from_dict({**SCENE, "bed": {"shape": "triangular", "amplitude": 0.036,
                                         "wavelength": 0.072, "file": "x.csv"}})
    # dx = 0.01 m against a 0.005 m high strip
    low = {"points": [[0.0, 0.0], [0.0, 0.005], [0.1, 0.005], [0.1, 0.0]]}
    with pytest.raises(InputError, match=r"\[numerics.sph\] dx = 0.01 m exceeds the "
                                                  r"height of the \[bed\] profile \(0.005 m"):
        case_from_dict(scene_with(**low))
    with pytest.raises(InputError,
                       match=r"Scene.bed must be a Bed, got str \(or a ProfileBed\)"):
        Scene(name="x", channel=Channel(6.0), bed="sill",  # type: ignore[arg-type]
              inflow=Inflow(0.1, 4.0))
    sc = Scene(name="x", channel=Channel(6.0), bed=baffles(start=2.0), inflow=Inflow(0.1, 4.0),
               gate=Gate(0.0, 0.1))
    assert sc.bed.end == 2.2


def test_scene_file_relative_to_the_scene(tmp_path) -> None:
    (tmp_path / "geo").mkdir()
    write(tmp_path / "geo", "blocks.csv", (GEOMETRY / "baffle_blocks.csv").read_text())
    text = (SCENES / "end_sill_f4.toml").read_text().replace(
        '"../geometry/end_sill.csv"', '"geo/blocks.csv"')
    case = load_case(write(tmp_path, "s.toml", text))
    assert np.allclose(np.array(case.scene.bed.points), BAFFLES + [3.5, 0.0], rtol=0.0,
                       atol=TOL)


# --------------------------------------------------------------------------------------------
# the walls along a profile (sph.engine.walls.polyline_walls) and the flume
# --------------------------------------------------------------------------------------------


def test_polyline_walls_along_the_sill_are_uniform_with_normals_into_the_water() -> None:
    from sph.engine.walls import distance_to_polyline, polyline_walls

    dx = 0.01
    bed = ProfileBed(points=SILL, start=0.5)
    face = bed.profile(0.0, 1.2, 0.5 * dx)  # as the flume asks for it
    walls = polyline_walls(face, dx, 1000.0, layers=3, side=+1)
    d = distance_to_polyline(walls.x, walls.y, face)
    # every particle is one of the layers (k + 1/2) dx behind the face (1e-9 m: round-off)
    layer = np.round(d / dx - 0.5)
    assert np.allclose(d, (layer + 0.5) * dx, rtol=0.0, atol=1e-9)
    # the first layer in order along the face: spacing <= dx (each piece sampled at L/n,
    # n = ceil(L / dx)) and >= dx / 2 (the de-duplication radius of sph.engine.walls)
    first = np.flatnonzero(layer == 0)
    gaps = np.hypot(np.diff(walls.x[first]), np.diff(walls.y[first]))
    assert gaps.max() <= dx * (1 + 1e-9) and gaps.min() >= 0.5 * dx * (1 - 1e-9)
    # the faces continue the fluid lattice: 0.5 m of floor upstream of the sill is 50 dx,
    # so the particles there are spaced by exactly dx (to round-off of the positions)
    floor = first[walls.x[first] < 0.5 - dx]
    assert np.allclose(np.diff(walls.x[floor]), dx, rtol=0.0, atol=1e-12)
    # normals point into the water: a step of dx/4 past the face along n ends above the bed,
    # off the face, at every particle, the four corners of the sill included; dx/4 from the
    # face where the normal is a face's (on a corner arc it points into the corner's wedge,
    # so the point lands closer to the two faces)
    q = np.column_stack([walls.x, walls.y]) + (d + 0.25 * dx)[:, None] * np.column_stack(
        [walls.nx, walls.ny])
    assert np.all(q[:, 1] > bed.elevation(q[:, 0]))
    dq = distance_to_polyline(q[:, 0], q[:, 1], face)
    arc = np.minimum(np.abs(walls.nx), np.abs(walls.ny)) > 1e-9
    assert arc.sum() >= 6  # the wedges behind both feet, in every layer
    assert np.allclose(dq[~arc], 0.25 * dx, rtol=0.0, atol=1e-9)
    assert np.all((dq[arc] > 0.01 * dx) & (dq[arc] <= 0.25 * dx + 1e-9))
    # the feet of the sill (concave seen from the water) are filled with corner arcs whose
    # normals point at the corner, between the floor's (0, 1) and the face's (-1, 0) / (1, 0)
    for corner, sx in ((0.5, -1.0), (0.6, 1.0)):
        near = (np.hypot(walls.x - corner, walls.y) < 0.6 * dx) & (layer == 0)
        assert near.sum() == 1
        assert walls.nx[near][0] * sx > 0.5 and walls.ny[near][0] > 0.5
    # first layer: behind the crest (z = 0.05) the normal is up, behind the upstream face
    # (x = 0.5) upstream, behind the downstream face (x = 0.6) downstream
    row = layer == 0
    for sel, n in (((np.abs(walls.y - 0.045) < 1e-9) & (walls.x > 0.5), (0.0, 1.0)),
                   ((np.abs(walls.x - 0.505) < 1e-9) & (walls.y > 0.0), (-1.0, 0.0)),
                   ((np.abs(walls.x - 0.595) < 1e-9) & (walls.y > 0.0), (1.0, 0.0))):
        assert (sel & row).sum() >= 2
        assert np.allclose(walls.nx[sel & row], n[0]) and np.allclose(walls.ny[sel & row], n[1])


def test_end_sill_flume_builds_and_runs() -> None:
    from sph.engine.physics import BOUNDARY, FLUID
    from sph.scenarios.flume import flume_from_case, run_flume

    d = load_case(SCENES / "end_sill_f4.toml").to_dict()
    d["numerics"]["sph"] = {"particles_per_y1": 4.0}  # dx = 0.025 m: the sill is 2 dx high
    fl = flume_from_case(case_from_dict(d))
    setup = fl.build()
    assert np.allclose(setup.bed_points[1:-1], SILL + [3.5, 0.0], rtol=0.0, atol=TOL)
    p = setup.particles
    f, b = p.kind == FLUID, p.kind == BOUNDARY
    assert np.all(p.y[f] > fl.bed_z(p.x[f]))  # no water inside the sill
    # boundary particles stand behind the sill's faces, above the floor's three layers
    on_sill = b & (p.x > 3.5) & (p.x < 3.6) & (p.y > 0.0)
    assert on_sill.sum() >= 4
    res = run_flume(fl, t_end=0.05, average=0.02, threads=1)
    # particle bookkeeping (in = out + storage, counted in particles) is exact by construction
    assert res.summary["mass_balance_error"] == 0.0
    assert np.all(np.isfinite(res.series["n_fluid"]))


# --------------------------------------------------------------------------------------------
# gmsh formats (optional extra)
# --------------------------------------------------------------------------------------------


def test_geo_sill_reads_to_its_corners() -> None:
    pytest.importorskip("gmsh")
    pts, curved = read_profile(GEOMETRY / "end_sill.geo")
    assert np.allclose(pts, SILL, rtol=0.0, atol=GMSH_TOL) and not curved.any()
    assert np.allclose(pts, load_profile(GEOMETRY / "end_sill.csv"), rtol=0.0, atol=GMSH_TOL)
    bed = ProfileBed.from_file(GEOMETRY / "end_sill.geo", offset=3.5)
    assert np.allclose(np.array(bed.points), SILL + [3.5, 0.0], rtol=0.0, atol=GMSH_TOL)


def test_msh_from_the_geo_gives_the_same_profile(tmp_path) -> None:
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(GEOMETRY / "end_sill.geo"))
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.01)  # several elements per edge
        gmsh.model.mesh.generate(1)
        gmsh.write(str(tmp_path / "sill.msh"))
        # load_profile inside an initialised gmsh leaves the caller's model current
        pts = load_profile(tmp_path / "sill.msh")
        assert gmsh.model.getCurrent() == "end_sill"
    finally:
        gmsh.finalize()
    assert np.allclose(pts, SILL, rtol=0.0, atol=GMSH_TOL)


def test_step_written_by_opencascade_gives_the_same_profile(tmp_path) -> None:
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        # the file then says mm and holds 100 for 0.1 m; read back in metres by load_profile
        gmsh.option.setString("Geometry.OCCTargetUnit", "M")
        gmsh.model.add("step")
        occ = gmsh.model.occ
        corners = [occ.addPoint(x, z, 0.0) for x, z in SILL]
        lines = [occ.addLine(corners[i], corners[(i + 1) % 4]) for i in range(4)]
        occ.addPlaneSurface([occ.addCurveLoop(lines)])
        occ.synchronize()
        try:
            gmsh.write(str(tmp_path / "sill.step"))
        except Exception as exc:  # a gmsh built without OpenCASCADE cannot write STEP
            pytest.skip(f"gmsh cannot write STEP here: {exc}")
    finally:
        gmsh.finalize()
    pts = load_profile(tmp_path / "sill.step")
    assert np.allclose(pts, SILL, rtol=0.0, atol=GMSH_TOL)


GROUPED = """
// a domain box around a sill: only the physical group "bed" is the bed
Point(1) = {-0.5, 0, 0}; Point(2) = {0, 0, 0}; Point(3) = {0, 0.05, 0};
Point(4) = {0.1, 0.05, 0}; Point(5) = {0.1, 0, 0}; Point(6) = {0.6, 0, 0};
Point(7) = {0.6, 0.5, 0}; Point(8) = {-0.5, 0.5, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 5}; Line(5) = {5, 6};
Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 1};
Physical Curve("bed") = {1, 2, 3, 4, 5};
Physical Curve("walls") = {6, 7, 8};
"""


def test_physical_group_selects_the_bed(tmp_path) -> None:
    pytest.importorskip("gmsh")
    path = write(tmp_path, "box.geo", GROUPED)
    pts = load_profile(path)
    assert np.allclose(pts, [[-0.5, 0.0], [0.0, 0.0], [0.0, 0.05], [0.1, 0.05], [0.1, 0.0],
                             [0.6, 0.0]], rtol=0.0, atol=GMSH_TOL)
    # all curves: the box's lid is the envelope, and its side walls are the faces
    no_group = write(tmp_path, "nogroup.geo", GROUPED.replace('Physical Curve("bed")', "//"))
    assert np.allclose(load_profile(no_group), [[-0.5, 0.0], [-0.5, 0.5], [0.6, 0.5],
                                                [0.6, 0.0]], rtol=0.0, atol=GMSH_TOL)
    with pytest.raises(InputError, match=r"no physical group named 'sill' "
                                                  r"\(groups: 'bed', 'walls'\)"):
        load_profile(path, group="sill")


def test_curved_edge_is_sampled_with_exact_ends(tmp_path) -> None:
    pytest.importorskip("gmsh")
    # a rounded hump: a half circle of radius 0.05 m from (0, 0) over (0.05, 0.05) to (0.1, 0)
    geo = write(tmp_path, "hump.geo", """
Point(1) = {0, 0, 0}; Point(2) = {0.05, 0, 0}; Point(3) = {0.1, 0, 0};
Point(4) = {0.05, 0.05, 0};
Circle(1) = {1, 2, 4}; Circle(2) = {4, 2, 3}; Line(3) = {3, 1};
""")
    pts, curved = read_profile(geo, max_chord=0.001)
    assert np.array_equal(pts[[0, -1]], [[0.0, 0.0], [0.1, 0.0]])
    assert np.allclose(pts[np.argmax(pts[:, 1])], [0.05, 0.05], rtol=0.0, atol=GMSH_TOL)
    assert curved.all()
    chords = np.hypot(*np.diff(pts, axis=0).T)
    assert chords.max() <= 0.001 * (1 + 1e-6)  # uniform in the circle's angle parameter
    r = np.hypot(pts[:, 0] - 0.05, pts[:, 1])
    assert np.allclose(r, 0.05, rtol=0.0, atol=GMSH_TOL)  # the vertices lie on the circle
    bed = ProfileBed(points=pts, curved=tuple(curved), start=1.0)
    p = bed.profile(0.0, 2.0, 0.01)
    assert len(p) == math.ceil(math.pi * 0.05 / 0.01) + 3  # 16 chords and two floor ends


def test_gmsh_errors(tmp_path) -> None:
    pytest.importorskip("gmsh")
    bad = write(tmp_path, "bad.geo", "Point(1) = {0, 0, 0\n")
    with pytest.raises(InputError, match=r"bad\.geo: gmsh cannot read it"):
        load_profile(bad)
    points_only = write(tmp_path, "pts.geo", "Point(1) = {0, 0, 0};\n")
    with pytest.raises(InputError, match=r"no curves"):
        load_profile(points_only)
    tilted = write(tmp_path, "tilted.geo", "Point(1) = {0, 0, 0}; Point(2) = {1, 1, 1};\n"
                                           "Line(1) = {1, 2};\n")
    with pytest.raises(InputError, match=r"not a 2D drawing"):
        load_profile(tilted)
    # drawn in the x-z plane instead of x-y: read the same
    xz = write(tmp_path, "xz.geo", (GEOMETRY / "end_sill.geo").read_text().replace(
        "{0, height, 0}", "{0, 0, height}").replace("{length, height, 0}",
                                                    "{length, 0, height}"))
    assert np.allclose(load_profile(xz), SILL, rtol=0.0, atol=GMSH_TOL)
