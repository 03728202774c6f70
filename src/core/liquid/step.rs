//! The two-phase update of one time step (validation/models.md section 1): the kernel records what it
//! sees into [`StepEvents`] while reading only start-of-step state; [`Liquid::finish_step`]
//! then applies everything at once, in key order, so the result depends neither on the order
//! pairs were visited nor on how the events were split over threads.

use super::store::{Bridge, BridgeKey, Tag, WallId};
use super::Liquid;
use crate::bridge::transfer::{TransferShape, TransferTables};
use std::collections::BTreeMap;

/// The share `T_i` of a rupturing bridge's volume that goes to its first particle (the smaller
/// tag, or the particle of a wall bridge), given the bridge shape and `V* = V/R_h^3` with
/// R_h from [`TransferShape::r_h`] (a wire counts as the second sphere).
pub trait TransferRatio {
    fn ratio(&self, shape: &TransferShape, v_star: f64) -> f64;
}

impl<F: Fn(&TransferShape, f64) -> f64> TransferRatio for F {
    fn ratio(&self, shape: &TransferShape, v_star: f64) -> f64 {
        self(shape, v_star)
    }
}

/// A shape without a solution gives NaN: the step counts it in
/// [`StepOutcome::transfer_clamped`] and splits that bridge equally.
impl TransferRatio for TransferTables {
    fn ratio(&self, shape: &TransferShape, v_star: f64) -> f64 {
        TransferTables::ratio(self, shape, v_star).unwrap_or(f64::NAN)
    }
}

/// A bridge the kernel wants to form: what each partner would give, from start-of-step liquid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Formation {
    pub key: BridgeKey,
    /// Given by the key's first particle, and by its partner (particle or wall).
    pub given: [f64; 2],
    /// The givers' holdings at the start of the step.
    pub holdings: [f64; 2],
    pub shape: TransferShape,
    pub element: u64,
    pub r_h: f64,
}

/// What happened during one step's pass over the pairs. Keep one per thread and
/// [`merge`](Self::merge) them; presenting the same pair twice is harmless.
#[derive(Clone, Debug, Default)]
pub struct StepEvents {
    pub(crate) formed: Vec<Formation>,
    pub(crate) ruptured: Vec<BridgeKey>,
    /// Wall bridges seen and holding, with the element they sit on now.
    pub(crate) held_on_walls: Vec<(BridgeKey, u64)>,
    pub(crate) removed: Vec<(Tag, f64)>,
    pub(crate) out_of_fit_range: bool,
}

impl StepEvents {
    /// The wall bridges this step proposes to form (before the finish settles which do).
    pub fn proposed_wall_bridges(&self) -> impl Iterator<Item = BridgeKey> + '_ {
        self.formed
            .iter()
            .map(|f| f.key)
            .filter(|k| matches!(k, BridgeKey::Wall(..)))
    }

    pub fn merge(&mut self, other: StepEvents) {
        self.formed.extend(other.formed);
        self.ruptured.extend(other.ruptured);
        self.held_on_walls.extend(other.held_on_walls);
        self.removed.extend(other.removed);
        self.out_of_fit_range |= other.out_of_fit_range;
    }

    /// What new bridges of this step ask of each particle, sorted by tag (duplicates
    /// counted once): summed over ranks at the particle's owner, it gives the global scale for
    /// [`Liquid::finish_step_scaled`].
    pub fn requests(&self) -> Vec<(Tag, f64)> {
        let mut formed = self.formed.clone();
        formed.sort_by_key(|f| f.key);
        formed.dedup_by(|a, b| a.key == b.key);
        let mut sums: BTreeMap<Tag, f64> = BTreeMap::new();
        for f in &formed {
            *sums.entry(f.key.first()).or_insert(0.0) += f.given[0];
            if let BridgeKey::Particles(_, b) = f.key {
                *sums.entry(b).or_insert(0.0) += f.given[1];
            }
        }
        sums.into_iter().collect()
    }

    /// What new wall bridges of this step ask of each wall, one entry per bridge, sorted by
    /// (wall, tag) (duplicates counted once) in `withdrawn`: gathered from every store that
    /// shares the walls, they give [`Liquid::wall_scales`].
    pub fn wall_requests(&self) -> Vec<WallChange> {
        let mut out: Vec<WallChange> = self
            .formed
            .iter()
            .filter_map(|f| match f.key {
                BridgeKey::Wall(tag, wall) => Some(WallChange {
                    wall,
                    tag,
                    withdrawn: f.given[1],
                    returned: 0.0,
                }),
                BridgeKey::Particles(..) => None,
            })
            .collect();
        out.sort_by_key(|c| (c.wall, c.tag));
        out.dedup_by_key(|c| (c.wall, c.tag));
        out
    }

    /// The particle leaves the simulation at the end of this step holding `liquid`: that
    /// liquid and its share of each of its bridges are booked as removed, the partners get
    /// their shares back.
    pub fn remove_particle(&mut self, tag: Tag, liquid: f64) {
        self.removed.push((tag, liquid));
    }
}

