//! The fix's wall pass: every local atom meets the closest element of each wall its film
//! reaches (the elements LIGGGHTS's wall neighbour lists give it) and of each wall it is
//! bridged with (found in the fix's own grid of the wall's elements, within its reach). The
//! shim hands each wall over once per step: the elements whose lists are not empty, and
//! callbacks into LIGGGHTS's mesh for an element's geometry and list.

use super::atoms::Atoms;
use super::WetdemFix;
use std::ffi::{c_int, c_void};
use wetdem_core::bridge::{CapillaryLaw, Relative, Vec3};
use wetdem_core::geometry::closest_on_triangle;
use wetdem_core::liquid::{Body, BridgeKey, LawSet, WallId, WallSite, WallSize};
use wetdem_core::spatial::{box_distance_squared, BoxGrid};

/// Element `t`'s id, with its three nodes written to `out[0..9]` and its unit normal to
/// `out[9..12]`.
pub type ElementQuery =
    Option<unsafe extern "C" fn(ctx: *mut c_void, t: c_int, out: *mut f64) -> c_int>;
/// Element `t`'s nodes' velocities into `out[0..9]`; NULL for a mesh at rest.
pub type VelocityQuery = Option<unsafe extern "C" fn(ctx: *mut c_void, t: c_int, out: *mut f64)>;
/// The local atoms LIGGGHTS's wall neighbour list gives element `t`, their count in `n`.
pub type ListQuery =
    Option<unsafe extern "C" fn(ctx: *mut c_void, t: c_int, n: *mut c_int) -> *const c_int>;

/// One wall as LIGGGHTS holds it on this rank, local then ghost elements (`WetdemWall` in
/// wetdem_ffi.h).
#[repr(C)]
pub struct WetdemWall {
    pub present: c_int,
    pub nelements: c_int,
    pub element: ElementQuery,
    pub velocities: VelocityQuery,
    pub listed: ListQuery,
    /// The `nlisted` elements whose lists are not empty, ascending.
    pub listed_elements: *const c_int,
    pub nlisted: c_int,
    pub ctx: *mut c_void,
}

/// [m]: far above the rounding of a gap at apparatus coordinates (~1e-17 m), far below any gap
/// that matters; the plane's bound skips an element only when it cannot be the closest.
const BOUND_MARGIN: f64 = 1e-12;

/// One element as the shim reads it.
#[derive(Clone, Copy)]
struct Element {
    index: usize,
    id: u64,
    nodes: [Vec3; 3],
    normal: Vec3,
}

impl Element {
    /// The gap from a sphere to the element's plane: a lower bound of its gap to the element.
    fn gap_below(&self, x: &Vec3, radius: f64) -> f64 {
        self.normal.dot(&(x - self.nodes[0])).abs() - radius
    }
}

/// Safe reads over a [`WetdemWall`], whose validity the shim guarantees for the call.
struct Mesh<'a> {
    raw: &'a WetdemWall,
}

