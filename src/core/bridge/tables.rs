//! The exact capillary force at DEM speed: the Young-Laplace solver's force tabulated once per
//! family of bridges and interpolated at every step.
//!
//! A family is what the dimensionless force depends on besides the volume and the gap: the two
//! contact angles and the radius ratio (or a plane). Lengths are scaled by the smaller sphere's
//! radius r_1, forces by sigma r_1, so one table serves every size of a family.
//!
//! Axes. The volume axis is uniform in ln V* (V* = V / r_1^3). Along the gap the force has two
//! scales: it falls from its contact value over gaps of the order of the immersion depth
//! d ~ sqrt(V* / 2 pi) (a few per cent of the rupture gap at small volumes), and it ends at the
//! fold of the stable branch as sqrt(S_rup - S). The gap axis resolves both:
//! zeta = ln(1 + S / d) / ln(1 + S_rup / d) is linear in S within d and logarithmic beyond,
//! and g = sqrt(1 - zeta), 1 at contact and 0 at rupture, turns the fold's square root into a
//! straight line. The rupture gap S_rup(V*), 1 / d and 1 / ln(1 + S_rup / d) are tabulated on
//! the volume axis; a bridge's volume fixes them over its life, so a step takes a logarithm
//! and a square root. All are interpolated by four-point Lagrange cubics (tensor product for
//! the force, each g cell's cubic kept as its coefficients); end cells use ghost nodes
//! extrapolated by the cubic through the first (last) four
//! nodes, so every evaluation reads a fixed 4 x 4 block without branches.
//!
//! Error bound. After a table is built, the solver is evaluated at the centre of every cell
//! (where a cubic's error peaks; the rupture gap also at the quarters of the volume cells) and
//! the largest relative deviation, of the force and of the rupture gap, is kept with the table
//! ([`ForceTable::error`]). A table whose bound exceeds
//! [`TARGET_ERROR`] is rebuilt with twice the nodes along both axes.
//!
//! Cache. A built table is kept in [`cache_dir`] under a name made of its family's exact bits
//! and [`TABLE_VERSION`], so a scene's tables are built once per machine.
//!
//! Range. V* from [`V_STAR_MIN`] up to the largest volume the solver resolves for the family
//! at contact (below [`V_STAR_MAX`]; convex bridges and contact lines past the equator are
//! outside the solver's range). Outside it [`ForceTable::force`] returns `None` and the law
//! falls back to Rabinovich (validation/models.md).

use super::capillary::{CapillaryLaw, Rabinovich, VolumeTerms};
use super::young_laplace::{Branch, YoungLaplaceError};
use super::{Pair, PairConstants, Partner};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Changes whenever the solver's results or a table's construction change, so that tables
/// cached by another version are not read.
pub const TABLE_VERSION: u32 = 4;

/// Where tables are kept between runs: `$WETDEM_CACHE`, else `$XDG_CACHE_HOME/wetdem`, else
/// `$HOME/.cache/wetdem`.
pub fn cache_dir() -> Option<PathBuf> {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("WETDEM_CACHE")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("wetdem")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("wetdem")))
}

/// The table kept in `file` when it reads back and `fits`, else `build`'s, left in `file` (a
/// cache that cannot be written only costs the next run a build; a damaged or foreign file is
/// rebuilt).
pub(crate) fn through_cache<T, E>(
    file: Option<PathBuf>,
    fits: impl Fn(&T) -> bool,
    build: impl FnOnce() -> Result<T, E>,
) -> Result<T, E>
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    let kept = file
        .as_deref()
        .and_then(|f| std::fs::read(f).ok())
        .and_then(|bytes| postcard::from_bytes::<T>(&bytes).ok())
        .filter(|t| fits(t));
    if let Some(table) = kept {
        return Ok(table);
    }
    let table = build()?;
    if let (Some(file), Ok(bytes)) = (file, postcard::to_stdvec(&table)) {
        let _ = crate::output::write_atomic(&file, |w| std::io::Write::write_all(w, &bytes));
    }
    Ok(table)
}

