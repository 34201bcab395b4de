//! Flat-joint contact (Potyondy 2012, PFC's `flatjoint`): a flat interface of radius
//! R̄ = λ̄·min(R1, R2) between the balls, split into Nr radial × Na angular elements. Each
//! element is a spring pair at its centroid cᵉ (area Aᵉ, k̄n = Ēc/L, k̄s = k̄n/k̄r):
//! opening uᵉ = d − d0 + ∫(Δθ × cᵉ)·n, Fnᵉ = −k̄n·Aᵉ·uᵉ, ΔFsᵉ = −k̄s·Aᵉ·(Vs·Δt + Δθ × cᵉ)ₜ.
//! A bonded element breaks on its own stress: in tension at −Fnᵉ ≥ σ̄c·Aᵉ, in shear at
//! |Fsᵉ| ≥ (c̄ + σᵉ·tan φ̄b)·Aᵉ (σᵉ = Fnᵉ/Aᵉ); an unbonded (broken, slit or gapped) element
//! carries compression only and slips at μ·Fnᵉ. The moment Σ cᵉ × Fᵉ makes the interface
//! resist relative rotation while any element is bonded or closed.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub use crate::dem::record_state::{FjElement, FlatJointState};

use super::{LawState, RecordLaw};
use crate::dem::crack::CrackMode;
use crate::dem::geometry::{to_tangent_plane, PairGeom};
use crate::dem::pair_record::PairRecord;
use crate::dem::Vec3;
use crate::params::MicroParams;

/// Parameters of the flat-joint law (interface stiffness and strengths as the parallel
/// bond's: Ēc, k̄r, σ̄c, c̄ = τ̄c; friction μ of unbonded elements from the contacts).
#[derive(Clone, Copy, Debug)]
pub struct FlatJointLaw {
    pub modulus_pa: f64,
    pub stiffness_ratio: f64,
    pub friction: f64,
    pub tan_friction_angle: f64,
}

/// A unit vector perpendicular to n.
fn perpendicular(n: &Vec3) -> Vec3 {
    let a = n.iamin();
    let mut e = Vec3::zeros();
    e[a] = 1.0;
    (e - n * n.dot(&e)).normalize()
}

impl FlatJointState {
    /// Element layout for `p` (Nr rings × Na sectors of the unit disc), each element
    /// bonded, gapped (open by a gap uniform in [0, fj_gap_max_ratio·rmin]) or slit with the
    /// fractions of `p`, drawn from `rng` in element order.
    pub fn new(n: &Vec3, p: &MicroParams, rmin_m: f64, rng: &mut ChaCha8Rng) -> FlatJointState {
        let nr = p.fj_radial_elements.max(1);
        let na = p.fj_angular_elements.max(1);
        let phi = 2.0 * std::f64::consts::PI / na as f64;
        let sinc = if na == 1 {
            0.0
        } else {
            (0.5 * phi).sin() / (0.5 * phi)
        };
        let mut elements = Vec::with_capacity((nr * na) as usize);
        for k in 0..nr {
            let (r0, r1) = (k as f64 / nr as f64, (k + 1) as f64 / nr as f64);
            let ring = r1 * r1 - r0 * r0;
            let rho = 2.0 / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0) / ring * sinc;
            for m in 0..na {
                let theta = (m as f64 + 0.5) * phi;
                let (mut bonded, mut open_m) = (true, 0.0);
                if p.fj_gapped_fraction > 0.0 || p.fj_slit_fraction > 0.0 {
                    let u: f64 = rng.gen();
                    if u < p.fj_gapped_fraction {
                        bonded = false;
                        open_m = rng.gen::<f64>() * p.fj_gap_max_ratio * rmin_m;
                    } else if u < p.fj_gapped_fraction + p.fj_slit_fraction {
                        bonded = false;
                    }
                }
                elements.push(FjElement {
                    x: rho * theta.cos(),
                    y: rho * theta.sin(),
                    area_fraction: ring / na as f64,
                    bonded,
                    open_m,
                    fn_n: 0.0,
                    fs_n: Vec3::zeros(),
                });
            }
        }
        FlatJointState {
            t1: perpendicular(n),
            hand: 1.0,
            elements,
        }
    }

    /// Σ Aᵉ·|cᵉ|² / R̄², in units of πR̄²·R̄² (bending and twist of the element springs).
    pub fn second_moment_fraction(&self) -> f64 {
        self.elements
            .iter()
            .map(|e| e.area_fraction * (e.x * e.x + e.y * e.y))
            .sum()
    }

    pub fn bonded_elements(&self) -> usize {
        self.elements.iter().filter(|e| e.bonded).count()
    }
}

fn state(b: &PairRecord) -> &FlatJointState {
    match b.state.as_deref() {
        Some(LawState::FlatJoint(s)) => s,
        _ => panic!(
            "flat-joint record {}–{} without its element state",
            b.i, b.j
        ),
    }
}

impl FlatJointLaw {
    pub fn from_params(p: &MicroParams) -> Self {
        Self {
            modulus_pa: p.bond_modulus_pa,
            stiffness_ratio: p.bond_stiffness_ratio,
            friction: p.friction,
            tan_friction_angle: p.fj_friction_angle_deg.to_radians().tan(),
        }
    }