/// What [`Liquid::finish_step`] does with bridges that no pair call presented this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unvisited {
    /// Their partners left the neighbour range, hence are beyond rupture: rupture them.
    Rupture,
    /// Keep them (a rank whose bridges are also evaluated elsewhere).
    Keep,
}

/// The new liquid of one particle: `apply` it to the holding the kernel saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleChange {
    pub tag: Tag,
    pub withdrawn: f64,
    pub returned: f64,
}

impl ParticleChange {
    pub fn apply(&self, liquid: f64) -> f64 {
        (liquid - self.withdrawn).max(0.0) + self.returned
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// Sorted by tag; particles absent here keep their liquid. Removed particles are absent.
    pub particles: Vec<ParticleChange>,
    pub formed: usize,
    pub ruptured: usize,
    /// A bridge formed outside its capillary law's fit range (engines warn once per run).
    pub out_of_fit_range: bool,
    /// Transfer ratios outside [0, 1] (clamped) or not finite (replaced by 0.5): a fault of the
    /// transfer-ratio source that engines should report.
    pub transfer_clamped: usize,
    /// Bridges that no pair call presented and that [`Unvisited::Keep`] kept.
    pub unvisited: usize,
    /// Only from [`Liquid::finish_step_shared`]: every bridge's effect on its wall, sorted by
    /// (wall, tag), for [`Liquid::apply_wall_changes`] once gathered from all stores.
    pub walls: Vec<WallChange>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scale {
    Full,
    Local(f64),
    External(f64),
}

/// Whoever gives liquid to a bridge and gets it back: a particle or a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Giver {
    Particle(Tag),
    Wall(WallId),
}

/// The share of what new bridges ask of a giver that it can give: `min(1, holding/requested)`.
pub fn formation_scale(requested: f64, holding: f64) -> f64 {
    if requested > holding {
        holding.max(0.0) / requested
    } else {
        1.0
    }
}

/// One bridge's effect on a wall in one step, seen from the bridge's particle: for stores that
/// share walls (MPI ranks, each with the wall bridges of its own particles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallChange {
    pub wall: WallId,
    pub tag: Tag,
    pub withdrawn: f64,
    pub returned: f64,
}

fn second_holder(key: &BridgeKey) -> Giver {
    match *key {
        BridgeKey::Particles(_, b) => Giver::Particle(b),
        BridgeKey::Wall(_, w) => Giver::Wall(w),
    }
}

impl Liquid {
    /// Applies one step's events: ruptures (seen, unvisited per `unvisited`, and bridges of
    /// removed particles) return `T V` to the first partner and the rest to the second;
    /// formations withdraw from start-of-step holdings, scaled down per giver so no holding
    /// goes negative. All sums run in key order.
    pub fn finish_step(
        &mut self,
        events: StepEvents,
        transfer: &impl TransferRatio,
        unvisited: Unvisited,
    ) -> StepOutcome {
        self.finish_step_scaled(events, transfer, unvisited, |_| None)
    }

    /// [`finish_step`](Self::finish_step) for a store that sees only part of some particles'
    /// requests (MPI ranks with ghost atoms): `global_scale(tag)` returns the scale decided by
    /// the particle's owner from the sum of [`StepEvents::requests`] over all ranks
    /// (`min(1, holding/requested)`), or `None` to decide here from the local requests.
    pub fn finish_step_scaled(
        &mut self,
        events: StepEvents,
        transfer: &impl TransferRatio,
        unvisited: Unvisited,
        global_scale: impl Fn(Tag) -> Option<f64>,
    ) -> StepOutcome {
        let scale = |giver: Giver| match giver {
            Giver::Particle(tag) => global_scale(tag),
            Giver::Wall(_) => None,
        };
        self.finish(events, transfer, unvisited, scale, None)
    }