/// The smallest V* tabulated: below the films' formation volumes of DEM scenes.
pub const V_STAR_MIN: f64 = 1e-7;
/// The largest V* sought: past it pendular bridges between spheres turn funicular.
pub const V_STAR_MAX: f64 = 0.5;
/// The fraction of the solver's largest volume that a table covers.
pub const EDGE_MARGIN: f64 = 0.8;
/// The largest relative error a table is built for, at the centres of its cells: within the
/// 0.5 % the law promises, with a margin for points between the centres.
pub const TARGET_ERROR: f64 = 4e-3;
/// Nodes of the first build along the volume and the gap axis.
const FIRST_NODES: (usize, usize) = (49, 33);
/// Builds of finer tables before giving up on the target.
const REFINEMENTS: usize = 1;

/// What the dimensionless force of a bridge depends on besides volume and gap. Spheres are
/// ordered smaller first (and, at equal radii, by contact angle), so either order of a pair
/// finds the same family.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Family {
    /// Contact angles on the first (smaller) sphere and on its partner, radians.
    pub theta_1: f64,
    pub theta_2: f64,
    /// r_2 / r_1 >= 1 for a second sphere; `None` for a plane.
    pub ratio: Option<f64>,
}

impl Family {
    /// The family of `pair` and the radius r_1 that scales it.
    pub fn of(pair: &Pair) -> (Family, f64) {
        match pair.partner {
            Partner::Wall => (
                Family {
                    theta_1: pair.theta_i,
                    theta_2: pair.theta_j,
                    ratio: None,
                },
                pair.r_i,
            ),
            Partner::Sphere { radius } => {
                let keep =
                    pair.r_i < radius || (pair.r_i == radius && pair.theta_i <= pair.theta_j);
                let (r_1, r_2, theta_1, theta_2) = if keep {
                    (pair.r_i, radius, pair.theta_i, pair.theta_j)
                } else {
                    (radius, pair.r_i, pair.theta_j, pair.theta_i)
                };
                (
                    Family {
                        theta_1,
                        theta_2,
                        ratio: Some(r_2 / r_1),
                    },
                    r_1,
                )
            }
        }
    }

    /// The file name of its cached table: the exact bits of its angles and ratio.
    fn cache_name(&self) -> String {
        let ratio = self
            .ratio
            .map_or("plane".to_string(), |r| format!("{:016x}", r.to_bits()));
        format!(
            "young-laplace-v{TABLE_VERSION}-{:016x}-{:016x}-{ratio}.bin",
            self.theta_1.to_bits(),
            self.theta_2.to_bits()
        )
    }

    /// The family's bridge with r_1 = 1.
    fn unit_pair(&self) -> Pair {
        match self.ratio {
            Some(ratio) => Pair::spheres(1.0, ratio, self.theta_1, self.theta_2),
            None => Pair::wall(1.0, self.theta_1, self.theta_2),
        }
    }
}

/// Every family of bridges that particles of these kinds (radius, contact angle) form with
/// each other and with walls of these contact angles: what both engines tabulate.
pub fn families(kinds: &[(f64, f64)], wall_angles: &[f64]) -> Vec<Family> {
    let mut out = Vec::new();
    for (k, &(r_a, theta_a)) in kinds.iter().enumerate() {
        for &(r_b, theta_b) in &kinds[k..] {
            out.push(Family::of(&Pair::spheres(r_a, r_b, theta_a, theta_b)).0);
        }
        for &theta_w in wall_angles {
            out.push(Family::of(&Pair::wall(r_a, theta_a, theta_w)).0);
        }
    }
    out
}

/// Why a family could not be tabulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error(
        "the Young-Laplace solver resolves no bridge of this family at V* = {V_STAR_MIN:e}: {0}"
    )]
    NoRange(YoungLaplaceError),
    #[error("the Young-Laplace solver failed at V* = {v_star:e}, S* = {s_star:e}: {error}")]
    Solve {
        v_star: f64,
        s_star: f64,
        error: YoungLaplaceError,
    },
}

/// A table's nodes: volumes uniform in ln V* from [`V_STAR_MIN`], gaps uniform in g.
struct Axes {
    family: Family,
    pair: Pair,
    ln_first: f64,
    per_ln_v: f64,
    volumes: usize,
    gaps: usize,
}

