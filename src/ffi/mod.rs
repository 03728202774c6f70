//! The C ABI that the LIGGGHTS shim (`cpp_bridge/`) calls; its C declarations are in
//! `cpp_bridge/wetdem_ffi.h`. Thin: it converts LIGGGHTS's view of a contact into
//! [`crate::liquid`]'s types and hands the bookkeeping to it, following the multi-rank recipe
//! documented there (newton off, walls shared by all ranks).
//!
//! The fix's state on one MPI rank is a [`WetdemFix`]: the laws, the per-type contact angles,
//! and the rank's [`Liquid`] (the bridges with one of its own atoms, keyed by atom tags, and a
//! copy of every wall's liquid). Every pair is handed to the kernel with the lower tag first, so
//! the two ranks that see a pair across a processor boundary compute bit-identical results.

mod arguments;
mod atoms;
mod boundary;
#[cfg(wetdem_liggghts)]
mod header;
mod walls;

pub use atoms::{WetdemAtoms, WetdemNeighbours};

use crate::bridge::transfer::{TransferTables, TABLE_V_STAR_MAX};
use crate::bridge::{film, CapillaryLaw};
use crate::dem::contact::{DeepestOverlap, OVERLAP_LIMIT};
use crate::liquid::{
    formation_scale, BridgeKey, Giver, LawSet, LawSetVisitor, Laws, Liquid, LiquidSettings,
    StepEvents, StepOutcome, Tag, Unvisited, WallChange, WallId, PACKED_BRIDGE_LEN,
};
use atoms::{Atoms, Neighbours};
use boundary::guarded;
pub use boundary::{wetdem_on_failure, FailureHandler};
use std::ffi::{c_char, c_int, c_long, c_void, CStr, CString};
use walls::WallPass;
pub use walls::WetdemWall;

/// Values per wall record (wall, tag, withdrawn, returned) in the buffers the shim gathers.
const WALL_RECORD_LEN: usize = 4;

/// Initial liquid of a particle.
#[derive(Clone, Copy, Debug, PartialEq)]
enum InitialLiquid {
    FilmThickness(f64),
    /// The paper's start: liquid mass as a percentage of the whole charge's mass, on one film
    /// thickness for every particle; the film is decided once from the charge.
    ChargePercent {
        percent: f64,
        film: Option<f64>,
    },
    /// Liquid mass as a percentage of each particle's own mass.
    MassPercent(f64),
    Volume(f64),
}

/// One of the fix's passes over this rank's atoms, for [`WetdemFix::run`].
enum Pass<'a> {
    /// Every bridge of a particle pair: held or ruptured ([`WetdemFix::pair_bridges`]).
    PairBridges,
    /// Pairs of LIGGGHTS's neighbour list that may form a bridge ([`WetdemFix::form_pairs`]).
    PairFormations(&'a Neighbours<'a>),
    /// Every atom against each wall ([`WetdemFix::wall_pass`]).
    Walls {
        walls: &'a [WetdemWall],
        rebuilt: bool,
        cutoff: f64,
        skin: f64,
    },
}

/// The fix's configuration and state on one rank.
pub struct WetdemFix {
    laws: Laws,
    /// Contact angle per atom type (index type - 1), radians.
    theta: Vec<f64>,
    theta_wall: f64,
    /// Per wall: the wire radius of a screen made of wires thinner than the particles (the
    /// small-wall formation rule), 0 for a plane.
    wire_radius: Vec<f64>,
    /// The particles' radii, for the tables of `capillary young-laplace`.
    radii: Vec<f64>,
    /// The `fix mesh/surface` IDs of the walls, in the fix's order.
    walls: Vec<CString>,
    /// How far a bridged partner may be, in contact distances (LIGGGHTS's ghost cutoff and the
    /// shim's wall search).
    reach: f64,
    initial: InitialLiquid,
    settings: LiquidSettings,
    wall_film: f64,
    liquid: Liquid,
    events: StepEvents,
    /// The agreed scales of the walls this step ([`Liquid::wall_scales`]).
    wall_scales: Vec<(WallId, f64)>,
    /// The last finished step: its particle and wall changes.
    outcome: StepOutcome,
    transfer: TransferTables,
    /// A bridge formed outside the capillary law's fit range (reported once).
    outside_fit: bool,
    /// A bridge ruptured beyond the transfer tables' V* range (reported once).
    beyond_table: bool,
    /// The store's generation when the per-atom bridge outputs were last counted.
    outputs_generation: Option<u64>,
    wall_pass: WallPass,
    /// This step's deepest pair overlap past [`OVERLAP_LIMIT`], with the two tags.
    deepest: DeepestOverlap<(Tag, Tag)>,
}

