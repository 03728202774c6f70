//! The time loop: velocity Verlet as LIGGGHTS's `nve/sphere`, neighbour lists with a skin,
//! contact forces with history, mesh walls in motion, removal of collected particles.
//!
//! Determinism: each particle pair is evaluated once into its own slot (`pairs`), then
//! every particle sums its pairs' loads (partners in ascending index) and its wall contacts
//! (elements in ascending index) itself, so no cross-thread reduction exists and the result is
//! bit-identical for any number of threads.

use super::cells::CellList;
use super::contact::{evaluate, History, Touch};
use super::material::{ContactTable, ParticleType};
use super::pairs::{Carried, PairList, PairLoad};
use super::wall::Walls;
use super::wet::Wet;
use super::Vec3;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::{Duration, Instant};
use wetdem_core::bridge::{CapillaryLaw, Relative};
use wetdem_core::liquid::{
    Body, BridgeForce, BridgeHint, BridgeKey, FormationBound, Held, LawSet, LawSetVisitor,
    StepEvents, Unvisited, WallSite,
};
use wetdem_core::overlap::DeepestOverlap;
pub use wetdem_core::overlap::OVERLAP_LIMIT;

/// Particles per parallel job in loops of a few operations per particle (integration): below
/// this, waking a second thread costs more than it saves.
const CHEAP_CHUNK: usize = 4096;

/// Particle state, one entry per particle (structure of arrays).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Stable id (1-based, as LIGGGHTS tags).
    pub id: Vec<u32>,
    /// Index into the particle types.
    pub kind: Vec<u16>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub x: Vec<Vec3>,
    pub v: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
}

/// What the force passes read of every particle: the state the step started from.
#[derive(Clone, Copy)]
struct ParticleView<'a> {
    id: &'a [u32],
    kind: &'a [u16],
    radius: &'a [f64],
    mass: &'a [f64],
    x: &'a [Vec3],
    v: &'a [Vec3],
    omega: &'a [Vec3],
}

impl Particles {
    /// The particles' state beside their force and torque, which the particle pass writes.
    fn split_loads(&mut self) -> (ParticleView<'_>, &mut [Vec3], &mut [Vec3]) {
        let state = ParticleView {
            id: &self.id,
            kind: &self.kind,
            radius: &self.radius,
            mass: &self.mass,
            x: &self.x,
            v: &self.v,
            omega: &self.omega,
        };
        (state, &mut self.force, &mut self.torque)
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    pub fn push(&mut self, id: u32, kind: u16, radius: f64, mass: f64, x: Vec3, v: Vec3) {
        self.id.push(id);
        self.kind.push(kind);
        self.radius.push(radius);
        self.mass.push(mass);
        self.x.push(x);
        self.v.push(v);
        self.omega.push(Vec3::zeros());
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
    }

    fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().expect("mask covers every particle"));
        }
        filter(&mut self.id, keep);
        filter(&mut self.kind, keep);
        filter(&mut self.radius, keep);
        filter(&mut self.mass, keep);
        filter(&mut self.x, keep);
        filter(&mut self.v, keep);
        filter(&mut self.omega, keep);
        filter(&mut self.force, keep);
        filter(&mut self.torque, keep);
    }
}

/// A particle that reached the collecting bin and left the simulation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Collected {
    pub id: u32,
    pub kind: u16,
    pub mass: f64,
    pub liquid: f64,
    pub time: f64,
}

/// Wall-contact histories of one particle by wall element: last step's and this step's,
/// swapped every step.
#[derive(Clone, Debug, Default)]
struct Book {
    previous: Vec<(u32, History)>,
    current: Vec<(u32, History)>,
}

impl Book {
    fn take(&self, element: u32) -> History {
        self.previous
            .iter()
            .find(|(e, _)| *e == element)
            .map_or_else(History::default, |(_, h)| *h)
    }
}

/// Who overlaps beyond [`OVERLAP_LIMIT`].
#[derive(Clone, Debug, PartialEq)]
pub enum Overlapping {
    Particles(u32, u32),
    /// A particle and a wall (by name in the error).
    Wall(u32, String),
}

/// A step's deepest overlap past the limit: the particle's id and its partner (particles in pair
/// order, then walls in particle order).
type Deepest = DeepestOverlap<(u32, Touched)>;

/// What a particle overlaps: another particle (by id) or a wall (by index).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Touched {
    Particle(u32),
    Wall(u32),
}

/// Pairs per chunk of the pair pass: its bridges that hold stay in the first-level cache until their laws are evaluated.
const PAIR_CHUNK: usize = 256;

/// Engine settings that are not part of the particles or walls.
#[derive(Clone, Debug)]
pub struct EngineSettings {
    pub dt: f64,
    pub gravity: Vec3,
    /// Verlet skin \[m\].
    pub skin: f64,
    /// Extra interaction range beyond touching \[m\] (liquid bridges): neighbour lists reach
    /// r_i + r_j + reach + skin.
    pub reach: f64,
    /// Particles whose centre falls below this height are collected (removed and recorded).
    pub collect_below: Option<f64>,
    pub threads: usize,
}

