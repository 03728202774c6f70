//! Many bridges: the bridge store keyed by partner ids, the two-phase update of one time step,
//! liquid on particles and walls, and the liquid ledger.
//!
//! # How an engine uses it
//!
//! Once per scene: build [`Laws`] and call [`Laws::dispatch`] with a [`LawSetVisitor`]; its
//! `visit` receives a [`LawSet<C>`] with the capillary law as a type, so the whole run loop is
//! monomorphised (viscous terms are dropped when `eta = 0` or both are off). Register each wall
//! (mesh) with [`Liquid::add_wall`] (area, initial liquid). Particle liquid stays in the
//! engine's own arrays; the kernel reads it and the step's outcome says how it changes.
//!
//! Every step:
//! 1. `let mut events = StepEvents::default();` (one per thread, then [`StepEvents::merge`]).
//! 2. For every particle pair within reach (the neighbour range must cover the largest
//!    rupture gap and the film-formation distance), call
//!    [`LawSet::particles`]`(&liquid, &a, &b, gap, &rel, &mut events)` with [`Body`] values
//!    holding the start-of-step liquid; for every particle and the closest element of each
//!    wall, [`LawSet::wall`]`(&liquid, &p, &site, gap, &rel, &mut events)`. A returned
//!    [`BridgeForce`] acts on `a` (`-force_a` on `b`), plus `torque_a`/`torque_b`. The calls
//!    only read `liquid`, so they can run in parallel.
//! 3. Particles leaving the simulation: [`StepEvents::remove_particle`].
//! 4. `let outcome = liquid.finish_step(events, &transfer, Unvisited::Rupture);` then for each
//!    [`ParticleChange`] `c` in `outcome.particles`: `L[c.tag] = c.apply(L[c.tag])`.
//!
//! New bridges act from the step after they form. A bridge ruptures in the first step its gap
//! exceeds the rupture gap; its liquid goes `T_i V` to the first particle (smaller tag) and
//! the rest to the partner, `T_i` from the [`TransferRatio`] when the bridge forms
//! ([`Bridge::first_share`]; a closure `Fn(&TransferShape, v_star) -> f64` works). Results
//! are independent of pair order and thread split: `finish_step` sorts by key and sums in that
//! order.
//!
//! Conservation: [`Liquid::ledger`] with the engine's particle total gives particles + walls
//! + bridges + removed; it stays constant to rounding.
//!
//! # MPI ranks (the LIGGGHTS fix)
//! Each rank keeps its own [`Liquid`]. Particles are identified by [`Tag`] (the atom tag).
//! [`BridgeStore::extract_particle`] removes and packs all bridges of one atom into a flat f64
//! buffer (for migration), [`BridgeStore::pack_particle`] packs without removing (restart,
//! ghost copies), [`BridgeStore::insert_packed`] inserts such a buffer on the receiving side.
//! When a particle's new bridges are formed on several ranks (ghost atoms), sum each rank's
//! [`StepEvents::requests`] at the owner, decide `min(1, holding/requested)` there, give it to
//! every rank's [`Liquid::finish_step_scaled`], and sum the resulting [`ParticleChange`]s of a
//! tag over ranks before applying them.
//!
//! With newton off (each rank evaluates every pair with one of its own atoms, so a pair across
//! a rank boundary is evaluated on both), the owner's own [`StepEvents::requests`] are complete:
//! it decides [`formation_scale`] for its atoms, forwards it to the ranks holding them as
//! ghosts, and every rank passes those scales (1 included) to [`Liquid::finish_step_shared`],
//! applying only its own atoms' [`ParticleChange`]s; both ranks then hold the same bridge.
//! After migration, [`BridgeStore::retain_particles`] drops bridges with no local particle.
//! Walls shared by ranks: every rank keeps a copy of every wall ([`Liquid::set_wall`]) and the
//! wall bridges of its own particles; gather all ranks' [`StepEvents::wall_requests`] for
//! [`Liquid::wall_scales`], and all ranks' [`StepOutcome::walls`] for
//! [`Liquid::apply_wall_changes`]. [`Unvisited::Keep`] with [`StepOutcome::unvisited`] finds
//! bridges a rank's neighbour list lost.

mod laws;
mod settings;
mod step;
mod store;