impl Default for WetdemFix {
    fn default() -> Self {
        WetdemFix {
            laws: Laws::default(),
            theta: Vec::new(),
            theta_wall: 0.0,
            wire_radius: Vec::new(),
            radii: Vec::new(),
            walls: Vec::new(),
            reach: 2.0,
            initial: InitialLiquid::FilmThickness(0.0),
            settings: LiquidSettings::new(0.0),
            wall_film: 0.0,
            liquid: Liquid::new(),
            events: StepEvents::default(),
            wall_scales: Vec::new(),
            outcome: StepOutcome::default(),
            transfer: TransferTables::default(),
            outside_fit: false,
            beyond_table: false,
            outputs_generation: None,
            wall_pass: WallPass::default(),
            deepest: DeepestOverlap::default(),
        }
    }
}

impl WetdemFix {
    /// The laws and tables of checked settings.
    fn finish(&mut self, settings: LiquidSettings) -> Result<(), String> {
        self.laws = settings.laws();
        self.transfer = settings.transfer_tables().map_err(|e| e.to_string())?;
        self.settings = settings;
        if self.laws.needs_tables() {
            if self.radii.is_empty() {
                return Err("capillary or rupture young-laplace needs keyword 'radii' with the particles' radii (m): its tables are built for those".into());
            }
            // Repeated angles repeat families, which the build tabulates once.
            let kinds: Vec<(f64, f64)> = self
                .theta
                .iter()
                .flat_map(|&theta| self.radii.iter().map(move |&r| (r, theta)))
                .collect();
            let families = crate::bridge::tables::families(&kinds, &[self.theta_wall]);
            self.laws.tables = crate::bridge::tables::YoungLaplace::build(&families);
        }
        Ok(())
    }

    /// Runs `pass` with the laws monomorphised for the fix's capillary law: one dispatch per
    /// pass, none per pair.
    fn run(&mut self, atoms: &Atoms, pass: Pass) {
        struct Run<'f, 'a> {
            fix: &'f mut WetdemFix,
            atoms: &'a Atoms<'a>,
            pass: Pass<'a>,
        }
        impl LawSetVisitor for Run<'_, '_> {
            type Out = ();
            fn visit<C: CapillaryLaw>(self, laws: LawSet<C>) {
                let Run { fix, atoms, pass } = self;
                match pass {
                    Pass::PairBridges => fix.pair_bridges(&laws, atoms),
                    Pass::PairFormations(neighbours) => {
                        fix.deepest = fix.form_pairs(&laws, atoms, neighbours);
                    }
                    Pass::Walls {
                        walls,
                        rebuilt,
                        cutoff,
                        skin,
                    } => fix.wall_pass(&laws, atoms, walls, rebuilt, cutoff, skin),
                }
            }
        }
        // Arcs and numbers: the clone lets the pass borrow the fix whole.
        let laws = self.laws.clone();
        laws.dispatch(Run {
            fix: self,
            atoms,
            pass,
        });
    }

    /// What a particle pass uses at once: the store (read), the step's events, and the contact
    /// angle of an atom type.
    fn pass_parts(&mut self) -> (&Liquid, &mut StepEvents, impl Fn(c_int) -> f64 + '_) {
        let theta = &self.theta;
        (&self.liquid, &mut self.events, move |t| theta_of(theta, t))
    }

