//! The bridge store: every live bridge, keyed by its partners' ids, with the flat f64 packing
//! that moves all bridges of one particle between MPI ranks or into a restart file.

use crate::bridge::transfer::{TransferPartner, TransferShape};
use crate::bridge::{PairConstants, VolumeTerms};
use crate::hashing::KeyMap;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// A particle's id: the LIGGGHTS atom tag, or the native engine's particle id.
pub type Tag = u64;
/// A wall (one mesh) of the scene; its liquid is kept per wall.
pub type WallId = u32;

/// Who a bridge connects. Particle pairs are stored with the smaller tag first, so both
/// orders of presenting a pair reach the same bridge.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum BridgeKey {
    Particles(Tag, Tag),
    Wall(Tag, WallId),
}

impl BridgeKey {
    pub fn particles(a: Tag, b: Tag) -> BridgeKey {
        if a <= b {
            BridgeKey::Particles(a, b)
        } else {
            BridgeKey::Particles(b, a)
        }
    }

    pub fn wall(particle: Tag, wall: WallId) -> BridgeKey {
        BridgeKey::Wall(particle, wall)
    }

    /// The particle the shape and the transfer ratio refer to as "i": the smaller tag.
    pub fn first(&self) -> Tag {
        match *self {
            BridgeKey::Particles(a, _) | BridgeKey::Wall(a, _) => a,
        }
    }

    pub fn involves(&self, tag: Tag) -> bool {
        match *self {
            BridgeKey::Particles(a, b) => a == tag || b == tag,
            BridgeKey::Wall(a, _) => a == tag,
        }
    }

    /// The part of this bridge a store counts in its ledger when stores share bridges (ranks):
    /// half for each partner it `holds`, a particle pair held by two stores being in both; all
    /// of a wall bridge, which its particle's store alone holds.
    pub fn part_held(&self, holds: impl Fn(Tag) -> bool) -> f64 {
        match *self {
            BridgeKey::Particles(a, b) => 0.5 * (holds(a) as u8 + holds(b) as u8) as f64,
            BridgeKey::Wall(..) => 1.0,
        }
    }
}

/// One live bridge.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bridge {
    pub volume: f64,
    /// The wall element the bridge currently sits on (0 for particle pairs); it follows the
    /// particle's closest element.
    pub element: u64,
    pub shape: TransferShape,
    /// `T_i V`: what the key's first particle gets back when the bridge ruptures, the rest going
    /// to its partner. Fixed at formation: neither the volume nor the shape changes over a
    /// bridge's life, so it is also the split "as if it ruptured now".
    pub first_share: f64,
}

/// A bridge's liquid and how it splits at rupture, as [`Bridge`] holds them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BridgeLiquid {
    pub volume: f64,
    pub first_share: f64,
}

/// A particle's part of one bridge ([`BridgeStore::particle_parts`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BridgePart {
    pub tag: Tag,
    /// Its part of the bridge's volume now: half a particle bridge, all of a wall bridge.
    pub held: f64,
    /// What it gets back should the bridge rupture now.
    pub share: f64,
}

/// f64 values per packed bridge in [`BridgeStore::pack_particle`].
pub const PACKED_BRIDGE_LEN: usize = 10;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PackError {
    #[error("bridge buffer of {len} values is not a count followed by whole bridges of {PACKED_BRIDGE_LEN} values")]
    Length { len: usize },
    #[error("packed bridge {index}: unknown {field} code {value}")]
    Code {
        index: usize,
        field: &'static str,
        value: f64,
    },
    #[error("packed bridge {index}: {field} is {value}, expected a finite non-negative number")]
    Value {
        index: usize,
        field: &'static str,
        value: f64,
    },
    /// Also what a record written before the share was packed looks like.
    #[error(
        "packed bridge {index}: its first partner's share {share} exceeds its volume {volume}"
    )]
    Share {
        index: usize,
        share: f64,
        volume: f64,
    },
}

/// What the laws need of a bridge at every step and that stays the same over its life, since
/// neither its volume nor its partners change: computed by the first pair call presenting it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BridgeConstants {
    pub pair: PairConstants,
    pub capillary: VolumeTerms,
    /// The rupture gap when it does not depend on the relative speed.
    pub static_gap: Option<f64>,
}

