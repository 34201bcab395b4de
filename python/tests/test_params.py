"""MicroParams and table4: the params.json checks and messages, from a dict or a file."""

import json

import pytest

import rockfit


def test_table4_is_the_papers_parameter_set():
    p = rockfit.table4()
    assert isinstance(p, rockfit.MicroParams)
    assert p.contact_stiffness_ratio == 2.5
    assert p.bond_kind == "parallel"
    assert p == rockfit.MicroParams.table4() == rockfit.MicroParams()
    assert len(p.hash) == 16


def test_a_dict_fills_the_missing_fields_from_table4_and_replace_checks_again():
    p = rockfit.MicroParams({"friction": 0.7})
    assert p.friction == 0.7
    assert p.contact_modulus_pa == rockfit.table4().contact_modulus_pa
    q = p.replace(contact_stiffness_ratio=1.5)
    assert q.contact_stiffness_ratio == 1.5 and q.friction == 0.7
    assert q.hash != p.hash
    with pytest.raises(ValueError, match="friction"):
        p.replace(friction=-1.0)


def test_a_params_file_round_trips(tmp_path):
    p = rockfit.table4().replace(friction=0.61)
    path = tmp_path / "params.json"
    p.save(path)
    assert rockfit.MicroParams(path) == p == rockfit.MicroParams.from_file(str(path))
    assert json.loads(p.to_json())["friction"] == 0.61


def test_bad_values_and_fields_raise_value_error_with_the_cli_message(tmp_path):
    with pytest.raises(ValueError, match=r"params file <dict>: friction must be a non-negative number, got -1"):
        rockfit.MicroParams({"friction": -1})
    with pytest.raises(ValueError, match=r"params file <dict>: invalid MicroParams field.*frictio"):
        rockfit.MicroParams({"frictio": 0.5})
    bad = tmp_path / "bad.json"
    bad.write_text('{\n  "friction": "high"\n}\n')
    with pytest.raises(ValueError, match=r"bad\.json: invalid MicroParams field.*line 2"):
        rockfit.MicroParams(bad)
    arr = tmp_path / "array.json"
    arr.write_text("[1, 2]")
    with pytest.raises(ValueError, match="must be a JSON object of MicroParams fields"):
        rockfit.MicroParams(arr)
    with pytest.raises(ValueError, match="not JSON data"):
        rockfit.MicroParams({"friction": float("nan")})
    with pytest.raises(OSError, match="missing.json"):
        rockfit.MicroParams(tmp_path / "missing.json")
    with pytest.raises(TypeError):
        rockfit.MicroParams(3.5)


def test_params_are_read_only():
    p = rockfit.table4()
    with pytest.raises(AttributeError):
        p.friction = 1.0
    with pytest.raises(AttributeError, match="no field"):
        p.no_such_field
