//! One LIGGGHTS step of the fix, in one call from the shim's `post_force`: new atoms' liquid,
//! the step's start (deleted atoms, atoms that left the rank), the stability and reach checks,
//! the particle and wall passes, and the two-phase liquid update across ranks (wetdem_core::liquid's
//! recipe for newton off), then the per-atom outputs.

use super::atoms::{Atoms, Neighbours};
use super::ranks::{Forward, Ranks};
use super::walls::WetdemWall;
use super::{Pass, WetdemFix, WetdemNeighbours, OUTPUT_COLUMNS};
use std::ffi::c_int;
use wetdem_core::bridge::transfer::TABLE_V_STAR_MAX;
use wetdem_core::bridge::viscous::DAMPING_PER_STEP_LIMIT;
use wetdem_core::liquid::{
    formation_scale, BridgeKey, Giver, StepEvents, Tag, Unvisited, WallChange, WallId,
};
use wetdem_core::overlap::OVERLAP_LIMIT;

/// Values per wall record (wall, tag, withdrawn, returned) gathered from every rank.
const WALL_RECORD_LEN: usize = 4;

/// How much thicker than at the start of a run the films may grow before the neighbour lists no
/// longer cover them ([`WetdemFix::contact_distance_factor`]).
pub const FILM_GROWTH: f64 = 4.0;

/// What LIGGGHTS's step is (`WetdemStep` in wetdem_ffi.h).
#[repr(C)]
pub struct WetdemStep {
    /// 0 in the setup passes of a `run` (Verlet::setup calls post_force): forces only.
    pub advance: c_int,
    /// The atoms moved in LIGGGHTS's arrays or arrived since the last step.
    pub recount: c_int,
    /// LIGGGHTS rebuilt its neighbour lists since the last step.
    pub rebuilt: c_int,
    /// Atoms left this rank by exchange since the last step.
    pub atoms_left: c_int,
    /// Group bits of the fixes that move atoms by their forces (`nve`, `nve/sphere`, ...); the
    /// others' motion a script prescribes (`fix move`, `fix freeze`).
    pub integrated: c_int,
    pub step: i64,
    pub dt: f64,
    /// LIGGGHTS's neighbour cutoff, skin and contact distance factor.
    pub cutoff: f64,
    pub skin: f64,
    pub contact_distance_factor: f64,
    pub neighbours: *const WetdemNeighbours,
    pub walls: *const WetdemWall,
    pub nwalls: c_int,
}

/// Why a step stops the run: on this rank alone (LIGGGHTS's `error->one`), or on every rank
/// at once (`error->all`).
pub enum Stop {
    One(String),
    All(String),
}

impl WetdemFix {
    /// At the fix's creation, over the group's atoms now: decides the charge's film
    /// (liquid_content) and returns LIGGGHTS's contact distance factor for the neighbour lists.
    ///
    /// New bridges form where films touch, so the lists must hold every pair and wall element
    /// within the films' reach: a film h_i and a wall film h_w are covered while
    /// h_i + h_w <= (factor - 1) r_i. The factor is set once, before LIGGGHTS sizes its lists,
    /// for films [`FILM_GROWTH`] times the initial ones; a step stops the run when a film grows
    /// beyond it. Without atoms yet (inserted during the run) nothing bounds the films, and the
    /// lists reach as far as the bridges.
    pub(super) fn start(&mut self, atoms: &Atoms, ranks: &Ranks) -> f64 {
        self.decide_charge(atoms, ranks);
        let (mut ratio, mut count) = (0.0f64, 0.0);
        for i in (0..atoms.nlocal()).filter(|&i| atoms.in_group(i)) {
            let r = atoms.radius(i);
            let h = match atoms.liquid(i) {
                Some(_) => atoms.film(i),
                None => {
                    wetdem_core::bridge::film::thickness(r, self.initial_liquid(r, atoms.mass(i)))
                }
            };
            ratio = ratio.max((h + self.wall_film) / r);
            count += 1.0;
        }
        let (ratio, count) = (ranks.max(ratio), ranks.sum(count));
        if count > 0.0 {
            1.0 + FILM_GROWTH * ratio
        } else {
            self.reach
        }
    }