/// A bridge, the last step stamp at which a pair call presented it, and its constants. Atomic
/// and write-once so that pair calls, which only read the store, can run in parallel (every
/// call of a step writes the same stamp).
#[derive(Debug)]
struct Entry {
    bridge: Bridge,
    seen: AtomicU64,
    constants: OnceLock<BridgeConstants>,
}

impl Clone for Entry {
    fn clone(&self) -> Entry {
        Entry {
            bridge: self.bridge,
            seen: AtomicU64::new(self.seen.load(Ordering::Relaxed)),
            constants: self.constants.clone(),
        }
    }
}

/// Where a pair's bridge was found in the store the last time the pair was presented. A bridge's
/// place is stable while it lives and reused after it ends, so the store checks the key before
/// trusting it; an engine that keeps one per listed pair looks most bridges up without hashing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BridgeHint(u32);

impl BridgeHint {
    /// Nothing known: the key is looked up.
    pub const UNKNOWN: BridgeHint = BridgeHint(u32::MAX);
    /// The pair had no bridge when last presented, and has proposed none since (pair bridges
    /// form only from their own pair's proposal), or the engine knows it holds none.
    pub const NONE: BridgeHint = BridgeHint(u32::MAX - 1);

    /// False when the pair is known to hold no bridge.
    #[inline]
    pub fn may_hold_bridge(self) -> bool {
        self != BridgeHint::NONE
    }
}

impl Default for BridgeHint {
    fn default() -> Self {
        BridgeHint::UNKNOWN
    }
}

/// All bridges of one rank (or of the whole native run), each in a place of its own
/// ([`BridgeHint`]) found by key through an index, with an index from each particle to its
/// bridges so that one particle's bridges can be moved out and in quickly, and every bridge's
/// volume and share (constant over its life) in key order, so that sums and ordered passes over
/// all bridges need no sorting.
#[derive(Clone, Debug, Default)]
pub struct BridgeStore {
    places: Vec<Option<(BridgeKey, Entry)>>,
    free: Vec<u32>,
    place_of: KeyMap<BridgeKey, u32>,
    by_particle: KeyMap<Tag, Vec<BridgeKey>>,
    /// Each bridge's liquid and place.
    in_key_order: BTreeMap<BridgeKey, (BridgeLiquid, u32)>,
    /// Counts insertions and removals, so that callers can tell an unchanged store cheaply.
    generation: u64,
}

/// A store travels as its bridges in key order: places and indices are rebuilt on arrival, and
/// nothing computed from the store depends on them.
impl serde::Serialize for BridgeStore {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.sorted())
    }
}

impl<'de> serde::Deserialize<'de> for BridgeStore {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let bridges = Vec::<(BridgeKey, Bridge)>::deserialize(deserializer)?;
        let mut store = BridgeStore::default();
        for (key, bridge) in bridges {
            store.insert(key, bridge);
        }
        Ok(store)
    }
}

impl BridgeStore {
    pub fn len(&self) -> usize {
        self.place_of.len()
    }

    pub fn is_empty(&self) -> bool {
        self.place_of.is_empty()
    }

    /// The place of `key`'s bridge, with its entry.
    fn placed(&self, key: &BridgeKey) -> Option<(u32, &Entry)> {
        let place = *self.place_of.get(key)?;
        self.places[place as usize]
            .as_ref()
            .map(|(_, e)| (place, e))
    }

    fn entry(&self, key: &BridgeKey) -> Option<&Entry> {
        self.placed(key).map(|(_, e)| e)
    }