impl Mesh<'_> {
    fn len(&self) -> usize {
        self.raw.nelements.max(0) as usize
    }

    fn element(&self, t: usize) -> Element {
        let query = super::callback(self.raw.element, "element");
        let mut out = [0.0; 12];
        // SAFETY: the shim's query writes 12 values for any element below `nelements`.
        let id = unsafe { query(self.raw.ctx, t as c_int, out.as_mut_ptr()) };
        let at = |k: usize| Vec3::new(out[3 * k], out[3 * k + 1], out[3 * k + 2]);
        Element {
            index: t,
            id: id as u64,
            nodes: std::array::from_fn(at),
            normal: at(3),
        }
    }

    /// The wall's velocity at `point` of element `e` (zero for a mesh at rest).
    fn velocity_at(&self, e: &Element, point: &Vec3) -> Vec3 {
        let Some(query) = self.raw.velocities else {
            return Vec3::zeros();
        };
        let mut out = [0.0; 9];
        // SAFETY: as for `element`.
        unsafe { query(self.raw.ctx, e.index as c_int, out.as_mut_ptr()) };
        let b = barycentric(point, &e.nodes);
        (0..3)
            .map(|k| Vec3::new(out[3 * k], out[3 * k + 1], out[3 * k + 2]) * b[k])
            .sum()
    }

    fn listed_elements(&self) -> &[c_int] {
        if self.raw.listed_elements.is_null() || self.raw.nlisted <= 0 {
            return &[];
        }
        // SAFETY: the shim's array of `nlisted` elements, valid for the call.
        unsafe { std::slice::from_raw_parts(self.raw.listed_elements, self.raw.nlisted as usize) }
    }

    fn listed(&self, t: usize) -> &[c_int] {
        let query = super::callback(self.raw.listed, "listed");
        let mut n = 0;
        // SAFETY: the shim returns its list of `n` atoms, valid for the call.
        unsafe {
            let atoms = query(self.raw.ctx, t as c_int, &mut n);
            if atoms.is_null() || n <= 0 {
                return &[];
            }
            std::slice::from_raw_parts(atoms, n as usize)
        }
    }
}

/// Barycentric coordinates of `p`, a point of triangle `tri`.
fn barycentric(p: &Vec3, [a, b, c]: &[Vec3; 3]) -> [f64; 3] {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (v0.dot(&v0), v0.dot(&v1), v1.dot(&v1));
    let (d20, d21) = (v2.dot(&v0), v2.dot(&v1));
    let denom = d00 * d11 - d01 * d01;
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    [1.0 - v - w, v, w]
}

/// The closest element found so far for one atom.
#[derive(Clone, Copy)]
struct Closest {
    gap: f64,
    element: Element,
    point: Vec3,
}

/// The closest element of one wall for each local atom, as found so far.
struct Search<'p> {
    closest: &'p mut [Option<Closest>],
    /// The atoms given a closest element, in the order found.
    touched: &'p mut Vec<usize>,
}

impl Search<'_> {
    /// Element `e` for atom `i`, kept when closer than the one found. An element that cannot be
    /// closer (its gap is at least `below`) is skipped; an exact tie (an atom on a shared edge)
    /// goes to the lower element id, whatever the element order.
    #[inline]
    fn consider(&mut self, e: Element, i: usize, below: f64, atoms: &Atoms) {
        let seen = &mut self.closest[i];
        if seen.is_some_and(|c| below > c.gap + BOUND_MARGIN) {
            return;
        }
        let x = atoms.position(i);
        let (point, _) = closest_on_triangle(&x, &e.nodes);
        let gap = (x - point).norm() - atoms.radius(i);
        if let Some(c) = seen {
            if gap > c.gap || (gap == c.gap && e.id > c.element.id) {
                return;
            }
        } else {
            self.touched.push(i);
        }
        *seen = Some(Closest {
            gap,
            element: e,
            point,
        });
    }

    /// The elements LIGGGHTS's wall neighbour list gives the local atoms of the group that are
    /// not bridged with the wall, within the reach of their film and the wall's (`film_w`).
    fn listed(&mut self, mesh: &Mesh, atoms: &Atoms, is_bridged: &[bool], film_w: f64) {
        let nlocal = atoms.nlocal();
        for &t in mesh.listed_elements() {
            let t = t as usize;
            let listed = mesh.listed(t);
            if listed.is_empty() {
                continue;
            }
            let e = mesh.element(t);
            for &i in listed {
                let i = i as usize;
                if i >= nlocal || !atoms.in_group(i) || is_bridged[i] {
                    continue;
                }
                let below = e.gap_below(&atoms.position(i), atoms.radius(i));
                if below > atoms.film(i) + film_w {
                    continue;
                }
                self.consider(e, i, below, atoms);
            }
        }
    }

    /// The elements within `reach` radii (plus the skin twice) of each atom bridged with the
    /// wall, from the wall's grid, nearest first; kept per atom until the next list build. An
    /// element whose bound lies beyond the closest found ends the search, as do all after it.
    fn bridged(
        &mut self,
        mesh: &Mesh,
        index: &mut WallIndex,
        atoms: &Atoms,
        bridged: &[usize],
        reach: f64,
        skin: f64,
    ) {
        for &i in bridged {
            let x = atoms.position(i);
            let radius = atoms.radius(i);
            for &(bound, t) in index.near(i, &x, reach * radius + 2.0 * skin, skin) {
                if self.closest[i].is_some_and(|c| bound - radius > c.gap + BOUND_MARGIN) {
                    break;
                }
                let e = mesh.element(t as usize);
                let below = e.gap_below(&x, radius);
                self.consider(e, i, below, atoms);
            }
        }
    }
}