/// Where the engine's time went, by phase of the step (what LIGGGHTS prints after a run as its
/// timing breakdown).
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// Both half-steps of velocity Verlet and the rebuild test.
    pub integrate: Duration,
    /// Neighbour lists and wall candidates.
    pub neighbours: Duration,
    /// Particle pairs: contacts and bridges.
    pub pairs: Duration,
    /// Each particle's sum of its pairs, its wall contacts and wall bridges.
    pub particles: Duration,
    /// The liquid update of the step and the removal of collected particles.
    pub liquid: Duration,
}

impl Timings {
    /// (name, seconds) in the order of the step.
    pub fn phases(&self) -> [(&'static str, f64); 5] {
        [
            ("integrate", self.integrate.as_secs_f64()),
            ("neighbours", self.neighbours.as_secs_f64()),
            ("pairs", self.pairs.as_secs_f64()),
            ("particles and walls", self.particles.as_secs_f64()),
            ("liquid and collection", self.liquid.as_secs_f64()),
        ]
    }
}

/// Everything of a run that changes over time and is not derived from the rest: what a
/// checkpoint holds. The neighbour lists are not in it: a resumed engine builds them anew, and
/// since they list every pair that can interact before the next build, forces do not depend on
/// when they were built.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct State {
    step: u64,
    time: f64,
    particles: Particles,
    collected: Vec<Collected>,
    rebuilds: u64,
    timings: Timings,
    /// Contact histories of touching pairs, by id.
    contacts: Vec<((u32, u32), History)>,
    /// Each particle's wall-contact histories, by element.
    wall_contacts: Vec<Vec<(u32, History)>>,
    wet: Option<super::wet::WetState>,
}

pub struct Engine {
    pub particles: Particles,
    pub types: Vec<ParticleType>,
    pub table: ContactTable,
    pub walls: Walls,
    pub settings: EngineSettings,
    pub time: f64,
    pub step: u64,
    pub collected: Vec<Collected>,
    /// Number of neighbour-list builds so far.
    pub rebuilds: u64,
    pub timings: Timings,
    pairs: PairList,
    candidates: Vec<Vec<u32>>,
    books: Vec<Book>,
    x_at_build: Vec<Vec3>,
    walls_at_build: Vec<Vec3>,
    walls_active_at_build: Vec<bool>,
    /// Particles whose wall candidates reach the largest rupture gap (they hold a wall bridge).
    wall_bridged: Vec<bool>,
    pool: Arc<rayon::ThreadPool>,
    /// Liquid state; `None` for a dry scene, which then computes nothing of it.
    pub wet: Option<Wet>,
    /// Particle index by id (`u32::MAX` once collected).
    index_of: Vec<u32>,
    /// The last force evaluation's deepest overlap beyond [`OVERLAP_LIMIT`].
    deepest: Deepest,
}

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error("cannot start {0} threads: {1}")]
    Threads(usize, String),
    #[error("{0}")]
    Transfer(String),
    #[error("particle {id} left the finite range (position {x:?}) at t = {time} s: the time step is too large or the scene unstable")]
    Unstable { id: u32, x: [f64; 3], time: f64 },
    #[error("{} overlap by {:.0} % of the smaller radius at step {step} (t = {time:.6} s), beyond the engine's limit of {:.0} %: the time step ({dt:.3e} s) is too large for the contact stiffness (raise `steps_per_contact`: velocity Verlet needs more than pi/2, and the screening scenes use 10 to 50), or particles were placed overlapping", describe(.who), 100.0 * .fraction, 100.0 * OVERLAP_LIMIT)]
    Overlap {
        who: Overlapping,
        fraction: f64,
        step: u64,
        time: f64,
        dt: f64,
    },
    #[error(transparent)]
    Start(#[from] super::start::StartError),
}

fn describe(who: &Overlapping) -> String {
    match who {
        Overlapping::Particles(a, b) => format!("particles {a} and {b}"),
        Overlapping::Wall(a, wall) => format!("particle {a} and wall `{wall}`"),
    }
}

impl Engine {
    /// `wet` (moist scenes) holds per-particle liquid aligned with `particles`.
    pub fn new(
        particles: Particles,
        types: Vec<ParticleType>,
        table: ContactTable,
        mut walls: Walls,
        settings: EngineSettings,
        wet: Option<Wet>,
    ) -> Result<Self, EngineError> {
        walls.index();
        let pool = thread_pool(settings.threads)?;
        let n = particles.len();
        let groups = walls.groups.len();
        let mut engine = Engine {
            particles,
            types,
            table,
            walls,
            settings,
            time: 0.0,
            step: 0,
            collected: Vec::new(),
            rebuilds: 0,
            timings: Timings::default(),
            pairs: PairList::default(),
            candidates: vec![Vec::new(); n],
            books: vec![Book::default(); n],
            x_at_build: Vec::new(),
            walls_at_build: vec![Vec3::zeros(); groups],
            walls_active_at_build: Vec::new(),
            wall_bridged: Vec::new(),
            pool,
            wet,
            index_of: Vec::new(),
            deepest: Deepest::default(),
        };
        engine.reindex();
        engine.rebuild();
        // The set-up evaluation forms no bridges: its events are dropped.
        engine.compute_forces(false);
        engine.check_overlap()?;
        Ok(engine)
    }

    /// Runs `run` on one of the engine's worker threads: a loop of [`Engine::advance`] calls
    /// inside it hands over to the pool once, not once per step.
    pub fn on_pool<R: Send>(&mut self, run: impl FnOnce(&mut Engine) -> R + Send) -> R {
        let pool = Arc::clone(&self.pool);
        pool.install(|| run(self))
    }