    /// liquid_content: one film for the whole charge, from the group's particles when the fix
    /// is created, or from the first particles a group that was empty then receives.
    fn decide_charge(&mut self, atoms: &Atoms, ranks: &Ranks) {
        if !self.charge_pending() {
            return;
        }
        let mine: Vec<f64> = (0..atoms.nlocal())
            .filter(|&i| atoms.in_group(i) && atoms.liquid(i).is_none())
            .flat_map(|i| [atoms.radius(i), atoms.mass(i)])
            .collect();
        let mut all: Vec<[f64; 2]> = ranks
            .gather(&mine)
            .chunks_exact(2)
            .map(|p| [p[0], p[1]])
            .collect();
        self.set_charge(&mut all);
    }

    /// Gives the atoms without liquid yet (created or inserted since the last step, once their
    /// radius and mass are set) their initial liquid: the group's atoms by the fix's rule, the
    /// others none.
    fn initialise_new_liquid(&mut self, atoms: &Atoms, ranks: &Ranks) {
        self.decide_charge(atoms, ranks);
        let mut added = 0.0;
        for i in (0..atoms.nlocal()).filter(|&i| atoms.liquid(i).is_none()) {
            let liquid = if atoms.in_group(i) {
                self.initial_liquid(atoms.radius(i), atoms.mass(i))
            } else {
                0.0
            };
            atoms.set_liquid(i, liquid);
            atoms.keep_own_tag(i);
            added += liquid;
        }
        self.liquid_added += ranks.sum(added);
    }

    /// One step: see the module's documentation.
    pub(super) fn post_force(
        &mut self,
        atoms: &Atoms,
        step: &WetdemStep,
        ranks: &Ranks,
    ) -> Result<(), Stop> {
        let advance = step.advance != 0;
        self.initialise_new_liquid(atoms, ranks);
        ranks.forward(Forward::Liquid);

        let natoms = ranks.sum(atoms.nlocal() as f64);
        let deleted = natoms < self.atoms_last_step;
        if deleted {
            self.check_tags_kept(atoms, ranks)?;
        }
        // Setup passes book nothing: the deleted atoms wait for the first advancing step.
        let removed = if advance {
            self.atoms_last_step = natoms;
            std::mem::take(&mut self.deleted)
        } else {
            Vec::new()
        };
        // This rank's atoms, with those deleted here that this step books or a setup pass
        // leaves for the next: their bridges stay until their shares are booked as removed.
        let mut deleted_here: Vec<Tag> =
            (removed.iter().chain(&self.deleted)).map(|r| r.0).collect();
        deleted_here.sort_unstable();
        let mine = |tag| atoms.is_local(tag) || deleted_here.binary_search(&tag).is_ok();
        self.begin_step(
            &removed,
            (step.atoms_left != 0).then_some(mine),
            // Without deletions a partner missing from this rank can only be one the ghost
            // cutoff did not bring here: that bridge is lost (an error at the step's end).
            deleted.then_some(|tag| atoms.index(tag).is_some()),
        );

        self.check_films_listed(atoms, step)?;
        // Atoms and the timestep change only at these steps.
        if !advance || step.recount != 0 || step.rebuilt != 0 {
            self.check_lubrication_step(atoms, step)?;
        }
        if step.rebuilt != 0 {
            // The bridge pass walks the store in key order: its memory follows, read in turn
            // rather than wherever each bridge formed (bridges form and rupture between builds).
            self.liquid.bridges.place_in_key_order();
        }
        self.run(atoms, Pass::PairBridges);
        // SAFETY: the shim passes LIGGGHTS's current list for this fix (wetdem_ffi.h).
        let neighbours = unsafe { Neighbours::new(&*step.neighbours) };
        self.run(atoms, Pass::PairFormations(&neighbours));
        self.check_overlaps(step)?;
        let walls: &[WetdemWall] = if step.nwalls > 0 {
            // SAFETY: the shim passes `nwalls` views valid for the call.
            unsafe { std::slice::from_raw_parts(step.walls, step.nwalls as usize) }
        } else {
            &[]
        };
        if !walls.is_empty() {
            self.run(
                atoms,
                Pass::Walls {
                    walls,
                    rebuilt: step.rebuilt != 0,
                    cutoff: step.cutoff,
                    skin: step.skin,
                },
            );
        }
        if advance {
            self.finish_shared(atoms, ranks, !walls.is_empty(), mine)?;
        }
        self.sum_wall_bridge_shares(ranks);
        self.refresh_outputs(atoms, step);
        Ok(())
    }