    /// [`finish_step_scaled`](Self::finish_step_scaled) for stores that also share walls: each
    /// holds the wall bridges of its own particles and a copy of every wall's liquid. `scale`
    /// gives the agreed scale of each giver (walls: [`Liquid::wall_scales`] of every store's
    /// [`StepEvents::wall_requests`]), `None` to decide from the local requests. Wall liquid is
    /// left alone: gather every store's [`StepOutcome::walls`] and give them all to each
    /// store's [`Liquid::apply_wall_changes`]. `accounted` is the part of a bridge this store's
    /// ledger counts (a bridge held by two stores, each half): a removed particle's share of it
    /// leaves from this store in that part, so that every store holding it books it once in all.
    pub fn finish_step_shared(
        &mut self,
        events: StepEvents,
        transfer: &impl TransferRatio,
        unvisited: Unvisited,
        scale: impl Fn(Giver) -> Option<f64>,
        accounted: impl Fn(&BridgeKey) -> f64,
    ) -> StepOutcome {
        self.finish(events, transfer, unvisited, scale, Some(&accounted))
    }

    /// The scale of each wall that new bridges ask more of than it holds, from the requests of
    /// every store sharing the walls ([`StepEvents::wall_requests`], in any order).
    pub fn wall_scales(&self, mut requests: Vec<WallChange>) -> Vec<(WallId, f64)> {
        requests.sort_by(|a, b| {
            (a.wall, a.tag)
                .cmp(&(b.wall, b.tag))
                .then(a.withdrawn.total_cmp(&b.withdrawn))
        });
        let mut sums: BTreeMap<WallId, f64> = BTreeMap::new();
        for r in &requests {
            *sums.entry(r.wall).or_insert(0.0) += r.withdrawn;
        }
        sums.into_iter()
            .map(|(wall, requested)| (wall, formation_scale(requested, self.wall_liquid(wall))))
            .collect()
    }

    /// Books the wall changes of all stores sharing the walls (every store's
    /// [`StepOutcome::walls`], in any order): summed per wall in (wall, tag) order, so every
    /// store ends with the same wall liquid.
    pub fn apply_wall_changes(&mut self, mut changes: Vec<WallChange>) {
        changes.sort_by(|a, b| {
            (a.wall, a.tag)
                .cmp(&(b.wall, b.tag))
                .then(a.withdrawn.total_cmp(&b.withdrawn))
                .then(a.returned.total_cmp(&b.returned))
        });
        let mut sums: BTreeMap<WallId, (f64, f64)> = BTreeMap::new();
        for c in &changes {
            let e = sums.entry(c.wall).or_insert((0.0, 0.0));
            e.0 += c.withdrawn;
            e.1 += c.returned;
        }
        for (w, (withdrawn, back)) in sums {
            let wall = self.wall_mut(w);
            wall.liquid = (wall.liquid - withdrawn).max(0.0) + back;
        }
    }

    fn finish(
        &mut self,
        mut events: StepEvents,
        transfer: &impl TransferRatio,
        unvisited: Unvisited,
        global_scale: impl Fn(Giver) -> Option<f64>,
        // For stores that share walls: the part of each bridge the store accounts for.
        shared: Option<&dyn Fn(&BridgeKey) -> f64>,
    ) -> StepOutcome {
        let mut outcome = StepOutcome {
            out_of_fit_range: events.out_of_fit_range,
            ..StepOutcome::default()
        };
        events.formed.sort_by_key(|a| a.key);
        events.formed.dedup_by(|a, b| a.key == b.key);
        events.removed.sort_by_key(|a| a.0);
        events.removed.dedup_by(|a, b| a.0 == b.0);

        let shared_walls = shared.is_some();
        self.step += 1;
        for (key, element) in &events.held_on_walls {
            self.bridges.move_to_element(key, *element);
        }
        let ruptures = self.ruptures(&mut events, unvisited);
        let (returned, mut removed) =
            self.rupture(&ruptures, &events.removed, shared, &mut outcome);
        if unvisited == Unvisited::Keep {
            outcome.unvisited = self.bridges.unseen(self.step).count();
        }
        let formed = self.new_formations(&events);
        let withdrawals = Withdrawals::new(&formed, global_scale);
        self.form(
            &formed,
            &withdrawals.portions,
            transfer,
            shared_walls,
            &mut outcome,
        );
        self.book(&withdrawals, returned, shared_walls, &mut outcome);
        for &(_, liquid) in &events.removed {
            removed += liquid.max(0.0);
        }
        self.removed += removed;
        outcome.walls.sort_by_key(|c| (c.wall, c.tag));
        outcome
    }