impl Axes {
    fn new(family: Family, v_star_max: f64, volumes: usize, gaps: usize) -> Axes {
        let (ln_first, ln_last) = (V_STAR_MIN.ln(), v_star_max.ln());
        Axes {
            family,
            pair: family.unit_pair(),
            ln_first,
            per_ln_v: (volumes - 1) as f64 / (ln_last - ln_first),
            volumes,
            gaps,
        }
    }

    /// V* at volume node `u` (fractional between nodes).
    fn v_at(&self, u: f64) -> f64 {
        (self.ln_first + u / self.per_ln_v).exp()
    }

    /// g at gap node `y`.
    fn g_at(&self, y: f64) -> f64 {
        y / (self.gaps - 1) as f64
    }

    /// The solver's rupture gap and forces of volume node `u` at the g nodes (or between them,
    /// at `offset` 0.5).
    fn column(&self, u: f64, offset: f64) -> Result<(f64, Vec<f64>), TableError> {
        let v_star = self.v_at(u);
        let failed = |s_star: f64| {
            move |error| TableError::Solve {
                v_star,
                s_star,
                error,
            }
        };
        let branch = Branch::solve(&self.pair, v_star).map_err(failed(0.0))?;
        let s_rup = branch.rupture_gap();
        let count = if offset == 0.0 {
            self.gaps
        } else {
            self.gaps - 1
        };
        let forces = (0..count)
            .map(|k| {
                let s_star = gap_at(self.g_at(k as f64 + offset), s_rup, depth(v_star));
                branch.force(s_star, 1.0).map_err(failed(s_star))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok((s_rup, forces))
    }
}

/// The immersion depth that scales the gap axis near contact, in units of r_1.
#[inline]
fn depth(v_star: f64) -> f64 {
    (v_star * (0.5 / std::f64::consts::PI)).sqrt()
}

/// The gap at g on the gap axis of a bridge with this rupture gap and depth.
fn gap_at(g: f64, s_rup: f64, depth: f64) -> f64 {
    if g <= 0.0 {
        return s_rup;
    }
    (depth * ((1.0 - g * g) * (s_rup / depth).ln_1p()).exp_m1()).min(s_rup)
}

/// The cubic through `f` at nodes -1, 0, 1, 2 as coefficients of 1, t, t^2, t^3: a cell's
/// four-point Lagrange cubic, evaluated by Horner's scheme without its weights.
fn cubic_coefficients(f: &[f64]) -> [f64; 4] {
    [
        f[1],
        -f[0] / 3.0 - 0.5 * f[1] + f[2] - f[3] / 6.0,
        0.5 * (f[0] + f[2]) - f[1],
        (f[3] - f[0]) / 6.0 + 0.5 * (f[1] - f[2]),
    ]
}

/// Four-point Lagrange weights at `t` in [0, 1] between the second and third of nodes at
/// -1, 0, 1, 2.
#[inline]
fn weights(t: f64) -> [f64; 4] {
    let (tp, tm, tmm) = (t + 1.0, t - 1.0, t - 2.0);
    [
        -t * tm * tmm * (1.0 / 6.0),
        tp * tm * tmm * 0.5,
        -tp * t * tmm * 0.5,
        tp * t * tm * (1.0 / 6.0),
    ]
}

/// The values of `nodes` with a ghost node at each end, extrapolated by the cubic through the
/// four nodes nearest that end.
fn padded(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let ghost = |a: f64, b: f64, c: f64, d: f64| 4.0 * a - 6.0 * b + 4.0 * c - d;
    let mut out = Vec::with_capacity(n + 2);
    out.push(ghost(nodes[0], nodes[1], nodes[2], nodes[3]));
    out.extend_from_slice(nodes);
    out.push(ghost(
        nodes[n - 1],
        nodes[n - 2],
        nodes[n - 3],
        nodes[n - 4],
    ));
    out
}

/// One family's force and rupture gap over (ln V*, g).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForceTable {
    pub family: Family,
    /// ln V* of the first volume node, and nodes per unit of ln V*.
    ln_v_first: f64,
    per_ln_v: f64,
    volumes: usize,
    gaps: usize,
    /// S_rup / r_1, 1 / d and 1 / ln(1 + S_rup / d) at the volume nodes, with ghosts.
    rupture: Vec<f64>,
    inv_depth: Vec<f64>,
    inv_span: Vec<f64>,
    /// F / (sigma r_1) along g: per volume node (ghosts included) and g cell, the coefficients
    /// of the cell's cubic in its own coordinate (nodes with ghosts on both axes behind them).
    force: Vec<f64>,
    /// The largest V* covered.
    pub v_star_max: f64,
    error: f64,
    /// (V*, S*) where the error was found.
    worst: (f64, f64),
    /// Per volume cell: whether a check in it missed [`TARGET_ERROR`].
    off_target: Vec<bool>,
}

impl ForceTable {
    /// Tabulates `family` within [`TARGET_ERROR`] where the solver allows it, refining up to
    /// `REFINEMENTS` times; the bound reached is [`ForceTable::error`].
    pub fn build(family: Family) -> Result<ForceTable, TableError> {
        let v_star_max = largest_volume(&family)?;
        let (mut volumes, mut gaps) = FIRST_NODES;
        let mut table = ForceTable::tabulate(family, v_star_max, volumes, gaps)?;
        for _ in 0..REFINEMENTS {
            if table.error <= TARGET_ERROR {
                break;
            }
            volumes = 2 * volumes - 1;
            gaps = 2 * gaps - 1;
            table = ForceTable::tabulate(family, v_star_max, volumes, gaps)?;
        }
        Ok(table)
    }

