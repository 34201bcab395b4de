"""fit and stability: arrays or a CSV, the committed report's numbers, bad input."""

import json

import numpy as np
import pytest

import rockfit
from conftest import GAA_STRENGTHS, REPO, SHARED


def gaa_table():
    rows = [l for l in GAA_STRENGTHS.read_text().splitlines() if l and not l.startswith("#")]
    head = rows[0].split(",")
    cols = [head.index(c) for c in ("sigma3_mpa", "sigma2_mpa", "sigma1_mpa")]
    data = np.array([[float(r.split(",")[i]) for i in cols] for r in rows[1:]])
    return data[:, 0], data[:, 1], data[:, 2]


def test_criteria_lists_every_slug():
    slugs = [s for s, _ in rockfit.criteria()]
    assert slugs[0] == "mohr_coulomb" and "modified_lade" in slugs and "drucker_prager_free" in slugs
    assert len(set(slugs)) == len(slugs) >= 6


def test_fit_on_arrays_equals_fit_on_the_csv_and_gives_parameters_and_rmse():
    s3, s2, s1 = gaa_table()
    a = rockfit.fit(s3, s2, s1, criteria=["mohr_coulomb", "drucker_prager_free"], grid=20)
    b = rockfit.fit(str(GAA_STRENGTHS), criteria="mohr_coulomb,drucker_prager_free", grid=20)
    assert len(a) == 2 and all(f.mode == "direct" for f in a)
    for fa, fb in zip(a, b):
        assert fa.values == fb.values and fa.rmse_mpa == fb.rmse_mpa
    mc = a.get("mohr_coulomb")
    assert set(mc.values) >= {"c", "phi"} or len(mc.values) == 2
    assert 0 < mc.rmse_mpa < 2 and mc.n_points == len(s1)
    both = rockfit.fit(s3, s2, s1, criteria=["mohr_coulomb"], mode="both", grid=20)
    assert sorted(f.mode for f in both) == ["direct", "paper"]
    assert both.best().rmse_mpa <= min(f.rmse_mpa for f in both)


def test_fit_reproduces_the_committed_polyaxial_report_bit_for_bit():
    data = SHARED / "data" / "polyaxial" / "westerly_granite.csv"
    if not data.exists():
        pytest.skip(f"{data} missing (../shared beside the checkout)")
    committed = json.loads((REPO / "reports" / "polyaxial" / "westerly_granite" / "fits.json").read_text())
    got = rockfit.fit(data, mode="both")  # the report's defaults: every criterion, grid 100
    want = committed["fits"]["fits"]
    assert len(got) == len(want)
    for g, w in zip(got.to_dict()["fits"], want):
        assert (g["criterion"], g["mode"]) == (w["criterion"], w["mode"])
        assert g["params"] == w["params"] and g["rmse_mpa"] == w["rmse_mpa"], g["label"]


@pytest.mark.parametrize(
    "args, kwargs, err, msg",
    [
        (([0, 1, 2], [0, 1, 3], [10, 0.5, 20]), {}, ValueError,
         r"arrays \(element n on line n \+ 2\): line 3, column `sigma1_mpa`: σ1 = 0.5 MPa is below σ2 = 1 MPa"),
        (([0, 5], [0, 1], [10, 20]), {}, ValueError, r"line 3, column `sigma2_mpa`: σ2 = 1 MPa is below σ3 = 5 MPa"),
        (([0, 1], [0, 1], [10]), {}, ValueError, "same length"),
        (([0, float("nan")], [0, 1], [10, 20]), {}, ValueError, "not a finite number"),
        (([0, 1, 2], [0, 1, 2], [5, 6, 7]), {"criteria": ["coulomb"]}, ValueError, "unknown criterion `coulomb`"),
        (([0, 1], [0, 1], [5, 6]), {"criteria": ["modified_lade"]}, ValueError, "too few for every chosen criterion"),
        (([0, 1, 2], [0, 1, 2], [5, 6, 7]), {"mode": "best"}, ValueError, "mode must be"),
        (([0, 1, 2], [0, 1, 2], [5, 6, 7]), {"grid": 1}, ValueError, "--grid must be at least 2"),
        (([0, 1, 2],), {}, TypeError, "needs sigma3, sigma2 and sigma1"),
        (("/no/such/table.csv",), {}, ValueError, "/no/such/table.csv: cannot read"),
    ],
)
def test_fit_bad_input(args, kwargs, err, msg):
    with pytest.raises(err, match=msg):
        rockfit.fit(*args, **kwargs)


def test_stability_studies_a_table_and_ranks_the_criteria():
    s3, s2, s1 = gaa_table()
    st = rockfit.stability(s3, s2, s1, criteria=["mohr_coulomb", "drucker_prager_free"],
                           bootstrap=5, k_folds=2, grid=10, progress=False)
    assert [r.criterion for r in st.ranking] and len(st.ranking) >= 2
    assert st.k_fold and st.bootstrap
    assert "Stability" in st.markdown or "k-fold" in st.markdown.lower()
    again = rockfit.stability(s3, s2, s1, criteria=["mohr_coulomb", "drucker_prager_free"],
                              bootstrap=5, k_folds=2, grid=10, progress=False)
    assert again.to_dict()["bootstrap"] == st.to_dict()["bootstrap"]  # same seed, same draws


def test_stability_bad_input():
    s3, s2, s1 = gaa_table()
    with pytest.raises(ValueError, match="--k-folds must be at least 2"):
        rockfit.stability(s3, s2, s1, k_folds=1, progress=False)
    with pytest.raises(ValueError, match="--limited-lowest"):
        rockfit.stability(s3, s2, s1, limited_lowest=0, progress=False)
    # a count given is held to the table, as the command holds it; None is the paper's 3
    with pytest.raises(ValueError, match=r"--limited-lowest 99 is more than the \d+ rows of the fullest σ3 level"):
        rockfit.stability(s3, s2, s1, limited_lowest=99, progress=False)
