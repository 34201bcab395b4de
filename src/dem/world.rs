//! `World`: one DEM simulation — balls, walls, interactions, bonds, crack log, clock — and
//! the step that ties them together: interaction forces in parallel, crack logging, wall
//! forces, fixed-order gather and integration, wall motion, Verlet bookkeeping, health.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::crack::Crack;
use super::error::DemError;
use super::integrator::{gather_and_integrate, Forces};
use super::interaction::{bond_block, geom, pair_block, ContactInfo, Pair};
use super::laws::linear_contact::{ContactState, LinearContact};
use super::laws::{LawKind, Laws};
use super::morton::morton_order;
use super::neighbour::candidate_pairs;
use super::pair_out::PairOut;
use super::pair_record::PairRecord;
use super::settings::SimSettings;
use super::spin_free::{spin_free_block, SpinFreePairs};
use super::timestep::critical_dt;
use super::wall::{servo_speed, Wall, WallControl, WallState};
use super::Vec3;
use crate::params::laws::{GappedContactParams, LawParams};
use crate::params::MicroParams;

/// Bonds per parallel work item of the bond pass, which reports per chunk whether a bond
/// broke there (the crack log visits only those chunks).
const BOND_CHUNK: usize = 1024;

/// Pairs per parallel work item of the contact passes.
const PAIR_CHUNK: usize = 512;

/// One DEM simulation. Serialize it to snapshot a prepared sample; a restored world continues
/// bit-identically.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    pub(crate) params: MicroParams,
    pub(crate) settings: SimSettings,
    pub(crate) balls: Balls,
    pub(crate) next_id: u32,
    pub(crate) walls: Vec<Wall>,
    pub(crate) wall_state: Vec<WallState>,
    pub(crate) box_walls: Option<[usize; 6]>,
    /// Unbonded candidate pairs, sorted by (i, j).
    pub(crate) pairs: Vec<Pair>,
    /// Pair records (live, or bonds broken since the last rebuild), sorted by (i, j).
    pub(crate) records: Vec<PairRecord>,
    /// Output slots: bonds first, then pairs (empty while the world steps spin-free).
    pub(crate) out: Vec<PairOut>,
    /// The pairs and their forces as a spin-free step works on them (`World::spins`).
    #[serde(skip)]
    pub(crate) spin_free: SpinFreePairs,
    pub(crate) adj: Adjacency,
    pub(crate) fwall: Vec<Vec3>,
    pub(crate) pos_at_build: Vec<Vec3>,
    pub(crate) skin_m: f64,
    pub(crate) dt: f64,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) cracks: Vec<Crack>,
    pub(crate) strain_tag: f64,
    /// Balls, radii or walls changed: full rebuild and fresh time step before the next step.
    pub(crate) dirty: bool,
    /// Something moved more than half the skin: rebuild the Verlet list.
    pub(crate) rebuild_due: bool,
    pub(crate) neighbour_builds: u64,
}

fn truncated_normal(rng: &mut ChaCha8Rng, mean: f64, std: f64) -> f64 {
    if std <= 0.0 {
        return mean;
    }
    loop {
        let z: f64 = StandardNormal.sample(rng);
        let x = mean + std * z;
        if x > 0.0 {
            return x;
        }
    }
}

impl World {
    pub fn new(params: MicroParams, settings: SimSettings) -> World {
        World {
            params,
            settings,
            balls: Balls::default(),
            next_id: 0,
            walls: Vec::new(),
            wall_state: Vec::new(),
            box_walls: None,
            pairs: Vec::new(),
            records: Vec::new(),
            out: Vec::new(),
            spin_free: SpinFreePairs::default(),
            adj: Adjacency::default(),
            fwall: Vec::new(),
            pos_at_build: Vec::new(),
            skin_m: 0.0,
            dt: 0.0,
            time: 0.0,
            steps: 0,
            cracks: Vec::new(),
            strain_tag: 0.0,
            dirty: true,
            rebuild_due: true,
            neighbour_builds: 0,
        }
    }

    pub fn params(&self) -> &MicroParams {
        &self.params
    }

    /// Change the micro-parameters of a prepared sample. Laws and stiffnesses follow at once;
    /// bond strengths drawn by `bond_contacts` are kept.
    pub fn set_params(&mut self, params: MicroParams) {
        self.params = params;
        self.recompute_masses();
        self.dirty = true;
    }

    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    pub fn set_settings(&mut self, settings: SimSettings) {
        self.settings = settings;
        self.recompute_masses();
        self.dirty = true;
    }

