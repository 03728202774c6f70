//! The C ABI that the LIGGGHTS shim (`cpp_bridge/`) calls; its C declarations are in
//! `cpp_bridge/wetdem_ffi.h`. The fix's logic is here, the shim only adapts LIGGGHTS: it passes
//! views of LIGGGHTS's arrays, lists and meshes and its collectives ([`WetdemRanks`]), one call
//! per hook (a whole step is [`wetdem_fix_post_force`]). This side converts LIGGGHTS's view of
//! a contact into [`wetdem_core::liquid`]'s types and hands the bookkeeping to it, following the
//! multi-rank recipe documented there (newton off, walls shared by all ranks).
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
mod ledger;
mod partners;
mod ranks;
mod step;
mod walls;

pub use atoms::{WetdemAtoms, WetdemNeighbours};
pub use ranks::WetdemRanks;
pub use step::WetdemStep;

use atoms::{Atoms, Neighbours};
use boundary::guarded;
pub use boundary::{wetdem_on_failure, FailureHandler};
use partners::Partners;
use ranks::Ranks;
use std::ffi::{c_char, c_int, CStr, CString};
use step::Stop;
use walls::WallPass;
pub use walls::WetdemWall;
use wetdem_core::bridge::transfer::TransferTables;
use wetdem_core::bridge::{film, CapillaryLaw};
use wetdem_core::liquid::{
    BridgeKey, LawSet, LawSetVisitor, Laws, Liquid, LiquidSettings, StepEvents, StepOutcome, Tag,
    WallId, PACKED_BRIDGE_LEN,
};
use wetdem_core::overlap::DeepestOverlap;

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
    /// The particle partners the bridge pass met this step, for the formation pass.
    partners: Partners,
    /// This step's deepest pair overlap past [`OVERLAP_LIMIT`], with the two tags.
    deepest: DeepestOverlap<(Tag, Tag)>,
    /// All the liquid put in, on every rank: the ledger's reference.
    liquid_added: f64,
    /// Atoms over all ranks at the last advancing step: fewer now means atoms were deleted.
    atoms_last_step: f64,
    /// The atoms this rank deleted since the last step, with their liquid.
    deleted: Vec<(Tag, f64)>,
    /// Per wall, over all ranks: its shares of the bridges it holds after the last step (what
    /// it would keep were they to rupture then).
    wall_bridge_shares: Vec<f64>,
    /// Whether the walls hold liquid already (their initial film, or a restart's).
    walls_wetted: bool,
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
            partners: Partners::default(),
            deepest: DeepestOverlap::default(),
            liquid_added: 0.0,
            atoms_last_step: 0.0,
            deleted: Vec::new(),
            walls_wetted: false,
            wall_bridge_shares: Vec::new(),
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
            let families = wetdem_core::bridge::tables::families(&kinds, &[self.theta_wall]);
            self.laws.tables = wetdem_core::bridge::tables::YoungLaplace::build(&families);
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

    /// What a particle pass uses at once: the store (read), the step's events, the partners
    /// met, and the contact angle of an atom type.
    fn pass_parts(
        &mut self,
    ) -> (
        &Liquid,
        &mut StepEvents,
        &mut Partners,
        impl Fn(c_int) -> f64 + '_,
    ) {
        let theta = &self.theta;
        (
            &self.liquid,
            &mut self.events,
            &mut self.partners,
            move |t| theta_of(theta, t),
        )
    }

    /// Every particle bridge of this rank, in key order: held (its forces added to the local
    /// atoms of the pair) or ruptured. A bridge whose partner is not on this rank is left
    /// unpresented: [`WetdemFix::finish_step`] counts it as lost.
    fn pair_bridges<C: CapillaryLaw>(&mut self, laws: &LawSet<C>, atoms: &Atoms) {
        let (liquid, events, partners, theta) = self.pass_parts();
        let nlocal = atoms.nlocal();
        partners.clear(nlocal);
        for (key, mut hint) in liquid.bridges.hints_in_key_order() {
            // Particle pairs come first in key order.
            let BridgeKey::Particles(tag_a, tag_b) = *key else {
                break;
            };
            let (Some(mut a), Some(mut b)) = (atoms.index(tag_a), atoms.index(tag_b)) else {
                continue;
            };
            // The map's index of a local atom is its own, not a ghost image's.
            if a < nlocal {
                partners.meet(a, tag_b);
            }
            if b < nlocal {
                partners.meet(b, tag_a);
            }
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
        let (liquid, events, partners, theta) = self.pass_parts();
        for (i, j) in neighbours.pairs() {
            if !atoms.in_group(i) || !atoms.in_group(j) || !atoms.films_touch(i, j) {
                continue;
            }
            if let Some((depth, smaller)) = atoms.overlap(i, j) {
                deepest.see(depth, smaller, (atoms.tag(i), atoms.tag(j)));
            }
            // Most touching pairs are bridged already; i is local (a half list's first atom),
            // and this step's bridge pass, which ran before, met its partners.
            let key = BridgeKey::particles(atoms.tag(i), atoms.tag(j));
            let bridged = partners
                .hold(i, atoms.tag(j))
                .unwrap_or_else(|| liquid.bridges.get(&key).is_some());
            debug_assert_eq!(bridged, liquid.bridges.get(&key).is_some(), "{key:?}");
            if bridged {
                continue;
            }
            let c = atoms.contact(i, j, &theta);
            laws.form_particles(&c.a, &c.b, c.gap, &c.rel, events);
        }
        deepest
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
        *film = Some(wetdem_core::bridge::film::uniform_film(&radii, volume));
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
pub unsafe extern "C" fn wetdem_fix_wall_film(fix: *const WetdemFix, wall: c_int) -> f64 {
    guarded(|| (*fix).liquid.wall_film(wall.max(0) as WallId))
}

/// The liquid of wall `wall` per unit of its area: its film and its shares of the bridges it
/// holds, spread over it, so that its mesh dump's per-element liquid sums to what the wall
/// would keep were every bridge to rupture now (its part of the fraction retained, eq. 44).
///
/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_wall_liquid_per_area(
    fix: *const WetdemFix,
    wall: c_int,
) -> f64 {
    guarded(|| {
        let fix = &*fix;
        let w = wall.max(0) as usize;
        let area = fix.liquid.wall_area(w as WallId);
        let shares = fix.wall_bridge_shares.get(w).copied().unwrap_or(0.0);
        if area > 0.0 {
            (fix.liquid.wall_liquid(w as WallId) + shares) / area
        } else {
            0.0
        }
    })
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_most_bridges_per_atom(fix: *const WetdemFix) -> c_int {
    guarded(|| (*fix).liquid.bridges.most_per_particle() as c_int)
}

/// The doubles of an atom's record ([`wetdem_fix_pack_atom`]) with `bridges` bridges.
#[no_mangle]
pub extern "C" fn wetdem_fix_atom_record_size(bridges: c_int) -> c_int {
    guarded(|| (2 + bridges.max(0) as usize * PACKED_BRIDGE_LEN) as c_int)
}

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_atom_record_size_of(
    fix: *const WetdemFix,
    tag: c_int,
) -> c_int {
    guarded(|| wetdem_fix_atom_record_size((*fix).liquid.bridges.count_of(tag as Tag) as c_int))
}

/// Atom `i`'s record for exchange and restart: its liquid, then its bridges (count first);
/// the store keeps them. Returns the doubles written, or -1 past `cap`.
///
/// # Safety
/// `fix` is live; `atoms` as for [`wetdem_fix_start`]; `buf` holds `cap` doubles.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_pack_atom(
    fix: *const WetdemFix,
    atoms: *const WetdemAtoms,
    i: c_int,
    buf: *mut f64,
    cap: c_int,
) -> c_int {
    guarded(|| {
        let atoms = Atoms::new(&*atoms);
        let i = i as usize;
        let mut packed = vec![atoms.liquid(i).unwrap_or(-1.0)];
        (*fix)
            .liquid
            .bridges
            .pack_particle(atoms.tag(i), &mut packed);
        if packed.len() > cap.max(0) as usize {
            return -1;
        }
        std::ptr::copy_nonoverlapping(packed.as_ptr(), buf, packed.len());
        packed.len() as c_int
    })
}

/// Atom `i` arrived with its record (exchange, restart): its liquid and film, its bridges into
/// the store. Returns the doubles read, or -1 with a message in `msg`.
///
/// # Safety
/// As [`wetdem_fix_pack_atom`]; `buf` holds a record it wrote; `msg` holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_unpack_atom(
    fix: *mut WetdemFix,
    atoms: *const WetdemAtoms,
    i: c_int,
    buf: *const f64,
    msg: *mut c_char,
    len: usize,
) -> c_int {
    guarded(|| {
        let (fix, atoms, i) = (&mut *fix, Atoms::new(&*atoms), i as usize);
        let count = (*buf.add(1)).max(0.0) as c_int;
        let n = wetdem_fix_atom_record_size(count) as usize;
        let values = std::slice::from_raw_parts(buf.add(1), n - 1);
        if let Err(e) = fix.liquid.bridges.insert_packed(values) {
            report(
                &format!("Fix liquidbridge: bad bridge record: {e}"),
                msg,
                len,
            );
            return -1;
        }
        atoms.set_liquid(i, *buf);
        atoms.keep_own_tag(i);
        n as c_int
    })
}

/// Per-atom output columns of the fix (wetdem_ffi.h): liquid, film thickness, bridges, the
/// liquid in them, what the atom gets back should they all rupture now.
pub const OUTPUT_COLUMNS: usize = 5;

/// # Safety
/// `fix` is live; `atoms` describes this rank's atoms as wetdem_ffi.h says and `ranks` its
/// collectives, both valid for the call.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_start(
    fix: *mut WetdemFix,
    atoms: *const WetdemAtoms,
    ranks: *const WetdemRanks,
) -> f64 {
    guarded(|| (*fix).start(&Atoms::new(&*atoms), &Ranks::new(&*ranks)))
}

