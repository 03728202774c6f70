//! How a rupturing bridge splits its liquid (validation/models.md section 6): partner i gets `T_i V`.
//!
//! T_i comes from the bridge's shape at the rupture gap, a parabola y(x) = a x^2 + b x + c from
//! the contact line on i (x = 0) to the one on j (x = d_lb), split at its vertex (the neck). The
//! six equations reduce to two unknowns, the filling angles beta_i and beta_j: the contact
//! points and cap heights follow from them, the two contact angles fix the slopes at both ends
//! (b and a), and what is left is that the parabola reach the contact point on j
//! (height) and hold the bridge's volume. Both are solved by bracketed Brent iterations: the
//! height for beta_j at a given beta_i, the volume for beta_i; a solve that cannot bracket or
//! verify its root returns an error.
//!
//! Partners: a sphere (radius `ratio r_i`); a large wall, whose bridge has the shape of one
//! between two equal spheres (the wall as a sphere of radius r_i) with no cap on the wall side;
//! a wire, the second sphere of radius `ratio r_i` (the wire radius), again with no cap
//! subtracted on its side. The rupture gap is the default rupture law's for that pair.
//!
//! At run time T_i comes from [`TransferTables`]: tables over V* in [0, 0.5], interpolated
//! linearly, at radius-ratio nodes interpolated by cubic Lagrange, built when first needed.
//!
//! The law `young-laplace` ([`TransferLaw`]) tabulates instead the exact split: the liquid on
//! each side of the neck of the Young-Laplace bridge at its own rupture gap ([`exact_split`]).

use super::numeric::brent_root;
use super::tables::{cache_dir, through_cache, TABLE_VERSION};
use super::young_laplace::Branch;
use super::{Pair, Rupture};
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum TransferPartner {
    Sphere,
    LargeWall,
    Wire,
}

/// What a transfer ratio depends on besides V*.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransferShape {
    pub partner: TransferPartner,
    /// r_j / r_i for a sphere, r_wire / r_i for a wire; ignored for a large wall.
    pub ratio: f64,
    /// Contact angles on i and on j (the wall's or the wire's), rad.
    pub theta_i: f64,
    pub theta_j: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransferError {
    #[error("invalid transfer-ratio input: {0}")]
    InvalidInput(String),
    #[error("transfer ratio not solved: {0}")]
    NoSolution(String),
}

/// Where the split of a rupturing bridge comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TransferLaw {
    /// The paper's parabola at the default rupture law's gap.
    #[default]
    Parabola,
    /// The exact bridge at its fold, split at its neck.
    YoungLaplace,
}

super::named!(
    TransferLaw,
    "transfer law",
    [
        ("parabola", TransferLaw::Parabola),
        ("young-laplace", TransferLaw::YoungLaplace),
    ]
);

/// T_i of the exact bridge of `v_star` at its rupture gap: the liquid between i and the neck
/// plane over the whole (a wire is a sphere of its radius, as in the parabola's construction).
pub fn exact_split(shape: &TransferShape, v_star: f64) -> Result<f64, TransferError> {
    shape.validate()?;
    let pair = match shape.partner {
        TransferPartner::Sphere | TransferPartner::Wire => {
            Pair::spheres(1.0, shape.ratio, shape.theta_i, shape.theta_j)
        }
        TransferPartner::LargeWall => Pair::wall(1.0, shape.theta_i, shape.theta_j),
    };
    let volume = v_star * shape.r_h(1.0).powi(3);
    let m = Branch::solve(&pair, volume)
        .and_then(|b| b.meniscus_at(b.rupture_gap(), 1.0))
        .map_err(|e| TransferError::NoSolution(format!("exact split at V* = {v_star:e}: {e}")))?;
    Ok(m.volume_side_1 / (m.volume_side_1 + m.volume_side_2))
}

/// The largest V* a table covers; beyond it lookups are clamped.
pub const TABLE_V_STAR_MAX: f64 = 0.5;
/// The V* at which the table's first node (V* = 0) is evaluated: the shape has a limit there
/// but the equations degenerate at exactly zero volume.
const V_STAR_LIMIT: f64 = 1e-9;

