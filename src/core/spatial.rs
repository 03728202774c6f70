//! Wall elements near a point: axis-aligned boxes bucketed in a grid of cubic cells. Both
//! engines find a particle's candidate wall elements with it (the native engine in each motion
//! group's frame, the LIGGGHTS fix over the mesh elements of its rank).

use crate::bridge::Vec3;
use crate::hashing::KeyMap;
use nalgebra::Vector3;

/// An element spanning more cells than this is checked for every query instead (a tube, a
/// floor): bucketing it would fill the grid with copies of it.
const MAX_CELLS_PER_ITEM: usize = 64 * 64;

/// Boxes with ids, bucketed by the cells they overlap.
#[derive(Clone, Debug, Default)]
pub struct BoxGrid {
    cell: f64,
    /// Positions into `items` per cell, ascending.
    cells: KeyMap<[i32; 3], Vec<u32>>,
    /// Positions of the items too large to bucket.
    everywhere: Vec<u32>,
    /// (id, lower corner, upper corner), ids ascending.
    items: Vec<(u32, Vec3, Vec3)>,
}

impl BoxGrid {
    /// Buckets `items` (id and box, in ascending id order) in cells of side `cell`.
    pub fn new(cell: f64, items: impl IntoIterator<Item = (u32, (Vec3, Vec3))>) -> BoxGrid {
        let mut grid = BoxGrid {
            cell,
            ..BoxGrid::default()
        };
        for (id, (lo, hi)) in items {
            debug_assert!(grid.items.last().is_none_or(|last| last.0 < id));
            let position = grid.items.len() as u32;
            grid.items.push((id, lo, hi));
            let a = grid.cell_of(&lo);
            let b = grid.cell_of(&hi);
            let cells: f64 = (0..3).map(|d| b[d] as f64 - a[d] as f64 + 1.0).product();
            if cells > MAX_CELLS_PER_ITEM as f64 {
                grid.everywhere.push(position);
                continue;
            }
            for i in a.x..=b.x {
                for j in a.y..=b.y {
                    for k in a.z..=b.z {
                        grid.cells.entry([i, j, k]).or_default().push(position);
                    }
                }
            }
        }
        grid
    }

    fn cell_of(&self, p: &Vec3) -> Vector3<i32> {
        p.map(|v| (v / self.cell).floor() as i32)
    }

    /// Appends to `out` the ids of the items whose box comes within `reach` of `q`, ascending,
    /// each once.
    pub fn near(&self, q: &Vec3, reach: f64, out: &mut Vec<u32>) {
        let start = out.len();
        let lo = self.cell_of(&(q - Vec3::repeat(reach)));
        let hi = self.cell_of(&(q + Vec3::repeat(reach)));
        let span = |a: i32, b: i32| (b as f64 - a as f64 + 1.0).max(0.0);
        let cells_in_reach = span(lo.x, hi.x) * span(lo.y, hi.y) * span(lo.z, hi.z);
        if cells_in_reach > self.cells.len() as f64 {
            // A reach wider than the occupied cells (up to the whole range of cell indices):
            // the occupied cells are fewer to visit.
            for (c, list) in &self.cells {
                let inside = (0..3).all(|d| {
                    let (l, h) = ([lo.x, lo.y, lo.z][d], [hi.x, hi.y, hi.z][d]);
                    (l..=h).contains(&c[d])
                });
                if inside {
                    out.extend_from_slice(list);
                }
            }
        } else {
            for i in lo.x..=hi.x {
                for j in lo.y..=hi.y {
                    for k in lo.z..=hi.z {
                        if let Some(list) = self.cells.get(&[i, j, k]) {
                            out.extend_from_slice(list);
                        }
                    }
                }
            }
        }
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
            let outside = (lo - q).sup(&(q - hi)).sup(&Vec3::zeros());
            if outside.norm_squared() <= reach * reach {
                out[kept] = *id;
                kept += 1;
            }
        }
        out.truncate(kept);
    }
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
        for cell in [0.005, 0.01, 0.05] {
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