    /// The largest relative deviation from the solver found at the cells' centres, of the
    /// force or of the rupture gap.
    pub fn error(&self) -> f64 {
        self.error
    }

    /// The family's table from `cache` when it holds one of this version, else built and left
    /// there.
    pub fn cached(family: Family, cache: Option<&Path>) -> Result<ForceTable, TableError> {
        through_cache(
            cache.map(|dir| dir.join(family.cache_name())),
            |t: &ForceTable| t.family == family,
            || ForceTable::build(family),
        )
    }

    /// Whether the table is within [`TARGET_ERROR`]. One that is not is still used (its
    /// error is stated), but the law reports its bridges as outside its fit.
    pub fn meets_target(&self) -> bool {
        self.error <= TARGET_ERROR
    }

    /// Whether the volume cell of `v_star` met [`TARGET_ERROR`] at every check in it (false
    /// outside the table).
    pub fn meets_target_at(&self, v_star: f64) -> bool {
        self.volume_cell(v_star)
            .is_some_and(|(cell, _)| !self.off_target[cell])
    }

    /// Where [`ForceTable::error`] was found: (V*, S / r_1).
    pub fn worst(&self) -> (f64, f64) {
        self.worst
    }

    /// Nodes along the volume and the gap axis.
    pub fn nodes(&self) -> (usize, usize) {
        (self.volumes, self.gaps)
    }

    fn tabulate(
        family: Family,
        v_star_max: f64,
        volumes: usize,
        gaps: usize,
    ) -> Result<ForceTable, TableError> {
        let axes = Axes::new(family, v_star_max, volumes, gaps);
        let nodes = (0..volumes)
            .into_par_iter()
            .map(|i| axes.column(i as f64, 0.0))
            .collect::<Result<Vec<_>, _>>()?;
        let mut table = ForceTable::from_nodes(&axes, v_star_max, &nodes);
        table.bound(&axes)?;
        Ok(table)
    }