impl TransferShape {
    /// A particle of contact angle `theta_i` on a wall of `theta_w`, both in radians (a large
    /// wall has no radius ratio).
    pub fn large_wall(theta_i: f64, theta_w: f64) -> TransferShape {
        TransferShape {
            partner: TransferPartner::LargeWall,
            ratio: 1.0,
            theta_i,
            theta_j: theta_w,
        }
    }

    /// The R_h that `V*` refers to, given particle i's radius: the pair's for a sphere or a
    /// wire (the wire is the second sphere of the transfer geometry), `r_i` for a large wall.
    pub fn r_h(&self, r_i: f64) -> f64 {
        match self.partner {
            TransferPartner::Sphere | TransferPartner::Wire => {
                2.0 * r_i * self.ratio / (1.0 + self.ratio)
            }
            TransferPartner::LargeWall => r_i,
        }
    }

    fn validate(&self) -> Result<(), TransferError> {
        let bad = |m: String| Err(TransferError::InvalidInput(m));
        if self.partner != TransferPartner::LargeWall
            && !(self.ratio.is_finite() && self.ratio > 0.0)
        {
            return bad(format!(
                "radius ratio must be positive and finite, got {}",
                self.ratio
            ));
        }
        for (name, th) in [("theta_i", self.theta_i), ("theta_j", self.theta_j)] {
            if !(th.is_finite() && (0.0..FRAC_PI_2).contains(&th)) {
                return bad(format!(
                    "contact angle {name} must lie in [0, 90) deg, got {} deg",
                    th.to_degrees()
                ));
            }
        }
        Ok(())
    }

    /// The partner's radius in units of r_i, as the parabola sees it.
    fn r_j(&self) -> f64 {
        match self.partner {
            TransferPartner::LargeWall => 1.0,
            TransferPartner::Sphere | TransferPartner::Wire => self.ratio,
        }
    }

    /// The pair whose rupture law gives the split gap (r_i = 1).
    fn pair(&self) -> Pair {
        match self.partner {
            TransferPartner::LargeWall => Pair::wall(1.0, self.theta_i, self.theta_j),
            TransferPartner::Sphere | TransferPartner::Wire => {
                Pair::spheres(1.0, self.ratio, self.theta_i, self.theta_j)
            }
        }
    }
}

/// The parabola between the two contact lines for given filling angles (r_i = 1).
struct Parabola {
    a: f64,
    b: f64,
    c: f64,
    length: f64,
    /// How far the parabola misses the contact point on j (zero when solved).
    height_miss: f64,
    cap_i: f64,
    cap_j: f64,
}

impl Parabola {
    fn new(shape: &TransferShape, gap: f64, beta_i: f64, beta_j: f64) -> Parabola {
        let r_j = shape.r_j();
        let (c, d_i) = (beta_i.sin(), 1.0 - beta_i.cos());
        let (y_l, d_j) = (r_j * beta_j.sin(), r_j * (1.0 - beta_j.cos()));
        let length = d_i + d_j + gap;
        // Slopes from the contact angles: th_i = pi/2 + atan(y'(0)) - beta_i,
        // th_j = pi/2 - atan(y'(d_lb)) - beta_j.
        let b = (shape.theta_i + beta_i - FRAC_PI_2).tan();
        let slope_end = (FRAC_PI_2 - shape.theta_j - beta_j).tan();
        let a = (slope_end - b) / (2.0 * length);
        let height_miss = 0.5 * (slope_end + b) * length + c - y_l;
        let cap = |y: f64, d: f64| PI / 6.0 * (3.0 * y * y * d + d * d * d);
        let cap_j = match shape.partner {
            TransferPartner::Sphere => cap(y_l, d_j),
            TransferPartner::LargeWall | TransferPartner::Wire => 0.0,
        };
        Parabola {
            a,
            b,
            c,
            length,
            height_miss,
            cap_i: cap(c, d_i),
            cap_j,
        }
    }

    /// pi times the integral of y^2 from 0 to x.
    fn swept(&self, x: f64) -> f64 {
        let (a, b, c) = (self.a, self.b, self.c);
        PI * x
            * (c * c
                + x * (b * c
                    + x * ((b * b + 2.0 * a * c) / 3.0 + x * (a * b / 2.0 + x * a * a / 5.0))))
    }