/// One wall's elements on this rank from their boxes at the last neighbour-list build, and
/// what each atom asked of it since: until the next build neither the atom nor the wall moves
/// more than half the skin, which the search radius allows for.
#[derive(Default)]
pub(super) struct WallIndex {
    grid: BoxGrid,
    /// Per element: its box at the build.
    boxes: Vec<(Vec3, Vec3)>,
    /// Per local atom: its range in `near` once it has asked, [`NOT_ASKED`] before.
    asked: Vec<(u32, u32)>,
    /// Each asking atom's elements within reach, ascending by a lower bound of the centre's
    /// distance to the element until the next build: (bound, element).
    near: Vec<(f64, u32)>,
    /// The grid's answer to the last query, kept for its allocation until the next build.
    found: Vec<u32>,
}

const NOT_ASKED: (u32, u32) = (u32::MAX, u32::MAX);

impl WallIndex {
    /// Each element of `mesh` in a grid of `cell` by its box.
    fn new(mesh: &Mesh, cell: f64) -> WallIndex {
        WallIndex::of_boxes(
            (0..mesh.len())
                .map(|t| node_box(&mesh.element(t).nodes))
                .collect(),
            cell,
        )
    }

    /// The elements of these `boxes` (element t's at index t).
    fn of_boxes(boxes: Vec<(Vec3, Vec3)>, cell: f64) -> WallIndex {
        WallIndex {
            grid: BoxGrid::new(cell, boxes.iter().enumerate().map(|(t, b)| (t as u32, *b))),
            boxes,
            ..WallIndex::default()
        }
    }

    fn elements(&self) -> usize {
        self.boxes.len()
    }

    /// Atom i's elements within `within` of its centre `x` when it first asks, with their
    /// bounds: the box's distance at the build less twice the `skin` (the atom may move half of
    /// it before asking and half after, the wall half of it).
    fn near(&mut self, i: usize, x: &Vec3, within: f64, skin: f64) -> &[(f64, u32)] {
        if self.asked.len() <= i {
            self.asked.resize(i + 1, NOT_ASKED);
        }
        if self.asked[i] == NOT_ASKED {
            self.found.clear();
            self.grid.near(x, within, &mut self.found);
            let start = self.near.len();
            self.near.extend(self.found.iter().map(|&t| {
                let (lo, hi) = &self.boxes[t as usize];
                (box_distance_squared(lo, hi, x).sqrt() - 2.0 * skin, t)
            }));
            self.near[start..].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            self.asked[i] = (start as u32, self.near.len() as u32);
        }
        let (start, end) = self.asked[i];
        &self.near[start as usize..end as usize]
    }
}

/// What one wall pass keeps between walls and steps.
#[derive(Default)]
pub(super) struct WallPass {
    index: Vec<Option<WallIndex>>,
    /// Per local atom: its closest element of the wall being scanned.
    closest: Vec<Option<Closest>>,
    /// Per local atom: it holds a bridge with the wall being scanned.
    bridged: Vec<bool>,
    /// Per wall: the local atoms bridged with it.
    bridged_atoms: Vec<Vec<usize>>,
    /// The atoms given a closest element of the wall being scanned.
    touched: Vec<usize>,
}

