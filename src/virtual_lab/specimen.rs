//! Turning cached packed geometry into a bonded specimen for given
//! micro-parameters: build a world, add the balls (and the genesis walls of a
//! cube), bond every contact, release the walls and relax. This is the cheap
//! per-trial part of sample preparation.

use anyhow::{bail, Context, Result};

use crate::dem::neighbour::candidate_pairs;
use crate::dem::{SimSettings, Vec3, Wall, World};
use crate::params::MicroParams;

use super::genesis::{equilibrate, genesis_params, PackedSample, ISOTROPIC_STRAIN};
use super::run::FAILED_BOND_FRACTION;
use super::spec::{RunOptions, SampleShape};

/// A bonded, relaxed specimen ready for loading.
pub struct Specimen {
    pub world: World,
    /// Box walls x−, x+, y−, y+, z−, z+ (cube) or only z−, z+ platens (disc: indices 4, 5
    /// hold the platens, the others are unused and equal to usize::MAX).
    pub walls: [usize; 6],
    /// Steps spent bonding and relaxing.
    pub preparation_steps: u64,
    pub bonds: usize,
    /// Mean bonds per core ball (`PackedSample::in_core`) right after bonding.
    pub core_bond_coordination: f64,
}

/// Extent of the balls along `axis`: (min of x−r, max of x+r).
pub fn ball_extent(world: &World, axis: usize) -> (f64, f64) {
    let b = world.balls();
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (p, r) in b.pos.iter().zip(&b.radius) {
        lo = lo.min(p[axis] - r);
        hi = hi.max(p[axis] + r);
    }
    (lo, hi)
}

/// Install `params` on the packed geometry, bond, release and relax.
pub fn prepare(params: &MicroParams, packed: &PackedSample, opts: &RunOptions) -> Result<Specimen> {
    let settings = SimSettings {
        density_scale: opts.density_scale,
        ..SimSettings::default()
    };
    let mut world = World::new(params.clone(), settings);
    let relief = prestress_relief(packed, params);
    let centre = Vec3::from(packed.centre);
    // No relief leaves the packing's coordinates as they are, bit for bit.
    let at = |p: [f64; 3]| match relief {
        0.0 => Vec3::from(p),
        _ => centre + (Vec3::from(p) - centre) * (1.0 + relief),
    };
    for (&p, &r) in packed.pos.iter().zip(&packed.radius) {
        world.add_ball(at(p), r);
    }
    let cube = matches!(packed.spec.shape, SampleShape::Cube { .. });
    let mut walls = [usize::MAX; 6];
    // Walls at the genesis positions: the cube keeps its packing walls while bonding;
    // the disc gets its two platens touching the top and bottom balls. (Not at the
    // carving box: a disc is carved by ball centre, so its balls reach up to Rmax beyond
    // it, and platens there would overlap them by a radius and blow the disc apart.)
    let (zlo, zhi) = ball_extent(&world, 2);
    for k in 0..6 {
        let axis = k / 2;
        if !cube && axis != 2 {
            continue;
        }
        let mut point = Vec3::zeros();
        let mut normal = Vec3::zeros();
        if k % 2 == 0 {
            point[axis] = if cube { at(packed.box_lo)[axis] } else { zlo };
            normal[axis] = 1.0;
        } else {
            point[axis] = if cube { at(packed.box_hi)[axis] } else { zhi };
            normal[axis] = -1.0;
        }
        walls[k] = world.add_wall(Wall::new(point, normal));
    }
    if cube {
        world.set_box_walls(walls);
    }
    let bonds = world.install_records(packed.spec.seed);
    let core_bond_coordination = core_bond_coordination(&world, packed);
    // Genesis leaves the balls in random order; along a Morton curve a bond's two balls sit
    // near each other in memory (1.15–1.24× faster at L/Dmin 30, docs/dem.md).
    world.reorder_spatially();
    // Release: move every wall clear of the sample, relax to equilibrium, then bring each
    // wall back to touch the relaxed sample.
    let gap = 0.5 * packed.spec.rmin_m();
    for k in 0..6 {
        if walls[k] == usize::MAX {
            continue;
        }
        let axis = k / 2;
        let w = &mut world.walls_mut()[walls[k]];
        w.point[axis] += if k % 2 == 0 { -gap } else { gap };
    }
    let intact = world.num_bonds();
    let steps = equilibrate(&mut world, 1e-3, 3_000).context("relaxing the bonded sample")?;
    check_release(&world, params, intact)?;
    world.zero_velocities();
    reposition_walls(&mut world, &walls);
    Ok(Specimen {
        world,
        walls,
        preparation_steps: steps,
        bonds,
        core_bond_coordination,
    })
}

