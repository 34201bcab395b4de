//! Plausibility of a parsed lab file for rock: every value within the ranges of
//! lab_data/README.md ("Plausible ranges"), with a guess at the unit where a factor of 10,
//! 100 or 1000 would bring a value in. `read.rs` checks the syntax; this checks the sense.

use std::path::Path;

use super::curve::modulus_at_half_peak;
use super::data::{CompressionKind, LabData};
use super::macros::MacroProps;
use super::read::{read_lab_file, LabError};

/// Strengths and stresses of rock, MPa (a weak gypsum to the strongest quartzite).
pub const STRENGTH_MPA: (f64, f64) = (0.1, 1000.0);
/// Young's modulus of rock, GPa.
pub const YOUNGS_GPA: (f64, f64) = (0.05, 200.0);
/// Poisson's ratio of rock.
pub const POISSON: (f64, f64) = (0.0, 0.5);
/// Largest |strain| on a rock's stress–strain curve (10 %).
pub const STRAIN_MAX: f64 = 0.1;
/// Brazilian disc thickness / diameter.
pub const DISC_T_OVER_D: (f64, f64) = (0.2, 2.0);
/// Specimen sizes (cube edge, disc diameter), mm.
pub const SAMPLE_MM: (f64, f64) = (10.0, 1000.0);
/// Bulk density of rock, kg/m³.
pub const DENSITY_KG_M3: (f64, f64) = (1000.0, 6000.0);
/// A triaxial peak may fall this many UCS standard deviations below the mean UCS (the
/// standard deviation taken as at least 10 % of the mean, so one UCS test has a scatter too).
pub const TRIAXIAL_BELOW_UCS_SD: f64 = 2.0;

/// One implausible value: its line in the lab file (0: the file as a whole), its field, and
/// what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    pub line: u64,
    pub field: String,
    pub msg: String,
}

impl Finding {
    /// `file:line: field `f`: msg`, as every lab error reads.
    pub fn show(&self, file: &Path) -> String {
        match self.line {
            0 => format!("{}: {}", file.display(), self.msg),
            l => format!(
                "{}:{l}: field `{}`: {}",
                file.display(),
                self.field,
                self.msg
            ),
        }
    }
}

/// `v` (in `unit`) outside `range`: the message, with the unit guessed from `hints`
/// ((factor, question): the first factor that brings `v` into the range).
fn outside(
    what: &str,
    v: f64,
    unit: &str,
    range: (f64, f64),
    hints: &[(f64, &str)],
) -> Option<String> {
    let inside = |x: f64| x >= range.0 && x <= range.1;
    if inside(v) {
        return None;
    }
    let u = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let mut msg = format!(
        "{what} {}{u} is outside {}–{}{u}, the range of rock",
        show(v),
        show(range.0),
        show(range.1)
    );
    if let Some((_, q)) = hints.iter().find(|(f, _)| inside(v * f)) {
        msg += &format!(": {q}");
    }
    Some(msg)
}

