//! LIGGGHTS's per-atom arrays and neighbour list as the shim hands them over each step, so that
//! the particle passes (every bridge in key order, every neighbour pair that may form one) run
//! here in one call each, not one call per pair.

use super::OUTPUT_COLUMNS;
use std::ffi::{c_int, c_void};
use wetdem_core::bridge::{film, Relative, Vec3};
use wetdem_core::liquid::{Body, Tag};

/// The atoms of one rank, local then ghost (`WetdemAtoms` in wetdem_ffi.h). Per-atom arrays are
/// LIGGGHTS's own (`x[i][k]` style for vectors), but for `fix`: the fix's own per-atom array,
/// one row of `Column::COUNT` per atom.
#[repr(C)]
pub struct WetdemAtoms {
    pub nlocal: c_int,
    pub tag: *const c_int,
    pub atom_type: *const c_int,
    pub mask: *const c_int,
    pub groupbit: c_int,
    pub x: *const *const f64,
    pub v: *const *const f64,
    pub omega: *const *const f64,
    pub f: *const *mut f64,
    pub torque: *const *mut f64,
    pub radius: *const f64,
    pub rmass: *const f64,
    pub fix: *const *mut f64,
    /// `atom->map(tag)`: the local or ghost index of a tag, or -1.
    pub map: extern "C" fn(*mut c_void, c_int) -> c_int,
    /// `domain->closest_image(i, j)`, or NULL in a box without periodic boundaries.
    pub closest_image: Option<extern "C" fn(*mut c_void, c_int, c_int) -> c_int>,
    pub ctx: *mut c_void,
}

/// The columns of the fix's per-atom rows after its outputs (wetdem_ffi.h): one LIGGGHTS array,
/// so that it grows, migrates and is copied as one.
#[derive(Clone, Copy)]
pub enum Column {
    /// Below 0: an atom whose liquid is not given yet.
    Liquid = OUTPUT_COLUMNS as isize,
    Film,
    /// The share of the liquid it was asked for that the atom gives this step.
    Scale,
    /// The tag the fix first saw the atom with, -1 before.
    OwnTag,
}

impl Column {
    /// Columns per atom: the outputs, then these.
    pub const COUNT: usize = Column::OwnTag as usize + 1;
}

/// A half neighbour list (`WetdemNeighbours` in wetdem_ffi.h).
#[repr(C)]
pub struct WetdemNeighbours {
    pub inum: c_int,
    pub ilist: *const c_int,
    pub numneigh: *const c_int,
    pub firstneigh: *const *const c_int,
    pub neighmask: c_int,
}

/// One pair as the kernel takes it: the smaller tag first, `rel` seen from it.
pub struct PairContact {
    pub a: Body,
    pub b: Body,
    pub gap: f64,
    pub rel: Relative,
}

/// Safe reads and writes over [`WetdemAtoms`], whose validity the shim guarantees for the call.
pub struct Atoms<'a> {
    raw: &'a WetdemAtoms,
}

impl<'a> Atoms<'a> {
    /// # Safety
    /// Every pointer of `raw` is valid for all local and ghost atoms for the lifetime `'a`, and
    /// `f`/`torque` are not read or written elsewhere meanwhile.
    pub unsafe fn new(raw: &'a WetdemAtoms) -> Self {
        Atoms { raw }
    }

    pub fn nlocal(&self) -> usize {
        self.raw.nlocal.max(0) as usize
    }

    /// The index of `tag` on this rank, if it is here.
    pub fn index(&self, tag: Tag) -> Option<usize> {
        let i = (self.raw.map)(self.raw.ctx, tag as c_int);
        usize::try_from(i).ok()
    }

    /// The image of `j` closest to `i` (itself without periodic boundaries).
    pub fn closest_image(&self, i: usize, j: usize) -> usize {
        match self.raw.closest_image {
            Some(closest) => (closest)(self.raw.ctx, i as c_int, j as c_int) as usize,
            None => j,
        }
    }

    /// Whether `tag` is one of this rank's own atoms.
    pub fn is_local(&self, tag: Tag) -> bool {
        self.index(tag).is_some_and(|i| i < self.nlocal())
    }

