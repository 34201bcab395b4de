//! A servo-held wall reaches its target stress on a packed sample and holds it; the wall
//! stress agrees with a measurement sphere in the middle of the sample.

mod support;

use rockfit::dem::{Vec3, WallControl};
use rockfit::params::MicroParams;

#[test]
fn servo_walls_reach_and_hold_target_stress() {
    let (mut w, ids) = support::dem::packed_cube(400, 0.02, 1e5, 3, MicroParams::default());
    let target = 3e5;
    for &i in &ids {
        if let WallControl::Servo { max_speed_m_s, .. } = w.walls()[i].control {
            w.walls_mut()[i].control = WallControl::Servo {
                target_stress_pa: target,
                chi: 0.5,
                max_speed_m_s,
            };
        }
    }
    let mut reached = None;
    for k in 0..100 {
        w.cycle(100).unwrap();
        if ids
            .iter()
            .all(|&i| (w.wall_stress_pa(i) - target).abs() < 0.01 * target)
        {
            reached = Some(k);
            break;
        }
    }
    assert!(
        reached.is_some(),
        "servo did not reach {target} Pa: {:?}",
        ids.map(|i| w.wall_stress_pa(i))
    );
    for _ in 0..20 {
        w.cycle(100).unwrap();
        for &i in &ids {
            let s = w.wall_stress_pa(i);
            assert!(
                (s - target).abs() < 0.03 * target,
                "wall {i} drifted to {s}"
            );
        }
    }
    // Measurement sphere in the middle sees the same isotropic state (loose: 400 balls).
    let size = w.box_size_m();
    let mut centre = Vec3::zeros();
    for a in 0..3 {
        centre[a] = w.walls()[ids[2 * a]].point[a] + 0.5 * size[a];
    }
    let s = w.sphere_stress_pa(centre, 0.35 * size.min());
    let mean = s.trace() / 3.0;
    assert!(
        (mean - target).abs() < 0.25 * target,
        "sphere mean stress {mean} vs {target}"
    );
}