impl WetdemFix {
    /// The wall pass of one step; `rebuilt` says LIGGGHTS rebuilt its neighbour lists since the
    /// last one, `cutoff` and `skin` are its neighbour cutoff and skin.
    pub(super) fn wall_pass<C: CapillaryLaw>(
        &mut self,
        laws: &LawSet<C>,
        atoms: &Atoms,
        walls: &[WetdemWall],
        rebuilt: bool,
        cutoff: f64,
        skin: f64,
    ) {
        let nlocal = atoms.nlocal();
        let mut pass = std::mem::take(&mut self.wall_pass);
        let WallPass {
            index: indices,
            closest,
            bridged: is_bridged,
            bridged_atoms: bridged,
            touched,
        } = &mut pass;
        bridged.resize_with(walls.len(), Vec::new);
        bridged.iter_mut().for_each(Vec::clear);
        for key in self.liquid.bridges.wall_keys() {
            if let BridgeKey::Wall(tag, w) = *key {
                if let Some(i) = atoms.index(tag).filter(|&i| i < nlocal) {
                    bridged[w as usize].push(i);
                }
            }
        }
        closest.resize(nlocal, None);
        is_bridged.resize(nlocal, false);
        indices.resize_with(walls.len(), || None);
        // A cell as wide as the largest search: a search then spans at most two cells per axis,
        // and a long element (a wire's facet) is listed in few cells.
        let cell = 2.0 * (self.reach * 0.5 * (cutoff - skin) + 2.0 * skin);
        for (w, raw) in walls.iter().enumerate() {
            if raw.present == 0 {
                self.rupture_wall_bridges(laws, atoms, w, &bridged[w]);
                continue;
            }
            let mesh = Mesh { raw };
            let index = &mut indices[w];
            if rebuilt || index.as_ref().is_none_or(|x| x.elements() != mesh.len()) {
                *index = Some(WallIndex::new(&mesh, cell));
            }
            let index = index.as_mut().expect("indexed above");
            bridged[w].retain(|&i| atoms.in_group(i));
            for &i in &bridged[w] {
                is_bridged[i] = true;
            }
            let film_w = self.liquid.wall_film(w as WallId);
            touched.clear();
            let mut search = Search { closest, touched };
            search.listed(&mesh, atoms, is_bridged, film_w);
            search.bridged(&mesh, index, atoms, &bridged[w], self.reach, skin);
            self.closest_bridges(laws, atoms, &mesh, w, &mut search, is_bridged, film_w);
            for &i in &bridged[w] {
                is_bridged[i] = false;
            }
        }
        self.wall_pass = pass;
    }

    /// The bridges of the atoms `search` gave an element of wall `w`, at their closest point:
    /// those bridged with the wall, and those whose film reaches it.
    #[allow(clippy::too_many_arguments)]
    fn closest_bridges<C: CapillaryLaw>(
        &mut self,
        laws: &LawSet<C>,
        atoms: &Atoms,
        mesh: &Mesh,
        w: usize,
        search: &mut Search,
        is_bridged: &[bool],
        film_w: f64,
    ) {
        for &i in search.touched.iter() {
            let c = search.closest[i]
                .take()
                .expect("touched atoms have a closest element");
            let x = atoms.position(i);
            let d = c.point - x;
            let dist = d.norm();
            if dist <= 0.0 || (!is_bridged[i] && c.gap > atoms.film(i) + film_w) {
                continue;
            }
            let body = atoms.body(i, &|t| super::theta_of(&self.theta, t));
            let rel = Relative {
                n: d / dist,
                v: atoms.velocity(i) - mesh.velocity_at(&c.element, &c.point),
                w_s: atoms.spin(i) * body.radius,
            };
            if let Some(f) = self.wall_bridge(laws, &body, w, c.element.id, c.gap, &rel) {
                atoms.add(i, &f.force_a, &f.torque_a);
            }
        }
    }