    /// The table of the solver's `nodes` (one column per volume): each axis padded with its
    /// ghost nodes, the forces stored volume-major.
    fn from_nodes(axes: &Axes, v_star_max: f64, nodes: &[(f64, Vec<f64>)]) -> ForceTable {
        let (volumes, gaps) = (axes.volumes, axes.gaps);
        let rupture = padded(&nodes.iter().map(|(s, _)| *s).collect::<Vec<_>>());
        let inv_depth = padded(
            &(0..volumes)
                .map(|i| 1.0 / depth(axes.v_at(i as f64)))
                .collect::<Vec<_>>(),
        );
        let inv_span = padded(
            &nodes
                .iter()
                .enumerate()
                .map(|(i, (s, _))| 1.0 / (s / depth(axes.v_at(i as f64))).ln_1p())
                .collect::<Vec<_>>(),
        );
        let padded_columns: Vec<Vec<f64>> = nodes.iter().map(|(_, f)| padded(f)).collect();
        let mut force = Vec::with_capacity((volumes + 2) * (gaps + 2));
        for k in 0..gaps + 2 {
            let along: Vec<f64> = padded_columns.iter().map(|c| c[k]).collect();
            force.extend(padded(&along));
        }
        // Stored gap-major above; per volume row, each g cell's cubic from its four nodes.
        let row = |i: usize| -> Vec<f64> {
            (0..gaps + 2)
                .map(|k| force[k * (volumes + 2) + i])
                .collect()
        };
        let cubics: Vec<f64> = (0..volumes + 2)
            .flat_map(|i| {
                let nodes = row(i);
                (0..gaps - 1)
                    .flat_map(|k| cubic_coefficients(&nodes[k..k + 4]))
                    .collect::<Vec<_>>()
            })
            .collect();
        ForceTable {
            family: axes.family,
            ln_v_first: axes.ln_first,
            per_ln_v: axes.per_ln_v,
            volumes,
            gaps,
            rupture,
            inv_depth,
            inv_span,
            force: cubics,
            v_star_max,
            error: 0.0,
            worst: (0.0, 0.0),
            off_target: Vec::new(),
        }
    }

    /// The error bound against the solver: the force and the rupture gap at every cell's
    /// centre, and the rupture gap at the quarters of the volume cells too (where the solver's
    /// fold jumps, a POM sphere on steel near V* = 1.5e-3, the worst of a cell lies off its
    /// centre). Marks the cells off the target.
    fn bound(&mut self, axes: &Axes) -> Result<(), TableError> {
        let volumes = axes.volumes;
        let centres = (0..volumes - 1)
            .into_par_iter()
            .map(|i| axes.column(i as f64 + 0.5, 0.5))
            .collect::<Result<Vec<_>, _>>()?;
        // A quarter the solver does not resolve has no reference to compare with: left out.
        let quarters: Vec<(usize, f64, f64)> = (0..2 * (volumes - 1))
            .into_par_iter()
            .filter_map(|q| {
                let cell = q / 2;
                let v_star = axes.v_at(cell as f64 + if q % 2 == 0 { 0.25 } else { 0.75 });
                Branch::solve(&axes.pair, v_star)
                    .ok()
                    .map(|b| (cell, v_star, b.rupture_gap()))
            })
            .collect();
        // A point the table cannot evaluate counts as an infinite error.
        let relative = |a: Option<f64>, b: f64| a.map_or(f64::INFINITY, |a| ((a - b) / b).abs());
        let mut worst = (0.0, f64::NAN, f64::NAN);
        let mut off_target = vec![false; volumes - 1];
        let mut see = |cell: usize, e: f64, v_star: f64, s_star: f64| {
            if e.is_nan() || e > TARGET_ERROR {
                off_target[cell] = true;
            }
            if e > worst.0 || e.is_nan() {
                worst = (if e.is_nan() { f64::INFINITY } else { e }, v_star, s_star);
            }
        };
        for &(cell, v_star, s_rup) in &quarters {
            see(
                cell,
                relative(self.rupture_gap(v_star), s_rup),
                v_star,
                s_rup,
            );
        }
        for (i, (s_rup, forces)) in centres.iter().enumerate() {
            let v_star = axes.v_at(i as f64 + 0.5);
            see(
                i,
                relative(self.rupture_gap(v_star), *s_rup),
                v_star,
                *s_rup,
            );
            for (k, f) in forces.iter().enumerate() {
                let s_star = gap_at(axes.g_at(k as f64 + 0.5), *s_rup, depth(v_star));
                see(i, relative(self.force(v_star, s_star), *f), v_star, s_star);
            }
        }
        (self.error, self.worst) = (worst.0, (worst.1, worst.2));
        self.off_target = off_target;
        Ok(())
    }

    /// The volume cell of `v_star` and the weights within it, `None` outside the table.
    #[inline]
    fn volume_cell(&self, v_star: f64) -> Option<(usize, [f64; 4])> {
        let u = (v_star.ln() - self.ln_v_first) * self.per_ln_v;
        let last = (self.volumes - 1) as f64;
        // The last node is the largest volume the solver resolved: a hair beyond it, rounding.
        if !(u >= 0.0 && u <= last * (1.0 + 1e-12)) {
            return None;
        }
        let cell = (u as usize).min(self.volumes - 2);
        Some((cell, weights(u.min(last) - cell as f64)))
    }