    /// Where the profile is narrowest: the vertex, or an end when the vertex lies outside.
    fn neck(&self) -> f64 {
        if self.a > 0.0 {
            (-self.b / (2.0 * self.a)).clamp(0.0, self.length)
        } else if self.b >= 0.0 {
            0.0
        } else {
            self.length
        }
    }

    /// A bridge shape only if the parabola stays off the axis.
    fn is_bridge(&self) -> bool {
        let x = self.neck();
        self.c + x * (self.b + x * self.a) > 0.0
    }

    /// The liquid on each side of the neck.
    fn volumes(&self) -> (f64, f64) {
        let left = self.swept(self.neck());
        let total = self.swept(self.length);
        (left - self.cap_i, total - left - self.cap_j)
    }
}

/// The filling angle on j at which the parabola from beta_i reaches j's contact point.
fn beta_j_for(shape: &TransferShape, gap: f64, beta_i: f64) -> Option<f64> {
    let miss = |beta_j: f64| Parabola::new(shape, gap, beta_i, beta_j).height_miss;
    let (lo, hi) = (1e-12, FRAC_PI_2);
    let (f_lo, f_hi) = (miss(lo), miss(hi));
    let (beta_j, f) = brent_root(miss, lo, hi, f_lo, f_hi, 1e-15, 300)?;
    (f.abs() <= 1e-12 * (1.0 + shape.r_j())).then_some(beta_j)
}

/// T_i by the direct solve of the six equations at the rupture gap of the default rupture law.
pub fn transfer_ratio(shape: &TransferShape, v_star: f64) -> Result<f64, TransferError> {
    shape.validate()?;
    if !(v_star.is_finite() && v_star > 0.0) {
        return Err(TransferError::InvalidInput(format!(
            "V* must be positive and finite, got {v_star}"
        )));
    }
    let pair = shape.pair();
    let volume = v_star * pair.r_h().powi(3);
    let gap = Rupture::default().gap(&pair, volume, 0.0);
    let no = |m: &str| TransferError::NoSolution(format!("{shape:?}, V* = {v_star}: {m}"));
    // None where the parabola would cross the axis: no bridge has that shape.
    let excess = |beta_i: f64| -> Option<f64> {
        let beta_j = beta_j_for(shape, gap, beta_i)?;
        let parabola = Parabola::new(shape, gap, beta_i, beta_j);
        let (v_i, v_j) = parabola.volumes();
        parabola.is_bridge().then_some(v_i + v_j - volume)
    };
    // The volume of the bridge shapes grows with the filling angle. Scan for the sign change,
    // resolving where the shapes start to exist, so that no bracket straddles two roots unseen.
    let mut scan: Vec<(f64, Option<f64>)> = (0..=60)
        .map(|k| 1e-6 * (FRAC_PI_2 / 1e-6f64).powf(k as f64 / 60.0))
        .map(|b| (b, excess(b)))
        .collect();
    if let Some(k) = scan
        .iter()
        .position(|(_, e)| e.is_some())
        .filter(|&k| k > 0)
    {
        let (mut invalid, mut valid) = (scan[k - 1].0, scan[k].0);
        for _ in 0..100 {
            let mid = 0.5 * (invalid + valid);
            if excess(mid).is_some() {
                valid = mid;
            } else {
                invalid = mid;
            }
        }
        scan.insert(k, (valid, excess(valid)));
    }
    let mut changes = scan.windows(2).filter_map(|w| match (w[0], w[1]) {
        ((a, Some(fa)), (b, Some(fb))) if fa < 0.0 && fb >= 0.0 => Some((a, fa, b, fb)),
        _ => None,
    });
    let (a, fa, b, fb) = changes
        .next()
        .ok_or_else(|| no("no parabolic bridge shape holds this volume at the rupture gap"))?;
    if changes.next().is_some() {
        return Err(no("more than one bridge shape holds this volume"));
    }
    let f = |beta: f64| excess(beta).unwrap_or(f64::NAN);
    let (beta_i, _) =
        brent_root(f, a, b, fa, fb, 1e-15, 300).ok_or_else(|| no("volume not converged"))?;
    let beta_j = beta_j_for(shape, gap, beta_i).ok_or_else(|| no("end point not converged"))?;
    let (v_i, v_j) = Parabola::new(shape, gap, beta_i, beta_j).volumes();
    if ((v_i + v_j) / volume - 1.0).abs() > 1e-9 || v_i < 0.0 || v_j < 0.0 {
        return Err(no(
            "volume not matched by a bridge with liquid on both sides",
        ));
    }
    Ok(v_i / (v_i + v_j))
}