/// A number as a lab sheet gives it, in scientific notation where it is far off.
fn show(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-4..1e6).contains(&v.abs()) {
        return format!("{v:.3e}");
    }
    // four significant digits, trailing zeros dropped
    let d = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{v:.d$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

const STRESS_HINTS: &[(f64, &str)] = &[
    (1e-3, "is the column in kPa?"),
    (1e-6, "is the column in Pa?"),
    (1e3, "is the column in GPa?"),
];
const MODULUS_HINTS: &[(f64, &str)] = &[
    (1e-3, "is it in MPa?"),
    (1e-6, "is it in kPa?"),
    (1e-9, "is it in Pa?"),
];
const STRAIN_HINTS: &[(f64, &str)] = &[
    (1e-2, "are the strains in percent?"),
    (1e-3, "are the strains in ‰ (millistrain)?"),
    (1e-6, "are the strains in microstrain?"),
];
const SIZE_HINTS: &[(f64, &str)] = &[(1e3, "is it in m?"), (10.0, "is it in cm?")];

/// Every implausible value of `lab`, in file order.
pub fn check(lab: &LabData) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut add = |line: u64, field: &str, msg: Option<String>| {
        if let Some(msg) = msg {
            out.push(Finding {
                line,
                field: field.to_string(),
                msg,
            });
        }
    };
    let prop_line = |key: &str, i: usize| {
        lab.property_lines
            .iter()
            .filter(|(k, _)| k == key)
            .nth(i)
            .map_or(0, |(_, l)| *l)
    };
    if let Some(s) = lab.sample_size_mm {
        let l = prop_line("sample_size_mm", 0);
        add(
            l,
            "value",
            outside("sample_size_mm", s, "mm", SAMPLE_MM, SIZE_HINTS),
        );
    }
    for (i, e) in lab.youngs_modulus_gpa.iter().enumerate() {
        let l = prop_line("youngs_modulus_gpa", i);
        add(
            l,
            "value",
            outside("youngs_modulus_gpa", *e, "GPa", YOUNGS_GPA, MODULUS_HINTS),
        );
    }
    for (i, nu) in lab.poisson_ratio.iter().enumerate() {
        let l = prop_line("poisson_ratio", i);
        add(
            l,
            "value",
            outside(
                "poisson_ratio",
                *nu,
                "",
                POISSON,
                &[(1e-2, "is it in percent?")],
            ),
        );
    }
    for (i, d) in lab.density_kg_m3.iter().enumerate() {
        let l = prop_line("density_kg_m3", i);
        add(
            l,
            "value",
            outside(
                "density_kg_m3",
                *d,
                "kg/m³",
                DENSITY_KG_M3,
                &[(1e3, "is it in g/cm³?")],
            ),
        );
    }
    for t in &lab.compression {
        let what = match t.kind {
            CompressionKind::Ucs => "UCS peak σ1",
            CompressionKind::Triaxial => "triaxial peak σ1",
            CompressionKind::TrueTriaxial => "true-triaxial peak σ1",
        };
        add(
            t.line,
            "sigma1_mpa",
            outside(what, t.sigma1_peak_mpa, "MPa", STRENGTH_MPA, STRESS_HINTS),
        );
        if t.sigma3_mpa > STRENGTH_MPA.1 {
            add(
                t.line,
                "sigma3_mpa",
                outside(
                    "σ3",
                    t.sigma3_mpa,
                    "MPa",
                    (0.0, STRENGTH_MPA.1),
                    STRESS_HINTS,
                ),
            );
        }
        if t.sigma2_mpa > STRENGTH_MPA.1 {
            add(
                t.line,
                "sigma2_mpa",
                outside(
                    "σ2",
                    t.sigma2_mpa,
                    "MPa",
                    (0.0, STRENGTH_MPA.1),
                    STRESS_HINTS,
                ),
            );
        }
        if let Some(c) = &t.curve {
            let worst = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let ax = worst(&c.axial_strain);
            add(
                t.line,
                "axial_strain",
                outside(
                    &format!("largest axial strain of the curve of `{}`:", t.id),
                    ax,
                    "",
                    (0.0, STRAIN_MAX),
                    STRAIN_HINTS,
                ),
            );
            if let Some(lat) = &c.lateral_strain {
                add(
                    t.line,
                    "lateral_strain",
                    outside(
                        &format!("largest lateral strain of the curve of `{}`:", t.id),
                        worst(lat),
                        "",
                        (0.0, STRAIN_MAX),
                        STRAIN_HINTS,
                    ),
                );
            }
            let peak = worst(&c.axial_stress_mpa);
            if peak > STRENGTH_MPA.1 {
                add(
                    t.line,
                    "axial_stress_mpa",
                    outside(
                        &format!("largest stress of the curve of `{}`:", t.id),
                        peak,
                        "MPa",
                        (0.0, STRENGTH_MPA.1),
                        STRESS_HINTS,
                    ),
                );
            }
        }
    }
    for b in &lab.brazilian {
        add(
            b.line,
            "diameter_mm",
            outside("disc diameter", b.diameter_mm, "mm", SAMPLE_MM, SIZE_HINTS),
        );
        let ratio = b.thickness_mm / b.diameter_mm;
        if !(DISC_T_OVER_D.0..=DISC_T_OVER_D.1).contains(&ratio) {
            add(b.line, "thickness_mm", Some(format!(
                "disc thickness {} mm for a diameter of {} mm: t/D = {ratio:.3} is outside {}–{} (ISRM: about 0.5)",
                b.thickness_mm, b.diameter_mm, DISC_T_OVER_D.0, DISC_T_OVER_D.1
            )));
        }
        let t = b.tensile_mpa();
        if let Some(mut m) = outside("Brazilian σt = 2P/(πDt)", t, "MPa", STRENGTH_MPA, &[]) {
            if (STRENGTH_MPA.0..=STRENGTH_MPA.1).contains(&(t * 1e-3)) {
                m += ": is load_kn in N?";
            }
            add(b.line, "load_kn", Some(m));
        }
        if let Some(r) = b.tensile_reported_mpa {
            add(
                b.line,
                "tensile_mpa",
                outside("reported σt", r, "MPa", STRENGTH_MPA, STRESS_HINTS),
            );
        }
    }
    // the derived values: T below UCS, triaxial peaks above the UCS's lower scatter, E and ν
    // readable off the curves where they are not reported
    let mac = MacroProps::from_lab(lab);
    if let (Some(u), Some(t)) = (&mac.ucs_mpa, &mac.tensile_mpa) {
        if t.mean >= u.mean {
            let l = lab.brazilian.first().map_or(0, |b| b.line);
            let q = if t.mean * 1e-3 < u.mean && t.mean * 1e-3 >= STRENGTH_MPA.0 {
                "is load_kn in N?"
            } else {
                "check the units of load_kn, diameter_mm and thickness_mm"
            };
            add(l, "load_kn", Some(format!(
                "Brazilian T = {:.4} MPa (mean of 2P/(πDt)) is not below the UCS {:.4} MPa: rock is weaker in tension (UCS/T is 3–30); {q}",
                t.mean, u.mean
            )));
        }
    }
    if let Some(u) = &mac.ucs_mpa {
        let sd = u.std_or_zero().max(0.1 * u.mean);
        let lower = u.mean - TRIAXIAL_BELOW_UCS_SD * sd;
        for t in lab.triaxial_tests() {
            if t.sigma1_peak_mpa < lower {
                add(t.line, "sigma1_mpa", Some(format!(
                    "triaxial peak σ1 {} MPa at σ3 {} MPa is below the UCS's lower scatter {lower:.4} MPa (mean {:.4} − {TRIAXIAL_BELOW_UCS_SD}·{sd:.3}): confinement strengthens rock; is it σ1 − σ3, or in another unit than the UCS?",
                    t.sigma1_peak_mpa, t.sigma3_mpa, u.mean
                )));
            }
        }
    }
    let reported_e = !lab.youngs_modulus_gpa.is_empty();
    let reported_nu = !lab.poisson_ratio.is_empty();
    for t in lab.ucs_tests() {
        let Some(c) = &t.curve else { continue };
        if reported_e && (reported_nu || c.lateral_strain.is_none()) {
            continue;
        }
        match modulus_at_half_peak(c) {
            None => add(t.line, "axial_strain", Some(format!(
                "E cannot be read off the curve of `{}` (no rise of stress with strain up to its peak: strains all equal, or the peak at the first point)",
                t.id
            ))),
            // ν off a curve is a ratio of two strains in one unit, so no unit slip shows in
            // it; above 0.5 it reads dilatancy before half the peak (bonded-sphere samples'
            // own curves give 0.53–0.99 at L/Dmin 10: tests/diagnose_hidden.rs), not a mistake.
            Some((e, _nu)) => {
                if !reported_e {
                    add(t.line, "axial_strain", outside(&format!("E read off the curve of `{}`:", t.id), e, "GPa", YOUNGS_GPA, &[(1e2, "are the strains in percent?"), (1e-3, "is the stress in kPa?"), (1e3, "are the strains in ‰?")]));
                }
            }
        }
    }
    out.sort_by_key(|f| f.line);
    out
}