    fn scalar(p: *const f64, i: usize) -> f64 {
        // SAFETY: `new`'s contract covers every atom index the passes use.
        unsafe { *p.add(i) }
    }

    fn get(&self, i: usize, c: Column) -> f64 {
        // SAFETY: as for `scalar`; each row holds `Column::COUNT` values.
        unsafe { *(*self.raw.fix.add(i)).add(c as usize) }
    }

    fn put(&self, i: usize, c: Column, value: f64) {
        // SAFETY: as for `get`; the fix's own array is written by nothing else meanwhile.
        unsafe { *(*self.raw.fix.add(i)).add(c as usize) = value }
    }

    /// Atom `i`'s output columns, for the caller to write.
    pub fn outputs(&self, i: usize) -> *mut [f64; OUTPUT_COLUMNS] {
        // SAFETY: as for `get`.
        unsafe { *self.raw.fix.add(i) as *mut [f64; OUTPUT_COLUMNS] }
    }

    fn int(p: *const c_int, i: usize) -> c_int {
        // SAFETY: as for `scalar`.
        unsafe { *p.add(i) }
    }

    fn vector(p: *const *const f64, i: usize) -> [f64; 3] {
        // SAFETY: as for `scalar`; each row holds 3 values.
        unsafe {
            let row = *p.add(i);
            [*row, *row.add(1), *row.add(2)]
        }
    }

    pub fn tag(&self, i: usize) -> Tag {
        Atoms::int(self.raw.tag, i) as Tag
    }

    pub fn in_group(&self, i: usize) -> bool {
        self.in_groups(i, self.raw.groupbit)
    }

    /// Whether atom i is in any of the groups of these bits.
    pub fn in_groups(&self, i: usize, groupbits: c_int) -> bool {
        Atoms::int(self.raw.mask, i) & groupbits != 0
    }

    pub fn position(&self, i: usize) -> Vec3 {
        Vec3::from(Atoms::vector(self.raw.x, i))
    }

    pub fn velocity(&self, i: usize) -> Vec3 {
        Vec3::from(Atoms::vector(self.raw.v, i))
    }

    pub fn spin(&self, i: usize) -> Vec3 {
        Vec3::from(Atoms::vector(self.raw.omega, i))
    }

    pub fn radius(&self, i: usize) -> f64 {
        Atoms::scalar(self.raw.radius, i)
    }

    pub fn mass(&self, i: usize) -> f64 {
        Atoms::scalar(self.raw.rmass, i)
    }

    pub fn film(&self, i: usize) -> f64 {
        self.get(i, Column::Film)
    }

    /// The atom's liquid, `None` while it is not given yet.
    pub fn liquid(&self, i: usize) -> Option<f64> {
        Some(self.get(i, Column::Liquid)).filter(|&l| l >= 0.0)
    }

    /// Sets the atom's liquid and the film thickness it makes.
    pub fn set_liquid(&self, i: usize, liquid: f64) {
        self.put(i, Column::Liquid, liquid);
        self.put(i, Column::Film, film::thickness(self.radius(i), liquid));
    }

    pub fn scale(&self, i: usize) -> f64 {
        self.get(i, Column::Scale)
    }

    pub fn set_scale(&self, i: usize, scale: f64) {
        self.put(i, Column::Scale, scale);
    }

    /// The tag the fix first saw atom `i` with, `None` before.
    pub fn own_tag(&self, i: usize) -> Option<Tag> {
        let tag = self.get(i, Column::OwnTag);
        (tag >= 0.0).then_some(tag as Tag)
    }

    pub fn keep_own_tag(&self, i: usize) {
        self.put(i, Column::OwnTag, self.tag(i) as f64);
    }