/// The strain by which the packing is expanded before bonding so that it carries no more
/// than its genesis prestress (≈ 50 kPa) at a contact modulus above the genesis one. The
/// packing's overlaps were made at 1.25 GPa; at a granite's 59 GPa they would lock in 47×
/// the stress, 2.4 MPa, which on release loads the bonds in tension (PFC installs a small
/// isotropic stress at the model's own stiffness; Potyondy & Cundall 2004 used 0.1 MPa for
/// Lac du Bonnet granite). The strain c solves Σ R̃ (u − c·d)⁺ = Σ R̃ u / s over the
/// contacts (overlap u, centre distance d, kn ∝ R̃, s = Ec / Ec,genesis): the total contact
/// force stays the genesis one. 0 for s ≤ 1, so softer models keep the packing as it is.
fn prestress_relief(packed: &PackedSample, params: &MicroParams) -> f64 {
    let s = params.contact_modulus_pa / genesis_params().contact_modulus_pa;
    if s <= 1.0 {
        return 0.0;
    }
    let pos: Vec<Vec3> = packed.pos.iter().map(|&p| Vec3::from(p)).collect();
    let contacts: Vec<(f64, f64, f64)> = candidate_pairs(&pos, &packed.radius, 0.0)
        .into_iter()
        .filter_map(|(i, j)| {
            let (ri, rj) = (packed.radius[i as usize], packed.radius[j as usize]);
            let d = (pos[j as usize] - pos[i as usize]).norm();
            let u = ri + rj - d;
            (u > 0.0).then_some((u, d, 0.5 * (ri + rj)))
        })
        .collect();
    let force = |c: f64| -> f64 {
        contacts
            .iter()
            .map(|&(u, d, rt)| rt * (u - c * d).max(0.0))
            .sum()
    };
    let target = force(0.0) / s;
    let (mut lo, mut hi) = (
        0.0,
        contacts.iter().map(|&(u, d, _)| u / d).fold(0.0, f64::max),
    );
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The packing carries its prestress (`ISOTROPIC_STRAIN` of the contact modulus, at most the
/// genesis stress: `prestress_relief`) when it is bonded; on release the bonds take it in
/// tension. Bonds within a few times that stress break there, and a sample that lost more
/// than `FAILED_BOND_FRACTION` of its bonds is a heap, not a rock: say which parameters made
/// it, before any test runs on it (Table 4's stiffness with σ̄c = τ̄c = 0.05 MPa keeps 7 of
/// 1,367 bonds; before the relief a granite's 59 GPa with the paper's 4.25 MPa kept 61, and
/// its platens never seated).
fn check_release(world: &World, params: &MicroParams, intact: usize) -> Result<()> {
    let broke = intact.saturating_sub(world.num_bonds());
    if intact == 0 || (broke as f64) <= FAILED_BOND_FRACTION * intact as f64 {
        return Ok(());
    }
    let prestress_mpa = prestress_pa(params) / 1e6;
    bail!(
        "the bonded sample fell apart on release: {broke} of {intact} bonds broke under the \
         {prestress_mpa:.3} MPa prestress the packing carries at Ec {:.3} GPa, with bond \
         strengths σ̄c {:.3} MPa, τ̄c {:.3} MPa ({:.0}× the prestress): raise the bond \
         strengths (a rock's bonds are hundreds of times stronger)",
        params.contact_modulus_pa / 1e9,
        params.bond_tensile_mean_pa / 1e6,
        params.bond_shear_mean_pa / 1e6,
        params.bond_tensile_mean_pa.min(params.bond_shear_mean_pa) / prestress_pa(params),
    )
}

/// What checkpoint keys add for a model the prestress relief applies to (a contact modulus
/// above the genesis one): its results changed with the relief, so keys written before it
/// must not match, while every other key still does.
pub fn relief_key_marker(params: &MicroParams) -> &'static str {
    if params.contact_modulus_pa > genesis_params().contact_modulus_pa {
        ", prestress capped at genesis"
    } else {
        ""
    }
}

/// The isotropic stress the bonded packing carries: the genesis strain at the installed
/// contact modulus, capped at the genesis stress (`prestress_relief`).
pub fn prestress_pa(params: &MicroParams) -> f64 {
    ISOTROPIC_STRAIN
        * params
            .contact_modulus_pa
            .min(genesis_params().contact_modulus_pa)
}

/// Mean number of bonds of the balls whose centre lies in the packing's core.
fn core_bond_coordination(world: &World, packed: &PackedSample) -> f64 {
    let b = world.balls();
    let core: Vec<bool> = b
        .pos
        .iter()
        .map(|p| packed.in_core(&[p[0], p[1], p[2]]))
        .collect();
    let ends: usize = world
        .records()
        .iter()
        // Gapped contacts are records but not bonds.
        .filter(|bd| bd.kind.law().bond)
        .map(|bd| usize::from(core[bd.i as usize]) + usize::from(core[bd.j as usize]))
        .sum();
    ends as f64 / core.iter().filter(|c| **c).count().max(1) as f64
}

/// Put each existing wall on the sample's current extent (touching, no overlap).
pub fn reposition_walls(world: &mut World, walls: &[usize; 6]) {
    for k in 0..6 {
        if walls[k] == usize::MAX {
            continue;
        }
        let axis = k / 2;
        let (lo, hi) = ball_extent(world, axis);
        let w = &mut world.walls_mut()[walls[k]];
        w.point[axis] = if k % 2 == 0 { lo } else { hi };
    }
}