/// # Safety
/// As [`wetdem_fix_start`]; `step` as wetdem_ffi.h says; `msg` holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_post_force(
    fix: *mut WetdemFix,
    atoms: *const WetdemAtoms,
    step: *const WetdemStep,
    ranks: *const WetdemRanks,
    msg: *mut c_char,
    len: usize,
) -> c_int {
    guarded(
        || match (*fix).post_force(&Atoms::new(&*atoms), &*step, &Ranks::new(&*ranks)) {
            Ok(()) => 0,
            Err(Stop::One(text)) => {
                report(&text, msg, len);
                STOP_ONE
            }
            Err(Stop::All(text)) => {
                report(&text, msg, len);
                STOP_ALL
            }
        },
    )
}

/// Return values of [`wetdem_fix_post_force`] (wetdem_ffi.h).
const STOP_ONE: c_int = 1;
const STOP_ALL: c_int = 2;

/// # Safety
/// `fix` is live.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_atom_deleted(fix: *mut WetdemFix, tag: c_int, liquid: f64) {
    guarded(|| (*fix).deleted.push((tag as Tag, liquid)))
}

/// # Safety
/// `fix` is live; `elements` holds `n` records of (id, wall, area), `present` one flag per wall
/// of the fix; `ranks` as for [`wetdem_fix_start`].
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_set_wall_areas(
    fix: *mut WetdemFix,
    elements: *const f64,
    n: c_int,
    present: *const c_int,
    ranks: *const WetdemRanks,
) {
    guarded(|| {
        let fix = &mut *fix;
        let elements = match n {
            1.. => std::slice::from_raw_parts(elements, n as usize * ledger::ELEMENT_RECORD_LEN),
            _ => &[],
        };
        let present: Vec<bool> = (0..fix.walls.len()).map(|w| *present.add(w) != 0).collect();
        fix.set_wall_areas(elements, &present, &Ranks::new(&*ranks));
    })
}

