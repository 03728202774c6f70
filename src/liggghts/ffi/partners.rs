//! The bridge partners of each local atom as the bridge pass met them, for the formation pass
//! that follows it in the same step: whether a touching pair holds a bridge already is then a
//! scan of one atom's row, read in LIGGGHTS's atom order, instead of a lookup in the store at a
//! random place of memory for every touching pair.

use wetdem_core::liquid::Tag;

/// Partners kept per atom, two cache lines of tags; an atom with more is looked up in the
/// store. On case 2's wet bed (M = 5 %, t = 1 s) that leaves 0.6 % of the formation pass's
/// checks to the store (30 % with eight).
const KEPT: usize = 16;

#[derive(Default)]
pub(super) struct Partners {
    tags: Vec<[Tag; KEPT]>,
    /// Per local atom: partners met, saturating at `KEPT + 1` (more than the row holds).
    met: Vec<u8>,
}

impl Partners {
    /// Forgets every atom's partners, for a step with `nlocal` local atoms.
    pub fn clear(&mut self, nlocal: usize) {
        self.met.clear();
        self.met.resize(nlocal, 0);
        if self.tags.len() < nlocal {
            self.tags.resize(nlocal, [0; KEPT]);
        }
    }

    /// Local atom `i` holds a bridge with `partner`.
    pub fn meet(&mut self, i: usize, partner: Tag) {
        let met = self.met[i] as usize;
        if met < KEPT {
            self.tags[i][met] = partner;
        }
        self.met[i] = (met + 1).min(KEPT + 1) as u8;
    }

    /// Whether local atom `i` holds a bridge with `partner`, `None` when it holds more than
    /// a row keeps (or is no local atom of this step).
    pub fn hold(&self, i: usize, partner: Tag) -> Option<bool> {
        let met = *self.met.get(i)? as usize;
        (met <= KEPT).then(|| self.tags[i][..met].contains(&partner))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atom_with_more_partners_than_a_row_is_left_to_the_store() {
        let mut partners = Partners::default();
        partners.clear(3);
        for tag in 0..KEPT as Tag {
            partners.meet(1, 100 + tag);
        }
        partners.meet(2, 7);
        assert_eq!(partners.hold(0, 100), Some(false));
        assert_eq!(partners.hold(1, 100 + KEPT as Tag - 1), Some(true));
        assert_eq!(partners.hold(1, 7), Some(false));
        assert_eq!(partners.hold(2, 7), Some(true));
        partners.meet(1, 7);
        assert_eq!(partners.hold(1, 7), None);
        // Saturated, not wrapped, however many more it meets.
        for tag in 0..300 {
            partners.meet(1, tag);
        }
        assert_eq!(partners.hold(1, 7), None);
        partners.clear(3);
        assert_eq!(partners.hold(1, 100), Some(false));
    }
}