    /// Advances one time step.
    pub fn advance(&mut self) -> Result<(), EngineError> {
        // One hand-over to the pool per step: the passes' own `install` calls then run on its
        // worker directly instead of each waking it and waiting (a step of a few hundred
        // particles is shorter than those round trips).
        let pool = Arc::clone(&self.pool);
        pool.install(|| self.advance_on_pool())
    }

    fn advance_on_pool(&mut self) -> Result<(), EngineError> {
        let dt = self.settings.dt;
        let half = 0.5 * dt;
        let started = Instant::now();
        let p = &mut self.particles;
        self.pool.install(|| {
            (
                &mut p.x,
                &mut p.v,
                &mut p.omega,
                (&p.force, &p.torque, &p.mass, &p.radius),
            )
                .into_par_iter()
                .with_min_len(CHEAP_CHUNK)
                .for_each(|(x, v, w, (f, t, m, r))| {
                    *v += f * (half / m);
                    *x += *v * dt;
                    *w += t * (half / (0.4 * m * r * r));
                });
        });
        self.time = (self.step + 1) as f64 * dt;
        self.step += 1;
        let rebuild = self.needs_rebuild();
        self.timings.integrate += started.elapsed();
        if rebuild {
            self.check_finite()?;
            self.rebuild();
        }
        let events = self.compute_forces(true);
        self.check_overlap()?;
        let started = Instant::now();
        let p = &mut self.particles;
        self.pool.install(|| {
            (
                &mut p.v,
                &mut p.omega,
                (&p.force, &p.torque, &p.mass, &p.radius),
            )
                .into_par_iter()
                .with_min_len(CHEAP_CHUNK)
                .for_each(|(v, w, (f, t, m, r))| {
                    *v += f * (half / m);
                    *w += t * (half / (0.4 * m * r * r));
                });
        });
        self.timings.integrate += started.elapsed();
        let (started, rebuilding) = (Instant::now(), self.timings.neighbours);
        self.collect(events);
        self.timings.liquid += started.elapsed() - (self.timings.neighbours - rebuilding);
        Ok(())
    }

    /// The engine's state between two steps.
    pub fn state(&self) -> State {
        State {
            step: self.step,
            time: self.time,
            particles: self.particles.clone(),
            collected: self.collected.clone(),
            rebuilds: self.rebuilds,
            timings: self.timings,
            contacts: self.pairs.carried(&self.particles.id).0,
            wall_contacts: self.books.iter().map(|b| b.previous.clone()).collect(),
            wet: self.wet.as_ref().map(Wet::state),
        }
    }

    /// Takes up `state`, saved from an engine of the same scene: the steps that follow are those
    /// the saved engine would have taken.
    pub fn restore(&mut self, state: State) {
        self.step = state.step;
        self.time = state.time;
        self.particles = state.particles;
        self.collected = state.collected;
        self.rebuilds = state.rebuilds;
        self.timings = state.timings;
        self.books = state
            .wall_contacts
            .into_iter()
            .map(|previous| Book {
                previous,
                current: Vec::new(),
            })
            .collect();
        if let (Some(wet), Some(saved)) = (self.wet.as_mut(), state.wet) {
            wet.restore(saved);
        }
        self.deepest = Deepest::default();
        self.reindex();
        self.rebuild_carrying(Carried(state.contacts));
    }