    /// The bridges that end this step, sorted, each once: those the kernel saw rupture, those
    /// no pair call presented (per `unvisited`) and those of removed particles.
    fn ruptures(&self, events: &mut StepEvents, unvisited: Unvisited) -> Vec<BridgeKey> {
        let mut ruptures = std::mem::take(&mut events.ruptured);
        if unvisited == Unvisited::Rupture {
            ruptures.extend(self.bridges.unseen(self.step));
        }
        for &(tag, _) in &events.removed {
            ruptures.extend(self.bridges.keys_of(tag));
        }
        ruptures.sort_unstable();
        ruptures.dedup();
        ruptures
    }

    /// Removes the `ruptures` from the store: what each giver gets back, and the shares of
    /// particles that leave (`removed`, sorted by tag). With `shared` stores, walls get theirs
    /// back through `outcome.walls` instead, and a leaving share counts in the part of its
    /// bridge the store accounts for.
    fn rupture(
        &mut self,
        ruptures: &[BridgeKey],
        removed: &[(Tag, f64)],
        shared: Option<&dyn Fn(&BridgeKey) -> f64>,
        outcome: &mut StepOutcome,
    ) -> (BTreeMap<Giver, f64>, f64) {
        let mut returned: BTreeMap<Giver, f64> = BTreeMap::new();
        let mut leaving = 0.0;
        for key in ruptures {
            let Some(bridge) = self.bridges.remove(key) else {
                continue;
            };
            let accounted = shared.map_or(1.0, |part| part(key));
            for (holder, share) in [
                (Giver::Particle(key.first()), bridge.first_share),
                (second_holder(key), bridge.volume - bridge.first_share),
            ] {
                match holder {
                    Giver::Particle(tag) if is_removed(removed, tag) => {
                        leaving += share * accounted
                    }
                    Giver::Wall(wall) if shared.is_some() => outcome.walls.push(WallChange {
                        wall,
                        tag: key.first(),
                        withdrawn: 0.0,
                        returned: share,
                    }),
                    h => *returned.entry(h).or_insert(0.0) += share,
                }
            }
            outcome.ruptured += 1;
        }
        (returned, leaving)
    }

    /// The step's formations of bridges not in the store, between partners that stay.
    fn new_formations(&self, events: &StepEvents) -> Vec<Formation> {
        let removed = &events.removed;
        events
            .formed
            .iter()
            .filter(|f| self.bridges.get(&f.key).is_none())
            .filter(|f| {
                !is_removed(removed, f.key.first())
                    && !matches!(second_holder(&f.key), Giver::Particle(t) if is_removed(removed, t))
            })
            .copied()
            .collect()
    }

    /// Stores the bridges `formed` with the liquid `portions` give them, split by the transfer
    /// ratio of their shape; with `shared_walls`, what each takes from its wall goes to
    /// `outcome.walls`.
    fn form(
        &mut self,
        formed: &[Formation],
        portions: &[[f64; 2]],
        transfer: &impl TransferRatio,
        shared_walls: bool,
        outcome: &mut StepOutcome,
    ) {
        for (f, p) in formed.iter().zip(portions) {
            if let (true, BridgeKey::Wall(tag, wall)) = (shared_walls, f.key) {
                outcome.walls.push(WallChange {
                    wall,
                    tag,
                    withdrawn: p[1],
                    returned: 0.0,
                });
            }
            let volume = p[0] + p[1];
            if volume > 0.0 {
                let t = transfer.ratio(&f.shape, volume / f.r_h.powi(3));
                let t = if t.is_finite() { t } else { f64::NAN };
                if !(0.0..=1.0).contains(&t) {
                    outcome.transfer_clamped += 1;
                }
                let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
                self.bridges.insert(
                    f.key,
                    Bridge {
                        volume,
                        element: f.element,
                        shape: f.shape,
                        first_share: t * volume,
                    },
                );
                outcome.formed += 1;
            }
        }
    }

