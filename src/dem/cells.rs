//! Particles bucketed in cubic cells for the neighbour search: a dense box of cells filled by a
//! counting sort, so a particle's 27 surrounding cells are nine contiguous runs of one array
//! (no hashing, no allocation per cell).

use super::Vec3;

/// The most cells a list spans (16 M: 64 MiB of starts). A box of particles wider than that,
/// some thrown far from the rest, is narrowed around the median particle; the others are
/// clamped into its boundary cells.
const MAX_CELLS: usize = 1 << 24;

/// Particle indices by cell, each cell's ascending. A position outside the box is clamped to its
/// boundary cells: clamping never moves two cells apart, so two particles closer than a cell's
/// side stay in the same or adjacent cells; the clamped ones only add candidates.
pub(super) struct CellList {
    side: f64,
    /// The box's first cell and its cells per axis.
    lo: [i64; 3],
    dims: [usize; 3],
    /// `order[starts[c]..starts[c + 1]]`: the particles of cell c (x fastest, then y, z).
    starts: Vec<u32>,
    order: Vec<u32>,
}

impl CellList {
    /// The particles at `x` in cells of side `side` > 0.
    pub fn new(x: &[Vec3], side: f64) -> CellList {
        let unclamped: Vec<[i64; 3]> = x
            .iter()
            .map(|p| [0, 1, 2].map(|d| (p[d] / side).floor() as i64))
            .collect();
        let mut lo = [0i64; 3];
        let mut dims = [1usize; 3];
        for d in 0..3 {
            let (min, max) = unclamped
                .iter()
                .fold((i64::MAX, i64::MIN), |(a, b), c| (a.min(c[d]), b.max(c[d])));
            if min <= max {
                lo[d] = min;
                dims[d] = usize::try_from(max - min).map_or(usize::MAX, |s| s.saturating_add(1));
            }
        }
        if dims
            .iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b))
            .is_none_or(|n| n > MAX_CELLS)
        {
            let side_cells = (MAX_CELLS as f64).cbrt() as usize;
            for d in 0..3 {
                if dims[d] > side_cells {
                    let mut column: Vec<i64> = unclamped.iter().map(|c| c[d]).collect();
                    let mid = column.len() / 2;
                    let median = *column.select_nth_unstable(mid).1;
                    lo[d] = median - side_cells as i64 / 2;
                    dims[d] = side_cells;
                }
            }
        }
        let mut list = CellList {
            side,
            lo,
            dims,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            order: vec![0; x.len()],
        };
        let cells: Vec<usize> = unclamped
            .iter()
            .map(|c| list.index(list.clamp(c)))
            .collect();
        for &c in &cells {
            list.starts[c + 1] += 1;
        }
        for c in 1..list.starts.len() {
            list.starts[c] += list.starts[c - 1];
        }
        let mut next = list.starts.clone();
        for (i, &c) in cells.iter().enumerate() {
            list.order[next[c] as usize] = i as u32;
            next[c] += 1;
        }
        list
    }

    fn clamp(&self, c: &[i64; 3]) -> [usize; 3] {
        [0, 1, 2].map(|d| (c[d] - self.lo[d]).clamp(0, self.dims[d] as i64 - 1) as usize)
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Calls `f` with every particle in the cell of `p` and the 26 around it.
    pub fn around(&self, p: &Vec3, mut f: impl FnMut(u32)) {
        let c = self.clamp(&[0, 1, 2].map(|d| (p[d] / self.side).floor() as i64));
        let span = |d: usize| c[d].saturating_sub(1)..=(c[d] + 1).min(self.dims[d] - 1);
        let (x0, x1) = (*span(0).start(), *span(0).end());
        for z in span(2) {
            for y in span(1) {
                let row = self.index([0, y, z]);
                let run = self.starts[row + x0] as usize..self.starts[row + x1 + 1] as usize;
                self.order[run].iter().copied().for_each(&mut f);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair closer than a cell's side is found, against all pairs, also with particles
    /// thrown far enough to make the box narrow around the median.
    #[test]
    fn every_close_pair_is_found_even_with_particles_far_away() {
        let side = 0.011;
        let mut x: Vec<Vec3> = (0..600)
            .map(|k| {
                let f = k as f64;
                Vec3::new(
                    (f * 0.618_034).fract() * 0.2 - 0.1,
                    (f * 0.414_214).fract() * 0.2 - 0.1,
                    (f * 0.732_051).fract() * 0.3,
                )
            })
            .collect();
        // Thrown spheres, two of them close to each other far out, one at a huge distance.
        x.push(Vec3::new(500.0, -300.0, 2.0));
        x.push(Vec3::new(500.004, -300.0, 2.0));
        x.push(Vec3::new(-1e9, 0.0, 1e9));
        for list in [CellList::new(&x, side), CellList::new(&x[..600], side)] {
            let n = list.order.len();
            for i in 0..n {
                let mut found = Vec::new();
                list.around(&x[i], |j| found.push(j as usize));
                found.sort_unstable();
                assert!(found.windows(2).all(|w| w[0] < w[1]), "each once");
                for j in 0..n {
                    if (x[i] - x[j]).norm() < side {
                        assert!(found.binary_search(&j).is_ok(), "{i} and {j}");
                    }
                }
            }
        }
    }
}