    /// Each wall's shares of the bridges it holds, over all ranks (each wall bridge is held by
    /// its atom's owner), for the mesh dumps ([`wetdem_fix_wall_liquid_per_area`](super::wetdem_fix_wall_liquid_per_area)).
    fn sum_wall_bridge_shares(&mut self, ranks: &Ranks) {
        let mut shares = vec![0.0; self.walls.len()];
        self.liquid.bridges.add_wall_shares(&mut shares);
        ranks.sum_each(&mut shares);
        self.wall_bridge_shares = shares;
    }

    /// Bridges, removals and ledgers are keyed by atom tag: `delete_atoms ... compress yes`
    /// renumbers the survivors, which would hand their bridges and liquid to other atoms.
    fn check_tags_kept(&self, atoms: &Atoms, ranks: &Ranks) -> Result<(), Stop> {
        let renumbered =
            (0..atoms.nlocal()).any(|i| atoms.own_tag(i).is_some_and(|own| own != atoms.tag(i)));
        if ranks.max(renumbered as u8 as f64) > 0.0 {
            return Err(Stop::All(
                "Fix liquidbridge: atom IDs were renumbered (delete_atoms ... compress yes?); bridges are keyed by \
                 atom ID: delete atoms with 'compress no'"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Stops the run when a film outgrows what the neighbour lists cover ([`WetdemFix::start`]).
    fn check_films_listed(&self, atoms: &Atoms, step: &WetdemStep) -> Result<(), Stop> {
        let factor = step.contact_distance_factor;
        let covered = factor - 1.0;
        let wall_film = (0..self.walls.len())
            .map(|w| self.liquid.wall_film(w as WallId))
            .fold(0.0, f64::max);
        let Some(i) = (0..atoms.nlocal())
            .find(|&i| atoms.in_group(i) && atoms.film(i) + wall_film > covered * atoms.radius(i))
        else {
            return Ok(());
        };
        let (film, r) = (atoms.film(i), atoms.radius(i));
        Err(Stop::One(format!(
            "Fix liquidbridge: at step {} the film of atom {} ({film} m, walls {wall_film} m) reaches beyond the \
             neighbour lists (contact distance factor {factor} covers {} m for its radius {r} m): new bridges could \
             be missed; raise it with 'neigh_modify contact_distance_factor' to at least {}",
            step.step,
            atoms.tag(i),
            covered * r,
            1.0 + FILM_GROWTH * (film + wall_film) / r
        )))
    }

    /// As the native engine's scene check, for the atoms that forces move: the timestep must
    /// resolve the lubrication at the closest gap ([`damping_per_step`](wetdem_core::bridge::Viscous::damping_per_step) within
    /// [`DAMPING_PER_STEP_LIMIT`]).
    fn check_lubrication_step(&self, atoms: &Atoms, step: &WetdemStep) -> Result<(), Stop> {
        let viscous = self.laws.viscous;
        let Some((i, unresolved)) = (0..atoms.nlocal())
            .filter(|&i| atoms.in_group(i) && atoms.in_groups(i, step.integrated))
            .find_map(|i| {
                viscous
                    .unresolved_damping(atoms.radius(i), atoms.mass(i), step.dt)
                    .map(|u| (i, u))
            })
        else {
            return Ok(());
        };
        let q = unresolved.q;
        Err(Stop::One(format!(
            "Fix liquidbridge: viscosity {} Pa s is too large for the timestep ({} s): at the closest gap \
             (min_gap_factor {} of R*) atom {} (radius {} m) would lose {q:.1} times its approach speed in one \
             step, and the explicit step follows the lubrication law only up to {DAMPING_PER_STEP_LIMIT} (past 2 \
             the motion grows without bound); use a timestep below {:.3e} s, a viscosity below {:.3e} Pa s or \
             min_gap_factor above {:.3e}",
            viscous.eta,
            step.dt,
            viscous.s_min_factor,
            atoms.tag(i),
            atoms.radius(i),
            unresolved.largest_dt,
            unresolved.largest_eta,
            unresolved.smallest_s_min_factor,
        )))
    }

    /// The native engine's stability guard: contact overlaps past [`OVERLAP_LIMIT`] mean the
    /// time step is too coarse for the stiffness (forces are no longer the contact law's).
    fn check_overlaps(&self, step: &WetdemStep) -> Result<(), Stop> {
        let Some((fraction, (tag_i, tag_j))) = self.deepest.found() else {
            return Ok(());
        };
        Err(Stop::One(format!(
            "Fix liquidbridge: at step {} atoms {tag_i} and {tag_j} overlap by {:.0}% of the smaller radius, \
             beyond {:.0}%: the timestep ({} s) is too large for the contact stiffness (use a fraction of the \
             contact time: LIGGGHTS warns about the Rayleigh and Hertz times at 'run'), or atoms were created \
             overlapping",
            step.step,
            100.0 * fraction,
            100.0 * OVERLAP_LIMIT,
            step.dt
        )))
    }

    /// A new step: books the atoms this rank deleted since the last step (`removed`, with their
    /// liquid), forgets the bridges with no atom of this rank when atoms have left it
    /// (`left_rank`: whether a tag is still local) and ends those of atoms deleted anywhere
    /// (`exists` is false for them).
    fn begin_step(
        &mut self,
        removed: &[(Tag, f64)],
        left_rank: Option<impl Fn(Tag) -> bool>,
        deleted: Option<impl Fn(Tag) -> bool>,
    ) {
        self.events = StepEvents::default();
        // First, so that a deleted atom found again among its partners' bridges keeps its liquid.
        for &(tag, liquid) in removed {
            self.events.remove_particle(tag, liquid);
        }
        if let Some(mine) = left_rank {
            self.liquid.bridges.retain_particles(mine);
        }
        if let Some(exists) = deleted {
            let mut gone: Vec<Tag> = Vec::new();
            for key in self.liquid.bridges.keys() {
                match *key {
                    BridgeKey::Particles(a, b) => {
                        gone.extend([a, b].into_iter().filter(|&t| !exists(t)))
                    }
                    BridgeKey::Wall(a, _) if !exists(a) => gone.push(a),
                    BridgeKey::Wall(..) => {}
                }
            }
            for tag in gone {
                self.events.remove_particle(tag, 0.0);
            }
        }
    }

    /// The second half of the two-phase update: each owner decides how much of its atoms'
    /// liquid this step's formations may draw and tells the ranks holding them as ghosts; walls
    /// are scaled and booked from all ranks' requests and changes, sorted so that the sums are
    /// bit for bit the same whatever the rank count.
    /// `mine` tells the atoms whose part of a bridge this rank's ledger counts.
    fn finish_shared(
        &mut self,
        atoms: &Atoms,
        ranks: &Ranks,
        walls: bool,
        mine: impl Fn(Tag) -> bool,
    ) -> Result<(), Stop> {
        let requests = self.events.requests();
        for i in 0..atoms.nlocal() {
            let scale = match requests.binary_search_by_key(&atoms.tag(i), |r| r.0) {
                Ok(at) => formation_scale(requests[at].1, atoms.liquid(i).unwrap_or(0.0)),
                Err(_) => 1.0,
            };
            atoms.set_scale(i, scale);
        }
        ranks.forward(Forward::Scales);
        if walls {
            let requests = gather_walls(ranks, &self.events.wall_requests());
            self.wall_scales = self.liquid.wall_scales(requests);
        }
        let lost = self.finish_step(|tag| atoms.index(tag).map_or(1.0, |i| atoms.scale(i)), mine);
        for change in &self.outcome.particles {
            if let Some(i) = atoms.index(change.tag).filter(|&i| i < atoms.nlocal()) {
                atoms.set_liquid(i, change.apply(atoms.liquid(i).unwrap_or(0.0)));
            }
        }
        if walls {
            let changes = gather_walls(ranks, &self.outcome.walls);
            self.liquid.apply_wall_changes(changes);
        }
        let lost = ranks.sum(lost as f64);
        if lost > 0.0 {
            return Err(Stop::All(format!(
                "Fix liquidbridge: {lost:.0} bridge(s) lost their partner before rupturing (a particle beyond the \
                 ghost cutoff, a wall farther than the reach); raise the fix's 'reach' (now {}) or the neighbor skin",
                self.reach
            )));
        }
        Ok(())
    }

    /// Applies the step with the owners' scales (`scale_of(tag)`, for every atom of this rank,
    /// ghosts included) and the wall scales; returns how many bridges no contact presented.
    /// A removed atom's share of a bridge is booked in the part of it `mine` makes this rank's.
    fn finish_step(&mut self, scale_of: impl Fn(Tag) -> f64, mine: impl Fn(Tag) -> bool) -> usize {
        let events = std::mem::take(&mut self.events);
        let walls = std::mem::take(&mut self.wall_scales);
        let scale = |giver: Giver| match giver {
            Giver::Particle(tag) => Some(scale_of(tag)),
            Giver::Wall(w) => Some(walls.iter().find(|s| s.0 == w).map_or(1.0, |s| s.1)),
        };
        self.outcome =
            self.liquid
                .finish_step_shared(events, &self.transfer, Unvisited::Keep, scale, |key| {
                    key.part_held(&mine)
                });
        if self.outcome.out_of_fit_range && !self.outside_fit {
            self.outside_fit = true;
            eprintln!(
                "WARNING: fix liquidbridge: a bridge volume lies outside the fit range of capillary law `{}`; \
                 its force is extrapolated (reported once)",
                self.laws.capillary
            );
        }
        if self.outcome.transfer_clamped > 0 {
            eprintln!(
                "WARNING: fix liquidbridge: {} transfer ratio(s) had no solution (liquid split equally) or fell outside [0, 1] (clamped)",
                self.outcome.transfer_clamped
            );
        }
        if self.transfer.beyond_range() > 0 && !self.beyond_table {
            self.beyond_table = true;
            eprintln!(
                "WARNING: fix liquidbridge: a bridge with V* beyond the transfer table (V* <= {TABLE_V_STAR_MAX}) ruptured; \
                 its ratio is the table's end value (reported once)"
            );
        }
        if self.outcome.unvisited > 0 {
            // The run stops on these: say which bridges they were.
            for key in self.liquid.unvisited().into_iter().take(5) {
                let partner = match key {
                    BridgeKey::Particles(_, b) => format!("atom {b}"),
                    BridgeKey::Wall(_, w) => format!("wall {} of the fix's list", w + 1),
                };
                eprintln!(
                    "ERROR: fix liquidbridge: the bridge of atom {} and {partner} was not presented this step",
                    key.first()
                );
            }
        }
        self.outcome.unvisited
    }

    /// The local atoms' outputs: liquid and film thickness, and the bridge columns (2 to 4),
    /// recounted when the store changed since the last count or when the atoms moved in
    /// LIGGGHTS's arrays.
    fn refresh_outputs(&mut self, atoms: &Atoms, step: &WetdemStep) {
        let n = atoms.nlocal();
        // SAFETY: one reference per row, and nothing else reads or writes the outputs meanwhile.
        let mut rows: Vec<&mut [f64; OUTPUT_COLUMNS]> =
            (0..n).map(|i| unsafe { &mut *atoms.outputs(i) }).collect();
        let generation = self.liquid.bridges.generation();
        if step.recount != 0 || self.outputs_generation != Some(generation) {
            for row in rows.iter_mut() {
                row[2..].fill(0.0);
            }
            for part in self.liquid.bridges.particle_parts() {
                if let Some(i) = atoms.index(part.tag).filter(|&i| i < n) {
                    rows[i][2] += 1.0;
                    rows[i][3] += part.held;
                    rows[i][4] += part.share;
                }
            }
            self.outputs_generation = Some(generation);
        }
        for (i, row) in rows.iter_mut().enumerate() {
            row[0] = atoms.liquid(i).unwrap_or(0.0);
            row[1] = atoms.film(i);
        }
    }
}

/// Every rank's wall records, as [`WallChange`]s.
fn gather_walls(ranks: &Ranks, mine: &[WallChange]) -> Vec<WallChange> {
    let flat: Vec<f64> = mine
        .iter()
        .flat_map(|c| [c.wall as f64, c.tag as f64, c.withdrawn, c.returned])
        .collect();
    ranks
        .gather(&flat)
        .chunks_exact(WALL_RECORD_LEN)
        .map(|r| WallChange {
            wall: r[0] as WallId,
            tag: r[1] as Tag,
            withdrawn: r[2],
            returned: r[3],
        })
        .collect()
}
