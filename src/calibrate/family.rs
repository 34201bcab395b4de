//! How each model family changes the Yang plan: the same stages and report serve every family,
//! so the diagnosis's model selection calibrates each candidate exactly as a user would.

use anyhow::{bail, Result};

use super::config::{DriverConfig, Targets};
use super::knob::Knob;
pub use super::model::*;
use super::plan::{Plan, Stage, Start};
use super::problems::{Quantity, Target};
use super::virtual_tests::VirtualTest;

impl Model {
    /// The plan changed for this family: rolling resistance takes μ's place in stage 5 and
    /// in the polish; the closure gap fits the toe after stage 4 in every pass.
    pub fn adapt(self, plan: &mut Plan, t: &Targets, cfg: &DriverConfig) -> Result<()> {
        if self == Model::CrackClosure {
            let Some(toe) = t.toe_ratio else {
                bail!("the crack_closure family fits the toe of the lab's UCS curves, and the lab file has none (curve_file or curve_point rows on UCS tests)");
            };
            // E and ν as the lab reads them, at 50 % of the UCS peak: the elastic test's
            // 0.3 % strain on unbreakable bonds ends before wide gaps have closed, and an Ec
            // matched there came out 15 % stiff at the peak's half (hidden toe case, z +4.5)
            for s in plan.elastic.iter_mut() {
                s.tests = vec![VirtualTest::ucs()];
                s.strong_bonds = false;
            }
            plan.pass_extra.push(Stage {
                name: "4b gap for the toe".into(),
                knob: Knob::field("closure_gap_ratio").expect("closure_gap_ratio is a field"),
                target: Target {
                    quantity: Quantity::ToeRatio,
                    value: toe,
                    rel_tol: cfg.rel_tol,
                    within_noise: cfg.within_noise,
                },
                tests: vec![VirtualTest::ucs()],
                range: CLOSURE_GAP_RANGE,
                strong_bonds: false,
                start: Start::Current,
                increasing: false,
            });
        }
        if matches!(self, Model::Interlocking | Model::SlitFlatJoint) {
            let Some(tensile) = t.tensile_mpa else {
                bail!("the {} family fits σ̄c to the Brazilian T, and the lab file has no Brazilian tests", self.id());
            };
            // UCS from τ̄c alone: at τ̄c ≫ σ̄c the disc's T follows σ̄c only
            // (reports/hard_rock: 0.167 MPa at τ̄c = 2, 5 and 10 σ̄c), the UCS both
            plan.strength.name = "4 τ̄c for UCS".into();
            plan.strength.knob = Knob::shear_strength();
            plan.pass_extra.push(Stage {
                name: "4b σ̄c for T".into(),
                knob: Knob::tensile_strength(),
                target: Target {
                    quantity: Quantity::Tensile,
                    value: tensile,
                    rel_tol: cfg.rel_tol,
                    within_noise: cfg.within_noise,
                },
                tests: vec![VirtualTest::brazilian()],
                range: cfg.strength_range_mpa,
                strong_bonds: false,
                start: Start::Current,
                increasing: true,
            });
            return Ok(());
        }
        if self != Model::RollingResistance {
            return Ok(());
        }
        let rr = Knob::field("rolling_resistance").expect("rolling_resistance is a field");
        if let Some(f) = plan.friction.as_mut() {
            f.name = "5 μr for φ".into();
            f.knob = rr.clone();
            f.range = ROLLING_RESISTANCE_RANGE;
        }
        if let Some(p) = plan.polish.as_mut() {
            let s = &mut p.simplex;
            for (k, b) in s.knobs.iter_mut().zip(s.bounds.iter_mut()) {
                if *k == Knob::friction() {
                    *k = rr.clone();
                    *b = ROLLING_RESISTANCE_RANGE;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::{DriverConfig, Targets};
    use crate::params::{LawKind, MicroParams};

    #[test]
    fn rolling_resistance_takes_the_place_of_friction_in_stage_5_and_the_polish() {
        let t = Targets {
            youngs_modulus_gpa: 1.0,
            poisson_ratio: 0.2,
            ucs_mpa: 5.0,
            friction_angle_deg: Some(40.0),
            tensile_mpa: Some(1.0),
            confinements_mpa: vec![1.0, 2.0],
            toe_ratio: None,
        };
        let cfg = DriverConfig::default();
        let mut plan = Plan::yang(&t, &cfg);
        Model::RollingResistance.adapt(&mut plan, &t, &cfg).unwrap();
        let rr = Knob::field("rolling_resistance").unwrap();
        assert_eq!(plan.friction.as_ref().unwrap().knob, rr);
        let s = &plan.polish.as_ref().unwrap().simplex;
        assert!(s.knobs.contains(&rr) && !s.knobs.contains(&Knob::friction()));
        let p = Model::RollingResistance.start(&MicroParams::paper_table4());
        assert_eq!(p.rolling_resistance, ROLLING_RESISTANCE_START);
        assert_eq!(p.friction, 0.6);
        let fj = Model::FlatJoint.start(&MicroParams::paper_table4());
        assert_eq!(Model::of(&fj), Model::FlatJoint);
        let mut other = Plan::yang(&t, &cfg);
        Model::FlatJoint.adapt(&mut other, &t, &cfg).unwrap();
        assert_eq!(other.friction.unwrap().knob, Knob::friction());
    }

    #[test]
    fn crack_closure_fits_the_gap_to_the_toe_in_every_pass_and_needs_curves() {
        let mut t = Targets {
            youngs_modulus_gpa: 1.0,
            poisson_ratio: 0.2,
            ucs_mpa: 5.0,
            friction_angle_deg: Some(40.0),
            tensile_mpa: None,
            confinements_mpa: vec![1.0],
            toe_ratio: None,
        };
        let cfg = DriverConfig::default();
        let mut plan = Plan::yang(&t, &cfg);
        let e = Model::CrackClosure.adapt(&mut plan, &t, &cfg).unwrap_err();
        assert!(e.to_string().contains("curve"), "{e}");
        t.toe_ratio = Some(0.4);
        Model::CrackClosure.adapt(&mut plan, &t, &cfg).unwrap();
        let s = &plan.pass_extra[0];
        assert_eq!(s.knob, Knob::field("closure_gap_ratio").unwrap());
        assert_eq!(
            (s.target.quantity, s.target.value),
            (Quantity::ToeRatio, 0.4)
        );
        assert!(!s.increasing);
        assert!(plan
            .elastic
            .iter()
            .all(|e| e.tests == [VirtualTest::ucs()] && !e.strong_bonds));
        let p = Model::CrackClosure.start(&MicroParams::paper_table4());
        assert_eq!(p.closure_gap_ratio, CLOSURE_GAP_START);
        assert_eq!(Model::of(&p), Model::CrackClosure);
        assert_eq!(Model::ParallelBond.start(&p).closure_gap_ratio, 0.0);
        assert_eq!(Model::CrackClosure.fitted_parameters(true), 6);
    }

    /// Lac du Bonnet-like targets, its Brazilian T left out until a test sets it.
    fn granite_without_discs() -> Targets {
        Targets {
            youngs_modulus_gpa: 69.0,
            poisson_ratio: 0.26,
            ucs_mpa: 200.0,
            friction_angle_deg: Some(56.0),
            tensile_mpa: None,
            confinements_mpa: vec![2.0, 5.0],
            toe_ratio: None,
        }
    }

    #[test]
    fn interlocking_fits_tau_for_ucs_and_sigma_for_t_on_contact_bonds_over_a_wide_range() {
        let mut t = granite_without_discs();
        let cfg = DriverConfig::default();
        let mut plan = Plan::yang(&t, &cfg);
        let e = Model::Interlocking.adapt(&mut plan, &t, &cfg).unwrap_err();
        assert!(e.to_string().contains("Brazilian"), "{e}");
        t.tensile_mpa = Some(9.3);
        Model::Interlocking.adapt(&mut plan, &t, &cfg).unwrap();
        assert_eq!(plan.strength.knob, Knob::shear_strength());
        let s = &plan.pass_extra[0];
        assert_eq!(s.knob, Knob::tensile_strength());
        assert_eq!(
            (s.target.quantity, s.target.value),
            (Quantity::Tensile, 9.3)
        );
        assert_eq!(s.tests, [VirtualTest::brazilian()]);
        let p = Model::Interlocking.start(&MicroParams::paper_table4());
        assert_eq!(p.bond_kind, LawKind::Contact);
        assert_eq!(p.bond_gap_ratio, INTERLOCKING_RANGE);
        assert_eq!(p.bond_shear_mean_pa, 4.25e6);
        assert_eq!(p.bond_tensile_mean_pa, 4.25e6 / INTERLOCKING_STRENGTH_RATIO);
        assert_eq!(Model::of(&p), Model::Interlocking);
        // A start of the family keeps its own strengths and a wider range.
        let mut own = p.clone();
        own.bond_gap_ratio = 1.0;
        own.bond_tensile_mean_pa = 2e6;
        let q = Model::Interlocking.start(&own);
        assert_eq!((q.bond_gap_ratio, q.bond_tensile_mean_pa), (1.0, 2e6));
        assert_eq!(Model::Interlocking.fitted_parameters(true), 5);
    }

    #[test]
    fn slit_flat_joints_cut_slits_over_a_gap_and_fit_c_for_ucs_and_sigma_for_t() {
        let mut t = granite_without_discs();
        let cfg = DriverConfig::default();
        let mut plan = Plan::yang(&t, &cfg);
        let e = Model::SlitFlatJoint.adapt(&mut plan, &t, &cfg).unwrap_err();
        assert!(e.to_string().contains("slit_flat_joint family"), "{e}");
        t.tensile_mpa = Some(9.3);
        Model::SlitFlatJoint.adapt(&mut plan, &t, &cfg).unwrap();
        assert_eq!(plan.strength.knob, Knob::shear_strength());
        assert_eq!(plan.pass_extra[0].knob, Knob::tensile_strength());
        let p = Model::SlitFlatJoint.start(&MicroParams::paper_table4());
        assert_eq!(p.bond_kind, LawKind::FlatJoint);
        assert_eq!(
            (p.fj_slit_fraction, p.bond_gap_ratio),
            (SLIT_FRACTION, SLIT_INSTALLATION_GAP)
        );
        assert_eq!(p.bond_tensile_mean_pa, 4.25e6 / SLIT_STRENGTH_RATIO);
        assert_eq!(Model::of(&p), Model::SlitFlatJoint);
        // Another family closes the slits; a start of the family keeps its own.
        assert_eq!(Model::of(&Model::FlatJoint.start(&p)), Model::FlatJoint);
        let mut own = p.clone();
        own.fj_slit_fraction = 0.3;
        own.bond_tensile_mean_pa = 2e6;
        let q = Model::SlitFlatJoint.start(&own);
        assert_eq!((q.fj_slit_fraction, q.bond_tensile_mean_pa), (0.3, 2e6));
        assert_eq!(Model::SlitFlatJoint.fitted_parameters(true), 5);
    }
}