    /// Changes the number of worker threads (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) -> Result<(), EngineError> {
        self.pool = thread_pool(threads)?;
        self.settings.threads = threads;
        Ok(())
    }

    fn reindex(&mut self) {
        let max_id = self.particles.id.iter().copied().max().unwrap_or(0) as usize;
        self.index_of.clear();
        self.index_of
            .resize(max_id.max(self.index_of.len()) + 1, u32::MAX);
        for (i, &id) in self.particles.id.iter().enumerate() {
            self.index_of[id as usize] = i as u32;
        }
    }

    /// The particle index of a particle id still in the run.
    pub fn index_of(&self, id: u32) -> usize {
        let i = self.index_of[id as usize];
        debug_assert!(i != u32::MAX, "particle {id} was collected");
        i as usize
    }

    /// Liquid per particle (zeros for a dry run are not stored: `None`).
    pub fn particle_liquid(&self) -> Option<&[f64]> {
        self.wet.as_ref().map(|w| w.particle_liquid.as_slice())
    }

    fn check_overlap(&self) -> Result<(), EngineError> {
        let Some((fraction, (id, partner))) = self.deepest.found() else {
            return Ok(());
        };
        let who = match partner {
            Touched::Particle(other) => Overlapping::Particles(id, other),
            Touched::Wall(w) => Overlapping::Wall(id, self.walls.walls[w as usize].name.clone()),
        };
        Err(EngineError::Overlap {
            who,
            fraction,
            step: self.step,
            time: self.time,
            dt: self.settings.dt,
        })
    }

    fn check_finite(&self) -> Result<(), EngineError> {
        let p = &self.particles;
        match (0..p.len()).find(|&i| !p.x[i].iter().all(|c| c.is_finite() && c.abs() < 1e6)) {
            Some(i) => Err(EngineError::Unstable {
                id: p.id[i],
                x: [p.x[i].x, p.x[i].y, p.x[i].z],
                time: self.time,
            }),
            None => Ok(()),
        }
    }

    /// Removes particles below the collecting height (recording their mass and liquid), then
    /// completes the step's liquid update with their removal included.
    fn collect(&mut self, events: Option<StepEvents>) {
        let p = &self.particles;
        let gone: Vec<usize> = match self.settings.collect_below {
            Some(z) => (0..p.len()).filter(|&i| p.x[i].z < z).collect(),
            None => Vec::new(),
        };
        let liquid_of = |i: usize| self.wet.as_ref().map_or(0.0, |w| w.particle_liquid[i]);
        let mut new_wall_bridges = Vec::new();
        for &i in &gone {
            self.collected.push(Collected {
                id: p.id[i],
                kind: p.kind[i],
                mass: p.mass[i],
                liquid: liquid_of(i),
                time: self.time,
            });
        }
        if let (Some(wet), Some(mut events)) = (self.wet.as_mut(), events) {
            for &i in &gone {
                events.remove_particle(p.id[i] as u64, wet.particle_liquid[i]);
            }
            new_wall_bridges.extend(events.proposed_wall_bridges());
            let outcome = wet
                .liquid
                .finish_step(events, &wet.transfer, Unvisited::Rupture);
            wet.transfer_faults += outcome.transfer_clamped;
            wet.out_of_fit_range |= outcome.out_of_fit_range;
            for c in &outcome.particles {
                let i = self.index_of[c.tag as usize] as usize;
                wet.particle_liquid[i] = c.apply(wet.particle_liquid[i]);
            }
        }
        if gone.is_empty() {
            self.widen_new_wall_bridges(&new_wall_bridges);
            return;
        }
        let carried = self.pairs.carried(&p.id);
        let mut keep = vec![true; p.len()];
        gone.iter().for_each(|&i| keep[i] = false);
        for &i in &gone {
            self.index_of[p.id[i] as usize] = u32::MAX;
        }
        self.particles.retain(&keep);
        let mut k = keep.iter();
        self.books
            .retain(|_| *k.next().expect("one book per particle"));
        if let Some(wet) = self.wet.as_mut() {
            let mut k = keep.iter();
            wet.particle_liquid
                .retain(|_| *k.next().expect("one holding per particle"));
        }
        self.reindex();
        self.rebuild_carrying(carried);
    }

    /// Whether a pair or a wall element may have come within reach of a particle unlisted.
    /// What counts is relative displacement since the build: a particle's against each wall
    /// group's, and two particles' against each other's, at most twice the largest distance of
    /// any particle's displacement from one common displacement (none, or a wall group's: the
    /// spheres riding the screen move with it, so its stroke alone calls for no build).
    fn needs_rebuild(&self) -> bool {
        let p = &self.particles;
        let active_changed = self
            .walls
            .walls
            .iter()
            .zip(&self.walls_active_at_build)
            .any(|(w, &was)| w.active(self.time) != was);
        if active_changed {
            return true;
        }
        let walls = self.walls.at(self.time);
        let moved_walls = walls
            .displacements()
            .iter()
            .zip(&self.walls_at_build)
            .map(|(now, then)| now - then);
        let frames: Vec<Vec3> = std::iter::once(Vec3::zeros()).chain(moved_walls).collect();
        // Per frame, the largest squared displacement of a particle relative to it.
        let farthest = self.pool.install(|| {
            (&p.x, &self.x_at_build)
                .into_par_iter()
                .with_min_len(CHEAP_CHUNK)
                .fold(
                    || vec![0.0; frames.len()],
                    |mut far, (a, b)| {
                        let d = a - b;
                        for (f, frame) in far.iter_mut().zip(&frames) {
                            *f = f64::max(*f, (d - frame).norm_squared());
                        }
                        far
                    },
                )
                .reduce(
                    || vec![0.0; frames.len()],
                    |a, b| a.iter().zip(&b).map(|(x, y)| x.max(*y)).collect(),
                )
        });
        let among_particles = farthest.iter().copied().fold(f64::INFINITY, f64::min);
        let from_walls = farthest.iter().copied().fold(0.0, f64::max);
        let skin = self.settings.skin;
        4.0 * among_particles > skin * skin || from_walls > skin * skin
    }

    /// Builds the neighbour lists and the wall candidates. A pair is listed when it touches or
    /// could form a bridge before the next build (within the formation gap plus the skin), or
    /// holds a bridge: a bridge keeps its partner listed however far it stretches, so the lists
    /// need not reach the largest rupture gap. A particle's wall candidates reach that far only
    /// while it holds a wall bridge (its closest element moves as it slides along the wall); the
    /// others reach the formation gap, and `Engine::widen_new_wall_bridges` widens them when
    /// a wall bridge forms.
    pub fn rebuild(&mut self) {
        let carried = self.pairs.carried(&self.particles.id);
        self.rebuild_carrying(carried);
    }

    /// [`Engine::rebuild`] with the contact histories of the last list, keyed by id.
    fn rebuild_carrying(&mut self, carried: Carried) {
        let started = Instant::now();
        self.rebuilds += 1;
        let (mut formation, mut wall_formation) = (0.0, 0.0);
        if let Some(wet) = self.wet.as_mut() {
            self.settings.reach = wet.reach(&self.particles.radius);
            wet.formation_reach = wet.formation_reach(&self.particles.radius);
            formation = wet.formation_reach;
            wall_formation = wet.wall_formation_reach();
        }
        let p = &self.particles;
        let n = p.len();
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let s = &self.settings;
        let range = 2.0 * r_max + formation + s.skin;
        let cells = CellList::new(&p.x, range);
        // Each particle lists its partners of higher index.
        let mut partners: Vec<Vec<u32>> = vec![Vec::new(); n];
        self.wall_bridged.clear();
        self.wall_bridged.resize(n, false);
        if let Some(wet) = &self.wet {
            for key in wet.liquid.bridges.keys() {
                match *key {
                    BridgeKey::Particles(a, b) => {
                        let (ia, ib) = (self.index_of[a as usize], self.index_of[b as usize]);
                        partners[ia.min(ib) as usize].push(ia.max(ib));
                    }
                    BridgeKey::Wall(a, _) => {
                        self.wall_bridged[self.index_of[a as usize] as usize] = true
                    }
                }
            }
        }
        let (reach, skin, time) = (s.reach, s.skin, self.time);
        let walls = self.walls.at(time);
        let wall_bridged = &self.wall_bridged;
        self.candidates.resize_with(n, Vec::new);
        self.books.resize_with(n, Book::default);
        self.pool.install(|| {
            (&mut partners, &mut self.candidates)
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (list, cands))| {
                    cells.around(&p.x[i], |j| {
                        let j_ = j as usize;
                        let lim = p.radius[i] + p.radius[j_] + formation + skin;
                        if j_ > i && (p.x[i] - p.x[j_]).norm_squared() < lim * lim {
                            list.push(j);
                        }
                    });
                    list.sort_unstable();
                    list.dedup();
                    let wall_reach = if wall_bridged[i] {
                        reach
                    } else {
                        wall_formation
                    };
                    walls.candidates(&p.x[i], p.radius[i] + wall_reach + skin, cands);
                });
        });
        self.pairs = PairList::build(&partners, &carried, &p.id);
        self.x_at_build.clone_from(&p.x);
        self.walls_at_build = walls.displacements().to_vec();
        self.walls_active_at_build = self.walls.walls.iter().map(|w| w.active(time)).collect();
        self.timings.neighbours += started.elapsed();
    }

    /// A particle that formed its first wall bridge since the last build gets wall candidates
    /// reaching the largest rupture gap: from where it is now, with twice the skin, since it
    /// may move a skin from here (relative to the walls) before the next build. `proposed`: the
    /// step's proposed wall bridges, of which those now in the store formed.
    fn widen_new_wall_bridges(&mut self, proposed: &[BridgeKey]) {
        let Some(wet) = &self.wet else { return };
        let (p, s) = (&self.particles, &self.settings);
        let walls = self.walls.at(self.time);
        for key in proposed {
            if let BridgeKey::Wall(a, _) = *key {
                let i = self.index_of[a as usize] as usize;
                if !self.wall_bridged[i] && wet.liquid.bridges.get(key).is_some() {
                    self.wall_bridged[i] = true;
                    let range = p.radius[i] + s.reach + 2.0 * s.skin;
                    walls.candidates(&p.x[i], range, &mut self.candidates[i]);
                }
            }
        }
    }

    /// Gravity, contact forces and (moist scenes) bridge forces; `advance_history` is false for
    /// the set-up evaluation (LIGGGHTS does not advance contact history there either). Returns
    /// the step's liquid events of a moist scene.
    fn compute_forces(&mut self, advance_history: bool) -> Option<StepEvents> {
        match self.wet.take() {
            None => {
                self.force_pass(&Dry, advance_history);
                None
            }
            Some(wet) => {
                let events = wet.laws.dispatch(WetStep {
                    engine: self,
                    wet: &wet,
                    advance_history,
                });
                self.wet = Some(wet);
                Some(events)
            }
        }
    }

    /// The pair pass, then the particle pass; their events merged.
    fn force_pass<P: Pass>(&mut self, pass: &P, advance_history: bool) -> P::Events {
        let started = Instant::now();
        let (events, deepest) = self.pair_pass(pass, advance_history);
        let between = Instant::now();
        let (more, on_walls) = self.particle_pass(pass, advance_history);
        self.deepest = deepest.merge(on_walls);
        self.timings.pairs += between - started;
        self.timings.particles += between.elapsed();
        P::merge(events, more)
    }

    /// Every particle pair once: its contact and its bridge, into the pair's load.
    fn pair_pass<P: Pass>(&mut self, pass: &P, advance_history: bool) -> (P::Events, Deepest) {
        let (state, ..) = self.particles.split_loads();
        let between = BetweenParticles {
            pass,
            p: state,
            table: &self.table,
            dt: self.settings.dt,
        };
        let x = state.x;
        let PairList {
            first,
            second,
            history,
            hint,
            acting,
            load,
            ..
        } = &mut self.pairs;
        // Chunk by chunk: contacts at once, the bridges that hold gathered and their laws
        // evaluated after, in one loop over independent bridges.
        let chunks = (
            load.par_chunks_mut(PAIR_CHUNK),
            acting.par_chunks_mut(PAIR_CHUNK),
            history.par_chunks_mut(PAIR_CHUNK),
            hint.par_chunks_mut(PAIR_CHUNK),
            first.par_chunks(PAIR_CHUNK),
            second.par_chunks(PAIR_CHUNK),
        );
        self.pool.install(|| {
            chunks
                .into_par_iter()
                .fold(
                    || (P::Events::default(), Vec::new(), Deepest::default()),
                    |(mut events, mut held, mut deepest),
                     (load, acting, history, hint, first, second)| {
                        held.clear();
                        for m in 0..load.len() {
                            let (i, j) = (first[m] as usize, second[m] as usize);
                            let delta = x[i] - x[j];
                            let radsum = state.radius[i] + state.radius[j];
                            let r2 = delta.norm_squared();
                            let touching = r2 < radsum * radsum;
                            let bridging = pass.may_bridge(hint[m], r2, radsum);
                            acting[m] = false;
                            if !touching && advance_history {
                                history[m] = None;
                            }
                            // Most listed pairs neither touch nor can bridge: no distance needed.
                            if !touching && !bridging {
                                continue;
                            }
                            let r = r2.sqrt();
                            if bridging {
                                let h = between.bridge(i, j, delta, r, &mut hint[m], &mut events);
                                if let Some(h) = h {
                                    held.push((m as u32, h));
                                    acting[m] = true;
                                }
                            }
                            if touching {
                                load[m] = between.touch(
                                    i,
                                    j,
                                    (delta, r),
                                    &mut history[m],
                                    advance_history,
                                    &mut deepest,
                                );
                                acting[m] = true;
                            } else if acting[m] {
                                load[m] = PairLoad::ZERO;
                            }
                        }
                        for (m, h) in &held {
                            let b = pass.act(h);
                            load[*m as usize].add(b.force_a, b.torque_a, b.torque_b);
                        }
                        (events, held, deepest)
                    },
                )
                .map(|(events, _, deepest)| (events, deepest))
                .reduce(
                    || (P::Events::default(), Deepest::default()),
                    |a, b| (P::merge(a.0, b.0), a.1.merge(b.1)),
                )
        })
    }

    /// Every particle: gravity, its pairs' loads, its wall contacts and wall bridges.
    fn particle_pass<P: Pass>(&mut self, pass: &P, advance_history: bool) -> (P::Events, Deepest) {
        let (state, force, torque) = self.particles.split_loads();
        let time = self.time;
        let on_walls = OnWalls {
            pass,
            p: state,
            walls: &self.walls,
            table: &self.table,
            motion: (self.walls.groups.iter())
                .map(|gr| (gr.displacement(time), gr.velocity(time)))
                .collect(),
            dt: self.settings.dt,
        };
        let (g, mass, pairs) = (self.settings.gravity, state.mass, &self.pairs);
        let (candidates, wall_bridged) = (&self.candidates, &self.wall_bridged);
        self.pool.install(|| {
            (force, torque, &mut self.books)
                .into_par_iter()
                .enumerate()
                .fold(
                    || (P::Events::default(), Deepest::default()),
                    |(mut events, mut deepest), (i, (f, t, book))| {
                        let mut load = (g * mass[i], Vec3::zeros());
                        for (k, second) in pairs.of(i) {
                            if let Some((pf, pt)) = pairs.load_on(k, second) {
                                load.0 += pf;
                                load.1 += pt;
                            }
                        }
                        book.current.clear();
                        let wall_hint = if wall_bridged[i] {
                            BridgeHint::UNKNOWN
                        } else {
                            BridgeHint::NONE
                        };
                        let mut on = Load {
                            events: &mut events,
                            deepest: &mut deepest,
                            load: &mut load,
                        };
                        on_walls.scan(i, &candidates[i], book, wall_hint, &mut on);
                        (*f, *t) = load;
                        if advance_history {
                            std::mem::swap(&mut book.previous, &mut book.current);
                        }
                        (events, deepest)
                    },
                )
                .reduce(
                    || (P::Events::default(), Deepest::default()),
                    |a, b| (P::merge(a.0, b.0), a.1.merge(b.1)),
                )
        })
    }
}