pub use laws::{
    Body, BridgeForce, FormationBound, Held, LawSet, LawSetVisitor, Laws, WallSite, WallSize,
};
pub use settings::{LiquidSettings, SettingFault};
pub use step::{
    formation_scale, Giver, ParticleChange, StepEvents, StepOutcome, TransferRatio, Unvisited,
    WallChange,
};
pub use store::{
    Bridge, BridgeHint, BridgeKey, BridgeLiquid, BridgePart, BridgeStore, PackError, Tag, WallId,
    PACKED_BRIDGE_LEN,
};

/// The liquid held by one wall (mesh), spread over its area.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallLiquid {
    pub area: f64,
    pub liquid: f64,
}

impl WallLiquid {
    /// `W_lf = liquid / area` (validation/models.md section 5); 0 for a wall without area.
    pub fn film(&self) -> f64 {
        if self.area > 0.0 {
            self.liquid.max(0.0) / self.area
        } else {
            0.0
        }
    }
}

/// Everything liquid outside the particles: bridges, walls, and what left with removed
/// particles.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Liquid {
    pub bridges: BridgeStore,
    walls: Vec<WallLiquid>,
    removed: f64,
    /// Counts finished steps; stamps which bridges a step presented.
    step: u64,
}

/// The liquid balance: particles + walls + bridges + removed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ledger {
    pub particles: f64,
    pub walls: f64,
    pub bridges: f64,
    pub removed: f64,
}

impl Ledger {
    pub fn total(&self) -> f64 {
        self.particles + self.walls + self.bridges + self.removed
    }

    /// `|total - initial| / initial` (absolute when `initial` is 0).
    pub fn drift(&self, initial: f64) -> f64 {
        let d = (self.total() - initial).abs();
        if initial != 0.0 {
            d / initial.abs()
        } else {
            d
        }
    }
}

impl Liquid {
    /// The stamp of the step being evaluated: pair calls mark the bridges they present with it.
    pub(crate) fn presenting_stamp(&self) -> u64 {
        self.step + 1
    }

    pub fn new() -> Liquid {
        Liquid::default()
    }

    /// Registers a wall; ids are given out in order from 0.
    pub fn add_wall(&mut self, area: f64, liquid: f64) -> WallId {
        self.walls.push(WallLiquid {
            area,
            liquid: liquid.max(0.0),
        });
        (self.walls.len() - 1) as WallId
    }

    /// Registers wall `wall` or updates it (a store that copies walls kept elsewhere).
    pub fn set_wall(&mut self, wall: WallId, area: f64, liquid: f64) {
        *self.wall_mut(wall) = WallLiquid {
            area,
            liquid: liquid.max(0.0),
        };
    }

    pub fn walls(&self) -> &[WallLiquid] {
        &self.walls
    }

    /// An unregistered wall is dry and has no area.
    /// The bridges the last finished step kept although no pair call presented them
    /// ([`Unvisited::Keep`]), in key order.
    pub fn unvisited(&self) -> Vec<BridgeKey> {
        let mut keys: Vec<BridgeKey> = self.bridges.unseen(self.step).collect();
        keys.sort_unstable();
        keys
    }

    pub fn wall_liquid(&self, wall: WallId) -> f64 {
        self.walls.get(wall as usize).map_or(0.0, |w| w.liquid)
    }

    pub fn wall_area(&self, wall: WallId) -> f64 {
        self.walls.get(wall as usize).map_or(0.0, |w| w.area)
    }

    pub fn wall_film(&self, wall: WallId) -> f64 {
        self.walls.get(wall as usize).map_or(0.0, WallLiquid::film)
    }

    /// Liquid returned to a wall nobody registered is still kept (and counted), on an entry
    /// without area.
    fn wall_mut(&mut self, wall: WallId) -> &mut WallLiquid {
        let index = wall as usize;
        if index >= self.walls.len() {
            self.walls.resize(index + 1, WallLiquid::default());
        }
        &mut self.walls[index]
    }

    pub fn removed(&self) -> f64 {
        self.removed
    }

    /// Sets the liquid removed so far, as a restart file recorded it (the engine that wrote it
    /// kept it elsewhere, e.g. summed over ranks).
    pub fn restore_removed(&mut self, volume: f64) {
        self.removed = volume;
    }

    /// The balance, given the engine's total of particle liquid.
    pub fn ledger(&self, particles: f64) -> Ledger {
        Ledger {
            particles,
            walls: self.walls.iter().map(|w| w.liquid).sum(),
            bridges: self.bridges.volume(),
            removed: self.removed,
        }
    }
}