    /// Every particle bridge of this rank, in key order: held (its forces added to the local
    /// atoms of the pair) or ruptured. A bridge whose partner is not on this rank is left
    /// unpresented: [`WetdemFix::finish_step`] counts it as lost.
    fn pair_bridges<C: CapillaryLaw>(&mut self, laws: &LawSet<C>, atoms: &Atoms) {
        let (liquid, events, theta) = self.pass_parts();
        let nlocal = atoms.nlocal();
        for (key, mut hint) in liquid.bridges.hints_in_key_order() {
            // Particle pairs come first in key order.
            let BridgeKey::Particles(tag_a, tag_b) = *key else {
                break;
            };
            let (Some(mut a), Some(mut b)) = (atoms.index(tag_a), atoms.index(tag_b)) else {
                continue;
            };
            if a < nlocal {
                b = atoms.closest_image(a, b);
            } else {
                a = atoms.closest_image(b, a);
            }
            let c = atoms.contact(a, b, &theta);
            if let Some(f) =
                laws.particles_hinted(liquid, &c.a, &c.b, c.gap, &c.rel, &mut hint, events)
            {
                // newton off: the rank owning a ghost applies that atom's part itself.
                if a < nlocal {
                    atoms.add(a, &f.force_a, &f.torque_a);
                }
                if b < nlocal {
                    atoms.add(b, &-f.force_a, &f.torque_b);
                }
            }
        }
    }

    /// Pairs of the neighbour list whose films touch and that hold no bridge: possible new
    /// bridges. Returns the deepest overlap past [`OVERLAP_LIMIT`].
    fn form_pairs<C: CapillaryLaw>(
        &mut self,
        laws: &LawSet<C>,
        atoms: &Atoms,
        neighbours: &Neighbours,
    ) -> DeepestOverlap<(Tag, Tag)> {
        let mut deepest = DeepestOverlap::default();
        let (liquid, events, theta) = self.pass_parts();
        for (i, j) in neighbours.pairs() {
            if !atoms.in_group(i) || !atoms.in_group(j) || !atoms.films_touch(i, j) {
                continue;
            }
            if let Some((depth, smaller)) = atoms.overlap(i, j) {
                deepest.see(depth, smaller, (atoms.tag(i), atoms.tag(j)));
            }
            // Most touching pairs are bridged already.
            if atoms.has_bridges(i)
                && atoms.has_bridges(j)
                && liquid
                    .bridges
                    .get(&BridgeKey::particles(atoms.tag(i), atoms.tag(j)))
                    .is_some()
            {
                continue;
            }
            let c = atoms.contact(i, j, &theta);
            laws.form_particles(&c.a, &c.b, c.gap, &c.rel, events);
        }
        deepest
    }

