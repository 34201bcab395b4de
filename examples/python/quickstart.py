"""rockfit from Python in one page: UCS tests of the bonded-particle model for three contact
stiffness ratios kr = kn/ks, the failure criteria fitted to a true-triaxial strength table,
and both drawn with matplotlib.

    pip install ./python matplotlib
    python examples/python/quickstart.py [OUT.png]

The table is the GAA campaign committed in reports/true_triaxial/gaa/strengths.csv
(29 σ3, σ2 states of the calibrated GAA model, 3 seeds each). The picture goes to
examples/python/quickstart.png unless another path is given.
"""

import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rockfit  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
TABLE = REPO / "reports" / "true_triaxial" / "gaa" / "strengths.csv"
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("quickstart.png")
KR = (1.5, 2.5, 4.0)  # Table 4 has kr = 2.5
RESOLUTION = 10  # cube side / Dmin: seconds a test on a laptop; the paper used 59.3

t0 = time.monotonic()
fig, (ax_curve, ax_env) = plt.subplots(1, 2, figsize=(12, 5))

# 1. UCS for three kr values: the curve columns are NumPy arrays, the summary attributes.
print(f"UCS of the Table 4 model at L/Dmin {RESOLUTION}:")
for kr in KR:
    params = rockfit.table4().replace(contact_stiffness_ratio=kr)
    r = rockfit.simulate("ucs", params, resolution=RESOLUTION, seed=1, progress=False)
    print(f"  kr {kr:3.1f}: UCS {r.peak_stress_pa / 1e6:6.3f} MPa, E {r.young_modulus_pa / 1e9:5.3f} GPa, "
          f"ν {r.poisson_ratio:5.3f}, cracks at peak {r.cracks_at_peak.tension} tensile + "
          f"{r.cracks_at_peak.shear} shear")
    ax_curve.plot(100 * r.curve["axial_strain"], r.curve["axial_stress_mpa"],
                  label=f"kr = {kr:g}: UCS {r.peak_stress_pa / 1e6:.2f} MPa, E {r.young_modulus_pa / 1e9:.2f} GPa")
ax_curve.set(xlabel="axial strain (%)", ylabel="axial stress σ1 (MPa)",
             title=f"Virtual UCS tests (Table 4, L/Dmin {RESOLUTION}, seed 1)")
ax_curve.legend(fontsize=8)
ax_curve.grid(alpha=0.3)

# 2. The criteria fitted to the strength table (direct mode: least squares on σ1).
fits = rockfit.fit(TABLE)
print(f"criteria fitted to {TABLE.relative_to(REPO)} ({fits.n_points} points), direct mode:")
for f in sorted(fits, key=lambda f: f.rmse_mpa):
    print(f"  {f.label:28s} RMSE {f.rmse_mpa:.3f} MPa  " + ", ".join(f"{k} {v:.4g}" for k, v in f.values.items()))

# 3. The envelope: σ1 against σ2 at each σ3 level, the data and the two best criteria.
rows = fits.table.rows
s3 = np.array([r.sigma3_mpa for r in rows])
s2 = np.array([r.sigma2_mpa for r in rows])
s1 = np.array([r.sigma1_mpa for r in rows])
best = sorted(fits, key=lambda f: f.rmse_mpa)[:2]
colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
for i, level in enumerate(np.unique(s3)):
    c = colours[i % len(colours)]
    on = s3 == level
    ax_env.plot(s2[on], s1[on], "o", color=c, label=f"σ3 = {level:g} MPa")
    grid = np.linspace(level, max(s2[on].max(), level) * 1.05 + 0.1, 60)
    for f, style in zip(best, ("-", "--")):
        ax_env.plot(grid, f.predict(np.full_like(grid, level), grid), style, color=c, lw=1)
for f, style in zip(best, ("-", "--")):
    ax_env.plot([], [], style, color="k", lw=1, label=f"{f.label} (RMSE {f.rmse_mpa:.2f} MPa)")
ax_env.set(xlabel="σ2 (MPa)", ylabel="σ1 at failure (MPa)",
           title="GAA virtual true-triaxial strengths and fitted envelopes")
ax_env.legend(fontsize=7, ncol=2)
ax_env.grid(alpha=0.3)

fig.tight_layout()
fig.savefig(OUT, dpi=110)
print(f"wrote {OUT} in {time.monotonic() - t0:.1f} s")