    /// Changes whenever a bridge is inserted, replaced or removed: per-particle figures derived
    /// from the store still hold while it stays the same.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn get(&self, key: &BridgeKey) -> Option<&Bridge> {
        self.entry(key).map(|e| &e.bridge)
    }

    /// The bridge a pair call presents in step `stamp`, stamped as seen, with its constants
    /// (from `compute` the first time); found through `hint`, which it updates.
    pub(crate) fn present(
        &self,
        key: &BridgeKey,
        hint: &mut BridgeHint,
        stamp: u64,
        compute: impl FnOnce(&Bridge) -> BridgeConstants,
    ) -> Option<(&Bridge, &BridgeConstants)> {
        let at_hint = match *hint {
            BridgeHint::NONE => return None,
            BridgeHint(place) => match self.places.get(place as usize) {
                Some(Some((k, entry))) if k == key => Some((place, entry)),
                _ => None,
            },
        };
        let found = at_hint.or_else(|| self.placed(key));
        let Some((place, entry)) = found else {
            *hint = BridgeHint::NONE;
            return None;
        };
        *hint = BridgeHint(place);
        entry.seen.store(stamp, Ordering::Relaxed);
        let constants = entry.constants.get_or_init(|| compute(&entry.bridge));
        Some((&entry.bridge, constants))
    }

    /// Inserts or replaces a bridge.
    pub fn insert(&mut self, key: BridgeKey, bridge: Bridge) {
        let entry = Entry {
            bridge,
            seen: AtomicU64::new(0),
            constants: OnceLock::new(),
        };
        self.generation += 1;
        let liquid = BridgeLiquid {
            volume: bridge.volume,
            first_share: bridge.first_share,
        };
        if let Some(&place) = self.place_of.get(&key) {
            self.places[place as usize] = Some((key, entry));
            self.in_key_order.insert(key, (liquid, place));
        } else {
            let place = match self.free.pop() {
                Some(place) => {
                    self.places[place as usize] = Some((key, entry));
                    place
                }
                None => {
                    self.places.push(Some((key, entry)));
                    (self.places.len() - 1) as u32
                }
            };
            self.place_of.insert(key, place);
            self.in_key_order.insert(key, (liquid, place));
            let mut index = |tag: Tag| self.by_particle.entry(tag).or_default().push(key);
            match key {
                BridgeKey::Particles(a, b) => {
                    index(a);
                    if b != a {
                        index(b);
                    }
                }
                BridgeKey::Wall(a, _) => index(a),
            }
        }
    }

    pub fn remove(&mut self, key: &BridgeKey) -> Option<Bridge> {
        let place = self.place_of.remove(key)?;
        let (_, entry) = self.places[place as usize].take()?;
        self.free.push(place);
        let bridge = entry.bridge;
        self.generation += 1;
        self.in_key_order.remove(key);
        let mut unindex = |tag: Tag| {
            if let Some(keys) = self.by_particle.get_mut(&tag) {
                keys.retain(|k| k != key);
                if keys.is_empty() {
                    self.by_particle.remove(&tag);
                }
            }
        };
        match *key {
            BridgeKey::Particles(a, b) => {
                unindex(a);
                unindex(b);
            }
            BridgeKey::Wall(a, _) => unindex(a),
        }
        Some(bridge)
    }

    /// Places every bridge anew in key order, so that a pass in key order
    /// ([`BridgeStore::hints_in_key_order`]) reads the places one after the other instead of
    /// wherever each bridge happened to form. Bridges and their order are unchanged; hints kept
    /// elsewhere turn stale, and a pair call given one finds its bridge by key once.
    pub fn place_in_key_order(&mut self) {
        let mut formed_order = std::mem::take(&mut self.places);
        self.places.reserve_exact(self.in_key_order.len());
        for (key, (_, place)) in self.in_key_order.iter_mut() {
            let entry = formed_order[*place as usize].take();
            debug_assert!(entry.is_some(), "{key:?} has no entry at its place");
            *place = self.places.len() as u32;
            self.place_of.insert(*key, *place);
            self.places.push(entry);
        }
        self.free.clear();
    }

    /// Moves a wall bridge to the element it sits on now.
    pub(crate) fn move_to_element(&mut self, key: &BridgeKey, element: u64) {
        if let Some(&place) = self.place_of.get(key) {
            if let Some((_, entry)) = &mut self.places[place as usize] {
                entry.bridge.element = element;
            }
        }
    }

    /// Keys of bridges not stamped with `stamp`, in no particular order.
    pub(crate) fn unseen(&self, stamp: u64) -> impl Iterator<Item = BridgeKey> + '_ {
        self.places
            .iter()
            .flatten()
            .filter(move |(_, e)| e.seen.load(Ordering::Relaxed) != stamp)
            .map(|(k, _)| *k)
    }

    /// The most bridges any one particle has.
    pub fn most_per_particle(&self) -> usize {
        self.by_particle.values().map(Vec::len).max().unwrap_or(0)
    }

    /// How many bridges `tag` has.
    pub fn count_of(&self, tag: Tag) -> usize {
        self.by_particle.get(&tag).map_or(0, Vec::len)
    }

    /// Keeps only the bridges with at least one particle that `keep` accepts (a rank keeps
    /// those of its own atoms, once atoms have migrated).
    pub fn retain_particles(&mut self, keep: impl Fn(Tag) -> bool) {
        let gone: Vec<BridgeKey> = self
            .place_of
            .keys()
            .filter(|key| match **key {
                BridgeKey::Particles(a, b) => !keep(a) && !keep(b),
                BridgeKey::Wall(a, _) => !keep(a),
            })
            .copied()
            .collect();
        for key in gone {
            self.remove(&key);
        }
    }

    /// Every key, in no particular order.
    pub fn keys(&self) -> impl Iterator<Item = &BridgeKey> + '_ {
        self.place_of.keys()
    }

    /// The keys of one particle's bridges, sorted.
    pub fn keys_of(&self, tag: Tag) -> Vec<BridgeKey> {
        let mut keys = Vec::new();
        self.keys_of_into(tag, &mut keys);
        keys
    }

    /// [`BridgeStore::keys_of`] into a buffer the caller reuses, for per-step loops over atoms.
    pub fn keys_of_into(&self, tag: Tag, keys: &mut Vec<BridgeKey>) {
        keys.clear();
        if let Some(held) = self.by_particle.get(&tag) {
            keys.extend_from_slice(held);
        }
        keys.sort_unstable();
    }

    /// Every bridge, sorted by key (deterministic, whatever the insertion history).
    pub fn sorted(&self) -> Vec<(BridgeKey, Bridge)> {
        self.in_key_order
            .keys()
            .map(|k| (*k, *self.get(k).expect("every key in order has a bridge")))
            .collect()
    }

    /// Every bridge's liquid, in key order.
    pub fn liquid_in_key_order(&self) -> impl Iterator<Item = (&BridgeKey, &BridgeLiquid)> + '_ {
        self.in_key_order.iter().map(|(k, (liquid, _))| (k, liquid))
    }

    /// Every wall bridge's key, in key order, without walking the particle bridges before them.
    pub fn wall_keys(&self) -> impl Iterator<Item = &BridgeKey> + '_ {
        self.in_key_order
            .range(BridgeKey::Wall(0, 0)..)
            .map(|(k, _)| k)
    }

    /// Adds to each wall's value in `walls` (indexed by wall) its shares of the bridges it holds
    /// (each bridge's volume less the particle's), in key order: what the wall would keep were
    /// they to rupture now.
    pub fn add_wall_shares(&self, walls: &mut [f64]) {
        for (k, (b, _)) in self.in_key_order.range(BridgeKey::Wall(0, 0)..) {
            if let BridgeKey::Wall(_, w) = *k {
                walls[w as usize] += b.volume - b.first_share;
            }
        }
    }

    /// Each particle's part of every bridge, in key order: both partners of a particle bridge,
    /// the particle of a wall bridge. Summed per particle in this order, the totals are the same
    /// in every engine and for any rank count.
    pub fn particle_parts(&self) -> impl Iterator<Item = BridgePart> + '_ {
        self.liquid_in_key_order().flat_map(|(key, b)| {
            let (first, partner) = match *key {
                BridgeKey::Particles(a, c) => {
                    let half = 0.5 * b.volume;
                    let rest = BridgePart {
                        tag: c,
                        held: half,
                        share: b.volume - b.first_share,
                    };
                    ((a, half), Some(rest))
                }
                BridgeKey::Wall(a, _) => ((a, b.volume), None),
            };
            let (tag, held) = first;
            std::iter::once(BridgePart {
                tag,
                held,
                share: b.first_share,
            })
            .chain(partner)
        })
    }

    /// Every bridge's key in key order, with the hint that finds it without hashing.
    pub fn hints_in_key_order(&self) -> impl Iterator<Item = (&BridgeKey, BridgeHint)> + '_ {
        self.in_key_order
            .iter()
            .map(|(k, (_, place))| (k, BridgeHint(*place)))
    }

    /// Total bridge liquid, summed in key order so it does not depend on history.
    pub fn volume(&self) -> f64 {
        self.in_key_order.values().map(|(b, _)| b.volume).sum()
    }

    /// Appends all bridges of `tag` to `buffer` as `[count, bridge...]`, each bridge
    /// [`PACKED_BRIDGE_LEN`] values; tags and ids travel bit-exact (`f64::from_bits`, so they
    /// may read as NaN: copy the buffer, never compute with it). A bridge
    /// between two particles is packed for either of them. The store keeps them.
    pub fn pack_particle(&self, tag: Tag, buffer: &mut Vec<f64>) {
        let keys = self.keys_of(tag);
        buffer.push(keys.len() as f64);
        for key in keys {
            let b = self
                .get(&key)
                .expect("every key of a particle has a bridge");
            let (kind, first, second) = match key {
                BridgeKey::Particles(a, c) => (0.0, a, c),
                BridgeKey::Wall(a, w) => (1.0, a, w as u64),
            };
            let partner = match b.shape.partner {
                TransferPartner::Sphere => 0.0,
                TransferPartner::LargeWall => 1.0,
                TransferPartner::Wire => 2.0,
            };
            buffer.extend_from_slice(&[
                kind,
                f64::from_bits(first),
                f64::from_bits(second),
                b.volume,
                f64::from_bits(b.element),
                partner,
                b.shape.ratio,
                b.shape.theta_i,
                b.shape.theta_j,
                b.first_share,
            ]);
        }
    }

    /// [`pack_particle`](Self::pack_particle), then removes those bridges from this store (an
    /// atom leaving this rank).
    pub fn extract_particle(&mut self, tag: Tag) -> Vec<f64> {
        let mut buffer = Vec::new();
        self.pack_particle(tag, &mut buffer);
        for key in self.keys_of(tag) {
            self.remove(&key);
        }
        buffer
    }

    /// Inserts the bridges of one packed buffer (from `pack_particle`/`extract_particle`),
    /// replacing bridges with the same key; returns how many values it read, so several
    /// particles' buffers can be concatenated. Nothing is inserted if the buffer is malformed.
    pub fn insert_packed(&mut self, buffer: &[f64]) -> Result<usize, PackError> {
        let (bridges, used) = unpack(buffer)?;
        for (key, bridge) in bridges {
            self.insert(key, bridge);
        }
        Ok(used)
    }
}