    /// Recounts the bridge columns of `rows` (2 to 4) and `nbridges` when the store changed
    /// since the last count or when `recount` says the rows moved; `local` finds a tag's row.
    fn atom_outputs(
        &mut self,
        rows: &mut [&mut [f64; OUTPUT_COLUMNS]],
        local: impl Fn(Tag) -> Option<usize>,
        recount: bool,
        nbridges: &mut [f64],
    ) {
        let generation = self.liquid.bridges.generation();
        if !recount && self.outputs_generation == Some(generation) {
            return;
        }
        for row in rows.iter_mut() {
            row[2..].fill(0.0);
        }
        for part in self.liquid.bridges.particle_parts() {
            if let Some(i) = local(part.tag) {
                rows[i][2] += 1.0;
                rows[i][3] += part.held;
                rows[i][4] += part.share;
            }
        }
        for (count, row) in nbridges.iter_mut().zip(rows.iter()) {
            *count = row[2];
        }
        self.outputs_generation = Some(generation);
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
        if let Some(is_local) = left_rank {
            self.liquid.bridges.retain_particles(is_local);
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

    /// Applies the step with the owners' scales (`scale_of(tag)`, for every atom of this rank,
    /// ghosts included) and the wall scales; returns how many bridges no contact presented.
    fn finish_step(&mut self, scale_of: impl Fn(Tag) -> f64) -> usize {
        let events = std::mem::take(&mut self.events);
        let walls = std::mem::take(&mut self.wall_scales);
        let scale = |giver: Giver| match giver {
            Giver::Particle(tag) => Some(scale_of(tag)),
            Giver::Wall(w) => Some(walls.iter().find(|s| s.0 == w).map_or(1.0, |s| s.1)),
        };
        self.outcome =
            self.liquid
                .finish_step_shared(events, &self.transfer, Unvisited::Keep, scale);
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

    fn initial_liquid(&self, radius: f64, mass: f64) -> f64 {
        match self.initial {
            InitialLiquid::FilmThickness(h) => film::liquid_for_thickness(radius, h),
            InitialLiquid::ChargePercent { film, .. } => {
                film::liquid_for_thickness(radius, film.unwrap_or(0.0))
            }
            InitialLiquid::MassPercent(p) => self.settings.moisture_volume(p, mass),
            InitialLiquid::Volume(v) => v,
        }
    }
}

impl WetdemFix {
    fn charge_pending(&self) -> bool {
        matches!(
            self.initial,
            InitialLiquid::ChargePercent { film: None, .. }
        )
    }

    /// Decides the charge's film from `(radius, mass)` of every particle in it; sorted first, so
    /// the film does not depend on how the particles are spread over ranks. An empty charge
    /// decides nothing.
    fn set_charge(&mut self, particles: &mut [[f64; 2]]) {
        let InitialLiquid::ChargePercent { percent, film } = &mut self.initial else {
            return;
        };
        if film.is_some() || particles.is_empty() {
            return;
        }
        particles.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let mass: f64 = particles.iter().map(|p| p[1]).sum();
        let radii: Vec<f64> = particles.iter().map(|p| p[0]).collect();
        let volume = self.settings.moisture_volume(*percent, mass);
        *film = Some(crate::dem::wet::uniform_film(&radii, volume));
    }
}

/// The contact angle of a 1-based atom type (0 for a type without one).
fn theta_of(theta: &[f64], atom_type: c_int) -> f64 {
    usize::try_from(atom_type - 1)
        .ok()
        .and_then(|k| theta.get(k))
        .copied()
        .unwrap_or(0.0)
}

/// `int f(void *ctx, int tag)`: what the shim answers about an atom tag (wetdem_ffi.h).
type TagQuery = Option<unsafe extern "C" fn(*mut c_void, c_int) -> c_int>;
/// `double f(void *ctx, int tag)`.
type TagValue = Option<unsafe extern "C" fn(*mut c_void, c_int) -> f64>;

/// A callback the shim must pass.
fn callback<F>(f: Option<F>, name: &str) -> F {
    f.unwrap_or_else(|| panic!("the shim passed no `{name}` callback"))
}

/// Writes `text` into the caller's buffer `msg` of `len` bytes, NUL-terminated, truncated.
fn report(text: &str, msg: *mut c_char, len: usize) -> c_int {
    if !msg.is_null() && len > 0 {
        let bytes = text.as_bytes();
        let n = bytes.len().min(len - 1);
        // SAFETY: the caller passes a writable buffer of `len` bytes (wetdem_ffi.h).
        unsafe {
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), msg as *mut u8, n);
            *msg.add(n) = 0;
        }
    }
    1
}

fn outcome(result: Result<(), String>, msg: *mut c_char, len: usize) -> c_int {
    match result {
        Ok(()) => 0,
        Err(text) => report(&text, msg, len),
    }
}

/// # Safety
/// `s` is a NUL-terminated string.
unsafe fn text<'a>(s: *const c_char) -> Result<&'a str, String> {
    if s.is_null() {
        return Err("missing value".into());
    }
    CStr::from_ptr(s)
        .to_str()
        .map_err(|_| "not UTF-8 text".to_string())
}

#[no_mangle]
pub extern "C" fn wetdem_fix_new() -> *mut WetdemFix {
    guarded(|| Box::into_raw(Box::default()))
}

/// # Safety
/// `fix` comes from [`wetdem_fix_new`] and is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_free(fix: *mut WetdemFix) {
    guarded(|| {
        if !fix.is_null() {
            drop(Box::from_raw(fix));
        }
    })
}

