//! The neighbour list as pairs, each held once: one evaluation per pair and step writes the
//! pair's forces into its slot, and every particle then gathers its slots in a fixed order
//! (partners by ascending index), so the sums do not depend on how the pairs were shared out
//! over threads.

use super::contact::History;
use super::Vec3;
use wetdem_core::liquid::BridgeHint;

/// What one pair's evaluation puts on its particles: `force` on the first (the second gets
/// `-force`) and a torque on each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PairLoad {
    pub force: Vec3,
    pub torque_first: Vec3,
    pub torque_second: Vec3,
}

impl PairLoad {
    pub const ZERO: PairLoad = PairLoad {
        force: Vec3::new(0.0, 0.0, 0.0),
        torque_first: Vec3::new(0.0, 0.0, 0.0),
        torque_second: Vec3::new(0.0, 0.0, 0.0),
    };

    pub fn add(&mut self, force: Vec3, torque_first: Vec3, torque_second: Vec3) {
        self.force += force;
        self.torque_first += torque_first;
        self.torque_second += torque_second;
    }
}

/// Contact histories of touching pairs keyed by the particles' ids (smaller first), sorted: what
/// carries over from one list to the next, since indices change when particles leave.
pub(super) struct Carried(pub Vec<((u32, u32), History)>);

/// The ids of a pair, smaller first.
fn id_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

impl Carried {
    fn get(&self, a: u32, b: u32) -> Option<History> {
        let key = id_key(a, b);
        self.0
            .binary_search_by_key(&key, |(k, _)| *k)
            .ok()
            .map(|at| self.0[at].1)
    }
}

#[derive(Clone, Debug, Default)]
pub(super) struct PairList {
    /// Pair k joins particles `first[k] < second[k]` (indices), grouped by `first` ascending,
    /// then by `second` ascending.
    pub first: Vec<u32>,
    pub second: Vec<u32>,
    /// The contact history of each pair, `None` when it did not touch in the last step.
    pub history: Vec<Option<History>>,
    /// Where each pair's bridge sits in the bridge store (moist scenes).
    pub hint: Vec<BridgeHint>,
    /// Whether the pair touched or held a bridge this step, and if so its load: most listed
    /// pairs do neither, and the gather then skips their loads.
    pub acting: Vec<bool>,
    pub load: Vec<PairLoad>,
    /// Particle i's slots are `slots[start[i]..start[i + 1]]`, each `k << 1 | side` with side 1
    /// when i is the pair's second particle, in ascending order of the partner's index.
    start: Vec<u32>,
    slots: Vec<u32>,
}

impl PairList {
    /// From each particle's partners of higher index (ascending, no repeats), with the
    /// histories of `carried` for pairs still listed (`id` maps indices to ids).
    pub fn build(partners: &[Vec<u32>], carried: &Carried, id: &[u32]) -> PairList {
        let n = partners.len();
        let total: usize = partners.iter().map(Vec::len).sum();
        let mut first = Vec::with_capacity(total);
        let mut second = Vec::with_capacity(total);
        for (i, list) in partners.iter().enumerate() {
            first.extend(std::iter::repeat_n(i as u32, list.len()));
            second.extend_from_slice(list);
        }
        let history = first
            .iter()
            .zip(&second)
            .map(|(&i, &j)| carried.get(id[i as usize], id[j as usize]))
            .collect();
        let mut start = vec![0u32; n + 1];
        for (&i, &j) in first.iter().zip(&second) {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        // A particle's partners of lower index come from earlier particles' lists: filling those
        // first, in slot order, then its own list keeps every particle's slots ascending.
        let mut fill: Vec<u32> = start[..n].to_vec();
        let mut slots = vec![0u32; 2 * total];
        for (k, &j) in second.iter().enumerate() {
            slots[fill[j as usize] as usize] = (k as u32) << 1 | 1;
            fill[j as usize] += 1;
        }
        for (k, &i) in first.iter().enumerate() {
            slots[fill[i as usize] as usize] = (k as u32) << 1;
            fill[i as usize] += 1;
        }
        PairList {
            hint: vec![BridgeHint::UNKNOWN; total],
            acting: vec![false; total],
            load: vec![PairLoad::ZERO; total],
            first,
            second,
            history,
            start,
            slots,
        }
    }

    /// The histories of touching pairs, keyed by id (`id` maps the list's indices to ids).
    pub fn carried(&self, id: &[u32]) -> Carried {
        let mut out: Vec<((u32, u32), History)> = self
            .history
            .iter()
            .enumerate()
            .filter_map(|(k, h)| {
                let h = (*h)?;
                Some((
                    id_key(id[self.first[k] as usize], id[self.second[k] as usize]),
                    h,
                ))
            })
            .collect();
        out.sort_unstable_by_key(|(k, _)| *k);
        Carried(out)
    }

    /// The pairs of particle i, partners ascending: the pair's index and whether i is its
    /// second particle.
    pub fn of(&self, i: usize) -> impl Iterator<Item = (usize, bool)> + '_ {
        let range = self.start[i] as usize..self.start[i + 1] as usize;
        self.slots[range]
            .iter()
            .map(|&s| ((s >> 1) as usize, s & 1 == 1))
    }

    /// The load particle i gets from pair `k` this step, (force, torque), if the pair acts.
    #[inline]
    pub fn load_on(&self, k: usize, second: bool) -> Option<(Vec3, Vec3)> {
        if !self.acting[k] {
            return None;
        }
        let l = &self.load[k];
        Some(if second {
            (-l.force, l.torque_second)
        } else {
            (l.force, l.torque_first)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_particle_sees_its_pairs_by_ascending_partner_with_histories_carried_by_id() {
        // Pairs 0-2, 0-3, 1-2, 2-3; ids are indices + 10.
        let partners = vec![vec![2, 3], vec![2], vec![3], vec![]];
        let id = [10, 11, 12, 13];
        let mut h = History::default();
        h.shear.x = 1.0;
        let carried = Carried(vec![((11, 12), h)]);
        let list = PairList::build(&partners, &carried, &id);
        assert_eq!(list.first.len(), 4);
        let partner = |i: usize| -> Vec<u32> {
            list.of(i)
                .map(|(k, second)| {
                    if second {
                        list.first[k]
                    } else {
                        list.second[k]
                    }
                })
                .collect()
        };
        assert_eq!(partner(0), [2, 3]);
        assert_eq!(partner(2), [0, 1, 3]);
        assert_eq!(partner(3), [0, 2]);
        assert_eq!(list.history[2], Some(h));
        assert_eq!(list.history.iter().filter(|h| h.is_some()).count(), 1);
        // Particle 0 leaves: the pair 11-12 is now 0-1 and keeps its history.
        let again = PairList::build(&[vec![1], vec![2], vec![]], &list.carried(&id), &id[1..]);
        assert_eq!(again.history[0], Some(h));
    }
}