/// The pair pass's view of the particles this step: what a pair needs to touch or bridge.
struct BetweenParticles<'a, P> {
    pass: &'a P,
    p: ParticleView<'a>,
    table: &'a ContactTable,
    dt: f64,
}

impl<P: Pass> BetweenParticles<'_, P> {
    /// The bridge of particles i and j, their centres `r` apart along `delta`, when it holds.
    #[inline]
    fn bridge(
        &self,
        i: usize,
        j: usize,
        delta: Vec3,
        r: f64,
        hint: &mut BridgeHint,
        events: &mut P::Events,
    ) -> Option<P::Held> {
        let (ri, rj) = (self.p.radius[i], self.p.radius[j]);
        let rel = Relative {
            n: -delta / r,
            v: self.p.v[i] - self.p.v[j],
            w_s: self.p.omega[i] * ri + self.p.omega[j] * rj,
        };
        let body_i = self.pass.body(i, self.p.id[i], self.p.kind[i] as usize, ri);
        let body_j = self.pass.body(j, self.p.id[j], self.p.kind[j] as usize, rj);
        (self.pass).pair(&body_i, &body_j, r - (ri + rj), &rel, hint, events)
    }

    /// The contact load of touching particles i and j, with their tangential `history`.
    #[inline]
    fn touch(
        &self,
        i: usize,
        j: usize,
        (delta, r): (Vec3, f64),
        history: &mut Option<History>,
        advance_history: bool,
        deepest: &mut Deepest,
    ) -> PairLoad {
        let (ri, rj) = (self.p.radius[i], self.p.radius[j]);
        let touch = Touch {
            delta,
            r,
            deltan: ri + rj - r,
            radius_i: ri,
            radius_j: Some(rj),
            v_i: self.p.v[i],
            v_j: self.p.v[j],
            omega_i: self.p.omega[i],
            omega_j: self.p.omega[j],
        };
        deepest.see(
            touch.deltan,
            ri.min(rj),
            (self.p.id[i], Touched::Particle(self.p.id[j])),
        );
        let mut h = history.unwrap_or_default();
        let (ki, kj) = (self.p.kind[i] as usize, self.p.kind[j] as usize);
        let re = evaluate(
            &touch,
            self.table.pair(ki, kj),
            self.table.rolling,
            &mut h,
            self.dt,
        );
        if advance_history {
            *history = Some(h);
        }
        let mut load = PairLoad::ZERO;
        load.add(re.force, re.torque, re.torque_partner);
        load
    }
}