    /// Whether the films of `i` and `j` reach each other (centre distance within both radii
    /// and both film thicknesses).
    pub fn films_touch(&self, i: usize, j: usize) -> bool {
        let (xi, xj) = (Atoms::vector(self.raw.x, i), Atoms::vector(self.raw.x, j));
        let (dx, dy, dz) = (xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
        let touch = Atoms::scalar(self.raw.radius, i)
            + Atoms::scalar(self.raw.radius, j)
            + self.get(i, Column::Film)
            + self.get(j, Column::Film);
        dx * dx + dy * dy + dz * dz <= touch * touch
    }

    /// How far local atoms i and j overlap, and the smaller radius, when they touch (the square
    /// root only then).
    pub fn overlap(&self, i: usize, j: usize) -> Option<(f64, f64)> {
        let (xi, xj) = (Atoms::vector(self.raw.x, i), Atoms::vector(self.raw.x, j));
        let (dx, dy, dz) = (xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
        let (ri, rj) = (
            Atoms::scalar(self.raw.radius, i),
            Atoms::scalar(self.raw.radius, j),
        );
        let r2 = dx * dx + dy * dy + dz * dz;
        (r2 < (ri + rj) * (ri + rj)).then(|| (ri + rj - r2.sqrt(), ri.min(rj)))
    }

    pub fn body(&self, i: usize, theta: &impl Fn(c_int) -> f64) -> Body {
        Body {
            tag: self.tag(i),
            radius: Atoms::scalar(self.raw.radius, i),
            theta: theta(Atoms::int(self.raw.atom_type, i)),
            liquid: self.get(i, Column::Liquid),
        }
    }

    /// Atoms `i` and `j` as the kernel sees them, the smaller tag first: the same rounding on
    /// every rank that holds the pair.
    pub fn contact(&self, i: usize, j: usize, theta: &impl Fn(c_int) -> f64) -> PairContact {
        let (a, b) = if self.tag(i) <= self.tag(j) {
            (i, j)
        } else {
            (j, i)
        };
        let (xa, xb) = (Atoms::vector(self.raw.x, a), Atoms::vector(self.raw.x, b));
        let d = [xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]];
        let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let (body_a, body_b) = (self.body(a, theta), self.body(b, theta));
        let (va, vb) = (Atoms::vector(self.raw.v, a), Atoms::vector(self.raw.v, b));
        let (wa, wb) = (
            Atoms::vector(self.raw.omega, a),
            Atoms::vector(self.raw.omega, b),
        );
        let (ra, rb) = (body_a.radius, body_b.radius);
        PairContact {
            gap: dist - ra - rb,
            rel: Relative {
                n: Vec3::new(d[0] / dist, d[1] / dist, d[2] / dist),
                v: Vec3::new(va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]),
                w_s: Vec3::new(
                    ra * wa[0] + rb * wb[0],
                    ra * wa[1] + rb * wb[1],
                    ra * wa[2] + rb * wb[2],
                ),
            },
            a: body_a,
            b: body_b,
        }
    }

    /// Adds a force and a torque to local atom `i`.
    pub fn add(&self, i: usize, force: &Vec3, torque: &Vec3) {
        // SAFETY: as for `scalar`; `new`'s contract gives this call the only access to f and
        // torque.
        unsafe {
            let (f, t) = (*self.raw.f.add(i), *self.raw.torque.add(i));
            for k in 0..3 {
                *f.add(k) += force[k];
                *t.add(k) += torque[k];
            }
        }
    }
}

/// Safe reads over [`WetdemNeighbours`].
pub struct Neighbours<'a> {
    raw: &'a WetdemNeighbours,
}

impl<'a> Neighbours<'a> {
    /// # Safety
    /// The list's arrays are valid for `inum` atoms and their neighbour counts for `'a`.
    pub unsafe fn new(raw: &'a WetdemNeighbours) -> Self {
        Neighbours { raw }
    }

    /// Every (i, j) pair of the list, i local.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let raw = self.raw;
        (0..raw.inum.max(0) as usize).flat_map(move |ii| {
            // SAFETY: `new`'s contract.
            let (i, count, row) = unsafe {
                let i = *raw.ilist.add(ii) as usize;
                (i, *raw.numneigh.add(i) as usize, *raw.firstneigh.add(i))
            };
            (0..count).map(move |jj| {
                // SAFETY: `new`'s contract.
                let j = unsafe { *row.add(jj) } & raw.neighmask;
                (i, j as usize)
            })
        })
    }
}
