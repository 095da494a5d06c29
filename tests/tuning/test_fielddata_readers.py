"""Field-data readers (drillsim.fielddata): unit suffixes, --column maps, LAS, and the
messages for files that cannot be used."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drillsim.errors import FieldDataError
from drillsim.fielddata import parse_column_option, read_field_data

KLBF = 4448.221615260501
FTLBF = 1.3558179483314004


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_suffix_units_load_directly(tmp_path):
    p = write(tmp_path, "a.csv",
              "bit_depth_ft,pick_up_hookload_klbf,slack_off_hookload_lbf,rotating_hookload_N,"
              "off_bottom_torque_ftlbf,hookload_kN,surface_torque_kNm,wob_kN,surface_rpm,"
              "rop_m_per_h\n"
              "1000,100,90000,400000,5000,300,4.5,50,120,20\n")
    d = read_field_data(p)
    v = {k: float(a[0]) for k, a in d.values.items()}
    assert d.depth_name == "bit_depth"
    assert v["bit_depth"] == pytest.approx(304.8)
    assert v["pick_up_hookload"] == pytest.approx(100 * KLBF)
    assert v["slack_off_hookload"] == pytest.approx(90000 * KLBF / 1000)
    assert v["rotating_hookload"] == 400000.0
    assert v["off_bottom_torque"] == pytest.approx(5000 * FTLBF)
    assert v["hookload"] == 300e3 and v["surface_torque"] == 4.5e3 and v["wob"] == 50e3
    assert v["surface_rpm"] == 120.0
    assert v["rop"] == pytest.approx(20 / 3600)


def test_volve_style_headers_and_extra_columns(tmp_path):
    p = write(tmp_path, "v.csv",
              "md_m,tvd_m,hookload_kN,wob_kN,surface_torque_kNm,surface_rpm,spp_kPa,"
              "mud_density_sg,bit_diameter_mm\n"
              "500,499,900,60,3.2,140,9000,1.21,311.15\n")
    d = read_field_data(p)
    assert d.depth_name == "md"
    assert d.values["mud_density"][0] == pytest.approx(1210.0)
    assert d.values["bit_diameter"][0] == pytest.approx(0.31115)
    assert "spp_kPa" in d.headers and "spp" not in d.values


def test_column_option_maps_any_header(tmp_path):
    p = write(tmp_path, "m.csv", "Depth,HKLD,Torque (ft.lbf)\n1000,200,3000\n")
    d = read_field_data(p, ["bit_depth=Depth:ft", "pick_up_hookload=HKLD:klbf",
                            "off_bottom_torque=Torque (ft.lbf):ft*lbf"])
    assert d.values["bit_depth"][0] == pytest.approx(304.8)
    assert d.values["pick_up_hookload"][0] == pytest.approx(200 * KLBF)
    assert d.values["off_bottom_torque"][0] == pytest.approx(3000 * FTLBF)
    m = parse_column_option("hookload=HKLD:kN")
    assert (m.canonical, m.header, m.unit) == ("hookload", "HKLD", "kN")


def test_missing_values_become_nan(tmp_path):
    p = write(tmp_path, "n.csv", "md_m,hookload_kN\n1,\n2,NaN\n3,-999.25\n4,NA\n5,12\n")
    hl = read_field_data(p).values["hookload"]
    assert np.isnan(hl[:4]).all() and hl[4] == 12e3


@pytest.mark.parametrize("text,needles", [
    ("md_m,hookload_tonnes\n1,2\n", ["unknown unit 'tonnes'", "--column hookload="]),
    ("md_m,hookload_kN\n1,2\n3,abc\n", ["line 3", "'abc' is not a number"]),
    ("depth,hookload_kN\n1,2\n", ["no depth column", "columns found: depth, hookload_kN"]),
    ("md,hookload_kN\n1,2\n", ["has no unit suffix", "md_UNIT"]),
    ("md_m,hookload_kN,hookload_klbf\n1,2,3\n", ["two columns give hookload"]),
])
def test_bad_csv_messages(tmp_path, text, needles):
    p = write(tmp_path, "bad.csv", text)
    with pytest.raises(FieldDataError) as err:
        read_field_data(p)
    for n in needles:
        assert n in str(err.value)


def test_bad_column_options(tmp_path):
    p = write(tmp_path, "c.csv", "md_m,X\n1,2\n")
    for option, needle in [("hookload", "expected CANONICAL=HEADER"),
                           ("hook=X:kN", "unknown channel 'hook'"),
                           ("hookload=Y:kN", "no column 'Y'"),
                           ("hookload=X", "has no unit"),
                           ("hookload=X:furlong", "unknown unit 'furlong'")]:
        with pytest.raises(FieldDataError, match=needle):
            read_field_data(p, [option])


LAS = """~Version Information
 VERS.   2.0 : CWLS LOG ASCII STANDARD - VERSION 2.0
 WRAP.   NO  : One line per depth step
~Well Information
 STRT.M      1000.0 :
 STOP.M      1020.0 :
 STEP.M        10.0 :
 NULL.      -999.25 :
 WELL.   TWIN       : WELL
~Curve Information
 {index}
 HKLD.klbf          : hookload while tripping out
 SOW .kN            : slack-off weight
~A
 1000.0   100.0   400.0
 1010.0  -999.25  401.0
 1020.0   102.0   402.0
"""


def test_las_reads_curves_with_units(tmp_path):
    p = write(tmp_path, "t.las", LAS.format(index="DEPT.M             : depth"))
    d = read_field_data(p, ["pick_up_hookload=HKLD", "slack_off_hookload=SOW"])
    assert d.format == "las" and d.depth_name == "md"
    np.testing.assert_allclose(d.depth, [1000, 1010, 1020])
    assert d.values["pick_up_hookload"][0] == pytest.approx(100 * KLBF)
    assert math.isnan(d.values["pick_up_hookload"][1])  # the LAS NULL
    assert d.values["slack_off_hookload"][2] == 402e3


def test_las_without_depth_curve(tmp_path):
    p = write(tmp_path, "time.las", LAS.format(index="TIME.S             : time")
              .replace("STRT.M", "STRT.S").replace("STOP.M", "STOP.S").replace("STEP.M", "STEP.S"))
    with pytest.raises(FieldDataError) as err:
        read_field_data(p, ["pick_up_hookload=HKLD"])
    text = str(err.value)
    assert "no depth curve" in text and "TIME" in text and "--column bit_depth=" in text