    #[inline]
    fn along_volume(values: &[f64], cell: usize, w: &[f64; 4]) -> f64 {
        let r = &values[cell..cell + 4];
        w[0] * r[0] + w[1] * r[1] + w[2] * r[2] + w[3] * r[3]
    }

    /// S_rup / r_1 of a bridge of `v_star`, `None` outside the table.
    pub fn rupture_gap(&self, v_star: f64) -> Option<f64> {
        let (cell, w) = self.volume_cell(v_star)?;
        Some(ForceTable::along_volume(&self.rupture, cell, &w))
    }

    /// Where a bridge of `v_star` lies on the volume axis, `None` outside the table's volumes.
    #[inline]
    pub fn on_volume(&self, v_star: f64) -> Option<OnVolume> {
        let (cell, weights) = self.volume_cell(v_star)?;
        Some(OnVolume {
            cell: cell as u32,
            weights,
            per_gap: ForceTable::along_volume(&self.inv_depth, cell, &weights),
            inv_span: ForceTable::along_volume(&self.inv_span, cell, &weights),
        })
    }

    /// F / (sigma r_1) of a bridge of `v_star` at the gap `s_star` = S / r_1 (at contact for
    /// `s_star <= 0`, at the fold past the rupture gap), `None` outside the table's volumes.
    pub fn force(&self, v_star: f64, s_star: f64) -> Option<f64> {
        self.on_volume(v_star).map(|at| self.force_on(&at, s_star))
    }

    /// F / (sigma r_1) of the bridge `at` at the gap `gap`, in the unit of `at`'s gap scale.
    #[inline]
    pub fn force_on(&self, at: &OnVolume, gap: f64) -> f64 {
        let g = if gap > 0.0 {
            // ln(1 + x) rather than ln_1p(x): rounding 1 + x moves zeta by about 1e-16, far
            // below the table's error, and the library's ln is the faster.
            let zeta = (1.0 + gap * at.per_gap).ln() * at.inv_span;
            (1.0 - zeta).max(0.0).sqrt()
        } else {
            1.0
        };
        let y = g * (self.gaps - 1) as f64;
        let cell = (y as usize).min(self.gaps - 2);
        let t = y - cell as f64;
        let stride = 4 * (self.gaps - 1);
        // The four volume rows' cubics of this g cell, one bounds check for all.
        let block = &self.force[at.cell as usize * stride + 4 * cell..][..3 * stride + 4];
        let mut sum = 0.0;
        for (a, wa) in at.weights.iter().enumerate() {
            let c = &block[a * stride..a * stride + 4];
            sum += wa * (c[0] + t * (c[1] + t * (c[2] + t * c[3])));
        }
        sum
    }
}

/// A bridge's place on its family's volume axis, which its fixed volume keeps over its life:
/// the volume cell, the weights within it, and the gap axis's scales interpolated there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OnVolume {
    cell: u32,
    weights: [f64; 4],
    /// 1 / d per unit of the gap, and 1 / ln(1 + S_rup / d).
    per_gap: f64,
    inv_span: f64,
}

/// A bridge of [`YoungLaplace`] ([`VolumeTerms::Table`]): its family's table, its place on the
/// volume axis with the gap in metres, and r_1, which scales the table's force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableCell {
    table: u32,
    at: OnVolume,
    r_1: f64,
}

/// The capillary law `young-laplace`: the exact static force from the tables of the families a
/// scene holds. A bridge outside them (another family, a family the solver could not
/// tabulate, or a volume beyond a table) gets Rabinovich's force, and
/// [`CapillaryLaw::in_fit_range`] says so, so that engines warn; so does a bridge of a family
/// whose table misses its error target.
#[derive(Clone, Debug, PartialEq)]
pub struct YoungLaplace {
    tables: Arc<[ForceTable]>,
    failed: Arc<[(Family, TableError)]>,
}

/// No tables: every bridge falls back.
impl Default for YoungLaplace {
    fn default() -> Self {
        YoungLaplace {
            tables: Arc::from(Vec::new()),
            failed: Arc::from(Vec::new()),
        }
    }
}

