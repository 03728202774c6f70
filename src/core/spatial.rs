//! Wall elements near a point: axis-aligned boxes bucketed in a grid of cubic cells. Both
//! engines find a particle's candidate wall elements with it (the native engine in each motion
//! group's frame, the LIGGGHTS fix over the mesh elements of its rank).

use crate::bridge::Vec3;

/// An element spanning more cells than this is checked for every query instead (a tube, a
/// floor): bucketing it would fill the grid with copies of it.
const MAX_CELLS_PER_ITEM: usize = 64 * 64;

/// The most cells a grid spans (4 M: 16 MiB of starts); boxes spread wider than that are
/// bucketed in coarser cells, which changes what a query visits, never what it finds.
const MAX_CELLS: usize = 1 << 22;

/// Boxes with ids, bucketed by the cells they overlap in a dense box of cells, so that a
/// query's cells are a few contiguous runs of one array (no hashing: the neighbour lists'
/// builds query it for every particle).
#[derive(Clone, Debug, Default)]
pub struct BoxGrid {
    cell: f64,
    /// The grid's first cell and its cells per axis (none when no box is bucketed).
    lo: [i64; 3],
    dims: [usize; 3],
    /// `bucketed[starts[c]..starts[c + 1]]`: positions into `items` of the boxes overlapping
    /// cell c (z fastest, then y, x), ascending.
    starts: Vec<u32>,
    bucketed: Vec<u32>,
    /// Positions of the items too large to bucket.
    everywhere: Vec<u32>,
    /// (id, lower corner, upper corner), ids ascending.
    items: Vec<(u32, Vec3, Vec3)>,
}

/// The cells from `lo` to `hi` (inclusive) of a box, per axis.
type CellRange = ([i64; 3], [i64; 3]);

impl BoxGrid {
    /// Buckets `items` (id and box, in ascending id order) in cells of side `cell`, or coarser
    /// ones when they spread over more than `MAX_CELLS` of those.
    pub fn new(cell: f64, items: impl IntoIterator<Item = (u32, (Vec3, Vec3))>) -> BoxGrid {
        let items: Vec<(u32, Vec3, Vec3)> = items
            .into_iter()
            .map(|(id, (lo, hi))| (id, lo, hi))
            .collect();
        debug_assert!(items.windows(2).all(|w| w[0].0 < w[1].0));
        let mut grid = BoxGrid {
            cell,
            ..BoxGrid::default()
        };
        let spans = loop {
            // Per item, the cells its box spans, or none when it is to be checked for every
            // query (too large, or not finite).
            let spans: Vec<Option<CellRange>> = (items.iter())
                .map(|(_, lo, hi)| {
                    let finite = lo.iter().chain(hi.iter()).all(|v| v.is_finite());
                    let (a, b) = (grid.cell_of(lo), grid.cell_of(hi));
                    (finite && cells_between(&a, &b) <= MAX_CELLS_PER_ITEM as f64).then_some((a, b))
                })
                .collect();
            let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
            for (a, b) in spans.iter().flatten() {
                for d in 0..3 {
                    lo[d] = lo[d].min(a[d]);
                    hi[d] = hi[d].max(b[d]);
                }
            }
            if lo[0] > hi[0] {
                break spans;
            }
            if cells_between(&lo, &hi) <= MAX_CELLS as f64 {
                grid.lo = lo;
                grid.dims = [0, 1, 2].map(|d| (hi[d] - lo[d] + 1) as usize);
                break spans;
            }
            grid.cell *= 2.0;
        };
        let cells = grid.dims.iter().product::<usize>();
        let mut starts = vec![0u32; cells + 1];
        for (a, b) in spans.iter().flatten() {
            grid.each_run(a, b, |first, last| {
                for c in first..=last {
                    starts[c + 1] += 1;
                }
            });
        }
        for c in 1..starts.len() {
            starts[c] += starts[c - 1];
        }
        let mut next = starts.clone();
        let mut bucketed = vec![0u32; starts[cells] as usize];
        let mut everywhere = Vec::new();
        for (position, span) in spans.iter().enumerate() {
            let Some((a, b)) = span else {
                everywhere.push(position as u32);
                continue;
            };
            grid.each_run(a, b, |first, last| {
                for c in first..=last {
                    bucketed[next[c] as usize] = position as u32;
                    next[c] += 1;
                }
            });
        }
        BoxGrid {
            starts,
            bucketed,
            everywhere,
            items,
            ..grid
        }
    }

    fn cell_of(&self, p: &Vec3) -> [i64; 3] {
        [0, 1, 2].map(|d| (p[d] / self.cell).floor() as i64)
    }