/// A table needs both ends of its V* range.
fn check_points(points: usize) -> Result<(), TransferError> {
    if points < 2 {
        return Err(TransferError::InvalidInput(format!(
            "a transfer table needs at least 2 points, got {points}"
        )));
    }
    Ok(())
}

/// Node k of `points` over [0, 0.5]: equally spaced in (V*/0.5)^(1/4), because T_i rises
/// steeply from its small-volume limit (about as V*^(1/4)), so that linear interpolation errs
/// about equally everywhere.
fn node_v_star(k: usize, points: usize) -> f64 {
    TABLE_V_STAR_MAX * (k as f64 / (points - 1) as f64).powi(4)
}

/// T_i against V* over [0, 0.5], interpolated linearly in V* between its nodes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TransferTable {
    shape: TransferShape,
    values: Vec<f64>,
    smallest_solved: f64,
}

impl TransferTable {
    /// Solves T_i at `points` (>= 2) equally spaced V* in [0, 0.5]; the node at 0 holds the
    /// small-volume limit.
    pub fn build(shape: TransferShape, points: usize) -> Result<Self, TransferError> {
        check_points(points)?;
        let node = |k: usize| node_v_star(k, points).max(V_STAR_LIMIT);
        let solved: Vec<Result<f64, TransferError>> = (0..points)
            .map(|k| transfer_ratio(&shape, node(k)))
            .collect();
        let first = solved
            .iter()
            .position(|t| t.is_ok())
            .ok_or_else(|| solved[points - 1].clone().unwrap_err())?;
        let mut smallest_solved = node(first);
        let mut values = Vec::with_capacity(points);
        if first > 0 {
            if let Err(e @ TransferError::InvalidInput(_)) = &solved[0] {
                return Err(e.clone());
            }
            // Small bridges with small contact angles have no parabolic shape at the rupture
            // gap: hold the value at the smallest V* that has one.
            let (mut lo, mut hi) = (node(first - 1), node(first));
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if transfer_ratio(&shape, mid).is_ok() {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            smallest_solved = hi;
            values.resize(first, transfer_ratio(&shape, hi)?);
        }
        for t in solved.into_iter().skip(first) {
            values.push(t?);
        }
        Ok(TransferTable {
            shape,
            values,
            smallest_solved,
        })
    }

    /// The exact split ([`exact_split`]) at the same nodes. A node the solver cannot resolve
    /// (beyond its range) holds the value of the nearest node it resolved, so a table never
    /// mixes the two constructions; none resolved is an error.
    pub fn build_exact(shape: TransferShape, points: usize) -> Result<Self, TransferError> {
        check_points(points)?;
        let node = |k: usize| node_v_star(k, points).max(V_STAR_LIMIT);
        let solved: Vec<Result<f64, TransferError>> =
            (0..points).map(|k| exact_split(&shape, node(k))).collect();
        let resolved: Vec<usize> = (0..points).filter(|&k| solved[k].is_ok()).collect();
        let Some(&first) = resolved.first() else {
            return Err(solved[points - 1].clone().unwrap_err());
        };
        let values = (0..points)
            .map(|k| {
                let nearest = *resolved
                    .iter()
                    .min_by_key(|&&n| n.abs_diff(k))
                    .expect("one node resolved");
                solved[nearest].clone().expect("a resolved node")
            })
            .collect();
        Ok(TransferTable {
            shape,
            values,
            smallest_solved: node(first),
        })
    }

    /// [`TransferTable::build_exact`]'s table from `cache` when it holds one of this version
    /// (one Young-Laplace branch per node is worth keeping between runs), else built and left
    /// there.
    pub fn cached_exact(
        shape: TransferShape,
        points: usize,
        cache: Option<&Path>,
    ) -> Result<Self, TransferError> {
        let name = format!(
            "exact-split-v{TABLE_VERSION}-{:?}-{:016x}-{:016x}-{:016x}-{points}.bin",
            shape.partner,
            shape.ratio.to_bits(),
            shape.theta_i.to_bits(),
            shape.theta_j.to_bits()
        );
        through_cache(
            cache.map(|dir| dir.join(name)),
            |t: &TransferTable| t.shape == shape && t.values.len() == points,
            || TransferTable::build_exact(shape, points),
        )
    }

    /// The smallest V* at which the table's construction has a solution; below it the table
    /// holds that value.
    pub fn smallest_solved(&self) -> f64 {
        self.smallest_solved
    }

    pub fn shape(&self) -> &TransferShape {
        &self.shape
    }

    /// Whether `v_star` lies inside the table (outside it [`lookup`](Self::lookup) clamps).
    pub fn covers(&self, v_star: f64) -> bool {
        (0.0..=TABLE_V_STAR_MAX).contains(&v_star)
    }

    /// T_i at `v_star`, linear in V* between nodes; V* outside [0, 0.5] (or NaN) is clamped.
    pub fn lookup(&self, v_star: f64) -> f64 {
        let points = self.values.len();
        let v = if v_star.is_nan() {
            0.0
        } else {
            v_star.clamp(0.0, TABLE_V_STAR_MAX)
        };
        let u = (v / TABLE_V_STAR_MAX).sqrt().sqrt() * (points - 1) as f64;
        let k = (u.floor() as usize).min(points - 2);
        let (v0, v1) = (node_v_star(k, points), node_v_star(k + 1, points));
        let w = ((v - v0) / (v1 - v0)).clamp(0.0, 1.0);
        self.values[k] + w * (self.values[k + 1] - self.values[k])
    }
}

/// Spacing of the radius-ratio nodes in ln(ratio): 16 nodes per doubling.
const RATIO_NODE_STEP: f64 = std::f64::consts::LN_2 / 16.0;

/// Which table: the partner kind, the ratio node (`k` for ratio `exp(k RATIO_NODE_STEP)`, 0 for
/// a large wall), the two angles' bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct TableKey {
    partner: TransferPartner,
    node: i64,
    theta_i: u64,
    theta_j: u64,
}

