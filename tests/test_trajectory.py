"""Tests of drillsim.trajectory: minimum curvature against closed forms, and input errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from drillsim.config import schema
from drillsim.trajectory import (
    Trajectory,
    TrajectoryPoint,
    dogleg_between,
    ratio_factor,
    read_survey_csv,
    stations_from_sections,
    trajectory_from_config,
    unit_tangent_vector,
)

# circular build from vertical: KOP 1100 m, 10 deg/30 m to 90 deg, then 1500 m hold
KOP = 1100.0
RATE = 10.0  # deg/30 m
RADIUS = 30.0 / math.radians(RATE)  # m, R = 30 / (10 pi / 180) = 171.887 m
LANDING_MD = 1370.0
BUILD_STATIONS = ([0.0, KOP, LANDING_MD, 2870.0], [0.0, 0.0, 90.0, 90.0], [0.0, 0.0, 0.0, 0.0])
BUILD_SECTIONS = [
    {"vertical": KOP},
    {"build": {"rate": RATE, "to_inclination": 90.0}},
    {"hold": 1500.0},
]


def _displacement(point) -> float:
    return math.hypot(point.north, point.east)


def _build_trajectories():
    from_stations = Trajectory(*BUILD_STATIONS)
    from_sections = Trajectory(*stations_from_sections(BUILD_SECTIONS))
    return from_stations, from_sections


# --------------------------------------------------------------------------- closed forms
@pytest.mark.reference
def test_radius_constant():
    """Reference only: the build radius the closed-form checks of this file use."""
    assert RADIUS == pytest.approx(171.887, abs=1e-3)


@pytest.mark.parametrize("which", [0, 1], ids=["stations", "sections"])
def test_circular_build_closed_form(which):
    traj = _build_trajectories()[which]
    land = traj.at(LANDING_MD)
    assert land.inc_deg == pytest.approx(90.0, abs=1e-9)
    assert land.tvd == pytest.approx(KOP + RADIUS, abs=1e-6)
    assert _displacement(land) == pytest.approx(RADIUS, abs=1e-6)
    # mid-arc: 45 deg after 135 m of arc
    mid = traj.at(KOP + 0.5 * (LANDING_MD - KOP))
    assert mid.inc_deg == pytest.approx(45.0, abs=1e-9)
    assert mid.tvd == pytest.approx(KOP + RADIUS * math.sin(math.radians(45.0)), abs=1e-6)
    assert _displacement(mid) == pytest.approx(RADIUS * (1.0 - math.cos(math.radians(45.0))),
                                               abs=1e-6)
    # every point of the arc: TVD = KOP + R sin I, displacement R (1 - cos I)
    s = np.linspace(KOP, LANDING_MD, 37)
    pts = traj.at(s)
    inc_expected = (s - KOP) * RATE / 30.0
    np.testing.assert_allclose(pts.inc_deg, inc_expected, atol=1e-9)
    np.testing.assert_allclose(pts.tvd, KOP + RADIUS * np.sin(np.radians(inc_expected)),
                               atol=1e-6)
    np.testing.assert_allclose(np.hypot(pts.north, pts.east),
                               RADIUS * (1 - np.cos(np.radians(inc_expected))), atol=1e-6)
    # a point exactly at a station belongs to the interval ending there (KOP: vertical)
    assert pts.dls_deg_per_30m[0] == 0.0
    np.testing.assert_allclose(pts.dls_deg_per_30m[1:], RATE, atol=1e-9)
    assert traj.at(0.0).dls_deg_per_30m == 0.0
    # end of the hold
    end = traj.at(traj.hole_end_md)
    assert end.tvd == pytest.approx(KOP + RADIUS, abs=1e-6)
    assert end.north == pytest.approx(RADIUS + 1500.0, abs=1e-6)
    assert traj.curvature(1200.0) == pytest.approx(math.radians(RATE) / 30.0, rel=1e-12)
    assert traj.curvature(2000.0) == 0.0


def test_stations_and_sections_agree():
    a, b = _build_trajectories()
    s = np.linspace(0.0, 2870.0, 577)
    pa, pb = a.at(s), b.at(s)
    for name in ("tvd", "north", "east"):
        np.testing.assert_allclose(getattr(pa, name), getattr(pb, name), atol=1e-6)
    np.testing.assert_allclose(pa.inc_deg, pb.inc_deg, atol=1e-9)


def test_sections_emit_stations_at_most_30m_apart():
    md, inc, azi = stations_from_sections(BUILD_SECTIONS)
    build = (md >= KOP) & (md <= LANDING_MD)
    assert np.max(np.diff(md[build])) <= 30.0 + 1e-12
    assert md[-1] == pytest.approx(2870.0, abs=1e-12)
    assert md.dtype == inc.dtype == azi.dtype == np.float64
    np.testing.assert_allclose(inc[build], (md[build] - KOP) / 3.0, atol=1e-12)


def test_straight_inclined_section_is_exact():
    inc, azi, length = 37.0, 123.0, 850.0
    traj = Trajectory([0.0, length], [inc, inc], [azi, azi])
    i, a = math.radians(inc), math.radians(azi)
    assert traj.tvd[-1] == pytest.approx(length * math.cos(i), abs=1e-9)
    assert traj.north[-1] == pytest.approx(length * math.sin(i) * math.cos(a), abs=1e-9)
    assert traj.east[-1] == pytest.approx(length * math.sin(i) * math.sin(a), abs=1e-9)
    p = traj.at(300.0)
    assert p.tvd == pytest.approx(300.0 * math.cos(i), abs=1e-9)
    assert p.inc_deg == pytest.approx(inc, abs=1e-12)
    assert p.azi_deg == pytest.approx(azi, abs=1e-12)
    assert traj.dls_deg_per_30m.tolist() == [0.0, 0.0]


def test_first_station_below_surface():
    vertical = Trajectory([500.0, 600.0], [0.0, 0.0], [0.0, 0.0])
    assert (vertical.tvd[0], vertical.north[0], vertical.east[0]) == (500.0, 0.0, 0.0)
    # inclined first station: straight tangent from the wellhead
    tangent = Trajectory([100.0, 200.0], [60.0, 60.0], [90.0, 90.0])
    assert tangent.tvd[0] == pytest.approx(50.0, abs=1e-12)
    assert tangent.east[0] == pytest.approx(100.0 * math.sin(math.radians(60.0)), abs=1e-12)
    assert tangent.north[0] == pytest.approx(0.0, abs=1e-12)


def test_ratio_factor_zero_dogleg_and_series():
    assert float(ratio_factor(0.0)) == 1.0
    assert float(ratio_factor(1e-12)) == 1.0
    beta = np.array([1e-6, 5e-4, 9.99e-4, 1.001e-3, 0.1, 1.0, 2.5])
    exact = 2.0 / beta * np.tan(beta / 2.0)
    np.testing.assert_allclose(ratio_factor(beta), exact, rtol=1e-14)
    # RF(pi/2) = (4/pi) tan(pi/4) = 4/pi
    assert float(ratio_factor(math.pi / 2)) == pytest.approx(4.0 / math.pi, rel=1e-15)


def test_tiny_dogleg_is_accurate():
    # dogleg of 1e-7 deg: the cosine formula gives 0 or noise, atan2 of cross/dot does not
    t1 = unit_tangent_vector(np.radians(30.0), np.radians(45.0))
    t2 = unit_tangent_vector(np.radians(30.0 + 1e-7), np.radians(45.0))
    assert float(dogleg_between(t1, t2)) == pytest.approx(math.radians(1e-7), rel=1e-6)
    traj = Trajectory([0.0, 30.0], [30.0, 30.0 + 1e-7], [45.0, 45.0])
    assert traj.dls_deg_per_30m[1] == pytest.approx(1e-7, rel=1e-6)


def test_azimuth_wrap_is_a_2_degree_turn():
    traj = Trajectory([0.0, 30.0], [90.0, 90.0], [359.0, 1.0])
    assert math.degrees(traj.dogleg_rad[0]) == pytest.approx(2.0, abs=1e-10)
    assert traj.dls_deg_per_30m[1] == pytest.approx(2.0, abs=1e-10)
    mid = traj.at(15.0)
    assert min(mid.azi_deg, 360.0 - mid.azi_deg) == pytest.approx(0.0, abs=1e-9)
    assert 0.0 <= mid.azi_deg < 360.0
    quarter = traj.at(7.5)
    assert quarter.azi_deg == pytest.approx(359.5, abs=1e-9)
    # inclined: dogleg from the cosine formula with dA = 2 deg, not 358 deg
    inclined = Trajectory([0.0, 30.0], [20.0, 20.0], [359.0, 1.0])
    i, da = math.radians(20.0), math.radians(2.0)
    expected = math.acos(math.cos(0.0) - math.sin(i) ** 2 * (1.0 - math.cos(da)))
    assert inclined.dogleg_rad[0] == pytest.approx(expected, rel=1e-9)


def test_vertical_station_azimuth_is_ignored():
    a = Trajectory([0.0, 100.0, 130.0], [0.0, 0.0, 5.0], [0.0, 123.0, 45.0])
    b = Trajectory([0.0, 100.0, 130.0], [0.0, 0.0, 5.0], [0.0, 300.0, 45.0])
    assert math.degrees(a.dogleg_rad[1]) == pytest.approx(5.0, abs=1e-12)
    np.testing.assert_allclose(a.north, b.north, atol=1e-12)
    np.testing.assert_allclose(a.east, b.east, atol=1e-12)
    # inside the build from vertical, the azimuth is that of the build plane
    p = a.at(np.array([100.5, 115.0, 130.0]))
    np.testing.assert_allclose(p.azi_deg, 45.0, atol=1e-9)
    # along a vertical interval the azimuth is undefined: a wrap-aware interpolation
    q = a.at(50.0)
    assert q.inc_deg == 0.0
    assert 0.0 <= q.azi_deg < 360.0


def test_arc_interpolation_of_a_general_interval():
    # interpolated points lie on the arc: recomputing min curvature from the interpolated
    # stations reproduces the positions, and the tangent reaches the station at f = 1
    traj = Trajectory([1000.0, 1090.0], [20.0, 55.0], [300.0, 40.0])
    s = np.linspace(1000.0, 1090.0, 10)
    p = traj.at(s)
    dense = Trajectory(s, p.inc_deg, p.azi_deg)
    np.testing.assert_allclose(dense.tvd - dense.tvd[0] + traj.tvd[0], p.tvd, atol=1e-9)
    np.testing.assert_allclose(dense.north - dense.north[0] + traj.north[0], p.north,
                               atol=1e-9)
    np.testing.assert_allclose(dense.east - dense.east[0] + traj.east[0], p.east, atol=1e-9)
    # constant dogleg severity along the arc
    np.testing.assert_allclose(dense.dls_deg_per_30m[1:], traj.dls_deg_per_30m[1], rtol=1e-9)
    end = traj.at(1090.0)
    assert end.inc_deg == pytest.approx(55.0, abs=1e-9)
    assert end.azi_deg == pytest.approx(40.0, abs=1e-9)
    assert (end.tvd, end.north, end.east) == pytest.approx(
        (traj.tvd[-1], traj.north[-1], traj.east[-1]), abs=1e-9)


def test_at_scalar_and_array_and_unit_tangent():
    traj = _build_trajectories()[0]
    p = traj.at(1200.0)
    assert isinstance(p, TrajectoryPoint)
    assert isinstance(p.tvd, float)
    arr = traj.at([1200.0, 1300.0])
    assert arr.tvd.shape == (2,)
    t = traj.unit_tangent([1100.0, 1235.0, 1370.0])
    assert t.shape == (3, 3)
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-15)
    h = math.sqrt(0.5)
    np.testing.assert_allclose(t, [[0, 0, 1], [h, 0, h], [1, 0, 0]], atol=1e-12)
    assert traj.unit_tangent(1235.0).shape == (3,)
    # at the ends, within 1e-9 m tolerance
    assert traj.at(-1e-10).md == 0.0
    assert traj.at(2870.0 + 1e-10).md == 2870.0
    assert traj.hole_end_md == 2870.0


def test_station_arrays_are_read_only():
    traj = _build_trajectories()[0]
    with pytest.raises(ValueError):
        traj.tvd[0] = 1.0


# --------------------------------------------------------------------------- turn sections
def _turn_plan(rate, to_azimuth=None, length=None):
    return [
        {"vertical": 500.0},
        {"build": {"rate": 3.0, "to_inclination": 30.0, "azimuth": 10.0}},
        {"turn": {"rate": rate, "to_azimuth": to_azimuth, "length": length}},
    ]


def test_turn_reaches_target_azimuth_shortest_way():
    md, inc, azi = stations_from_sections(_turn_plan(-3.0, to_azimuth=350.0))
    assert azi[-1] == pytest.approx(350.0, abs=1e-12)
    assert md[-1] == pytest.approx(800.0 + 20.0 / 3.0 * 30.0, abs=1e-9)  # 20 deg left
    np.testing.assert_allclose(inc[-8:], 30.0)
    assert np.max(np.diff(md[-8:])) <= 30.0 + 1e-12
    # a right turn to 350 goes the long way round: 340 deg
    md_r, _, azi_r = stations_from_sections(_turn_plan(3.0, to_azimuth=350.0))
    assert azi_r[-1] == pytest.approx(350.0, abs=1e-9)
    assert md_r[-1] == pytest.approx(800.0 + 340.0 / 3.0 * 30.0, abs=1e-9)
    traj = Trajectory(md, inc, azi)
    end = traj.at(traj.hole_end_md)
    assert end.azi_deg == pytest.approx(350.0, abs=1e-9)
    assert end.inc_deg == pytest.approx(30.0, abs=1e-9)


def test_turn_by_length():
    md, inc, azi = stations_from_sections(_turn_plan(2.0, length=90.0))
    assert azi[-1] == pytest.approx(16.0, abs=1e-12)
    assert md[-1] == pytest.approx(890.0, abs=1e-12)


@pytest.mark.parametrize("spacing, tolerance", [(30.0, 0.03), (3.0, 3e-4)])
def test_turn_position_converges_to_the_constant_rate_curve(spacing, tolerance):
    # constant azimuth rate k at constant inclination I from s0:
    # N = sin I / k (sin(A0 + k s) - sin A0), E = sin I / k (cos A0 - cos(A0 + k s))
    md, inc, azi = stations_from_sections(_turn_plan(-3.0, to_azimuth=350.0),
                                          max_spacing=spacing)
    traj = Trajectory(md, inc, azi)
    start = traj.at(800.0)
    end = traj.at(traj.hole_end_md)
    i, a0, k = math.radians(30.0), math.radians(10.0), math.radians(-3.0) / 30.0
    s = traj.hole_end_md - 800.0
    north = math.sin(i) / k * (math.sin(a0 + k * s) - math.sin(a0))
    east = math.sin(i) / k * (math.cos(a0) - math.cos(a0 + k * s))
    assert end.north - start.north == pytest.approx(north, abs=tolerance)
    assert end.east - start.east == pytest.approx(east, abs=tolerance)
    assert end.tvd - start.tvd == pytest.approx(s * math.cos(i), abs=tolerance)


def test_drop_and_build_in_new_plane_after_vertical():
    md, inc, azi = stations_from_sections([
        {"build": {"rate": 2.0, "length": 60.0, "azimuth": 90.0}},
        {"build": {"rate": -2.0, "to_inclination": 0.0}},
        {"vertical": 100.0},
        {"build": {"rate": 1.5, "to_inclination": 3.0, "azimuth": 200.0}},
    ])
    assert inc[-1] == pytest.approx(3.0)
    assert azi[-1] == 200.0
    assert md[-1] == pytest.approx(60.0 + 60.0 + 100.0 + 60.0)
    Trajectory(md, inc, azi)


def test_sections_from_pydantic_models(tmp_path):
    cfg = schema.Trajectory(sections=[
        schema.Section(vertical=KOP),
        schema.Section(build=schema.BuildSection(rate=RATE, to_inclination=90.0)),
        schema.Section(hold=1500.0),
    ])
    traj = trajectory_from_config(cfg, tmp_path)
    assert traj.at(LANDING_MD).tvd == pytest.approx(KOP + RADIUS, abs=1e-6)
    # unit strings are converted by the schema
    cfg2 = schema.Trajectory(sections=[
        schema.Section(vertical="1100 m"),
        schema.Section(build=schema.BuildSection(rate="10 deg/30m", to_inclination="90 deg")),
        schema.Section(hold=1500.0),
    ])
    assert trajectory_from_config(cfg2, tmp_path).at(LANDING_MD).tvd == pytest.approx(
        KOP + RADIUS, abs=1e-6)


def test_trajectory_from_survey_and_file(tmp_path):
    cfg = schema.Trajectory(survey=schema.Survey(md=BUILD_STATIONS[0],
                                                 inclination=BUILD_STATIONS[1],
                                                 azimuth=BUILD_STATIONS[2]))
    traj = trajectory_from_config(cfg, tmp_path)
    assert traj.tvd[2] == pytest.approx(KOP + RADIUS, abs=1e-6)
    sub = tmp_path / "plans"
    sub.mkdir()
    _write(sub / "s.csv", "azi_deg,md_m,inc_deg\n0,0,0\n0,1100,0\n0,1370,90\n")
    from_file = trajectory_from_config(schema.Trajectory(survey_file="s.csv"), sub)
    assert from_file.tvd[2] == pytest.approx(KOP + RADIUS, abs=1e-6)
    absolute = trajectory_from_config({"survey_file": str(sub / "s.csv")}, tmp_path)
    assert absolute.n_stations == 3


def test_trajectory_from_config_needs_exactly_one(tmp_path):
    with pytest.raises(ValueError, match="exactly one of survey, survey_file or sections"):
        trajectory_from_config(schema.Trajectory(), tmp_path)
    with pytest.raises(ValueError, match="exactly one"):
        trajectory_from_config({"survey_file": "a.csv", "sections": [{"hold": 1.0}]},
                               tmp_path)


# --------------------------------------------------------------------------- survey CSV
def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_read_survey_csv_any_order_and_extra_columns(tmp_path):
    p = _write(tmp_path / "s.csv",
               "station_type, azi_deg ,tvd,md_m,inc_deg\n"
               "tie,0,0,0,0\n\n"
               "gyro,359.5,10,100.5,1.25\n")
    md, inc, azi = read_survey_csv(p)
    assert md.tolist() == [0.0, 100.5]
    assert inc.tolist() == [0.0, 1.25]
    assert azi.tolist() == [0.0, 359.5]
    assert md.dtype == np.float64


def test_read_survey_csv_missing_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        read_survey_csv(tmp_path / "nope.csv")


def test_read_survey_csv_missing_columns(tmp_path):
    p = _write(tmp_path / "s.csv", "md_m,inclination,azi_deg\n0,0,0\n10,1,0\n")
    with pytest.raises(ValueError) as info:
        read_survey_csv(p)
    message = str(info.value)
    assert "inc_deg" in message and "inclination" in message  # expected and found


def test_read_survey_csv_non_numeric(tmp_path):
    p = _write(tmp_path / "s.csv", "md_m,inc_deg,azi_deg\n0,0,0\n10,abc,0\n")
    with pytest.raises(ValueError, match=r"line 3.*inc_deg.*'abc'"):
        read_survey_csv(p)
    q = _write(tmp_path / "q.csv", "md_m,inc_deg,azi_deg\n0,0,0\n10,nan,0\n")
    with pytest.raises(ValueError, match="line 3"):
        read_survey_csv(q)
    short = _write(tmp_path / "short.csv", "md_m,inc_deg,azi_deg\n0,0,0\n10,1\n")
    with pytest.raises(ValueError, match="line 3.*azi_deg"):
        read_survey_csv(short)


def test_read_survey_csv_too_few_rows(tmp_path):
    p = _write(tmp_path / "s.csv", "md_m,inc_deg,azi_deg\n0,0,0\n")
    with pytest.raises(ValueError, match="at least 2 stations"):
        read_survey_csv(p)
    empty = _write(tmp_path / "e.csv", "")
    with pytest.raises(ValueError, match="empty"):
        read_survey_csv(empty)


# --------------------------------------------------------------------------- Trajectory errors
@pytest.mark.parametrize(
    "md, inc, azi, match",
    [
        ([0, 10, 20], [0, 1], [0, 0, 0], "equal lengths"),
        ([0], [0], [0], "at least 2 stations"),
        ([0, 10, 10], [0, 1, 2], [0, 0, 0], "strictly increasing"),
        ([0, 20, 10], [0, 1, 2], [0, 0, 0], "strictly increasing"),
        ([0, 10], [0, 181], [0, 0], r"within \[0, 180\]"),
        ([0, 10], [-1, 0], [0, 0], r"within \[0, 180\]"),
        ([0, float("nan")], [0, 0], [0, 0], "non-finite"),
        ([0, 10], [0, 180], [0, 0], "opposite directions"),
        ([[0, 10]], [[0, 1]], [[0, 0]], "1-D"),
        (["a", "b"], [0, 1], [0, 0], "not a list of numbers"),
    ],
)
def test_trajectory_validation(md, inc, azi, match):
    with pytest.raises(ValueError, match=match):
        Trajectory(md, inc, azi)


def test_at_outside_range():
    traj = Trajectory([100.0, 200.0], [0.0, 10.0], [0.0, 0.0])
    for bad in (99.0, 200.001, [150.0, 250.0]):
        with pytest.raises(ValueError, match="outside the surveyed trajectory"):
            traj.at(bad)
    with pytest.raises(ValueError, match="outside"):
        traj.unit_tangent(100.0 - 1e-6)
    with pytest.raises(ValueError, match="outside"):
        traj.curvature(0.0)
    with pytest.raises(ValueError, match="non-finite"):
        traj.at(float("nan"))


# --------------------------------------------------------------------------- section errors
@pytest.mark.parametrize(
    "sections, match",
    [
        ([{"vertical": 100}, {"build": {"rate": 0.0, "to_inclination": 30}}],
         "section 1: build rate must be non-zero"),
        ([{"build": {"rate": -2.0, "to_inclination": 30}}], "section 0: rate .* wrong sign"),
        ([{"build": {"rate": 2.0, "to_inclination": 30}},
          {"build": {"rate": 2.0, "to_inclination": 10}}], "section 1: rate .* wrong sign"),
        ([{"build": {"rate": 2.0, "to_inclination": 0}}], "section 0: already at"),
        ([{"build": {"rate": 2.0}}], "section 0: give exactly one of to_inclination or length"),
        ([{"build": {"rate": 2.0, "to_inclination": 30, "length": 10}}],
         "section 0: give exactly one"),
        ([{"build": {"rate": 2.0, "to_inclination": 200}}], r"section 0: .*\[0, 180\]"),
        ([{"build": {"rate": -2.0, "length": 30}}], r"section 0: .*ends at inclination -2"),
        ([{"build": {"rate": 2.0, "length": 300, "azimuth": 0}},
          {"build": {"rate": 2.0, "length": 30, "azimuth": 90}}],
         "section 1: build azimuth 90 deg differs"),
        ([{"build": {"rate": 2.0, "to_inclination": 30}}, {"vertical": 100}],
         "section 1: a vertical section needs inclination 0"),
        ([{"vertical": 100}, {"turn": {"rate": 2.0, "to_azimuth": 30}}],
         "section 1: a turn needs a non-vertical hole"),
        ([{"build": {"rate": 2.0, "to_inclination": 30}},
          {"turn": {"rate": 0.0, "to_azimuth": 30}}], "section 1: turn rate must be non-zero"),
        ([{"build": {"rate": 2.0, "to_inclination": 30}}, {"turn": {"rate": 1.0}}],
         "section 1: give exactly one of to_azimuth or length"),
        ([{"build": {"rate": 2.0, "to_inclination": 30}},
          {"turn": {"rate": 1.0, "to_azimuth": 0}}], "section 1: already at the target azimuth"),
        ([{"vertical": 100, "hold": 100}], "section 0: give exactly one of"),
        ([{}], "section 0: give exactly one of"),
        ([{"bulid": {"rate": 1}}], r"section 0: unknown key\(s\) \['bulid'\]"),
        ([{"build": {"rate": 1, "to_inc": 3}}], r"section 0: unknown key\(s\) \['to_inc'\]"),
        ([{"hold": -5}], "section 0: hold length must be positive"),
        ([{"hold": "long"}], "section 0: hold must be a number"),
        ([], "at least one section"),
    ],
)
def test_section_errors(sections, match):
    with pytest.raises(ValueError, match=match):
        stations_from_sections(sections)