/// What one particle's wall scan adds to: the step's events, the deepest overlap, and the
/// particle's force and torque.
struct Load<'a, E> {
    events: &'a mut E,
    deepest: &'a mut Deepest,
    load: &'a mut (Vec3, Vec3),
}

/// The particle pass's view of the walls this step: where each wall group is and how fast it
/// moves, and what a particle needs to touch or bridge them.
struct OnWalls<'a, P> {
    pass: &'a P,
    p: ParticleView<'a>,
    walls: &'a Walls,
    table: &'a ContactTable,
    /// Per wall group: its displacement and velocity now.
    motion: Vec<(Vec3, Vec3)>,
    dt: f64,
}

impl<P: Pass> OnWalls<'_, P> {
    /// Particle i against its candidate elements: a contact with each element it touches, and
    /// a bridge to the closest element of each wall it is near (candidates come wall by wall).
    fn scan(
        &self,
        i: usize,
        candidates: &[u32],
        book: &mut Book,
        hint: BridgeHint,
        on: &mut Load<P::Events>,
    ) {
        let body = self
            .pass
            .body(i, self.p.id[i], self.p.kind[i] as usize, self.p.radius[i]);
        // Closest element of the wall being scanned: (wall, element, offset to the centre).
        let mut closest: Option<(usize, usize, Vec3)> = None;
        for &e in candidates {
            let e = e as usize;
            let w = self.walls.elements[e].wall as usize;
            let q = self.p.x[i] - self.motion[self.walls.walls[w].group].0;
            let (closest_point, contact) = self.walls.closest_and_contact(e, &q, self.p.radius[i]);
            if P::WET {
                if let Some(c) = closest.filter(|c| c.0 != w) {
                    self.bridge(i, &body, c, hint, on);
                    closest = None;
                }
                let offset = q - closest_point;
                if closest.is_none_or(|c| offset.norm_squared() < c.2.norm_squared()) {
                    closest = Some((w, e, offset));
                }
            }
            if let Some(c) = contact {
                self.touch(i, w, e, q - c, book, on);
            }
        }
        if let Some(c) = closest {
            self.bridge(i, &body, c, hint, on);
        }
    }

    /// The contact force of element `e` of wall `w` on particle i, `delta` from the contact
    /// point to the centre.
    fn touch(
        &self,
        i: usize,
        w: usize,
        e: usize,
        delta: Vec3,
        book: &mut Book,
        on: &mut Load<P::Events>,
    ) {
        let ri = self.p.radius[i];
        let r2 = delta.norm_squared();
        if r2 >= ri * ri || r2 == 0.0 {
            return;
        }
        let r = r2.sqrt();
        let wall = &self.walls.walls[w];
        let touch = Touch {
            delta,
            r,
            deltan: ri - r,
            radius_i: ri,
            radius_j: None,
            v_i: self.p.v[i],
            v_j: self.motion[wall.group].1,
            omega_i: self.p.omega[i],
            omega_j: Vec3::zeros(),
        };
        on.deepest
            .see(ri - r, ri, (self.p.id[i], Touched::Wall(w as u32)));
        let mut h = book.take(e as u32);
        let re = evaluate(
            &touch,
            self.table.wall(self.p.kind[i] as usize, wall.material),
            self.table.rolling,
            &mut h,
            self.dt,
        );
        on.load.0 += re.force;
        on.load.1 += re.torque;
        book.current.push((e as u32, h));
    }

    /// The bridge of particle i to the closest element of a wall, `offset` from that element
    /// to the centre.
    fn bridge(
        &self,
        i: usize,
        body: &Body,
        (wall, element, offset): (usize, usize, Vec3),
        hint: BridgeHint,
        on: &mut Load<P::Events>,
    ) {
        let d = offset.norm();
        if d == 0.0 {
            return;
        }
        let rel = Relative {
            n: -offset / d,
            v: self.p.v[i] - self.motion[self.walls.walls[wall].group].1,
            w_s: self.p.omega[i] * self.p.radius[i],
        };
        let gap = d - body.radius;
        if let Some(b) = (self.pass).wall(body, wall, element, gap, &rel, hint, on.events) {
            on.load.0 += b.force_a;
            on.load.1 += b.torque_a;
        }
    }
}