/// # Safety
/// `fix` is live; `words` holds `n` NUL-terminated strings; `msg` holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_configure(
    fix: *mut WetdemFix,
    words: *const *const c_char,
    n: c_int,
    ntypes: c_int,
    msg: *mut c_char,
    len: usize,
) -> c_int {
    guarded(|| {
        let words: Result<Vec<&str>, String> = (0..n.max(0) as usize)
            .map(|k| text(*words.add(k)))
            .collect();
        let result = words.and_then(|w| (*fix).configure(&w, ntypes.max(0) as usize));
        outcome(result, msg, len)
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_reach(fix: *const WetdemFix) -> f64 {
    guarded(|| (*fix).reach)
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_count(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).walls.len() as c_int)
}

/// # Safety
/// `fix` is live and `wall` below [`wetdem_fix_wall_count`]; the string lives as long as `fix`.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_id(fix: *const WetdemFix, wall: c_int) -> *const c_char {
    guarded(|| (&(*fix).walls)[wall as usize].as_ptr())
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_initial_liquid(
    fix: *const WetdemFix,
    radius: f64,
    mass: f64,
) -> f64 {
    guarded(|| (*fix).initial_liquid(radius, mass))
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_charge_pending(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).charge_pending() as c_int)
}

/// # Safety
/// `fix` is live; `particles` holds `n` (radius, mass) pairs, `2 n` doubles.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_set_charge(
    fix: *mut WetdemFix,
    particles: *const f64,
    n: c_int,
) {
    guarded(|| {
        let flat = std::slice::from_raw_parts(particles, 2 * n.max(0) as usize);
        let mut pairs: Vec<[f64; 2]> = flat.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
        (*fix).set_charge(&mut pairs);
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_initial_wall_film(fix: *const WetdemFix) -> f64 {
    guarded(|| (*fix).wall_film)
}

#[no_mangle]
pub extern "C" fn wetdem_fix_film_thickness(radius: f64, liquid: f64) -> f64 {
    guarded(|| film::thickness(radius, liquid))
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_set_wall(
    fix: *mut WetdemFix,
    wall: c_int,
    area: f64,
    liquid: f64,
) {
    guarded(|| {
        (*fix).liquid.set_wall(wall.max(0) as WallId, area, liquid);
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_liquid(fix: *const WetdemFix, wall: c_int) -> f64 {
    guarded(|| (*fix).liquid.wall_liquid(wall.max(0) as WallId))
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_film(fix: *const WetdemFix, wall: c_int) -> f64 {
    guarded(|| (*fix).liquid.wall_film(wall.max(0) as WallId))
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_removed(fix: *const WetdemFix) -> f64 {
    guarded(|| (*fix).liquid.removed())
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_restore_removed(fix: *mut WetdemFix, volume: f64) {
    guarded(|| (*fix).liquid.restore_removed(volume))
}

/// # Safety
/// `fix` is live; `removed_tags` and `removed_liquid` hold `n_removed` values; the callbacks may
/// be called with `ctx` for any tag.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_step_begin(
    fix: *mut WetdemFix,
    removed_tags: *const c_int,
    removed_liquid: *const f64,
    n_removed: c_int,
    is_local: TagQuery,
    exists: TagQuery,
    ctx: *mut c_void,
    atoms_left: c_int,
    atoms_deleted: c_int,
) {
    guarded(|| {
        let is_local = callback(is_local, "is_local");
        let local = |tag: Tag| is_local(ctx, tag as c_int) != 0;
        // Without deletions a partner missing from this rank can only be one the ghost cutoff did
        // not bring here: that bridge is lost (an error at the step's end), not ended.
        let exists = callback(exists, "exists");
        let exists = |tag: Tag| exists(ctx, tag as c_int) != 0;
        let removed: Vec<(Tag, f64)> = if n_removed > 0 {
            let n = n_removed as usize;
            let (tags, liquid) = (
                std::slice::from_raw_parts(removed_tags, n),
                std::slice::from_raw_parts(removed_liquid, n),
            );
            tags.iter()
                .zip(liquid)
                .map(|(&t, &l)| (t as Tag, l))
                .collect()
        } else {
            Vec::new()
        };
        (*fix).begin_step(
            &removed,
            (atoms_left != 0).then_some(local),
            (atoms_deleted != 0).then_some(exists),
        );
    })
}

/// # Safety
/// `fix` is live; `atoms` describes this rank's atoms as wetdem_ffi.h says, valid for the call.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_pair_bridges(fix: *mut WetdemFix, atoms: *const WetdemAtoms) {
    guarded(|| {
        (*fix).run(&Atoms::new(&*atoms), Pass::PairBridges);
    })
}

/// # Safety
/// As [`wetdem_fix_pair_bridges`]; `neighbours` is LIGGGHTS's current list for this fix.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_pair_formations(
    fix: *mut WetdemFix,
    atoms: *const WetdemAtoms,
    neighbours: *const WetdemNeighbours,
) {
    guarded(|| {
        let neighbours = Neighbours::new(&*neighbours);
        (*fix).run(&Atoms::new(&*atoms), Pass::PairFormations(&neighbours));
    })
}

/// The deepest overlap of two of the fix's atoms found by the last
/// [`wetdem_fix_pair_formations`] beyond [`OVERLAP_LIMIT`]: returns 1 and writes the fraction
/// of the smaller radius and the two tags, or returns 0.
///
/// # Safety
/// `fix` is live; the outputs are writable.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_deepest_overlap(
    fix: *const WetdemFix,
    fraction: *mut f64,
    tag_i: *mut c_int,
    tag_j: *mut c_int,
) -> c_int {
    guarded(|| match (*fix).deepest.found() {
        Some((f, (i, j))) => {
            *fraction = f;
            *tag_i = i as c_int;
            *tag_j = j as c_int;
            1
        }
        None => 0,
    })
}

/// The limit [`wetdem_fix_deepest_overlap`] applies (a fraction of the smaller radius).
#[no_mangle]
pub extern "C" fn wetdem_overlap_limit() -> f64 {
    guarded(|| OVERLAP_LIMIT)
}

/// # Safety
/// `fix` is live; `atoms` as for [`wetdem_fix_pair_bridges`]; `walls` holds `nwalls` views, each
/// valid for the call.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_pass(
    fix: *mut WetdemFix,
    atoms: *const WetdemAtoms,
    walls: *const WetdemWall,
    nwalls: c_int,
    rebuilt: c_int,
    cutoff: f64,
    skin: f64,
) {
    guarded(|| {
        let atoms = Atoms::new(&*atoms);
        let walls: &[WetdemWall] = if nwalls > 0 {
            std::slice::from_raw_parts(walls, nwalls as usize)
        } else {
            &[]
        };
        let rebuilt = rebuilt != 0;
        (*fix).run(
            &atoms,
            Pass::Walls {
                walls,
                rebuilt,
                cutoff,
                skin,
            },
        );
    })
}

/// # Safety
/// `fix` is live; `tags`, `holdings` and `scales` hold `n` values.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_owner_scales(
    fix: *const WetdemFix,
    tags: *const c_int,
    holdings: *const f64,
    n: c_int,
    scales: *mut f64,
) {
    guarded(|| {
        let n = n.max(0) as usize;
        let (tags, holdings) = (
            std::slice::from_raw_parts(tags, n),
            std::slice::from_raw_parts(holdings, n),
        );
        let scales = std::slice::from_raw_parts_mut(scales, n);
        let requests = (*fix).events.requests();
        for k in 0..n {
            scales[k] = match requests.binary_search_by_key(&(tags[k] as Tag), |r| r.0) {
                Ok(at) => formation_scale(requests[at].1, holdings[k]),
                Err(_) => 1.0,
            };
        }
    })
}

fn write_walls(changes: &[WallChange], buf: *mut f64) {
    if changes.is_empty() {
        return;
    }
    // SAFETY: the caller sized `buf` from the matching count (wetdem_ffi.h).
    let out = unsafe { std::slice::from_raw_parts_mut(buf, changes.len() * WALL_RECORD_LEN) };
    for (record, c) in out.chunks_exact_mut(WALL_RECORD_LEN).zip(changes) {
        record.copy_from_slice(&[c.wall as f64, c.tag as f64, c.withdrawn, c.returned]);
    }
}

fn read_walls(buf: *const f64, n: c_int) -> Vec<WallChange> {
    if buf.is_null() || n <= 0 {
        return Vec::new();
    }
    // SAFETY: the caller passes `n` records (wetdem_ffi.h).
    let values = unsafe { std::slice::from_raw_parts(buf, n.max(0) as usize * WALL_RECORD_LEN) };
    values
        .chunks_exact(WALL_RECORD_LEN)
        .map(|r| WallChange {
            wall: r[0] as WallId,
            tag: r[1] as Tag,
            withdrawn: r[2],
            returned: r[3],
        })
        .collect()
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_request_count(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).events.wall_requests().len() as c_int)
}

/// # Safety
/// `fix` is live; `buf` holds 4 doubles per request (wetdem_fix_wall_request_count).
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_requests(fix: *const WetdemFix, buf: *mut f64) {
    guarded(|| {
        write_walls(&(*fix).events.wall_requests(), buf);
    })
}

/// # Safety
/// `fix` is live; `all` holds `n` records from every rank's wetdem_fix_wall_requests.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_set_wall_requests(
    fix: *mut WetdemFix,
    all: *const f64,
    n: c_int,
) {
    guarded(|| {
        let fix = &mut *fix;
        fix.wall_scales = fix.liquid.wall_scales(read_walls(all, n));
    })
}

/// # Safety
/// `fix` is live; `scale_of` may be called with `ctx` for any tag this rank holds.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_finish_step(
    fix: *mut WetdemFix,
    scale_of: TagValue,
    ctx: *mut c_void,
) -> c_long {
    guarded(|| {
        let scale_of = callback(scale_of, "scale_of");
        (*fix).finish_step(|tag| scale_of(ctx, tag as c_int)) as c_long
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_change_count(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).outcome.particles.len() as c_int)
}

/// # Safety
/// `fix` is live; `k` < wetdem_fix_change_count.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_change_tag(fix: *const WetdemFix, k: c_int) -> c_int {
    guarded(|| (&(*fix).outcome.particles)[k as usize].tag as c_int)
}

/// # Safety
/// `fix` is live; `k` < wetdem_fix_change_count.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_change_apply(
    fix: *const WetdemFix,
    k: c_int,
    liquid: f64,
) -> f64 {
    guarded(|| (&(*fix).outcome.particles)[k as usize].apply(liquid))
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_change_count(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).outcome.walls.len() as c_int)
}