    fn ball_mass(&self, r: f64) -> (f64, f64) {
        let m = self.params.density_kg_m3 * 4.0 / 3.0
            * std::f64::consts::PI
            * r
            * r
            * r
            * self.settings.density_scale;
        (m, 0.4 * m * r * r)
    }

    fn recompute_masses(&mut self) {
        for k in 0..self.balls.len() {
            let (m, i) = self.ball_mass(self.balls.radius[k]);
            self.balls.mass[k] = m;
            self.balls.inertia[k] = i;
        }
    }

    pub fn add_ball(&mut self, pos: Vec3, radius_m: f64) -> usize {
        let (m, i) = self.ball_mass(radius_m);
        self.balls.push(pos, radius_m, m, i, self.next_id);
        self.next_id += 1;
        self.dirty = true;
        self.balls.len() - 1
    }

    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.wall_state.push(WallState {
            enabled: true,
            point_at_build: wall.point,
            ..Default::default()
        });
        self.walls.push(wall);
        self.dirty = true;
        self.walls.len() - 1
    }

    /// Declare six walls as a box, order x−, x+, y−, y+, z−, z+.
    pub fn set_box_walls(&mut self, ids: [usize; 6]) {
        self.box_walls = Some(ids);
    }

    /// Six fixed walls on the faces of the box [lo, hi], declared as the box.
    pub fn add_box_walls(&mut self, lo: Vec3, hi: Vec3) -> [usize; 6] {
        let mut ids = [0; 6];
        for a in 0..3 {
            let mut e = Vec3::zeros();
            e[a] = 1.0;
            let mut p_lo = (lo + hi) * 0.5;
            p_lo[a] = lo[a];
            let mut p_hi = p_lo;
            p_hi[a] = hi[a];
            ids[2 * a] = self.add_wall(Wall::new(p_lo, e));
            ids[2 * a + 1] = self.add_wall(Wall::new(p_hi, -e));
        }
        self.set_box_walls(ids);
        ids
    }

    pub fn box_walls(&self) -> Option<[usize; 6]> {
        self.box_walls
    }

    /// Edge lengths of the box from the opposing walls' positions (zero without a box).
    pub fn box_size_m(&self) -> Vec3 {
        match self.box_walls {
            None => Vec3::zeros(),
            Some(ids) => Vec3::from_fn(|a, _| {
                let lo = &self.walls[ids[2 * a]];
                let hi = &self.walls[ids[2 * a + 1]];
                (hi.point - lo.point).dot(&lo.normal)
            }),
        }
    }

    /// Area of a wall: the box face it bounds, else the area set with `set_wall_area_m2`.
    pub fn wall_area_m2(&self, wall: usize) -> f64 {
        if let Some(a) = self.wall_state[wall].area_override_m2 {
            return a;
        }
        if let Some(ids) = self.box_walls {
            if let Some(pos) = ids.iter().position(|&w| w == wall) {
                let s = self.box_size_m();
                let a = pos / 2;
                return s[(a + 1) % 3] * s[(a + 2) % 3];
            }
        }
        f64::NAN
    }

    pub fn set_wall_area_m2(&mut self, wall: usize, area_m2: f64) {
        self.wall_state[wall].area_override_m2 = Some(area_m2);
    }

    pub fn balls(&self) -> &Balls {
        &self.balls
    }

    /// Mutable access; the neighbour lists and time step are rebuilt before the next step.
    /// Change radii with `scale_radii` so masses follow.
    pub fn balls_mut(&mut self) -> &mut Balls {
        self.dirty = true;
        &mut self.balls
    }

    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    pub fn walls_mut(&mut self) -> &mut [Wall] {
        self.dirty = true;
        &mut self.walls
    }

    /// Take a wall out of the simulation (free lateral faces in UCS): no contacts, no force.
    pub fn disable_wall(&mut self, wall: usize) {
        self.wall_state[wall].enabled = false;
        self.wall_state[wall].force_n = 0.0;
        self.wall_state[wall].contacts = 0;
        self.dirty = true;
    }

    /// Same as `disable_wall`.
    pub fn remove_wall_contacts_of(&mut self, wall: usize) {
        self.disable_wall(wall);
    }

    pub fn enable_wall(&mut self, wall: usize) {
        self.wall_state[wall].enabled = true;
        self.dirty = true;
    }

    pub fn wall_enabled(&self, wall: usize) -> bool {
        self.wall_state[wall].enabled
    }

    /// Inward speed of the wall in the last step, m/s.
    pub fn wall_speed_m_s(&self, wall: usize) -> f64 {
        self.wall_state[wall].speed_m_s
    }

    /// Work done by the wall on the balls so far, J.
    pub fn wall_work_j(&self, wall: usize) -> f64 {
        self.wall_state[wall].work_j
    }

    /// Stiffness the wall uses, N/m.
    pub fn wall_stiffness_n_per_m(&self, wall: usize) -> f64 {
        self.wall_k(wall)
    }

    fn wall_k(&self, wall: usize) -> f64 {
        self.wall_k_at(wall, self.balls.mean_radius())
    }

    /// `wall_k` given the balls' mean radius (a rebuild computes it once for every wall).
    fn wall_k_at(&self, wall: usize, mean_radius_m: f64) -> f64 {
        self.walls[wall].stiffness_n_per_m.unwrap_or_else(|| {
            let laws = Laws::from_params(&self.params);
            self.params.wall_stiffness_factor * laws.contact.stiffness(mean_radius_m).0
        })
    }

    /// Every enabled wall's candidates (balls within radius + skin of its plane), in ball
    /// order, from one parallel pass over the balls for all walls.
    fn find_wall_candidates(&mut self) {
        const BALLS_PER_TASK: usize = 2048;
        let enabled: Vec<usize> = (0..self.walls.len())
            .filter(|&w| self.wall_state[w].enabled)
            .collect();
        let (balls, walls, skin) = (&self.balls, &self.walls, self.skin_m);
        let n = balls.len();
        let found: Vec<Vec<Vec<u32>>> = (0..n.div_ceil(BALLS_PER_TASK))
            .into_par_iter()
            .map(|task| {
                let mut near = vec![Vec::new(); enabled.len()];
                for b in task * BALLS_PER_TASK..((task + 1) * BALLS_PER_TASK).min(n) {
                    let (x, reach) = (&balls.pos[b], balls.radius[b] + skin);
                    for (list, &w) in near.iter_mut().zip(&enabled) {
                        if walls[w].distance(x) < reach {
                            list.push(b as u32);
                        }
                    }
                }
                near
            })
            .collect();
        for (slot, &w) in enabled.iter().enumerate() {
            let list = &mut self.wall_state[w].candidates;
            list.extend(found.iter().flat_map(|near| near[slot].iter().copied()));
        }
    }

    pub fn time_s(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time step; computed on the first step after a change, so call after one `step` (or
    /// `prepare`) for the value in use.
    pub fn dt_s(&self) -> f64 {
        self.dt
    }

    /// Rebuild neighbour lists and the time step now (normally done lazily by `step`).
    pub fn prepare(&mut self) -> Result<(), DemError> {
        self.rebuild(true)
    }

    pub fn neighbour_builds(&self) -> u64 {
        self.neighbour_builds
    }

    pub fn skin_m(&self) -> f64 {
        self.skin_m
    }

    fn ensure_built(&mut self) -> Result<(), DemError> {
        if self.dirty {
            self.rebuild(true)
        } else if self.rebuild_due {
            self.rebuild(false)
        } else {
            Ok(())
        }
    }

    /// Verlet rebuild: fresh candidate pairs with their contact history carried over, broken
    /// bonds folded back into ordinary pairs, adjacency, wall candidates, time step.
    fn rebuild(&mut self, full: bool) -> Result<(), DemError> {
        if full {
            self.params.validate().map_err(DemError::InvalidParams)?;
            crate::params::laws::validate(&self.params).map_err(DemError::InvalidParams)?;
            if !(self.settings.dt_safety > 0.0 && self.settings.density_scale > 0.0) {
                return Err(DemError::Setup(format!(
                    "dt_safety ({}) and density_scale ({}) must be positive",
                    self.settings.dt_safety, self.settings.density_scale
                )));
            }
        }
        let n = self.balls.len();
        for k in 0..n {
            if !self.balls.pos[k].iter().all(|v| v.is_finite()) {
                return Err(DemError::NonFinite {
                    step: self.steps,
                    ball: self.balls.id[k],
                    what: "position",
                    cause: self.likely_cause(),
                });
            }
        }
        let mean_r = self.balls.mean_radius();
        self.skin_m = self.settings.verlet_skin_m.unwrap_or(0.25 * mean_r);
        let cand = candidate_pairs(&self.balls.pos, &self.balls.radius, self.skin_m);
        let laws = Laws::from_params(&self.params);

        // Contact histories to carry: old pairs and broken bonds, sorted by (i, j).
        let mut carried: Vec<Pair> = std::mem::take(&mut self.pairs);
        for b in self.records.iter().filter(|b| !b.intact) {
            carried.push(Pair {
                i: b.i,
                j: b.j,
                contact: b.contact,
            });
        }
        if laws.contact.frictionless() {
            // A frictionless contact keeps no history (its kernels write zero each step;
            // the spin-free pass relies on finding it zero).
            carried.clear();
        }
        carried.sort_unstable_by_key(|p| (p.i, p.j));
        self.records.retain(|b| b.intact);
        self.records.sort_unstable_by_key(|b| (b.i, b.j));
        // Nothing to carry (a frictionless world): the old pairs' allocation takes the new
        // ones, which spares a fresh one of 56 bytes a pair and its page faults per rebuild.
        let mut pairs = if carried.is_empty() {
            let mut v = std::mem::take(&mut carried);
            v.reserve(cand.len());
            v
        } else {
            Vec::with_capacity(cand.len())
        };
        let (mut ib, mut ic) = (0usize, 0usize);
        for &(i, j) in &cand {
            let key = (i, j);
            while ib < self.records.len() && (self.records[ib].i, self.records[ib].j) < key {
                ib += 1;
            }
            if ib < self.records.len() && (self.records[ib].i, self.records[ib].j) == key {
                continue;
            }
            while ic < carried.len() && (carried[ic].i, carried[ic].j) < key {
                ic += 1;
            }
            let contact = if ic < carried.len() && (carried[ic].i, carried[ic].j) == key {
                carried[ic].contact
            } else {
                ContactState::default()
            };
            pairs.push(Pair { i, j, contact });
        }
        self.pairs = pairs;
        self.adj = Adjacency::build(
            n,
            self.records
                .iter()
                .map(|b| (b.i, b.j))
                .chain(self.pairs.iter().map(|p| (p.i, p.j))),
        );
        self.out.clear();
        self.spin_free.clear();
        if self.spins(&laws) {
            self.out
                .resize(self.records.len() + self.pairs.len(), PairOut::default());
        } else {
            self.view_spin_free();
        }
        self.fwall.clear();
        self.fwall.resize(n, Vec3::zeros());
        for w in 0..self.walls.len() {
            let k = self.wall_k_at(w, mean_r);
            let st = &mut self.wall_state[w];
            st.k_n_per_m = k;
            st.point_at_build = self.walls[w].point;
            st.candidates.clear();
        }
        self.find_wall_candidates();
        self.pos_at_build.clone_from(&self.balls.pos);
        let dt = match self.settings.fixed_dt_s {
            Some(dt) => dt,
            None => {
                let c = self.settings.dt_safety
                    * critical_dt(
                        &self.balls,
                        &self.pairs,
                        &self.records,
                        &self.adj,
                        &laws,
                        &self.wall_state,
                        self.settings.shear_free_dt,
                    );
                if full || self.dt <= 0.0 {
                    c
                } else {
                    self.dt.min(c)
                }
            }
        };
        if n > 0 && !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::Setup(format!(
                "time step {dt} s is not a positive number"
            )));
        }
        self.dt = dt;
        self.dirty = false;
        self.rebuild_due = false;
        self.neighbour_builds += 1;
        Ok(())
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.ensure_built()?;
        let dt = self.dt;
        let laws = Laws::from_params(&self.params);
        let nb = self.records.len();
        let spin = self.spins(&laws);
        if spin && self.out.len() != nb + self.pairs.len() {
            // Spin-free at the last rebuild (every slot is written below).
            self.spin_free.clear();
            self.out.resize(nb + self.pairs.len(), PairOut::default());
        }
        if !spin {
            // A restored world has no view yet (it is not serialized).
            self.view_spin_free();
        }
        // The wall forces (serial, a few thousand balls) run beside the contact pass: they
        // read only positions and write only their own arrays.
        let Self {
            balls,
            records,
            pairs,
            out,
            spin_free,
            walls,
            wall_state,
            fwall,
            ..
        } = self;
        let balls = &*balls;
        let mut broke = Vec::new();
        rayon::join(
            || wall_forces(walls, wall_state, balls, fwall),
            || {
                if spin {
                    let (out_b, out_p) = out.split_at_mut(nb);
                    records
                        .par_chunks_mut(BOND_CHUNK)
                        .zip(out_b.par_chunks_mut(BOND_CHUNK))
                        .map(|(b, o)| bond_block(&laws, balls, b, o, dt))
                        .collect_into_vec(&mut broke);
                    pairs
                        .par_chunks_mut(PAIR_CHUNK)
                        .zip(out_p.par_chunks_mut(PAIR_CHUNK))
                        .for_each(|(p, o)| pair_block(&laws, balls, p, o, dt));
                } else {
                    let (ij, force) = spin_free.pair_forces_mut();
                    ij.par_chunks(PAIR_CHUNK)
                        .zip(force.par_chunks_mut(PAIR_CHUNK))
                        .for_each(|(ij, f)| spin_free_block(&laws, balls, ij, f));
                }
            },
        );
        if broke.contains(&true) {
            self.log_cracks(&broke);
        }
        let forces = if spin {
            Forces::Spinning(&self.out)
        } else {
            Forces::SpinFree {
                force: &self.spin_free.force,
                lists: &self.spin_free.lists,
            }
        };
        let max_d2 = gather_and_integrate(
            &mut self.balls,
            &self.adj,
            forces,
            &self.fwall,
            &self.pos_at_build,
            self.params.local_damping,
            dt,
        );
        let max_wall = self.move_walls(dt);
        self.steps += 1;
        self.time += dt;
        let half = 0.5 * self.skin_m;
        if max_d2 > half * half || max_wall > half {
            self.rebuild_due = true;
        }
        if self.settings.check_every > 0 && self.steps % self.settings.check_every == 0 {
            self.health_check()?;
        }
        Ok(())
    }

    /// Step spin-free from now on: the pairs' compact view, and torques zero once (the
    /// spin-free gather leaves them as they are).
    fn view_spin_free(&mut self) {
        if !self.spin_free.live {
            self.balls.torque.fill(Vec3::zeros());
        }
        self.spin_free.view(&self.pairs, &self.adj);
    }

    /// Can anything turn a ball? Not without bonds (gapped contacts and flat joints are
    /// bond records too) and with frictionless contacts free of rolling resistance: every
    /// force then acts along a line of centres and walls push along their normals, so
    /// the step leaves torques and angular velocities out (the genesis packing, ≈ 1.2×).
    fn spins(&self, laws: &Laws) -> bool {
        !(self.records.is_empty() && laws.contact.frictionless())
    }

    /// Force on ball j of interaction k (bonds first, then pairs) in the last step, N.
    pub(crate) fn force_on_j(&self, k: usize) -> Vec3 {
        if self.spin_free.live {
            self.spin_free.force_on_j(k)
        } else {
            self.out.get(k).map(|o| o.f2).unwrap_or_default()
        }
    }

    /// `n` time steps; stops at the first error.
    pub fn cycle(&mut self, n: u64) -> Result<(), DemError> {
        if crate::interrupt::stop_requested() {
            return Err(DemError::Stopped { step: self.steps });
        }
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Log the bonds that broke in this step, visiting only the chunks that say so: past
    /// the peak a bond breaks in nearly every step, and a pass over every record streamed
    /// the whole bond store from memory once more per step (1.2× the CPU time of a
    /// true-triaxial test at 345,950 bonds). Chunks and bonds in order, so the log is the same.
    fn log_cracks(&mut self, broke: &[bool]) {
        let (balls, step, strain) = (&self.balls, self.steps, self.strain_tag);
        let chunks = self.records.chunks_mut(BOND_CHUNK).zip(broke);
        for b in chunks.filter(|(_, &x)| x).flat_map(|(c, _)| c.iter_mut()) {
            if let Some(mode) = b.just_broke.take() {
                let g = geom(balls, b.i as usize, b.j as usize, 0.0);
                self.cracks.push(Crack {
                    position: balls.pos[b.i as usize] + g.arm1(),
                    normal: g.n,
                    mode,
                    radius_m: b.radius_m,
                    step,
                    strain,
                    balls: [balls.id[b.i as usize], balls.id[b.j as usize]],
                });
            }
        }
    }

    /// Move walls by their control; returns the largest wall travel since the last build.
    fn move_walls(&mut self, dt: f64) -> f64 {
        let mut max_travel = 0.0f64;
        for w in 0..self.walls.len() {
            if !self.wall_state[w].enabled {
                self.wall_state[w].speed_m_s = 0.0;
                continue;
            }
            let speed = match self.walls[w].control {
                WallControl::Fixed => 0.0,
                WallControl::Velocity { speed_m_s } => speed_m_s,
                WallControl::Servo {
                    target_stress_pa,
                    chi,
                    max_speed_m_s,
                } => servo_speed(
                    self.wall_stress_pa(w),
                    target_stress_pa,
                    chi,
                    max_speed_m_s,
                    self.wall_area_m2(w),
                    self.wall_state[w].k_n_per_m,
                    self.wall_state[w].contacts,
                    dt,
                ),
            };
            let wall = &mut self.walls[w];
            let st = &mut self.wall_state[w];
            wall.point += wall.normal * (speed * dt);
            st.speed_m_s = speed;
            st.work_j += st.force_n * speed * dt;
            max_travel = max_travel.max((wall.point - st.point_at_build).norm());
        }
        max_travel
    }

    /// Multiply all radii (genesis growth); masses, inertias and the time step follow.
    pub fn scale_radii(&mut self, factor: f64) {
        for r in self.balls.radius.iter_mut() {
            *r *= factor;
        }
        self.recompute_masses();
        self.dirty = true;
    }

    /// Genesis: every law's records on the packed balls, as `params` asks, each law from its
    /// own ChaCha8 stream off `seed`: gapped contacts first (their pairs stay unbonded),
    /// then the bond of `bond_kind` on the other pairs. Returns the number of new bonds.
    pub fn install_records(&mut self, seed: u64) -> usize {
        let gapped = GappedContactParams::of(&self.params);
        if gapped.fraction > 0.0 {
            self.add_gapped_contacts(seed ^ 0x6A_99ED, gapped.fraction, gapped.max_ratio);
        }
        self.bond_contacts(seed ^ 0xB0_4D5)
    }

    /// Bond every ball pair in contact (or with a gap ≤ params.bond_gap_ratio × R̃) with the
    /// bond of params.bond_kind, except a random `params.initial_crack_fraction` of them, which
    /// stay unbonded (pre-existing cracks). Strengths are drawn per bond from truncated normals with a
    /// ChaCha8 generator seeded by `seed`, in (i, j) order. Returns the number of new bonds.
    /// An unstable state found while rebuilding is reported by the next `step`.
    pub fn bond_contacts(&mut self, seed: u64) -> usize {
        if self.ensure_built().is_err() {
            self.dirty = true;
        }
        let p = self.params.clone();
        let rmax = self.balls.max_radius();
        let cand = candidate_pairs(&self.balls.pos, &self.balls.radius, p.bond_gap_ratio * rmax);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Closure gaps from their own stream: the strengths stay those of the same sample
        // without them, so a toe can be compared with the bonds unchanged.
        let mut gaps = ChaCha8Rng::seed_from_u64(seed ^ 0xC105_E6A9);
        let (laws, kind) = (Laws::from_params(&p), LawKind::of_params(&p));
        let grain = (p.grain_ball_count > 0.0).then(|| {
            super::grains::grain_ids(&self.balls.pos, p.grain_ball_count, seed ^ 0x6EA1_5EED)
        });
        let mut new = Vec::new();
        for (i, j) in cand {
            let (iu, ju) = (i as usize, j as usize);
            let (r1, r2) = (self.balls.radius[iu], self.balls.radius[ju]);
            let d = (self.balls.pos[ju] - self.balls.pos[iu]).norm();
            if d - r1 - r2 > p.bond_gap_ratio * 0.5 * (r1 + r2) {
                continue;
            }
            if self
                .records
                .binary_search_by_key(&(i, j), |b| (b.i, b.j))
                .is_ok()
            {
                continue;
            }
            // Pre-existing microcracks: the pair stays an ordinary frictional contact. The draw
            // is only made when the extension is on, so the default bonds are unchanged.
            if p.initial_crack_fraction > 0.0 && rng.gen::<f64>() < p.initial_crack_fraction {
                continue;
            }
            let contact = match self.pairs.binary_search_by_key(&(i, j), |q| (q.i, q.j)) {
                Ok(k) => self.pairs[k].contact,
                Err(_) => ContactState::default(),
            };
            let sigma = truncated_normal(&mut rng, p.bond_tensile_mean_pa, p.bond_tensile_std_pa);
            let tau = truncated_normal(&mut rng, p.bond_shear_mean_pa, p.bond_shear_std_pa);
            // Within a grain: the same draws, scaled, so the bonds between grains stay those
            // of the sample without grains.
            let (sigma, tau) = match &grain {
                Some(g) if g[iu] == g[ju] => (
                    sigma * p.grain_strength_factor,
                    tau * p.grain_strength_factor,
                ),
                _ => (sigma, tau),
            };
            let n = (self.balls.pos[ju] - self.balls.pos[iu]) / d;
            let mut b = PairRecord::new(i, j, kind, 0.0, d, sigma, tau, contact);
            laws.genesis(&p, &mut b, (r1, r2), &n, &mut rng, &mut gaps);
            new.push(b);
        }
        let count = new.len();
        self.records.extend(new);
        self.records.sort_unstable_by_key(|b| (b.i, b.j));
        if self.rebuild(true).is_err() {
            self.dirty = true;
        }
        count
    }

    /// Gapped contacts (laws/gapped_contact.rs): of the pairs within the bonding range that
    /// have no record yet, a random `fraction` is given a normal gap uniform in
    /// [0, `max_ratio`·R̃] and left unbonded (`bond_contacts` skips pairs with a record).
    /// ChaCha8 draws seeded by `seed` in (i, j) order; returns the number installed.
    pub fn add_gapped_contacts(&mut self, seed: u64, fraction: f64, max_ratio: f64) -> usize {
        if self.ensure_built().is_err() {
            self.dirty = true;
        }
        let gap_ratio = self.params.bond_gap_ratio;
        let rmax = self.balls.max_radius();
        let cand = candidate_pairs(&self.balls.pos, &self.balls.radius, gap_ratio * rmax);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut new = Vec::new();
        for (i, j) in cand {
            let (iu, ju) = (i as usize, j as usize);
            let (r1, r2) = (self.balls.radius[iu], self.balls.radius[ju]);
            let d = (self.balls.pos[ju] - self.balls.pos[iu]).norm();
            let rt = 0.5 * (r1 + r2);
            if d - r1 - r2 > gap_ratio * rt
                || self
                    .records
                    .binary_search_by_key(&(i, j), |b| (b.i, b.j))
                    .is_ok()
                || rng.gen::<f64>() >= fraction
            {
                continue;
            }
            let gap = rng.gen::<f64>() * max_ratio * rt;
            let contact = match self.pairs.binary_search_by_key(&(i, j), |q| (q.i, q.j)) {
                Ok(k) => self.pairs[k].contact,
                Err(_) => ContactState::default(),
            };
            // The record's d0 is the closure distance R1 + R2 − g; no strengths (never breaks).
            new.push(PairRecord::new(
                i,
                j,
                LawKind::Gapped,
                r1.min(r2),
                r1 + r2 - gap,
                0.0,
                0.0,
                contact,
            ));
        }
        let count = new.len();
        self.records.extend(new);
        self.records.sort_unstable_by_key(|b| (b.i, b.j));
        if self.rebuild(true).is_err() {
            self.dirty = true;
        }
        count
    }

    /// Drop balls (e.g. floaters) and their interactions; `keep[k]` for ball index k.
    pub fn retain_balls(&mut self, keep: &[bool]) {
        assert_eq!(
            keep.len(),
            self.balls.len(),
            "retain_balls: one flag per ball"
        );
        let mut map = vec![u32::MAX; keep.len()];
        let mut next = 0u32;
        for (k, &kp) in keep.iter().enumerate() {
            if kp {
                map[k] = next;
                next += 1;
            }
        }
        self.balls.retain(keep);
        self.pairs
            .retain(|p| keep[p.i as usize] && keep[p.j as usize]);
        for p in self.pairs.iter_mut() {
            p.i = map[p.i as usize];
            p.j = map[p.j as usize];
        }
        self.records
            .retain(|b| keep[b.i as usize] && keep[b.j as usize]);
        for b in self.records.iter_mut() {
            b.i = map[b.i as usize];
            b.j = map[b.j as usize];
        }
        self.dirty = true;
    }

    /// Renumber balls along a Morton curve for memory locality; ids stay, indices change.
    pub fn reorder_spatially(&mut self) {
        let order = morton_order(&self.balls.pos);
        let mut inv = vec![0u32; order.len()];
        for (new, &old) in order.iter().enumerate() {
            inv[old as usize] = new as u32;
        }
        self.balls.permute(&order);
        for p in self.pairs.iter_mut() {
            p.i = inv[p.i as usize];
            p.j = inv[p.j as usize];
            if p.i > p.j {
                std::mem::swap(&mut p.i, &mut p.j);
                p.contact.fs = -p.contact.fs;
                p.contact.mr = -p.contact.mr;
            }
        }
        self.pairs.sort_unstable_by_key(|p| (p.i, p.j));
        for b in self.records.iter_mut() {
            b.i = inv[b.i as usize];
            b.j = inv[b.j as usize];
            if b.i > b.j {
                b.flip();
            }
        }
        self.records.sort_unstable_by_key(|b| (b.i, b.j));
        // Same physics, new numbering: rebuild lists but keep the time step.
        if !self.dirty {
            self.rebuild_due = true;
        }
    }

    pub fn cracks(&self) -> &[Crack] {
        &self.cracks
    }

    /// Recorded into cracks formed from now on.
    pub fn set_strain_tag(&mut self, strain: f64) {
        self.strain_tag = strain;
    }

    pub fn zero_velocities(&mut self) {
        for v in self.balls.vel.iter_mut() {
            *v = Vec3::zeros();
        }
        for w in self.balls.angvel.iter_mut() {
            *w = Vec3::zeros();
        }
    }

    /// Pair records, sorted by (i, j): every law's but the plain contact's (`kind`), live ones
    /// plus bonds broken since the last neighbour rebuild (intact = false).
    pub fn records(&self) -> &[PairRecord] {
        &self.records
    }

    /// Unbonded candidate pairs (touching or within the skin).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// Every ball pair that touches or is bonded, with its last-step force (for export).
    pub fn contacts(&self) -> Vec<ContactInfo> {
        let laws = Laws::from_params(&self.params);
        let mut v = Vec::new();
        let nb = self.records.len();
        let iter = self
            .records
            .iter()
            .map(|b| (b.i, b.j, Some(b)))
            .chain(self.pairs.iter().map(|p| (p.i, p.j, None)));
        for (k, (i, j, rec)) in iter.enumerate() {
            let g = geom(&self.balls, i as usize, j as usize, 0.0);
            let acts = match rec {
                Some(b) => laws.acts(b, &g),
                None => laws.contact.acts(&g),
            };
            if acts {
                v.push(ContactInfo {
                    i: i as usize,
                    j: j as usize,
                    point: self.balls.pos[i as usize] + g.arm1(),
                    normal: g.n,
                    overlap_m: g.overlap,
                    force_n: self.force_on_j(k),
                    bond: (k < nb).then_some(k),
                    bonded: rec.is_some_and(|b| laws.bonded(b)),
                });
            }
        }
        v
    }

    /// Records that still bond their pair (intact bonds, flat joints with a bonded element).
    pub fn num_bonds(&self) -> usize {
        let laws = Laws::from_params(&self.params);
        self.records.iter().filter(|b| laws.bonded(b)).count()
    }

    /// Ball–ball pairs that exert force: touching, bonded, or a closed gapped contact.
    pub fn num_contacts(&self) -> usize {
        let laws = Laws::from_params(&self.params);
        let touching = |i: u32, j: u32| {
            let (i, j) = (i as usize, j as usize);
            let r = self.balls.radius[i] + self.balls.radius[j];
            LinearContact::touching((self.balls.pos[j] - self.balls.pos[i]).norm_squared(), r)
        };
        self.records
            .iter()
            .filter(|b| laws.acts(b, &geom(&self.balls, b.i as usize, b.j as usize, 0.0)))
            .count()
            + self.pairs.iter().filter(|p| touching(p.i, p.j)).count()
    }

    /// Compressive normal force the balls exert on the wall in the last step, N.
    pub fn wall_force_n(&self, wall: usize) -> f64 {
        self.wall_state[wall].force_n
    }

    pub fn wall_contacts(&self, wall: usize) -> usize {
        self.wall_state[wall].contacts
    }

    /// Wall force over its current area, Pa (compression positive).
    pub fn wall_stress_pa(&self, wall: usize) -> f64 {
        self.wall_force_n(wall) / self.wall_area_m2(wall)
    }

    /// Bytes held by the world's arrays (capacity, not length).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let b = &self.balls;
        let v3 = size_of::<Vec3>();
        (b.pos.capacity()
            + b.vel.capacity()
            + b.angvel.capacity()
            + b.force.capacity()
            + b.torque.capacity())
            * v3
            + (b.radius.capacity() + b.mass.capacity() + b.inertia.capacity()) * 8
            + b.id.capacity() * 4
            + self.pairs.capacity() * size_of::<Pair>()
            + self.records.capacity() * size_of::<PairRecord>()
            + self.out.capacity() * size_of::<PairOut>()
            + self.spin_free.ij.capacity() * 8
            + self.spin_free.force.capacity() * 32
            + self.spin_free.lists.capacity() * 4
            + (self.adj.start.capacity() + self.adj.entries.capacity()) * 4
            + (self.fwall.capacity() + self.pos_at_build.capacity()) * v3
            + self
                .wall_state
                .iter()
                .map(|w| w.candidates.capacity() * 4)
                .sum::<usize>()
            + self.cracks.capacity() * size_of::<Crack>()
    }
}

/// Wall contact forces into `fwall` and each wall's total (sequential, fixed order; walls
/// touch few balls).
fn wall_forces(walls: &[Wall], wall_state: &mut [WallState], balls: &Balls, fwall: &mut [Vec3]) {
    for st in wall_state.iter() {
        for &b in &st.candidates {
            fwall[b as usize] = Vec3::zeros();
        }
    }
    for (wall, st) in walls.iter().zip(wall_state.iter_mut()) {
        let mut force = 0.0;
        let mut count = 0;
        for &b in &st.candidates {
            let b = b as usize;
            let ov = balls.radius[b] - wall.distance(&balls.pos[b]);
            if ov > 0.0 {
                let f = st.k_n_per_m * ov;
                fwall[b] += wall.normal * f;
                force += f;
                count += 1;
            }
        }
        st.force_n = force;
        st.contacts = count;
    }
}