/// The engine's worker threads (at least one).
fn thread_pool(threads: usize) -> Result<Arc<rayon::ThreadPool>, EngineError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map(Arc::new)
        .map_err(|e| EngineError::Threads(threads, e.to_string()))
}

/// What the force loop does about liquid: nothing ([`Dry`]) or the bridge kernel ([`WetPass`]).
/// Monomorphised, so a dry scene carries no liquid code in its loop.
trait Pass: Sync {
    type Events: Send + Default;
    /// A pair bridge that holds this step, for [`Pass::act`].
    type Held: Send;
    const WET: bool;
    fn merge(a: Self::Events, b: Self::Events) -> Self::Events;
    fn body(&self, i: usize, id: u32, kind: usize, radius: f64) -> Body;
    /// Whether a pair apart (`r2` its centres' squared distance) may hold or start a bridge.
    fn may_bridge(&self, hint: BridgeHint, r2: f64, radsum: f64) -> bool;
    fn pair(
        &self,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        hint: &mut BridgeHint,
        events: &mut Self::Events,
    ) -> Option<Self::Held>;
    fn act(&self, held: &Self::Held) -> BridgeForce;
    /// A particle and the closest element of one wall; `hint` is [`BridgeHint::NONE`] when
    /// the particle holds no wall bridge.
    #[allow(clippy::too_many_arguments)]
    fn wall(
        &self,
        p: &Body,
        wall: usize,
        element: usize,
        gap: f64,
        rel: &Relative,
        hint: BridgeHint,
        events: &mut Self::Events,
    ) -> Option<BridgeForce>;
}

