//! Unstable runs stop with an error naming the likely cause: a time step too large for the
//! stiffness, or walls moving too fast; bad parameters are refused with the field named.

mod support;

use rockfit::dem::{DemError, SimSettings};
use rockfit::params::MicroParams;

#[test]
fn too_large_time_step_is_named() {
    let settings = SimSettings {
        fixed_dt_s: Some(5e-6),
        check_every: 10,
        ..Default::default()
    };
    let (mut w, _) = support::dem::bonded_lattice(5, 1, MicroParams::default(), settings, 0.0);
    let err = w.cycle(20_000).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            DemError::EnergyRunaway { .. } | DemError::NonFinite { .. } | DemError::Escaped { .. }
        ),
        "{msg}"
    );
    assert!(msg.contains("time step too large for stiffness"), "{msg}");
}

#[test]
fn too_fast_wall_is_named() {
    let settings = SimSettings {
        check_every: 10,
        ..Default::default()
    };
    let (mut w, _) = support::dem::bonded_lattice(5, 1, MicroParams::default(), settings, 500.0);
    let err = w.cycle(20_000).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("wall velocity too high"), "{msg}");
}

#[test]
fn bad_params_are_refused_with_the_field() {
    let mut p = MicroParams::default();
    p.contact_modulus_pa = -1.0;
    let (mut w, _) =
        support::dem::bonded_lattice(3, 1, MicroParams::default(), SimSettings::default(), 0.0);
    w.set_params(p);
    let msg = w.step().unwrap_err().to_string();
    assert!(msg.contains("contact_modulus_pa"), "{msg}");
}
