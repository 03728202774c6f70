//! The fix's global state across ranks: the walls' areas and liquid, the ledger LIGGGHTS prints
//! (`f_ID[1..7]`), and the restart record that carries them.

use super::atoms::Atoms;
use super::ranks::Ranks;
use super::WetdemFix;
use wetdem_core::liquid::{BridgeKey, WallId};

/// Values per wall element record (element id, wall, area) in [`WetdemFix::set_wall_areas`].
pub const ELEMENT_RECORD_LEN: usize = 3;

/// The first value of a restart record of this layout; a record of an earlier wetdem starts
/// with its wall count (not negative) and holds no removed liquid.
const RESTART_LAYOUT: f64 = -2.0;

/// What the fix sums over all ranks (`compute_vector`, wetdem_ffi.h).
pub const TOTALS: usize = 7;

impl WetdemFix {
    /// The walls' areas from every rank's elements `(id, wall, area)` (before LIGGGHTS first
    /// distributes a mesh every rank holds all of it: each element counts once), summed in
    /// element-id order (LIGGGHTS's own area is summed in rank order). A wall not `present`
    /// (its fix mesh/surface removed) keeps the area its liquid was spread over. The first call
    /// (without a restart) wets every wall with the initial film.
    pub(super) fn set_wall_areas(&mut self, elements: &[f64], present: &[bool], ranks: &Ranks) {
        let gathered = ranks.gather(elements);
        let mut all: Vec<&[f64]> = gathered.chunks_exact(ELEMENT_RECORD_LEN).collect();
        all.sort_by(|a, b| (a[1], a[0]).partial_cmp(&(b[1], b[0])).expect("finite ids"));
        all.dedup_by(|a, b| a[0] == b[0] && a[1] == b[1]);
        let mut areas: Vec<f64> = (0..present.len())
            .map(|w| self.liquid.wall_area(w as WallId))
            .collect();
        for (w, area) in areas.iter_mut().enumerate() {
            if present[w] {
                *area = 0.0;
            }
        }
        for e in &all {
            areas[e[1] as usize] += e[2];
        }
        let wet = !std::mem::replace(&mut self.walls_wetted, true);
        for (w, &area) in areas.iter().enumerate() {
            let id = w as WallId;
            let liquid = if wet {
                let initial = self.wall_film * area;
                self.liquid_added += initial;
                initial
            } else {
                self.liquid.wall_liquid(id)
            };
            self.liquid.set_wall(id, area, liquid);
        }
    }

    /// Sums over all ranks: particle-particle bridges, wall bridges, liquid on particles, on
    /// walls, in bridges, all of it with what left with deleted atoms, and all that was put in.
    /// A bridge across a processor boundary is held by both ranks: each counts its half.
    pub(super) fn totals(&self, atoms: &Atoms, ranks: &Ranks) -> [f64; TOTALS] {
        let (mut pairs, mut walls, mut in_bridges) = (0.0, 0.0, 0.0);
        for (key, b) in self.liquid.bridges.sorted() {
            let share = key.part_held(|tag| atoms.is_local(tag));
            match key {
                BridgeKey::Particles(..) => pairs += share,
                BridgeKey::Wall(..) => walls += share,
            }
            in_bridges += share * b.volume;
        }
        let on_particles: f64 = (0..atoms.nlocal())
            .map(|i| atoms.liquid(i).unwrap_or(0.0))
            .sum();
        let [pairs, walls, on_particles, in_bridges, removed] = ranks.sums([
            pairs,
            walls,
            on_particles,
            in_bridges,
            self.liquid.removed(),
        ]);
        let on_walls: f64 = self.liquid.walls().iter().map(|w| w.liquid).sum();
        [
            pairs,
            walls,
            on_particles,
            on_walls,
            in_bridges,
            on_particles + on_walls + in_bridges + removed,
            self.liquid_added,
        ]
    }

    /// The restart record (every rank calls it; rank 0 writes it): its layout, the wall count,
    /// the liquid put in, the liquid that left with deleted atoms (all ranks'), each wall's
    /// liquid.
    pub(super) fn restart_record(&self, ranks: &Ranks) -> Vec<f64> {
        let removed = ranks.sum(self.liquid.removed());
        let walls = (0..self.walls.len()).map(|w| self.liquid.wall_liquid(w as WallId));
        [
            RESTART_LAYOUT,
            self.walls.len() as f64,
            self.liquid_added,
            removed,
        ]
        .into_iter()
        .chain(walls)
        .collect()
    }

    /// Reads a restart record (this layout or an earlier wetdem's) on rank `rank`: the removed
    /// liquid is a sum over ranks, so rank 0 alone holds it. `record` reads values from the
    /// record's start.
    ///
    /// # Errors
    /// A record for another number of walls.
    pub(super) fn restart(
        &mut self,
        record: impl Fn(usize) -> f64,
        rank: i32,
    ) -> Result<(), String> {
        let tagged = record(0) == RESTART_LAYOUT;
        let at = |k: usize| record(k + tagged as usize);
        if !tagged && rank == 0 {
            eprintln!(
                "WARNING: fix liquidbridge: a restart file of an earlier wetdem: the liquid that left with deleted \
                 atoms before it is not in the ledger (f_ID[6])"
            );
        }
        let nwalls = at(0) as usize;
        if nwalls != self.walls.len() {
            return Err(format!(
                "Fix liquidbridge: the restart file has liquid for {nwalls} wall(s), this fix lists {}",
                self.walls.len()
            ));
        }
        self.liquid_added = at(1);
        let first_wall = if tagged { 3 } else { 2 };
        if tagged && rank == 0 {
            self.liquid.restore_removed(at(2));
        }
        for w in 0..nwalls {
            let id = w as WallId;
            self.liquid
                .set_wall(id, self.liquid.wall_area(id), at(first_wall + w));
        }
        self.walls_wetted = true;
        Ok(())
    }
}