    /// The grid's cells from `a` to `b` (clamped to the grid), as runs of consecutive cell
    /// indices, one per (x, y).
    fn each_run(&self, a: &[i64; 3], b: &[i64; 3], mut run: impl FnMut(usize, usize)) {
        let mut from = [0usize; 3];
        let mut to = [0usize; 3];
        for d in 0..3 {
            let last = self.lo[d] + self.dims[d] as i64 - 1;
            if self.dims[d] == 0 || b[d] < self.lo[d] || a[d] > last {
                return;
            }
            from[d] = (a[d].max(self.lo[d]) - self.lo[d]) as usize;
            to[d] = (b[d].min(last) - self.lo[d]) as usize;
        }
        let [_, ny, nz] = self.dims;
        for x in from[0]..=to[0] {
            for y in from[1]..=to[1] {
                let column = (x * ny + y) * nz;
                run(column + from[2], column + to[2]);
            }
        }
    }

    /// Appends to `out` the ids of the items whose box comes within `reach` of `q`, ascending,
    /// each once.
    pub fn near(&self, q: &Vec3, reach: f64, out: &mut Vec<u32>) {
        let start = out.len();
        let a = self.cell_of(&(q - Vec3::repeat(reach)));
        let b = self.cell_of(&(q + Vec3::repeat(reach)));
        self.each_run(&a, &b, |first, last| {
            let cells = self.starts[first] as usize..self.starts[last + 1] as usize;
            out.extend_from_slice(&self.bucketed[cells]);
        });
        out.extend_from_slice(&self.everywhere);
        // An item spanning several of the cells is listed once per cell: each is tested once.
        out[start..].sort_unstable();
        let (mut kept, mut previous) = (start, None);
        for k in start..out.len() {
            let position = out[k];
            if previous.replace(position) == Some(position) {
                continue;
            }
            let (id, lo, hi) = &self.items[position as usize];
            if box_distance_squared(lo, hi, q) <= reach * reach {
                out[kept] = *id;
                kept += 1;
            }
        }
        out.truncate(kept);
    }
}

/// The squared distance from `q` to the box from `lo` to `hi` (0 inside).
#[inline]
pub fn box_distance_squared(lo: &Vec3, hi: &Vec3, q: &Vec3) -> f64 {
    (lo - q).sup(&(q - hi)).sup(&Vec3::zeros()).norm_squared()
}

/// How many cells the range from `a` to `b` spans (as a float: it may not fit an integer).
fn cells_between(a: &[i64; 3], b: &[i64; 3]) -> f64 {
    (0..3)
        .map(|d| (b[d] as f64 - a[d] as f64 + 1.0).max(0.0))
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a scan of every box: the grid finds exactly the boxes within reach, whatever the
    /// cell size, including boxes too large to bucket.
    #[test]
    fn the_grid_finds_exactly_the_boxes_within_reach() {
        let mut seed = 12345u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut boxes = Vec::new();
        for id in 0..300u32 {
            let lo = Vec3::new(next(), next(), next()) * 0.2;
            let size = if id % 50 == 0 { 2.0 } else { 0.02 };
            let hi = lo + Vec3::new(next(), next(), next()) * size;
            boxes.push((id * 3, (lo, hi)));
        }
        // A box without an end (never bucketed).
        let unbounded = Vec3::new(f64::INFINITY, 0.15, 0.15);
        boxes.push((900, (Vec3::repeat(0.1), unbounded)));
        // The finest cells spread the boxes over more cells than a grid spans: coarsened.
        for cell in [1e-6, 0.005, 0.01, 0.05] {
            let grid = BoxGrid::new(cell, boxes.iter().copied());
            for n in 0..200 {
                let q = Vec3::new(next(), next(), next()) * 0.25;
                // Now and then a reach past every box, up to one no cell index can hold.
                let reach = match n % 50 {
                    0 => 1.0,
                    1 => 1e10,
                    2 => 1e300,
                    _ => next() * 0.03,
                };
                let mut found = vec![7];
                grid.near(&q, reach, &mut found);
                let expected: Vec<u32> = std::iter::once(7)
                    .chain(boxes.iter().filter_map(|(id, (lo, hi))| {
                        let outside = (lo - q).sup(&(q - hi)).sup(&Vec3::zeros());
                        (outside.norm_squared() <= reach * reach).then_some(*id)
                    }))
                    .collect();
                assert_eq!(found, expected, "cell {cell}, q {q:?}, reach {reach}");
            }
        }
    }
}