/// T_i for every shape a run meets, from [`TransferTable`]s built the first time a lookup needs
/// them. Radius ratios are tabulated too, at nodes `RATIO_NODE_STEP` apart in ln(ratio),
/// interpolated by cubic Lagrange over the four nearest nodes; a ratio on a node (equal
/// spheres) reads that node alone. A run with a continuous size distribution then builds a few
/// dozen tables per angle pair, not one per pair of sizes that ever ruptures.
#[derive(Debug, Default)]
pub struct TransferTables {
    points: usize,
    law: TransferLaw,
    tables: Mutex<HashMap<TableKey, Option<TransferTable>>>,
    /// Lookups at V* beyond [`TABLE_V_STAR_MAX`] (clamped to the table's end).
    beyond_range: AtomicUsize,
}

impl Clone for TransferTables {
    fn clone(&self) -> Self {
        TransferTables {
            points: self.points,
            law: self.law,
            tables: Mutex::new(self.lock().clone()),
            beyond_range: AtomicUsize::new(self.beyond_range.load(Ordering::Relaxed)),
        }
    }
}

impl TransferTables {
    /// Tables of `points` (>= 2) nodes in V*, none built yet.
    pub fn new(points: usize) -> Result<Self, TransferError> {
        check_points(points)?;
        Ok(TransferTables {
            points,
            ..TransferTables::default()
        })
    }

    /// The same tables built by `law`.
    pub fn with_law(self, law: TransferLaw) -> Self {
        TransferTables { law, ..self }
    }

    pub fn law(&self) -> TransferLaw {
        self.law
    }

