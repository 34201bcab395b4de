"""read_lab: the macro properties with their scatter, and the reader's messages."""

import pytest

import rockfit
from conftest import GAA_LAB


def test_gaa_lab_file_gives_the_macro_properties_with_scatter():
    lab = rockfit.read_lab(GAA_LAB)
    assert lab.name == "gaa"
    ucs = lab.macro.ucs_mpa
    assert ucs.mean == pytest.approx((5.28 + 6.09 + 5.33) / 3)
    assert ucs.n == 3 and ucs.std > 0
    assert lab.macro.tensile_mpa.n == 5
    assert 0 < lab.macro.mohr_coulomb.friction_angle_deg < 90 and lab.macro.mohr_coulomb.cohesion_mpa > 0
    assert "UCS" in lab.summary
    assert len(lab.lab.compression) == 6 and len(lab.lab.brazilian) == 5


def test_a_bad_lab_file_names_file_line_and_field(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("test_type,id,sigma3_mpa,sigma1_mpa\nucs,A,0,5.2\nucs,B,0,abc\n")
    with pytest.raises(ValueError, match=r"bad\.csv:3: field `sigma1_mpa`: `abc` is not a number"):
        rockfit.read_lab(bad)
    typo = tmp_path / "typo.csv"
    typo.write_text("test_type,id,sigma1_mpaa\nucs,A,5.2\n")
    with pytest.raises(ValueError, match=r"typo\.csv.*sigma1_mpaa"):
        rockfit.read_lab(typo)
    with pytest.raises((OSError, ValueError), match="missing.csv"):
        rockfit.read_lab(tmp_path / "missing.csv")