fn unpack(buffer: &[f64]) -> Result<(Vec<(BridgeKey, Bridge)>, usize), PackError> {
    let len = buffer.len();
    let count = match buffer.first() {
        Some(&c) if c >= 0.0 && c.fract() == 0.0 && c as usize * PACKED_BRIDGE_LEN < len => {
            c as usize
        }
        _ => return Err(PackError::Length { len }),
    };
    let mut out = Vec::with_capacity(count);
    for index in 0..count {
        let v = &buffer[1 + index * PACKED_BRIDGE_LEN..1 + (index + 1) * PACKED_BRIDGE_LEN];
        let first = v[1].to_bits();
        let second = v[2].to_bits();
        let key = if v[0] == 0.0 {
            BridgeKey::particles(first, second)
        } else if v[0] == 1.0 && second <= WallId::MAX as u64 {
            BridgeKey::Wall(first, second as WallId)
        } else {
            return Err(PackError::Code {
                index,
                field: "bridge kind",
                value: v[0],
            });
        };
        let partner = if v[5] == 0.0 {
            TransferPartner::Sphere
        } else if v[5] == 1.0 {
            TransferPartner::LargeWall
        } else if v[5] == 2.0 {
            TransferPartner::Wire
        } else {
            return Err(PackError::Code {
                index,
                field: "partner",
                value: v[5],
            });
        };
        for (field, value) in [
            ("volume", v[3]),
            ("ratio", v[6]),
            ("theta_i", v[7]),
            ("theta_j", v[8]),
            ("first_share", v[9]),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PackError::Value {
                    index,
                    field,
                    value,
                });
            }
        }
        if v[9] > v[3] {
            return Err(PackError::Share {
                index,
                share: v[9],
                volume: v[3],
            });
        }
        out.push((
            key,
            Bridge {
                volume: v[3],
                element: v[4].to_bits(),
                shape: TransferShape {
                    partner,
                    ratio: v[6],
                    theta_i: v[7],
                    theta_j: v[8],
                },
                first_share: v[9],
            },
        ));
    }
    Ok((out, 1 + count * PACKED_BRIDGE_LEN))
}