    /// Presents each local atom's bridge with removed wall `w` beyond any rupture gap.
    fn rupture_wall_bridges<C: CapillaryLaw>(
        &mut self,
        laws: &LawSet<C>,
        atoms: &Atoms,
        w: usize,
        bridged: &[usize],
    ) {
        let away = Relative {
            n: Vec3::z(),
            v: Vec3::zeros(),
            w_s: Vec3::zeros(),
        };
        for &i in bridged {
            let body = atoms.body(i, &|t| super::theta_of(&self.theta, t));
            self.wall_bridge(laws, &body, w, 0, f64::INFINITY, &away);
        }
    }

    /// The bridge of `p` and element `element` of wall `w` at `gap`.
    fn wall_bridge<C: CapillaryLaw>(
        &mut self,
        laws: &LawSet<C>,
        p: &Body,
        w: usize,
        element: u64,
        gap: f64,
        rel: &Relative,
    ) -> Option<wetdem_core::liquid::BridgeForce> {
        let size = self
            .wire_radius
            .get(w)
            .copied()
            .filter(|&r_w| r_w > 0.0 && r_w < p.radius)
            .map_or(WallSize::Large, |radius| WallSize::Wire { radius });
        let site = WallSite {
            wall: w as WallId,
            element,
            theta: self.theta_wall,
            size,
        };
        laws.wall(&self.liquid, p, &site, gap, rel, &mut self.events)
    }
}

/// The box of a triangle's nodes.
fn node_box([a, b, c]: &[Vec3; 3]) -> (Vec3, Vec3) {
    (a.inf(b).inf(c), a.sup(b).sup(c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const SKIN: f64 = 1e-3;

    fn vector() -> impl Strategy<Value = Vec3> {
        prop::array::uniform3(-1.0f64..1.0).prop_map(Vec3::from)
    }

    proptest! {
        /// The bridged search stops at the first element whose bound lies beyond the closest
        /// found, so a bound must never exceed the element's distance while the lists hold: the
        /// atom anywhere within the skin of where it asked, the element within half of it.
        /// Every element within reach is listed, nearest bound first.
        #[test]
        fn near_lists_every_element_within_reach_with_bounds_that_hold_until_the_next_build(
            corners in prop::collection::vec(vector(), 3..90),
            asking in vector(),
        ) {
            let scale = 0.03;
            let triangles: Vec<[Vec3; 3]> = corners
                .chunks_exact(3)
                .map(|c| [c[0] * scale, c[1] * scale, c[2] * scale])
                .collect();
            let mut index = WallIndex::of_boxes(triangles.iter().map(node_box).collect(), 0.01);
            let x = asking * scale;
            let reach = 0.02;
            let near = index.near(0, &x, reach, SKIN).to_vec();
            prop_assert!(near.windows(2).all(|w| w[0].0 <= w[1].0));
            let listed: Vec<u32> = near.iter().map(|&(_, t)| t).collect();
            for (t, tri) in triangles.iter().enumerate() {
                let (lo, hi) = node_box(tri);
                let inside = box_distance_squared(&lo, &hi, &x) <= reach * reach;
                prop_assert_eq!(inside, listed.contains(&(t as u32)), "element {}", t);
            }
            // The worst case for each element: the atom a whole skin and the element half a
            // skin closer along the line between them.
            for &(bound, t) in &near {
                let tri = triangles[t as usize];
                let (point, _) = closest_on_triangle(&x, &tri);
                let towards = (point - x).try_normalize(0.0).unwrap_or_else(Vec3::x);
                let now = x + towards * SKIN;
                let tri = tri.map(|node| node - towards * (0.5 * SKIN));
                let (point, _) = closest_on_triangle(&now, &tri);
                prop_assert!(bound <= (now - point).norm(), "element {}: bound {} beyond it", t, bound);
            }
            // Asked again before the next build, the atom gets the same list.
            prop_assert_eq!(index.near(0, &(x + Vec3::repeat(SKIN)), reach, SKIN), &near[..]);
        }
    }
}