impl YoungLaplace {
    /// The tables of `families` from [`cache_dir`], building those it lacks.
    pub fn build(families: &[Family]) -> YoungLaplace {
        YoungLaplace::build_in(families, cache_dir().as_deref())
    }

    /// Tabulates each of `families` (repeats once), in parallel, through the cache `cache`.
    /// A family the solver cannot tabulate is left out ([`YoungLaplace::failures`]).
    pub fn build_in(families: &[Family], cache: Option<&Path>) -> YoungLaplace {
        let mut distinct: Vec<Family> = Vec::new();
        for f in families {
            if !distinct.contains(f) {
                distinct.push(*f);
            }
        }
        let built: Vec<(Family, Result<ForceTable, TableError>)> = distinct
            .into_par_iter()
            .map(|f| (f, ForceTable::cached(f, cache)))
            .collect();
        let (mut tables, mut failed) = (Vec::new(), Vec::new());
        for (family, result) in built {
            match result {
                Ok(table) => tables.push(table),
                Err(e) => failed.push((family, e)),
            }
        }
        YoungLaplace {
            tables: tables.into(),
            failed: failed.into(),
        }
    }

    /// [`YoungLaplace::build`] for callers that need every family: the first that the solver
    /// cannot tabulate is the error.
    pub fn build_every(families: &[Family]) -> Result<YoungLaplace, TableError> {
        let law = YoungLaplace::build(families);
        match law.failed.first() {
            Some((_, e)) => Err(e.clone()),
            None => Ok(law),
        }
    }

    /// The families the solver could not tabulate, and why.
    pub fn failures(&self) -> &[(Family, TableError)] {
        &self.failed
    }

    pub fn tables(&self) -> &[ForceTable] {
        &self.tables
    }

    /// The static rupture gap of `pair`'s bridge of `volume` \[m\] from its family's table,
    /// `None` without one or beyond its volumes.
    pub fn rupture_gap(&self, pair: &Pair, volume: f64) -> Option<f64> {
        let (k, v_star, r_1) = self.table_of(pair, volume)?;
        self.tables[k]
            .rupture_gap(v_star)
            .map(|s_star| s_star * r_1)
    }

    /// A bound on [`YoungLaplace::rupture_gap`] of any bridge of `volume` or less in these
    /// tables, whatever the radii (S_rup / V^(1/3) does not depend on them): its largest value
    /// at the tables' volume nodes, raised by a tenth for the cubics between nodes.
    pub fn rupture_gap_bound(&self, volume: f64) -> f64 {
        let per_cbrt_volume = self
            .tables
            .iter()
            .map(|t| {
                let nodes = &t.rupture[1..=t.volumes];
                nodes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| s / (t.ln_v_first + i as f64 / t.per_ln_v).exp().cbrt())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        1.1 * per_cbrt_volume * volume.max(0.0).cbrt()
    }

    /// The index of the table of `pair`'s family, with the bridge's V* in it and r_1; `None`
    /// without one.
    #[inline]
    fn table_of(&self, pair: &Pair, volume: f64) -> Option<(usize, f64, f64)> {
        let (family, r_1) = Family::of(pair);
        let k = self.tables.iter().position(|t| t.family == family)?;
        Some((k, volume / (r_1 * r_1 * r_1), r_1))
    }
}

impl CapillaryLaw for YoungLaplace {
    fn volume_terms(&self, pair: &Pair, volume: f64) -> VolumeTerms {
        let Some((k, v_star, r_1)) = self.table_of(pair, volume) else {
            return VolumeTerms::None;
        };
        match self.tables[k].on_volume(v_star) {
            Some(at) => VolumeTerms::Table(TableCell {
                table: k as u32,
                at: OnVolume {
                    per_gap: at.per_gap / r_1,
                    ..at
                },
                r_1,
            }),
            None => VolumeTerms::None,
        }
    }

    /// A bridge outside the tables ([`VolumeTerms::None`]) gets Rabinovich's force.
    #[inline]
    fn force_with(
        &self,
        pair: &Pair,
        constants: &PairConstants,
        terms: &VolumeTerms,
        volume: f64,
        gap: f64,
        sigma: f64,
    ) -> f64 {
        match terms {
            VolumeTerms::Table(c) if sigma.is_finite() => {
                sigma * c.r_1 * self.tables[c.table as usize].force_on(&c.at, gap)
            }
            _ => Rabinovich { small_gap: false }.force_with(
                pair,
                constants,
                &VolumeTerms::None,
                volume,
                gap,
                sigma,
            ),
        }
    }

