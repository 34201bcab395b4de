//! Genesis v4's elastic response and failure mode on a CI-sized sample (160 mm cube,
//! L/Dmin 10, one seed): no floaters left in the core, the bonding gap adds bonds there,
//! Table 4 fails mostly in tension, ν falls with kr, and the core-ball strain fit reads a
//! stiffer sample than the platens (wall contacts add compliance). The L/Dmin 15 numbers
//! behind the issue-9 acceptance are in docs/virtual_lab.md ("Genesis v4").

use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};

fn ucs(p: &MicroParams) -> rockfit::virtual_lab::TestResult {
    let sample = SampleSpec::cube(0.16, 10.0, 1);
    let opts = RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    };
    run_test(p, &sample, &TestSpec::Ucs, &opts).unwrap()
}

#[test]
fn genesis_v4_bonds_a_floater_free_core_and_fails_in_tension() {
    let t4 = MicroParams::paper_table4();
    let a = ucs(&t4);
    let i = &a.sample_info;
    eprintln!(
        "Table 4: {} balls, core {:?}, core bonds/ball {:.2}, grown {}, removed {}; UCS {:.3} MPa, E {:.3} GPa (core {:.3}), ν {:.3} (core {:.3}), cracks at peak {}/{}",
        i.balls, i.core, i.core_bond_coordination, i.floaters_grown, i.floaters_removed,
        a.peak_stress_pa * 1e-6, a.young_modulus_pa * 1e-9, a.young_modulus_core_pa * 1e-9,
        a.poisson_ratio, a.poisson_ratio_core, a.cracks_at_peak.tension, a.cracks_at_peak.shear
    );
    assert_eq!(i.core.floaters, 0, "a floater left in the core");
    assert!(i.floaters_grown > 0);
    assert!(
        i.core.coordination > 5.5,
        "core contacts/ball {}",
        i.core.coordination
    );
    assert!(i.core.porosity < 0.41, "core porosity {}", i.core.porosity);
    let (t, s) = (a.cracks_at_peak.tension, a.cracks_at_peak.shear);
    assert!(t >= 3 * s, "UCS-peak cracks {t} tensile / {s} shear");
    assert!(
        a.young_modulus_core_pa > a.young_modulus_pa,
        "core E {} vs platen E {}",
        a.young_modulus_core_pa,
        a.young_modulus_pa
    );

    let mut no_gap = t4.clone();
    no_gap.bond_gap_ratio = 0.0;
    let b = ucs(&no_gap);
    let zb = b.sample_info.core_bond_coordination;
    assert!(
        i.core_bond_coordination > zb + 0.5,
        "the bonding gap adds core bonds: {} vs {zb}",
        i.core_bond_coordination
    );

    let mut kr1 = t4.clone();
    kr1.contact_stiffness_ratio = 1.0;
    kr1.bond_stiffness_ratio = 1.0;
    let c = ucs(&kr1);
    eprintln!(
        "gap 0: ν {:.3}, core bonds/ball {zb:.2}; kr 1: ν {:.3} (core {:.3}), E {:.3} GPa",
        b.poisson_ratio,
        c.poisson_ratio,
        c.poisson_ratio_core,
        c.young_modulus_pa * 1e-9
    );
    assert!(
        c.poisson_ratio < a.poisson_ratio - 0.05,
        "ν at kr 1 ({}) vs kr 2.5 ({})",
        c.poisson_ratio,
        a.poisson_ratio
    );
}
