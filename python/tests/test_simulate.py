"""simulate: bit for bit the command's summary and curve, the arrays and pandas view,
thread independence, progress, Ctrl-C, and bad input."""

import csv
import json
import subprocess
import threading
import time
import _thread

import numpy as np
import pytest

import rockfit

RES = 6  # L/Dmin 6: about 100 balls, well under a second a test


def run_cli(cli, tmp_path, *args):
    out = tmp_path / "cli"
    subprocess.run([str(cli), "--quiet", "simulate", *args, "--out", str(out), "--no-cache"],
                   check=True, capture_output=True)
    (summary,) = out.glob("*_summary.json")
    (curve,) = out.glob("*_curve.csv")
    (cracks,) = out.glob("*_cracks.csv")
    with open(curve, newline="") as f:
        rows = list(csv.DictReader(f))
    with open(cracks, newline="") as f:
        crack_rows = list(csv.DictReader(f))
    return json.loads(summary.read_text()), rows, crack_rows


def assert_same_as_cli(r, summary, rows, crack_rows):
    mine = r.summary
    assert set(mine) == set(summary)
    # the run's wall time, and whether the packing came from a cache (this process may have
    # packed the sample before, the command does each time), are the only differences
    for d in (mine, summary):
        del d["wall_time_s"]
        del d["sample_info"]["from_cache"]
    assert mine == summary
    assert list(rows[0]) == list(rockfit.CURVE_COLUMNS)
    assert len(r.curve["step"]) == len(rows) > 10
    for col in rockfit.CURVE_COLUMNS:
        mine = r.curve[col]
        text = [row[col] for row in rows]
        if col in ("step", "cracks_tension", "cracks_shear"):
            assert mine.tolist() == [int(t) for t in text], col
        else:
            fmt = ".6f" if col.endswith("_mpa") else (".6e" if col == "platen_force_n" else ".8e")
            assert [float(format(v, fmt)) for v in mine] == [float(t) for t in text], col
    assert len(r.cracks["step"]) == len(crack_rows)
    assert [float(format(v, ".6e")) for v in r.cracks["x_m"]] == [float(c["x_m"]) for c in crack_rows]
    assert r.cracks["tensile"].tolist() == [c["mode"] == "tension" for c in crack_rows]


def test_ucs_is_the_commands_result_bit_for_bit(cli, tmp_path):
    r = rockfit.simulate("ucs", resolution=RES, seed=2, progress=False)
    assert_same_as_cli(r, *run_cli(cli, tmp_path, "ucs", "--resolution", str(RES), "--seed", "2"))
    assert r.peak_stress_pa > 1e6 and r.tensile_strength_pa is None
    assert r.cracks_at_peak.tension + r.cracks_at_peak.shear > 0
    assert r.sample_info.balls > 50
    assert r.params_hash == rockfit.table4().hash


def test_true_triaxial_with_own_params_is_the_commands_result(cli, tmp_path):
    p = rockfit.table4().replace(contact_stiffness_ratio=1.5)
    p.save(tmp_path / "params.json")
    r = rockfit.simulate("true-triaxial", p, resolution=RES, sigma3_mpa=0.5, sigma2_mpa=1.5,
                         progress=False)
    assert_same_as_cli(r, *run_cli(cli, tmp_path, "true-triaxial", "--resolution", str(RES),
                                   "--sigma3-mpa", "0.5", "--sigma2-mpa", "1.5",
                                   "--params", str(tmp_path / "params.json")))
    assert r.micro_params["contact_stiffness_ratio"] == 1.5
    assert r.params.contact_stiffness_ratio == 1.5
    assert r.test.sigma3_pa == 0.5e6


def test_brazilian_is_the_commands_result(cli, tmp_path):
    r = rockfit.simulate("brazilian", resolution=RES, progress=False)
    assert_same_as_cli(r, *run_cli(cli, tmp_path, "brazilian", "--resolution", str(RES)))
    assert r.tensile_strength_pa > 0


def test_one_thread_or_two_give_the_same_bits_and_a_dict_is_a_params_set():
    a = rockfit.simulate("ucs", {"friction": 0.6}, resolution=RES, threads=1, progress=False)
    b = rockfit.simulate("ucs", rockfit.table4().replace(friction=0.6), resolution=RES, threads=2,
                         progress=False)
    assert a.peak_stress_pa == b.peak_stress_pa
    assert np.array_equal(a.curve["axial_stress_mpa"], b.curve["axial_stress_mpa"])


def test_to_pandas_has_the_curve_csv_columns():
    pd = pytest.importorskip("pandas")
    r = rockfit.simulate("ucs", resolution=RES, progress=False)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(rockfit.CURVE_COLUMNS)
    assert df["axial_stress_mpa"].max() == pytest.approx(r.peak_stress_pa * 1e-6)


def test_progress_goes_to_the_callback_and_its_exception_stops_the_run():
    seen = []
    rockfit.simulate("ucs", resolution=RES, progress=lambda *a: seen.append(a))
    assert seen and all(isinstance(w, str) and d >= 0 and n >= 0 for w, d, n in seen)
    loading = [d for w, d, n in seen if w == "ucs"]
    assert loading and loading == sorted(loading)  # a few a second: a quick run may send one

    def boom(what, done, planned):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        rockfit.simulate("ucs", resolution=RES, progress=boom)
    # the stop request was withdrawn: the next run completes
    assert rockfit.simulate("ucs", resolution=RES, progress=False).peak_stress_pa > 0


def test_ctrl_c_raises_keyboard_interrupt_promptly_and_the_next_run_works():
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        # L/Dmin 14: a UCS test of several seconds
        rockfit.simulate("ucs", resolution=14, progress=False)
    assert time.monotonic() - t0 < 4.0
    timer.join()
    assert rockfit.simulate("ucs", resolution=RES, progress=False).peak_stress_pa > 0


@pytest.mark.parametrize(
    "kwargs, err, msg",
    [
        (dict(test="shear"), ValueError, "unknown test 'shear'"),
        (dict(test=3), TypeError, "test must be one of"),
        (dict(test="ucs", resolution=2), ValueError, r"--resolution \(size / Dmin\) must be in \[3, 200\], got 2"),
        (dict(test="ucs", sigma3_mpa=1.0), ValueError, "--sigma3-mpa does not apply to the ucs test"),
        (dict(test="triaxial", sigma3_mpa=-1.0), ValueError, "--sigma3-mpa must be a finite number ≥ 0"),
        (dict(test="true-triaxial", sigma3_mpa=2.0, sigma2_mpa=1.0), ValueError, "--sigma2-mpa must be a finite number ≥ σ3"),
        (dict(test="triaxial", sigma2_mpa=1.0), ValueError, "--sigma2-mpa does not apply to the triaxial test"),
        (dict(test="ucs", threads=0), ValueError, "--threads"),
        (dict(test="ucs", seed=1.5), TypeError, "seed must be an integer"),
        (dict(test="ucs", seed=-1), ValueError, "seed must be a whole number ≥ 0, got -1"),
        (dict(test="ucs", resolution="ten"), TypeError, "resolution must be a number"),
        (dict(test="ucs", max_strain=0.9), ValueError, r"--max-strain must be in"),
        (dict(test="ucs", params={"friction": -2}), ValueError, "friction must be a non-negative number"),
        (dict(test="ucs", params="/no/such/params.json"), OSError, "/no/such/params.json"),
    ],
)
def test_bad_input_raises_with_the_commands_message(kwargs, err, msg):
    with pytest.raises(err, match=msg):
        rockfit.simulate(**kwargs, progress=False)