/// # Safety
/// `fix` is live; `buf` holds 4 doubles per change (wetdem_fix_wall_change_count).
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_changes(fix: *const WetdemFix, buf: *mut f64) {
    guarded(|| {
        write_walls(&(*fix).outcome.walls, buf);
    })
}

/// # Safety
/// `fix` is live; `all` holds `n` records from every rank's wetdem_fix_wall_changes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_apply_wall_changes(
    fix: *mut WetdemFix,
    all: *const f64,
    n: c_int,
) {
    guarded(|| {
        (*fix).liquid.apply_wall_changes(read_walls(all, n));
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_bridge_count(fix: *const WetdemFix, tag: c_int) -> c_int {
    guarded(|| (*fix).liquid.bridges.count_of(tag as Tag) as c_int)
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_most_bridges_per_atom(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).liquid.bridges.most_per_particle() as c_int)
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_packed_size(fix: *const WetdemFix, tag: c_int) -> c_int {
    guarded(|| (1 + (*fix).liquid.bridges.count_of(tag as Tag) * PACKED_BRIDGE_LEN) as c_int)
}

#[no_mangle]
pub extern "C" fn wetdem_fix_packed_size_max(bridges: c_int) -> c_int {
    guarded(|| (1 + bridges.max(0) as usize * PACKED_BRIDGE_LEN) as c_int)
}

/// # Safety
/// `fix` is live; `buf` holds `cap` doubles.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_pack_bridges(
    fix: *const WetdemFix,
    tag: c_int,
    buf: *mut f64,
    cap: c_int,
) -> c_int {
    guarded(|| {
        let mut packed = Vec::new();
        (*fix).liquid.bridges.pack_particle(tag as Tag, &mut packed);
        if packed.len() > cap.max(0) as usize {
            return -1;
        }
        std::ptr::copy_nonoverlapping(packed.as_ptr(), buf, packed.len());
        packed.len() as c_int
    })
}

/// # Safety
/// `fix` is live; `buf` holds `n` doubles written by wetdem_fix_pack_bridges; `msg` holds `len`
/// bytes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_unpack_bridges(
    fix: *mut WetdemFix,
    buf: *const f64,
    n: c_int,
    msg: *mut c_char,
    len: usize,
) -> c_int {
    guarded(|| {
        let values = std::slice::from_raw_parts(buf, n.max(0) as usize);
        outcome(
            (*fix)
                .liquid
                .bridges
                .insert_packed(values)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            msg,
            len,
        )
    })
}

/// Per-atom output columns of the fix (wetdem_ffi.h): liquid, film thickness, bridges, the
/// liquid in them, what the atom gets back should they all rupture now.
pub const OUTPUT_COLUMNS: usize = 5;

/// # Safety
/// `fix` is live; `liquid`, `film` and `nbridges` hold `nlocal` values, `outputs` `nlocal` rows
/// of [`OUTPUT_COLUMNS`].
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn wetdem_fix_atom_outputs(
    fix: *mut WetdemFix,
    index_of: TagQuery,
    ctx: *mut c_void,
    nlocal: c_int,
    recount: c_int,
    liquid: *const f64,
    film: *const f64,
    outputs: *const *mut f64,
    nbridges: *mut f64,
) {
    guarded(|| {
        let index_of = callback(index_of, "index_of");
        let n = nlocal.max(0) as usize;
        let mut rows: Vec<&mut [f64; OUTPUT_COLUMNS]> = (0..n)
            .map(|i| &mut *(*outputs.add(i) as *mut [f64; OUTPUT_COLUMNS]))
            .collect();
        let local = |tag: Tag| {
            usize::try_from(index_of(ctx, tag as c_int))
                .ok()
                .filter(|&i| i < n)
        };
        let nbridges = std::slice::from_raw_parts_mut(nbridges, n);
        (*fix).atom_outputs(&mut rows, local, recount != 0, nbridges);
        for (i, row) in rows.iter_mut().enumerate() {
            row[0] = *liquid.add(i);
            row[1] = *film.add(i);
        }
    })
}

/// # Safety
/// `fix` is live; `out4` holds 4 doubles; `is_local` may be called with `ctx` for any tag.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_totals(
    fix: *const WetdemFix,
    is_local: TagQuery,
    ctx: *mut c_void,
    out4: *mut f64,
) {
    guarded(|| {
        let is_local = callback(is_local, "is_local");
        // A bridge across a processor boundary is held by both ranks: each counts its half.
        let (mut pairs, mut walls, mut liquid) = (0.0, 0.0, 0.0);
        for (key, b) in (*fix).liquid.bridges.sorted() {
            match key {
                BridgeKey::Particles(a, c) => {
                    let share = 0.5
                        * ((is_local(ctx, a as c_int) != 0) as u8
                            + (is_local(ctx, c as c_int) != 0) as u8)
                            as f64;
                    pairs += share;
                    liquid += share * b.volume;
                }
                BridgeKey::Wall(..) => {
                    walls += 1.0;
                    liquid += b.volume;
                }
            }
        }
        let out = std::slice::from_raw_parts_mut(out4, 4);
        out.copy_from_slice(&[pairs, walls, liquid, (*fix).liquid.removed()]);
    })
}