    /// False outside the tables, and in a volume cell where the table misses [`TARGET_ERROR`].
    fn in_fit_range(&self, pair: &Pair, volume: f64) -> bool {
        self.table_of(pair, volume)
            .is_some_and(|(k, v_star, _)| self.tables[k].meets_target_at(v_star))
    }
}

/// The largest V* tabulated: [`V_STAR_MAX`], or [`EDGE_MARGIN`] times the largest volume whose
/// whole stable branch the solver resolves (found to 0.1 % in ln V*). Towards that edge the
/// contact lines near a sphere's equator or the meniscus turns convex, and the force and the
/// rupture gap bend too sharply for the table's cells.
fn largest_volume(family: &Family) -> Result<f64, TableError> {
    let pair = family.unit_pair();
    let solves = |v: f64| Branch::solve(&pair, v);
    solves(V_STAR_MIN).map_err(TableError::NoRange)?;
    if solves(V_STAR_MAX).is_ok() {
        return Ok(V_STAR_MAX);
    }
    let (mut good, mut bad) = (V_STAR_MIN.ln(), V_STAR_MAX.ln());
    while bad - good > 1e-3 {
        let mid = 0.5 * (good + bad);
        if solves(mid.exp()).is_ok() {
            good = mid;
        } else {
            bad = mid;
        }
    }
    Ok(EDGE_MARGIN * good.exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lagrange_weights_and_a_cells_coefficients_reproduce_cubics() {
        let cubic = |x: f64| 0.3 - 1.2 * x + 0.7 * x * x - 0.25 * x * x * x;
        for t in [0.0, 0.13, 0.5, 0.99, 1.0] {
            let w = weights(t);
            let at = w[0] * cubic(-1.0) + w[1] * cubic(0.0) + w[2] * cubic(1.0) + w[3] * cubic(2.0);
            assert!((at - cubic(t)).abs() < 1e-14, "t = {t}");
        }
        let c = cubic_coefficients(&[-1.0, 0.0, 1.0, 2.0].map(cubic));
        for t in [0.0, 0.13, 0.5, 0.99, 1.0] {
            let at = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
            assert!((at - cubic(t)).abs() < 1e-14, "t = {t}");
        }
        let ends = padded(&[0.0, 1.0, 8.0, 27.0, 64.0]);
        assert!((ends[0] + 1.0).abs() < 1e-12 && (ends[6] - 125.0).abs() < 1e-9);
    }

    #[test]
    fn a_cached_table_is_read_back_whole_and_a_damaged_one_rebuilt() {
        let dir = std::env::temp_dir().join(format!("wetdem-tables-{}", std::process::id()));
        let family = Family::of(&Pair::spheres(1.0, 1.0, 0.26, 0.26)).0;
        let built = ForceTable::cached(family, Some(&dir)).unwrap();
        let file = dir.join(family.cache_name());
        assert!(file.is_file());
        assert_eq!(ForceTable::cached(family, Some(&dir)).unwrap(), built);
        std::fs::write(&file, b"not a table").unwrap();
        assert_eq!(ForceTable::cached(family, Some(&dir)).unwrap(), built);
        assert_ne!(std::fs::read(&file).unwrap(), b"not a table");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn either_order_of_a_pair_finds_the_same_family_and_scale() {
        let (a, ra) = Family::of(&Pair::spheres(0.0035, 0.0025, 0.7, 0.2));
        let (b, rb) = Family::of(&Pair::spheres(0.0025, 0.0035, 0.2, 0.7));
        assert_eq!((a, ra), (b, rb));
        assert_eq!(ra, 0.0025);
        assert_eq!(a.theta_1, 0.2);
        let (c, _) = Family::of(&Pair::spheres(0.002, 0.002, 0.7, 0.2));
        let (d, _) = Family::of(&Pair::spheres(0.002, 0.002, 0.2, 0.7));
        assert_eq!(c, d);
    }
}