    fn unit_stiffness(&self, r1: f64, r2: f64) -> (f64, f64) {
        let kn = self.modulus_pa / (r1 + r2);
        (kn, kn / self.stiffness_ratio)
    }
}

impl RecordLaw for FlatJointLaw {
    fn new(p: &MicroParams) -> Self {
        Self::from_params(p)
    }

    fn genesis_state(
        &self,
        p: &MicroParams,
        n: &Vec3,
        (r1, r2): (f64, f64),
        rng: &mut ChaCha8Rng,
        _gaps: &mut ChaCha8Rng,
    ) -> Option<LawState> {
        Some(LawState::FlatJoint(FlatJointState::new(
            n,
            p,
            r1.min(r2),
            rng,
        )))
    }

    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        let (kn, ks) = self.unit_stiffness(g.r1, g.r2);
        let rb = b.radius_m;
        let area = std::f64::consts::PI * rb * rb;
        let (sigma_c, cohesion) = (b.tensile_strength_pa, b.shear_strength_pa);
        let u0 = g.d - b.d0_m;
        let n = g.n;
        let Some(LawState::FlatJoint(st)) = b.state.as_deref_mut() else {
            panic!(
                "flat-joint record {}–{} without its element state",
                b.i, b.j
            );
        };
        let t1 = to_tangent_plane(&st.t1, &n, g.spin);
        let t1 = t1.try_normalize(1e-6).unwrap_or_else(|| perpendicular(&n));
        st.t1 = t1;
        let t2 = n.cross(&t1) * st.hand;
        let vsdt = g.vs * dt;
        let (mut f, mut m) = (Vec3::zeros(), Vec3::zeros());
        let (mut fn_sum, mut fs_sum) = (0.0, Vec3::zeros());
        let mut mode = None;
        for e in st.elements.iter_mut() {
            let c = (t1 * e.x + t2 * e.y) * rb;
            let a = area * e.area_fraction;
            // Relative displacement of the element's two faces from the relative rotation.
            let du = g.dtheta.cross(&c);
            let dun = n.dot(&du);
            e.open_m += dun;
            let mut fne = -kn * a * (u0 + e.open_m);
            let mut fs = to_tangent_plane(&e.fs_n, &n, g.spin) - (vsdt + (du - n * dun)) * (ks * a);
            if e.bonded {
                if -fne >= sigma_c * a {
                    e.bonded = false;
                    mode = Some(CrackMode::Tension);
                } else if {
                    // |Fsᵉ| ≥ (c̄ + σᵉ·tan φ̄b)·Aᵉ, squared when the strength is positive.
                    let lim = cohesion * a + fne * self.tan_friction_angle;
                    lim <= 0.0 || fs.norm_squared() >= lim * lim
                } {
                    e.bonded = false;
                    mode = Some(CrackMode::Shear);
                }
            }
            if !e.bonded {
                if fne <= 0.0 {
                    fne = 0.0;
                    fs = Vec3::zeros();
                } else {
                    let limit = self.friction * fne;
                    let s2 = fs.norm_squared();
                    if s2 > limit * limit {
                        fs *= limit / s2.sqrt();
                    }
                }
            }
            e.fn_n = fne;
            e.fs_n = fs;
            let fe = n * fne + fs;
            f += fe;
            m += c.cross(&fe);
            fn_sum += fne;
            fs_sum += fs;
        }
        // Resultants in the shared fields, for inspection and export.
        b.fn_n = fn_sum;
        b.fs_n = fs_sum;
        b.mt_nm = n.dot(&m);
        b.mb_nm = m - n * b.mt_nm;
        (f, m, mode)
    }

    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        let (kn, ks) = self.unit_stiffness(g.r1, g.r2);
        let area = std::f64::consts::PI * b.radius_m * b.radius_m;
        state(b)
            .elements
            .iter()
            .map(|e| {
                let a = area * e.area_fraction;
                0.5 * (e.fn_n * e.fn_n / (kn * a) + e.fs_n.norm_squared() / (ks * a))
            })
            .sum()
    }

    /// k̄n·A, k̄s·A, and the element springs' rotational stiffness k̄n·ΣAᵉ|cᵉ|² (an upper
    /// bound of the bending stiffness k̄n·ΣAᵉ|cᵉ|²/2) and k̄s·ΣAᵉ|cᵉ|².
    fn stiffness(&self, b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        let (kn, ks) = self.unit_stiffness(r1, r2);
        let r2b = b.radius_m * b.radius_m;
        let area = std::f64::consts::PI * r2b;
        let rot = area * r2b * state(b).second_moment_fraction();
        [kn * area, ks * area, kn * rot, ks * rot]
    }

    /// Acts while an element is bonded or closed.
    fn acts(&self, b: &PairRecord, g: &PairGeom) -> bool {
        let u0 = g.d - b.d0_m;
        state(b)
            .elements
            .iter()
            .any(|e| e.bonded || u0 + e.open_m < 0.0)
    }

    /// Bonded while any element is.
    fn bonded(&self, b: &PairRecord) -> bool {
        state(b).elements.iter().any(|e| e.bonded)
    }
}