/// Whether `lab_data`'s plausibility checks are enforced (`--allow-implausible` lifts them).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LabChecks {
    /// Run with a lab file whose values lie outside the ranges of rock (lab_data/README.md,
    /// "Plausible ranges"); each is printed as a warning and listed in the report.
    pub allow_implausible: bool,
}

/// Read a lab file and check it: implausible values are an error naming each (file, line,
/// field, the unit guessed), or with `checks.allow_implausible` warnings kept in
/// `LabData::overridden` for the report. A derived value that is not finite is always an error.
pub fn read_checked(path: &Path, checks: LabChecks) -> Result<LabData, LabError> {
    let mut lab = read_lab_file(path)?;
    let found: Vec<String> = check(&lab).iter().map(|f| f.show(path)).collect();
    if !found.is_empty() {
        if !checks.allow_implausible {
            return Err(LabError::Implausible {
                file: path.to_path_buf(),
                findings: found,
            });
        }
        for f in &found {
            eprintln!("warning (--allow-implausible): {f}");
        }
        lab.overridden = found;
    }
    if let Some(bad) = MacroProps::from_lab(&lab).not_finite() {
        return Err(LabError::File {
            file: path.to_path_buf(),
            msg: format!("derived {bad} is not a finite number (values too large to combine)"),
        });
    }
    Ok(lab)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_is_guessed_by_the_factor_that_fits() {
        let m = outside("UCS", 5567.0, "MPa", STRENGTH_MPA, STRESS_HINTS).unwrap();
        assert!(m.contains("kPa?"), "{m}");
        let m = outside("E", 1070.0, "GPa", YOUNGS_GPA, MODULUS_HINTS).unwrap();
        assert!(m.contains("in MPa?"), "{m}");
        let m = outside("UCS", 1e300, "MPa", STRENGTH_MPA, STRESS_HINTS).unwrap();
        assert!(!m.contains('?') && m.contains("1.000e300"), "{m}");
        assert_eq!(show(0.05681194848608295), "0.05681");
        assert_eq!(show(5280.0), "5280");
        assert_eq!(show(5.28), "5.28");
        assert!(outside("UCS", 5.0, "MPa", STRENGTH_MPA, STRESS_HINTS).is_none());
    }
}