    /// Books each giver's withdrawal and return: particles into `outcome.particles` (by tag),
    /// walls into the store unless they are shared.
    fn book(
        &mut self,
        withdrawals: &Withdrawals,
        returned: BTreeMap<Giver, f64>,
        shared_walls: bool,
        outcome: &mut StepOutcome,
    ) {
        let mut changes: BTreeMap<Giver, (f64, f64)> = BTreeMap::new();
        for holder in withdrawals.givers.keys() {
            changes.entry(*holder).or_insert((0.0, 0.0)).0 = withdrawals.withdrawn(holder);
        }
        for (holder, amount) in returned {
            changes.entry(holder).or_insert((0.0, 0.0)).1 = amount;
        }
        for (holder, (withdrawn, back)) in changes {
            match holder {
                Giver::Particle(tag) => outcome.particles.push(ParticleChange {
                    tag,
                    withdrawn,
                    returned: back,
                }),
                Giver::Wall(_) if shared_walls => {}
                Giver::Wall(w) => {
                    let wall = self.wall_mut(w);
                    wall.liquid = (wall.liquid - withdrawn).max(0.0) + back;
                }
            }
        }
    }
}

fn is_removed(removed: &[(Tag, f64)], tag: Tag) -> bool {
    removed.binary_search_by(|r| r.0.cmp(&tag)).is_ok()
}

/// What the step's formations take from their givers: scaled down per giver so that no holding
/// goes negative, or by the scale the giver's owner decided.
struct Withdrawals {
    /// Per giver: what the formations ask of it, and its holding at the start of the step.
    givers: BTreeMap<Giver, (f64, f64)>,
    scales: BTreeMap<Giver, Scale>,
    /// What each formation gets from its two givers.
    portions: Vec<[f64; 2]>,
    /// Per scaled giver: where its last portion sits, and the sum of its portions.
    last_of: BTreeMap<Giver, (usize, usize, f64)>,
}

impl Withdrawals {
    fn new(formed: &[Formation], global_scale: impl Fn(Giver) -> Option<f64>) -> Withdrawals {
        let mut givers: BTreeMap<Giver, (f64, f64)> = BTreeMap::new();
        for f in formed {
            for (k, holder) in [Giver::Particle(f.key.first()), second_holder(&f.key)]
                .into_iter()
                .enumerate()
            {
                let entry = givers
                    .entry(holder)
                    .or_insert((0.0, f.holdings[k].max(0.0)));
                entry.0 += f.given[k];
            }
        }
        let scales: BTreeMap<Giver, Scale> = givers
            .iter()
            .map(|(holder, &(requested, holding))| {
                let scale = match global_scale(*holder) {
                    Some(s) if s < 1.0 => Scale::External(s.max(0.0)),
                    Some(_) => Scale::Full,
                    None if requested > holding => {
                        Scale::Local(formation_scale(requested, holding))
                    }
                    None => Scale::Full,
                };
                (*holder, scale)
            })
            .collect();
        let mut portions: Vec<[f64; 2]> = Vec::with_capacity(formed.len());
        let mut last_of: BTreeMap<Giver, (usize, usize, f64)> = BTreeMap::new();
        for (index, f) in formed.iter().enumerate() {
            let mut p = [0.0; 2];
            for (k, holder) in [Giver::Particle(f.key.first()), second_holder(&f.key)]
                .into_iter()
                .enumerate()
            {
                p[k] = match scales[&holder] {
                    Scale::Full => f.given[k],
                    Scale::Local(s) | Scale::External(s) => {
                        let portion = f.given[k] * s;
                        let e = last_of.entry(holder).or_insert((index, k, 0.0));
                        *e = (index, k, e.2 + portion);
                        portion
                    }
                };
            }
            portions.push(p);
        }
        // A locally scaled giver gives exactly what it held: its last portion takes the
        // rounding residue.
        for (holder, (index, k, sum)) in &last_of {
            if let Scale::Local(_) = scales[holder] {
                let others = sum - portions[*index][*k];
                portions[*index][*k] = (givers[holder].1 - others).max(0.0);
            }
        }
        Withdrawals {
            givers,
            scales,
            portions,
            last_of,
        }
    }

    /// What `holder` gives in all this step.
    fn withdrawn(&self, holder: &Giver) -> f64 {
        let (requested, holding) = self.givers[holder];
        match self.scales[holder] {
            Scale::Full => requested,
            Scale::Local(_) => holding,
            Scale::External(_) => self.last_of[holder].2,
        }
    }
}