    /// Nodes in V* of each table.
    pub fn points(&self) -> usize {
        self.points
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<TableKey, Option<TransferTable>>> {
        // A panic elsewhere cannot leave a half-built table in the map: insertion is its last step.
        self.tables.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// T_i of `shape` at `v_star` (clamped to [0, 0.5]); an error when a table it needs has no
    /// solution.
    pub fn ratio(&self, shape: &TransferShape, v_star: f64) -> Result<f64, TransferError> {
        shape.validate()?;
        if v_star > TABLE_V_STAR_MAX {
            self.beyond_range.fetch_add(1, Ordering::Relaxed);
        }
        let mut tables = self.lock();
        let mut at = |node: i64| -> Result<f64, TransferError> {
            let key = TableKey {
                partner: shape.partner,
                node,
                theta_i: shape.theta_i.to_bits(),
                theta_j: shape.theta_j.to_bits(),
            };
            let table = tables.entry(key).or_insert_with(|| {
                let ratio = (node as f64 * RATIO_NODE_STEP).exp();
                let shape = TransferShape { ratio, ..*shape };
                match self.law {
                    TransferLaw::Parabola => TransferTable::build(shape, self.points),
                    TransferLaw::YoungLaplace => {
                        TransferTable::cached_exact(shape, self.points, cache_dir().as_deref())
                    }
                }
                .ok()
            });
            table.as_ref().map(|t| t.lookup(v_star)).ok_or_else(|| {
                TransferError::NoSolution(format!(
                    "no transfer table for {:?} at radius ratio {:.6}",
                    shape.partner,
                    (node as f64 * RATIO_NODE_STEP).exp()
                ))
            })
        };
        if shape.partner == TransferPartner::LargeWall {
            return at(0);
        }
        let x = shape.ratio.ln() / RATIO_NODE_STEP;
        let nearest = x.round();
        if (x - nearest).abs() < 1e-9 {
            return at(nearest as i64);
        }
        let k = x.floor() as i64;
        let t = x - x.floor();
        let weights = [
            -t * (t - 1.0) * (t - 2.0) / 6.0,
            (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0,
            (t + 1.0) * t * (t - 1.0) / 6.0,
        ];
        let mut sum = 0.0;
        for (offset, w) in (-1..=2).zip(weights) {
            sum += w * at(k + offset)?;
        }
        Ok(sum)
    }

    /// How many tables have been built (or found to have no solution) so far.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many lookups asked for V* beyond the tables (answered with the value at 0.5).
    pub fn beyond_range(&self) -> usize {
        self.beyond_range.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    fn spheres(ratio: f64, th_i: f64, th_j: f64) -> TransferShape {
        TransferShape {
            partner: TransferPartner::Sphere,
            ratio,
            theta_i: deg(th_i),
            theta_j: deg(th_j),
        }
    }

    #[test]
    fn equal_partners_share_equally() {
        for (th, smallest) in [(0.0, 0.02), (10.0, 0.02), (40.0, 1e-6)] {
            for v in [smallest, 0.1, 0.3, 0.5] {
                let t = transfer_ratio(&spheres(1.0, th, th), v).unwrap();
                assert!((t - 0.5).abs() < 1e-12, "theta {th} V* {v}: {t}");
            }
        }
    }

    #[test]
    fn the_larger_sphere_gets_more_and_more_with_volume() {
        // T_i for i the larger sphere: r_j / r_i < 1.
        for th in [10.0, 40.0] {
            let mut by_ratio = Vec::new();
            for ratio in [1.0, 0.8, 0.5, 0.25] {
                let ts: Vec<f64> = [0.05, 0.1, 0.3, 0.5]
                    .iter()
                    .map(|&v| transfer_ratio(&spheres(ratio, th, th), v).unwrap())
                    .collect();
                if ratio < 1.0 {
                    assert!(
                        ts.windows(2).all(|w| w[1] > w[0]),
                        "theta {th} ratio {ratio}: {ts:?}"
                    );
                }
                by_ratio.push(ts);
            }
            for w in by_ratio.windows(2) {
                assert!(
                    w[0].iter().zip(&w[1]).all(|(a, b)| b > a),
                    "theta {th}: {by_ratio:?}"
                );
            }
        }
    }

    #[test]
    fn the_better_wetted_partner_gets_more() {
        for v in [0.05, 0.1, 0.4] {
            let t = transfer_ratio(&spheres(1.0, 10.0, 40.0), v).unwrap();
            assert!(t > 0.5, "V* {v}: {t}");
            let wall_wetter = TransferShape::large_wall(deg(40.0), deg(10.0));
            let wall_drier = TransferShape {
                theta_j: deg(50.0),
                ..wall_wetter
            };
            assert!(
                transfer_ratio(&wall_drier, v).unwrap() > transfer_ratio(&wall_wetter, v).unwrap()
            );
        }
    }

    #[test]
    fn a_drier_wall_or_a_wetter_particle_leaves_more_on_the_particle() {
        // The paper's Fig. 7c,d: T_i rises with theta_w and falls with theta_i, for a large wall and
        // for a wire alike.
        for partner in [TransferPartner::LargeWall, TransferPartner::Wire] {
            for v in [0.1, 0.3, 0.5] {
                let t = |th_i: f64, th_w: f64| {
                    transfer_ratio(
                        &TransferShape {
                            partner,
                            ratio: 0.2,
                            theta_i: deg(th_i),
                            theta_j: deg(th_w),
                        },
                        v,
                    )
                    .unwrap()
                };
                for th_i in [10.0, 40.0] {
                    let by_wall: Vec<f64> = [0.0, 10.0, 30.0, 50.0]
                        .iter()
                        .map(|&w| t(th_i, w))
                        .collect();
                    assert!(
                        by_wall.windows(2).all(|w| w[1] > w[0]),
                        "{partner:?} V* {v} theta_i {th_i}: {by_wall:?}"
                    );
                }
                assert!(t(10.0, 30.0) > t(40.0, 30.0));
            }
        }
    }

    /// The exact split: one half for a symmetric bridge, complementary shares for a bridge seen
    /// from either side, and a table that holds the solver's values at its nodes.
    #[test]
    fn the_exact_split_is_symmetric_and_tabulated_at_its_nodes() {
        for v in [0.01, 0.1] {
            let equal = exact_split(&spheres(1.0, 30.0, 30.0), v).unwrap();
            assert!((equal - 0.5).abs() < 1e-9, "{equal}");
            let (a, b) = (
                exact_split(&spheres(0.5, 10.0, 30.0), v).unwrap(),
                exact_split(&spheres(2.0, 30.0, 10.0), v).unwrap(),
            );
            assert!((a + b - 1.0).abs() < 1e-6, "{a} + {b}");
        }
        let shape = spheres(0.5, 40.0, 40.0);
        let table = TransferTable::build_exact(shape, 11).unwrap();
        for k in [3, 7] {
            let v = node_v_star(k, 11);
            // To rounding: the lookup finds the node through (V* / 0.5)^(1/4).
            assert!((table.lookup(v) - exact_split(&shape, v).unwrap()).abs() < 1e-12);
        }
        assert!("neck"
            .parse::<TransferLaw>()
            .unwrap_err()
            .to_string()
            .contains("young-laplace"));
        let dir = std::env::temp_dir().join(format!("wetdem-split-{}", std::process::id()));
        let kept = TransferTable::cached_exact(shape, 11, Some(&dir)).unwrap();
        assert_eq!(kept, table);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        assert_eq!(
            TransferTable::cached_exact(shape, 11, Some(&dir)).unwrap(),
            table
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn swapping_the_spheres_swaps_the_shares() {
        for v in [0.05, 0.2] {
            let a = spheres(0.5, 10.0, 30.0);
            let b = spheres(2.0, 30.0, 10.0);
            // Same bridge seen from the other side: V* is defined on R_h, which is symmetric.
            let (ta, tb) = (
                transfer_ratio(&a, v).unwrap(),
                transfer_ratio(&b, v).unwrap(),
            );
            assert!((ta + tb - 1.0).abs() < 1e-9, "{ta} + {tb}");
        }
    }

    #[test]
    fn table_error_shrinks_with_resolution() {
        let shape = spheres(0.5, 40.0, 40.0);
        let probes: Vec<f64> = (1..200).map(|k| 0.5 * (k as f64 + 0.37) / 200.0).collect();
        let exact: Vec<f64> = probes
            .iter()
            .map(|&v| transfer_ratio(&shape, v).unwrap())
            .collect();
        let error = |points| {
            let table = TransferTable::build(shape, points).unwrap();
            probes
                .iter()
                .zip(&exact)
                .map(|(&v, &t)| (table.lookup(v) - t).abs())
                .fold(0.0, f64::max)
        };
        let errors: Vec<f64> = [11, 41, 161].map(error).to_vec();
        assert!(
            errors[0] > 2.0 * errors[1] && errors[1] > 2.0 * errors[2],
            "{errors:?}"
        );
        assert!(errors[2] < 1e-3, "{errors:?}");
    }

    #[test]
    fn small_volumes_without_a_parabolic_shape_hold_the_first_solved_value() {
        let shape = spheres(0.5, 0.0, 0.0);
        assert!(matches!(
            transfer_ratio(&shape, 1e-4),
            Err(TransferError::NoSolution(_))
        ));
        let table = TransferTable::build(shape, 51).unwrap();
        let v0 = table.smallest_solved();
        assert!(v0 > 1e-4 && v0 < 0.01, "{v0}");
        let t0 = transfer_ratio(&shape, v0).unwrap();
        assert!((table.lookup(0.0) - t0).abs() < 1e-12);
        assert!(transfer_ratio(&shape, 0.999 * v0).is_err());
    }

    #[test]
    fn tables_are_built_once_and_equal_spheres_read_one_node() {
        let tables = TransferTables::new(21).unwrap();
        let equal = spheres(1.0, 10.0, 10.0);
        let t = tables.ratio(&equal, 0.3).unwrap();
        assert_eq!(t, TransferTable::build(equal, 21).unwrap().lookup(0.3));
        assert_eq!(tables.len(), 1);
        tables.ratio(&equal, 0.1).unwrap();
        assert_eq!(tables.len(), 1);
        tables.ratio(&spheres(1.0, 10.0, 40.0), 0.1).unwrap();
        assert_eq!(tables.len(), 2);
        assert_eq!(tables.beyond_range(), 0);
        tables.ratio(&equal, 0.7).unwrap();
        assert_eq!(tables.beyond_range(), 1);
    }

    /// Against a table built at the exact ratio, over ratios that fall between nodes: the
    /// interpolation in ln(ratio) adds far less than the V* table's own error (1.4e-4 at 51
    /// nodes).
    #[test]
    fn radius_ratios_between_nodes_interpolate_to_the_exact_table() {
        let tables = TransferTables::new(21).unwrap();
        let mut worst: f64 = 0.0;
        for (ratio, ti, tj) in [
            (0.37, 20.0, 40.0),
            (0.71, 10.0, 10.0),
            (1.23, 40.0, 20.0),
            (2.9, 30.0, 5.0),
        ] {
            let shape = spheres(ratio, ti, tj);
            let exact = TransferTable::build(shape, 21).unwrap();
            for v in [1e-4, 0.003, 0.02, 0.1, 0.3] {
                worst = worst.max((tables.ratio(&shape, v).unwrap() - exact.lookup(v)).abs());
            }
        }
        assert!(worst < 1e-5, "{worst:e}");
        assert!(worst > 0.0, "no ratio fell between nodes");
    }

    #[test]
    fn lookups_clamp_and_bad_input_is_an_error() {
        let table = TransferTable::build(spheres(0.5, 10.0, 10.0), 21).unwrap();
        assert_eq!(table.lookup(0.9), table.lookup(0.5));
        assert_eq!(table.lookup(-1.0), table.lookup(0.0));
        assert_eq!(table.lookup(f64::NAN), table.lookup(0.0));
        assert!(!table.covers(0.6) && table.covers(0.2));
        assert!(TransferTable::build(spheres(0.5, 10.0, 10.0), 1).is_err());
        assert!(transfer_ratio(&spheres(-1.0, 10.0, 10.0), 0.1).is_err());
        assert!(transfer_ratio(&spheres(1.0, 95.0, 10.0), 0.1).is_err());
        assert!(transfer_ratio(&spheres(1.0, 10.0, 10.0), 0.0).is_err());
        assert!(transfer_ratio(&spheres(1.0, 10.0, 10.0), f64::INFINITY).is_err());
    }
}