struct Dry;

impl Pass for Dry {
    type Events = ();
    type Held = std::convert::Infallible;
    const WET: bool = false;
    fn merge(_: (), _: ()) {}
    fn body(&self, _: usize, id: u32, _: usize, radius: f64) -> Body {
        Body {
            tag: id as u64,
            radius,
            theta: 0.0,
            liquid: 0.0,
        }
    }
    fn may_bridge(&self, _: BridgeHint, _: f64, _: f64) -> bool {
        false
    }
    fn pair(
        &self,
        _: &Body,
        _: &Body,
        _: f64,
        _: &Relative,
        _: &mut BridgeHint,
        _: &mut (),
    ) -> Option<Self::Held> {
        None
    }
    fn act(&self, held: &Self::Held) -> BridgeForce {
        match *held {}
    }
    fn wall(
        &self,
        _: &Body,
        _: usize,
        _: usize,
        _: f64,
        _: &Relative,
        _: BridgeHint,
        _: &mut (),
    ) -> Option<BridgeForce> {
        None
    }
}

struct WetPass<'a, C: CapillaryLaw> {
    laws: LawSet<C>,
    wet: &'a Wet,
    reach: f64,
    formation: FormationBound,
}

impl<'a, C: CapillaryLaw> Pass for WetPass<'a, C> {
    type Events = StepEvents;
    type Held = Held<'a>;
    const WET: bool = true;
    fn merge(mut a: StepEvents, b: StepEvents) -> StepEvents {
        a.merge(b);
        a
    }
    #[inline]
    fn body(&self, i: usize, id: u32, kind: usize, radius: f64) -> Body {
        Body {
            tag: id as u64,
            radius,
            theta: self.wet.theta_type[kind],
            liquid: self.wet.particle_liquid[i],
        }
    }
    #[inline]
    fn may_bridge(&self, hint: BridgeHint, r2: f64, radsum: f64) -> bool {
        hint.may_hold_bridge() || !self.formation.excludes(r2, radsum)
    }
    /// Pairs beyond the bridge reach are left out: a bridge there ruptures as unvisited, the
    /// same outcome as presenting it.
    #[inline]
    fn pair(
        &self,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        hint: &mut BridgeHint,
        events: &mut StepEvents,
    ) -> Option<Held<'a>> {
        if gap > self.reach {
            return None;
        }
        self.laws
            .hold_particles(&self.wet.liquid, a, b, gap, rel, hint, events)
    }
    #[inline]
    fn act(&self, held: &Held<'a>) -> BridgeForce {
        self.laws.act(held)
    }
    #[inline]
    fn wall(
        &self,
        p: &Body,
        wall: usize,
        element: usize,
        gap: f64,
        rel: &Relative,
        hint: BridgeHint,
        events: &mut StepEvents,
    ) -> Option<BridgeForce> {
        let (theta, size) = self.wet.wall_sites[wall];
        let site = WallSite {
            wall: wall as u32,
            element: element as u64,
            theta,
            size,
        };
        self.laws
            .wall_hinted(&self.wet.liquid, p, &site, gap, rel, hint, events)
    }
}

struct WetStep<'a> {
    engine: &'a mut Engine,
    wet: &'a Wet,
    advance_history: bool,
}

impl LawSetVisitor for WetStep<'_> {
    type Out = StepEvents;
    fn visit<C: CapillaryLaw>(self, laws: LawSet<C>) -> StepEvents {
        let reach = self.engine.settings.reach;
        let formation =
            FormationBound::of(&self.engine.particles.radius, &self.wet.particle_liquid);
        self.engine.force_pass(
            &WetPass {
                laws,
                wet: self.wet,
                reach,
                formation,
            },
            self.advance_history,
        )
    }
}