/// # Safety
/// As [`wetdem_fix_start`]; `out` holds `ledger::TOTALS` (7) doubles.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_totals(
    fix: *const WetdemFix,
    atoms: *const WetdemAtoms,
    ranks: *const WetdemRanks,
    out: *mut f64,
) {
    guarded(|| {
        let totals = (*fix).totals(&Atoms::new(&*atoms), &Ranks::new(&*ranks));
        std::slice::from_raw_parts_mut(out, totals.len()).copy_from_slice(&totals);
    })
}

/// # Safety
/// `fix` is live; `ranks` as for [`wetdem_fix_start`]; `out` holds 4 doubles and one per wall.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_restart_record(
    fix: *const WetdemFix,
    ranks: *const WetdemRanks,
    out: *mut f64,
) -> c_int {
    guarded(|| {
        let record = (*fix).restart_record(&Ranks::new(&*ranks));
        std::slice::from_raw_parts_mut(out, record.len()).copy_from_slice(&record);
        record.len() as c_int
    })
}

/// # Safety
/// `fix` is live; `record` is a record [`wetdem_fix_restart_record`] (or an earlier wetdem)
/// wrote; `msg` holds `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn wetdem_fix_restart(
    fix: *mut WetdemFix,
    record: *const f64,
    rank: c_int,
    msg: *mut c_char,
    len: usize,
) -> c_int {
    guarded(|| outcome((*fix).restart(|k| *record.add(k), rank), msg, len))
}
