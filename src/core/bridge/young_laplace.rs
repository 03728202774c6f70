//! The exact static liquid bridge: an axisymmetric meniscus of constant mean curvature (the
//! Young-Laplace equation without gravity) between a sphere and a second sphere of any radius,
//! or a plane, with its own contact angle on each body and a fixed volume. It is the ground
//! truth the closed-form laws are measured against.
//!
//! Method. Lengths are scaled by the first sphere's radius r_1 and pressures by sigma / r_1. A
//! meridian of constant mean curvature is symmetric about its neck, so one half-meridian, shot
//! from the neck (radius y_0, dimensionless pressure p = (p_liquid - p_gas) r_1 / sigma) by arc
//! length s with RK4 (steps limited by the local curvature),
//!   z' = cos phi,  r' = sin phi,  phi' = cos phi / r - p,
//! carries the whole bridge: body k touches it where the meridian meets a sphere of radius r_k
//! (or a plane) at that body's contact angle, phi + asin(r / r_k) + theta_k = pi/2. Those two
//! points give the gap and the volume as smooth functions of (y_0, p). At fixed volume the neck
//! radius parameterises the whole solution branch, through its fold: the gap grows as the neck
//! thins on the stable branch, peaks at the rupture gap, and falls on the unstable one. Every
//! solve is bracketed (Brent) and its residual checked; a solve that cannot bracket or verify
//! its root returns an error, never a value.
//!
//! The axial force is a first integral of the meridian: F = 2 pi sigma r cos(phi) - pi r^2 dp is
//! the same across every section. It is evaluated at the neck and at the contact line on each
//! body; their agreement measures the integration's accuracy.
//!
//! Range: bridges with a neck between the bodies (concave or slightly convex menisci whose
//! contact lines lie on the near hemispheres), which covers the pendular bridges of DEM; contact
//! angles in [0, 90) degrees.

use super::numeric::{brent_min, brent_root};
use super::{Pair, Partner};
use std::f64::consts::{FRAC_PI_2, PI};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum YoungLaplaceError {
    #[error("invalid Young-Laplace input: {0}")]
    InvalidInput(String),
    /// The gap is beyond the largest one at which a stable bridge of this volume exists.
    #[error("no stable bridge of this volume at gap {gap:e} m (rupture gap {rupture_gap:e} m)")]
    Ruptured { gap: f64, rupture_gap: f64 },
    #[error("Young-Laplace solve did not converge: {0}")]
    NoConvergence(String),
}

type YlResult<T> = Result<T, YoungLaplaceError>;

/// A solved meniscus, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meniscus {
    /// Surface-to-surface gap, m.
    pub gap: f64,
    /// Filling angles (polar angle of the contact line seen from each sphere's centre), rad;
    /// 0 on a plane.
    pub beta_1: f64,
    pub beta_2: f64,
    pub contact_radius_1: f64,
    pub contact_radius_2: f64,
    pub neck_radius: f64,
    /// p_liquid - p_gas, Pa (negative: suction).
    pub pressure: f64,
    /// Axial force evaluated at the neck and at the contact line on each body, N, attractive
    /// positive.
    pub force_neck: f64,
    pub force_contact_1: f64,
    pub force_contact_2: f64,
    /// Surface energy sigma (A_liquid-gas - cos th_1 A_wet,1 - cos th_2 A_wet,2), J.
    pub surface_energy: f64,
    pub volume: f64,
    /// The liquid on body 1's and on body 2's side of the neck plane, m^3: where it goes when
    /// the bridge splits at its neck.
    pub volume_side_1: f64,
    pub volume_side_2: f64,
}

impl Meniscus {
    /// The force the bridge exerts, N, attractive positive.
    pub fn force(&self) -> f64 {
        self.force_neck
    }
}

/// The capillary force of the static bridge at `gap` (<= 0 is evaluated at contact), N,
/// attractive positive. Past the rupture gap: [`YoungLaplaceError::Ruptured`].
pub fn force(pair: &Pair, volume: f64, gap: f64, sigma: f64) -> YlResult<f64> {
    Ok(solve(pair, volume, gap, sigma)?.force())
}

/// The full meniscus at `gap` (<= 0 is evaluated at contact).
pub fn solve(pair: &Pair, volume: f64, gap: f64, sigma: f64) -> YlResult<Meniscus> {
    check_sigma(sigma)?;
    check_gap(gap)?;
    let branch = Branch::new(Problem::new(pair, volume)?)?;
    branch.meniscus_at(gap, sigma)
}

/// The largest gap at which a stable bridge of `volume` exists, m.
pub fn rupture_gap(pair: &Pair, volume: f64) -> YlResult<f64> {
    let branch = Branch::new(Problem::new(pair, volume)?)?;
    Ok(branch.rupture_gap * branch.problem.scale)
}

/// The stable branch of one bridge, solved once: the neck radii at contact and at the fold.
/// Forces at any number of gaps then cost one bracketed solve each.
#[derive(Debug, Clone, Copy)]
pub struct Branch {
    problem: Problem,
    contact: Bridge,
    fold: Bridge,
    /// Dimensionless rupture gap.
    rupture_gap: f64,
}

impl Branch {
    /// Solves the branch of `volume` between `pair`'s bodies.
    pub fn solve(pair: &Pair, volume: f64) -> YlResult<Branch> {
        Branch::new(Problem::new(pair, volume)?)
    }

    /// The same with RK4 steps `refinement` times shorter than the default: the discretisation
    /// error of the default is the difference (a convergence check, for the validation).
    pub fn solve_refined(pair: &Pair, volume: f64, refinement: f64) -> YlResult<Branch> {
        if !(refinement.is_finite() && refinement >= 1.0) {
            return Err(YoungLaplaceError::InvalidInput(format!(
                "refinement must be at least 1, got {refinement}"
            )));
        }
        let mut problem = Problem::new(pair, volume)?;
        problem.step_fraction /= refinement;
        Branch::new(problem)
    }

    fn new(problem: Problem) -> YlResult<Branch> {
        let contact = problem.contact()?;
        let fold = problem.fold(&contact)?;
        Ok(Branch {
            problem,
            contact,
            fold,
            rupture_gap: fold.gap,
        })
    }

    /// The rupture gap, m.
    pub fn rupture_gap(&self) -> f64 {
        self.rupture_gap * self.problem.scale
    }

    /// The stable meniscus at `gap` (<= 0 is evaluated at contact).
    pub fn meniscus_at(&self, gap: f64, sigma: f64) -> YlResult<Meniscus> {
        check_sigma(sigma)?;
        check_gap(gap)?;
        let s = gap.max(0.0) / self.problem.scale;
        // Gaps within rounding of the rupture gap are the fold itself.
        if s > self.rupture_gap * (1.0 + 1e-12) {
            return Err(YoungLaplaceError::Ruptured {
                gap,
                rupture_gap: self.rupture_gap(),
            });
        }
        let bridge = if s == 0.0 {
            self.contact
        } else if s >= self.rupture_gap {
            self.fold
        } else {
            self.problem.at_gap(s, &self.fold, &self.contact)?
        };
        Ok(self.problem.dimensional(&bridge, sigma))
    }

    /// The force at `gap`, N.
    pub fn force(&self, gap: f64, sigma: f64) -> YlResult<f64> {
        Ok(self.meniscus_at(gap, sigma)?.force())
    }
}

fn check_sigma(sigma: f64) -> YlResult<()> {
    if sigma.is_finite() && sigma > 0.0 {
        Ok(())
    } else {
        Err(YoungLaplaceError::InvalidInput(format!(
            "surface tension must be positive and finite, got {sigma}"
        )))
    }
}

fn check_gap(gap: f64) -> YlResult<()> {
    if gap.is_finite() {
        Ok(())
    } else {
        Err(YoungLaplaceError::InvalidInput(format!(
            "gap must be finite, got {gap}"
        )))
    }
}

/// One body, in units of r_1.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Body {
    Sphere { radius: f64, theta: f64 },
    Plane { theta: f64 },
}

impl Body {
    fn theta(&self) -> f64 {
        match *self {
            Body::Sphere { theta, .. } | Body::Plane { theta } => theta,
        }
    }

    /// The filling angle at which a contact line of radius r sits (none past the equator).
    fn filling_angle(&self, r: f64) -> Option<f64> {
        match *self {
            Body::Sphere { radius, .. } => (r < radius).then(|| (r / radius).asin()),
            Body::Plane { .. } => Some(0.0),
        }
    }

    /// How far the meridian is from meeting this body at its contact angle: zero at the
    /// contact line, negative before it.
    fn contact_mismatch(&self, st: &State) -> Option<f64> {
        Some(st.phi + self.filling_angle(st.r)? + self.theta() - FRAC_PI_2)
    }

    /// Cap height, cap volume and wetted area inside a contact line of radius r.
    fn cap(&self, r: f64) -> (f64, f64, f64) {
        match *self {
            Body::Sphere { radius, .. } => {
                let beta = (r / radius).min(1.0).asin();
                let h = radius * (1.0 - beta.cos());
                (
                    h,
                    PI * h * h * (3.0 * radius - h) / 3.0,
                    2.0 * PI * radius * h,
                )
            }
            Body::Plane { .. } => (0.0, 0.0, PI * r * r),
        }
    }
}

/// One bridge problem, dimensionless (lengths / r_1).
#[derive(Debug, Clone, Copy)]
struct Problem {
    scale: f64,
    bodies: [Body; 2],
    volume: f64,
    step_fraction: f64,
}

#[derive(Debug, Clone, Copy)]
struct State {
    z: f64,
    r: f64,
    phi: f64,
    volume: f64,
    area: f64,
}

/// Where a half-meridian meets one body.
#[derive(Debug, Clone, Copy)]
struct End {
    z: f64,
    r: f64,
    volume: f64,
    area: f64,
}

/// A meniscus with its neck radius and pressure (dimensionless).
#[derive(Debug, Clone, Copy)]
struct Bridge {
    neck: f64,
    pressure: f64,
    gap: f64,
    volume: f64,
    ends: [End; 2],
}

/// Steps per unit of the local length scale (the smaller of r, the meridian's radius of
/// curvature and the body radii): RK4's error goes as the fourth power of this fraction.
const STEP_FRACTION: f64 = 0.03;
/// Residual reported where no meniscus exists: larger than any real volume mismatch.
const MISS: f64 = 10.0;
const VOLUME_TOLERANCE: f64 = 1e-11;

impl Problem {
    fn new(pair: &Pair, volume: f64) -> YlResult<Self> {
        let bad = |m: String| Err(YoungLaplaceError::InvalidInput(m));
        let r1 = pair.r_i;
        if !(r1.is_finite() && r1 > 0.0) {
            return bad(format!(
                "sphere radius must be positive and finite, got {r1}"
            ));
        }
        for (name, th) in [("theta_i", pair.theta_i), ("theta_j", pair.theta_j)] {
            if !(th.is_finite() && (0.0..FRAC_PI_2).contains(&th)) {
                return bad(format!(
                    "contact angle {name} must lie in [0, 90) deg, got {} deg",
                    th.to_degrees()
                ));
            }
        }
        let second = match pair.partner {
            Partner::Sphere { radius } if radius.is_finite() && radius > 0.0 => Body::Sphere {
                radius: radius / r1,
                theta: pair.theta_j,
            },
            Partner::Sphere { radius } => {
                return bad(format!(
                    "second sphere radius must be positive and finite, got {radius}"
                ))
            }
            Partner::Wall => Body::Plane {
                theta: pair.theta_j,
            },
        };
        if !(volume.is_finite() && volume > 0.0) {
            return bad(format!(
                "bridge volume must be positive and finite, got {volume}"
            ));
        }
        let bodies = [
            Body::Sphere {
                radius: 1.0,
                theta: pair.theta_i,
            },
            second,
        ];
        Ok(Self {
            scale: r1,
            bodies,
            volume: volume / r1.powi(3),
            step_fraction: STEP_FRACTION,
        })
    }

    fn derivative(s: &State, p: f64) -> State {
        let (sin, cos) = s.phi.sin_cos();
        State {
            z: cos,
            r: sin,
            phi: cos / s.r - p,
            volume: PI * s.r * s.r * cos,
            area: 2.0 * PI * s.r,
        }
    }

    fn rk4(s: &State, p: f64, h: f64) -> State {
        let add = |a: &State, k: &State, f: f64| State {
            z: a.z + f * k.z,
            r: a.r + f * k.r,
            phi: a.phi + f * k.phi,
            volume: a.volume + f * k.volume,
            area: a.area + f * k.area,
        };
        let k1 = Self::derivative(s, p);
        let k2 = Self::derivative(&add(s, &k1, 0.5 * h), p);
        let k3 = Self::derivative(&add(s, &k2, 0.5 * h), p);
        let k4 = Self::derivative(&add(s, &k3, h), p);
        let w = h / 6.0;
        State {
            z: s.z + w * (k1.z + 2.0 * k2.z + 2.0 * k3.z + k4.z),
            r: s.r + w * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r),
            phi: s.phi + w * (k1.phi + 2.0 * k2.phi + 2.0 * k3.phi + k4.phi),
            volume: s.volume + w * (k1.volume + 2.0 * k2.volume + 2.0 * k3.volume + k4.volume),
            area: s.area + w * (k1.area + 2.0 * k2.area + 2.0 * k3.area + k4.area),
        }
    }

    /// The largest neck radius a bridge with a neck can have.
    fn largest_neck(&self) -> f64 {
        self.bodies
            .iter()
            .map(|b| match *b {
                Body::Sphere { radius, theta } => radius * theta.cos(),
                Body::Plane { .. } => f64::INFINITY,
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The meniscus with neck radius `neck` and pressure `p`, if it meets both bodies at their
    /// contact angles before turning back.
    fn bridge(&self, neck: f64, p: f64) -> Option<Bridge> {
        let mut st = State {
            z: 0.0,
            r: neck,
            phi: 0.0,
            volume: 0.0,
            area: 0.0,
        };
        let mut mismatch = [0.0; 2];
        for (k, body) in self.bodies.iter().enumerate() {
            mismatch[k] = body.contact_mismatch(&st)?;
            if mismatch[k] >= 0.0 {
                return None;
            }
        }
        let smallest = self
            .bodies
            .iter()
            .map(|b| match *b {
                Body::Sphere { radius, .. } => radius,
                Body::Plane { .. } => f64::INFINITY,
            })
            .fold(1.0, f64::min);
        let mut ends: [Option<End>; 2] = [None, None];
        for _ in 0..1_000_000 {
            let turning = (st.phi.cos() / st.r - p).abs();
            let h = self.step_fraction * st.r.min(1.0 / turning).min(smallest);
            let next = Self::rk4(&st, p, h);
            for (k, body) in self.bodies.iter().enumerate() {
                if ends[k].is_some() {
                    continue;
                }
                let m1 = body.contact_mismatch(&next)?;
                if m1 >= 0.0 {
                    let at = |t: f64| body.contact_mismatch(&Self::rk4(&st, p, t)).unwrap_or(1.0);
                    let (t, _) = brent_root(at, 0.0, h, mismatch[k], m1, 1e-15 * h, 200)?;
                    let e = Self::rk4(&st, p, t);
                    ends[k] = Some(End {
                        z: e.z,
                        r: e.r,
                        volume: e.volume,
                        area: e.area,
                    });
                }
                mismatch[k] = m1;
            }
            if let [Some(e1), Some(e2)] = ends {
                let mut gap = 0.0;
                let mut volume = 0.0;
                for (body, end) in self.bodies.iter().zip([e1, e2]) {
                    let (h, cap, _) = body.cap(end.r);
                    gap += end.z - h;
                    volume += end.volume - cap;
                }
                return Some(Bridge {
                    neck,
                    pressure: p,
                    gap,
                    volume,
                    ends: [e1, e2],
                });
            }
            st = next;
            // Turning back towards the axis (an unduloid's bulge) means the bodies are never met.
            if st.phi <= 0.0 || st.r > 1e3 {
                return None;
            }
        }
        None
    }

    /// The bridge of the problem's volume with neck radius `neck`, searching the pressure from
    /// `p_guess`. The volume grows with the pressure (less suction, a longer meniscus) until the
    /// menisci stop meeting the bodies.
    fn with_neck(&self, neck: f64, p_guess: f64) -> Option<Bridge> {
        let target = self.volume;
        let residual = |p: f64| match self.bridge(neck, p) {
            Some(b) => b.volume / target - 1.0,
            None => MISS,
        };
        let mut a = p_guess;
        let mut fa = residual(a);
        if fa.abs() <= VOLUME_TOLERANCE {
            return self.bridge(neck, a);
        }
        let mut step = 0.05 * (1.0 / neck + p_guess.abs());
        let direction = if fa > 0.0 { -1.0 } else { 1.0 };
        let mut bracket = None;
        for _ in 0..200 {
            let b = a + direction * step;
            let fb = residual(b);
            if fb.signum() != fa.signum() {
                bracket = Some(if a < b {
                    (a, fa, b, fb)
                } else {
                    (b, fb, a, fa)
                });
                break;
            }
            (a, fa) = (b, fb);
            step *= 2.0;
        }
        let (a, fa, b, fb) = bracket?;
        let (p, _) = brent_root(residual, a, b, fa, fb, 1e-15 * (a.abs() + b.abs()), 300)?;
        let bridge = self.bridge(neck, p)?;
        ((bridge.volume / target - 1.0).abs() <= VOLUME_TOLERANCE).then_some(bridge)
    }

    /// A first neck radius and pressure: the bridge at contact as a circular arc (toroid) in the
    /// gap between the bodies' parabolic approximations.
    fn initial_guess(&self) -> (f64, f64) {
        let k: f64 = self
            .bodies
            .iter()
            .map(|b| match *b {
                Body::Sphere { radius, .. } => 1.0 / radius,
                Body::Plane { .. } => 0.0,
            })
            .sum();
        let a = (2.0 * self.volume / (PI * k)).sqrt().sqrt();
        let height = 0.5 * k * a * a;
        let cosines: f64 = self.bodies.iter().map(|b| b.theta().cos()).sum();
        let rho = height / cosines;
        let neck = (a - rho).max(0.3 * a).min(0.9 * self.largest_neck());
        (neck, 1.0 / neck - 1.0 / rho)
    }

    /// The gap of the bridge with neck radius `neck` (NaN where none exists); updates `p`.
    fn gap_for_neck(&self, neck: f64, p: &mut f64) -> f64 {
        match self.with_neck(neck, *p) {
            Some(b) => {
                *p = b.pressure;
                b.gap
            }
            None => f64::NAN,
        }
    }

    /// The bridge at contact (gap 0) on the stable branch: the gap falls as the neck widens.
    fn contact(&self) -> YlResult<Bridge> {
        let fail = |m: &str| {
            YoungLaplaceError::NoConvergence(format!(
                "bridge at contact: {m} (bridges without a neck between the bodies, such as convex ones at large \
                 contact angles and volumes, or with a contact line past a sphere's equator, are outside this solver's range)"
            ))
        };
        let (neck0, mut p) = self.initial_guess();
        let largest = self.largest_neck();
        let g0 = self.gap_for_neck(neck0, &mut p);
        if !g0.is_finite() {
            return Err(fail("no meniscus near the toroidal estimate"));
        }
        // Walk the neck until the gap changes sign; the gap is monotone in the neck here.
        let (mut a, mut ga, mut pa) = (neck0, g0, p);
        let grow = if g0 > 0.0 { 1.05 } else { 1.0 / 1.05 };
        let mut bracket = None;
        for _ in 0..400 {
            let b = if grow > 1.0 {
                (a * grow).min(0.5 * (a + largest))
            } else {
                a * grow
            };
            let mut pb = pa;
            let gb = self.gap_for_neck(b, &mut pb);
            if !gb.is_finite() {
                return Err(fail("the branch ends before contact"));
            }
            if gb.signum() != ga.signum() {
                bracket = Some((a, ga, pa, b, gb));
                break;
            }
            (a, ga, pa) = (b, gb, pb);
        }
        let (a, ga, pa, b, gb) = bracket.ok_or_else(|| fail("contact not bracketed"))?;
        let mut p = pa;
        let (neck, _) = brent_root(
            |n| self.gap_for_neck(n, &mut p),
            a.min(b),
            a.max(b),
            if a < b { ga } else { gb },
            if a < b { gb } else { ga },
            1e-15 * b,
            300,
        )
        .ok_or_else(|| fail("contact not converged"))?;
        let mut bridge = self
            .with_neck(neck, p)
            .ok_or_else(|| fail("contact not verified"))?;
        // The root of the gap is zero to rounding; report exactly the contact.
        bridge.gap = bridge.gap.max(0.0);
        Ok(bridge)
    }

    /// The fold of the branch: the largest gap over the neck radius.
    fn fold(&self, contact: &Bridge) -> YlResult<Bridge> {
        let fail = |m: &str| YoungLaplaceError::NoConvergence(format!("rupture gap: {m}"));
        let shrink = 0.9;
        let mut trail = vec![(contact.neck, contact.gap, contact.pressure)];
        loop {
            let &(n, g, pn) = trail.last().unwrap();
            let next = n * shrink;
            let mut p = pn;
            let gn = if next < 1e-8 {
                f64::NAN
            } else {
                self.gap_for_neck(next, &mut p)
            };
            if gn.is_finite() && gn > g {
                trail.push((next, gn, p));
                continue;
            }
            let upper = if trail.len() >= 2 {
                trail[trail.len() - 2].0
            } else {
                n / shrink
            };
            let mut pm = if trail.len() >= 2 {
                trail[trail.len() - 2].2
            } else {
                pn
            };
            let lower = next;
            // The gap as a function of the neck is unimodal; a missing meniscus counts as -inf.
            let (neck, neg_gap) = brent_min(
                |x| {
                    let g = self.gap_for_neck(x, &mut pm);
                    if g.is_finite() {
                        -g
                    } else {
                        1e300
                    }
                },
                lower,
                upper,
                1e-10 * upper,
                300,
            );
            if neg_gap >= 1e299 {
                return Err(fail("no meniscus near the fold"));
            }
            // The minimiser's last pressure belongs to a neck next to the optimum: a warm start.
            // Where it is not close enough, the trail's pressures, nearest the fold first, are.
            return self
                .with_neck(neck, pm)
                .or_else(|| {
                    trail
                        .iter()
                        .rev()
                        .find_map(|&(_, _, p)| self.with_neck(neck, p))
                })
                .ok_or_else(|| fail("fold not verified"));
        }
    }

    /// The stable bridge at gap `s`, 0 < s < the fold's gap: its neck lies between the fold's
    /// and the contact's, where the gap falls monotonically.
    fn at_gap(&self, s: f64, fold: &Bridge, contact: &Bridge) -> YlResult<Bridge> {
        let fail =
            || YoungLaplaceError::NoConvergence(format!("bridge at gap {:e} m", s * self.scale));
        // Warm-start the pressure by interpolating between the two ends of the branch.
        let w = (s / fold.gap).clamp(0.0, 1.0);
        let mut p = contact.pressure + w * (fold.pressure - contact.pressure);
        let (neck, _) = brent_root(
            |n| self.gap_for_neck(n, &mut p) - s,
            fold.neck,
            contact.neck,
            fold.gap - s,
            contact.gap - s,
            1e-15 * contact.neck,
            300,
        )
        .ok_or_else(fail)?;
        let bridge = self.with_neck(neck, p).ok_or_else(fail)?;
        ((bridge.gap - s).abs() <= 1e-9 * (s + fold.gap))
            .then_some(bridge)
            .ok_or_else(fail)
    }

    fn dimensional(&self, b: &Bridge, sigma: f64) -> Meniscus {
        let l = self.scale;
        let p = b.pressure;
        let axial = |r: f64, cos_phi: f64| sigma * l * PI * (2.0 * r * cos_phi - r * r * p);
        let mut beta = [0.0; 2];
        let mut forces = [0.0; 2];
        let mut area = 0.0;
        let mut wet_energy = 0.0;
        let mut sides = [0.0; 2];
        for (k, (body, end)) in self.bodies.iter().zip(b.ends).enumerate() {
            sides[k] = (end.volume - body.cap(end.r).1) * l.powi(3);
            beta[k] = body.filling_angle(end.r).unwrap_or(FRAC_PI_2);
            forces[k] = axial(end.r, (beta[k] + body.theta()).sin());
            area += end.area;
            wet_energy += body.theta().cos() * body.cap(end.r).2;
        }
        Meniscus {
            gap: b.gap * l,
            beta_1: beta[0],
            beta_2: beta[1],
            contact_radius_1: b.ends[0].r * l,
            contact_radius_2: b.ends[1].r * l,
            neck_radius: b.neck * l,
            pressure: p * sigma / l,
            force_neck: axial(b.neck, 1.0),
            force_contact_1: forces[0],
            force_contact_2: forces[1],
            surface_energy: sigma * l * l * (area - wet_energy),
            volume: b.volume * l.powi(3),
            volume_side_1: sides[0],
            volume_side_2: sides[1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIGMA: f64 = 0.0206;

    fn cases() -> Vec<(Pair, f64)> {
        vec![
            (Pair::spheres(2.381e-3, 2.381e-3, 0.0, 0.0), 13.6e-12),
            (
                Pair::spheres(19e-6, 35e-6, 10f64.to_radians(), 30f64.to_radians()),
                2e-19,
            ),
            (Pair::spheres(35e-6, 19e-6, 0.0, 20f64.to_radians()), 5e-17),
            (
                Pair::wall(25e-6, 10f64.to_radians(), 25f64.to_radians()),
                170e-19,
            ),
            (
                Pair::spheres(1e-3, 2e-2, 40f64.to_radians(), 5f64.to_radians()),
                1e-11,
            ),
        ]
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn neck_and_both_contact_lines_carry_the_same_force() {
        for (pair, v) in cases() {
            let branch = Branch::solve(&pair, v).unwrap();
            for frac in [0.0, 0.3, 0.7, 0.99, 1.0] {
                let m = branch
                    .meniscus_at(frac * branch.rupture_gap(), SIGMA)
                    .unwrap();
                assert!(
                    rel(m.force_contact_1, m.force_neck) < 1e-6,
                    "{pair:?} {frac}: {m:?}"
                );
                assert!(
                    rel(m.force_contact_2, m.force_neck) < 1e-6,
                    "{pair:?} {frac}: {m:?}"
                );
                assert!(rel(m.volume, v) < 1e-9);
                assert!(rel(m.volume_side_1 + m.volume_side_2, v) < 1e-9);
                assert!((m.gap - frac * branch.rupture_gap()).abs() <= 1e-9 * branch.rupture_gap());
            }
        }
    }

    #[test]
    fn halving_the_steps_changes_nothing_that_matters() {
        for (pair, v) in cases() {
            let (a, b) = (
                Branch::solve(&pair, v).unwrap(),
                Branch::solve_refined(&pair, v, 2.0).unwrap(),
            );
            assert!(rel(a.rupture_gap(), b.rupture_gap()) < 1e-8, "{pair:?}");
            for frac in [0.0, 0.5, 0.95] {
                let s = frac * a.rupture_gap();
                assert!(
                    rel(a.force(s, SIGMA).unwrap(), b.force(s, SIGMA).unwrap()) < 1e-8,
                    "{pair:?} {frac}"
                );
            }
        }
    }

    #[test]
    fn force_is_the_gap_derivative_of_the_surface_energy() {
        for (pair, v) in cases() {
            let branch = Branch::solve(&pair, v).unwrap();
            let s = 0.4 * branch.rupture_gap();
            let h = 1e-4 * branch.rupture_gap();
            let e = |g: f64| branch.meniscus_at(g, SIGMA).unwrap().surface_energy;
            let de_ds = (e(s + h) - e(s - h)) / (2.0 * h);
            let f = branch.force(s, SIGMA).unwrap();
            assert!(rel(de_ds, f) < 1e-5, "{pair:?}: dE/dS {de_ds} vs F {f}");
        }
    }

    #[test]
    fn small_bridges_at_contact_approach_the_analytic_limits() {
        let th = 20f64.to_radians();
        let limits = [
            (
                Pair::spheres(1e-3, 1e-3, th, th),
                2.0 * PI * SIGMA * 1e-3 * th.cos(),
            ),
            (
                Pair::spheres(1e-3, 3e-3, th, th),
                2.0 * PI * SIGMA * 1.5e-3 * th.cos(),
            ),
            (Pair::wall(1e-3, th, th), 4.0 * PI * SIGMA * 1e-3 * th.cos()),
        ];
        for (pair, limit) in limits {
            let errors: Vec<f64> = [1e-4, 1e-6, 1e-8]
                .iter()
                .map(|v_star| {
                    rel(
                        force(&pair, v_star * pair.r_h().powi(3), 0.0, SIGMA).unwrap(),
                        limit,
                    )
                })
                .collect();
            assert!(
                errors[0] > errors[1] && errors[1] > errors[2],
                "{pair:?}: {errors:?}"
            );
            assert!(errors[2] < 5e-3, "{pair:?}: {errors:?}");
        }
    }

    #[test]
    fn swapping_the_spheres_changes_nothing() {
        for (pair, v) in cases()
            .into_iter()
            .filter(|(p, _)| matches!(p.partner, Partner::Sphere { .. }))
        {
            let (a, b) = (
                Branch::solve(&pair, v).unwrap(),
                Branch::solve(&pair.swapped(), v).unwrap(),
            );
            assert!(rel(a.rupture_gap(), b.rupture_gap()) < 1e-9);
            for frac in [0.0, 0.5, 0.9] {
                let s = frac * a.rupture_gap();
                assert!(rel(a.force(s, SIGMA).unwrap(), b.force(s, SIGMA).unwrap()) < 1e-8);
            }
        }
    }

    #[test]
    fn a_plane_is_the_limit_of_a_huge_sphere() {
        let (r, th_i, th_w, v) = (25e-6, 10f64.to_radians(), 30f64.to_radians(), 170e-19);
        let plane = Branch::solve(&Pair::wall(r, th_i, th_w), v).unwrap();
        let sphere = Branch::solve(&Pair::spheres(r, 1e6 * r, th_i, th_w), v).unwrap();
        assert!(rel(sphere.rupture_gap(), plane.rupture_gap()) < 1e-5);
        for frac in [0.0, 0.5, 0.9] {
            let s = frac * plane.rupture_gap();
            assert!(
                rel(
                    sphere.force(s, SIGMA).unwrap(),
                    plane.force(s, SIGMA).unwrap()
                ) < 1e-5
            );
        }
    }

    #[test]
    fn rupture_gap_agrees_with_the_published_fit_of_exact_solutions() {
        // Willett et al. (2000) fitted S_rup = (1 + th/2)(V*^(1/3) + 0.1 V*^(2/3)) R to numerical
        // Young-Laplace solutions for equal spheres, within a few per cent.
        for (v_star, th) in [
            (1e-3, 0.0),
            (1e-2, 10f64.to_radians()),
            (0.05, 20f64.to_radians()),
        ] {
            let pair = Pair::spheres(1e-3, 1e-3, th, th);
            let s = rupture_gap(&pair, v_star * 1e-9).unwrap();
            let fit = 1e-3 * (1.0 + th / 2.0) * (v_star.cbrt() + 0.1 * v_star.powf(2.0 / 3.0));
            assert!(rel(s, fit) < 0.05, "V* {v_star}: {s} vs {fit}");
        }
    }

    #[test]
    fn every_bridge_in_range_solves_consistently() {
        for r2 in [Some(1.0), Some(3.0), Some(10.0), None] {
            for (th1, th2) in [(0.0, 0.0), (30.0, 0.0), (0.0, 50.0), (30.0, 50.0)] {
                let (t1, t2) = (f64::to_radians(th1), f64::to_radians(th2));
                let pair = match r2 {
                    Some(r) => Pair::spheres(1e-3, r * 1e-3, t1, t2),
                    None => Pair::wall(1e-3, t1, t2),
                };
                for v_star in [1e-5, 1e-3, 0.1] {
                    let branch = Branch::solve(&pair, v_star * pair.r_h().powi(3)).unwrap();
                    let forces: Vec<f64> = [0.0, 0.5, 1.0]
                        .iter()
                        .map(|f| {
                            let m = branch.meniscus_at(f * branch.rupture_gap(), SIGMA).unwrap();
                            assert!(
                                rel(m.force_contact_1, m.force_neck) < 1e-6
                                    && rel(m.force_contact_2, m.force_neck) < 1e-6
                            );
                            m.force()
                        })
                        .collect();
                    assert!(
                        forces[0] > forces[1] && forces[1] > forces[2] && forces[2] > 0.0,
                        "{pair:?} {v_star}: {forces:?}"
                    );
                }
            }
        }
    }

    /// At a few isolated volumes the pressure the fold's minimiser ends with is too far from
    /// the fold's own for the final solve (POM spheres of 2.5 mm, V* = 0.2262, found by the
    /// tables' property test): the fold is solved from the search's trail instead, and lies
    /// where its neighbours' do.
    #[test]
    fn the_fold_is_found_where_the_warm_start_alone_missed_it() {
        let theta = 40f64.to_radians();
        let pair = Pair::spheres(2.5e-3, 2.5e-3, theta, theta);
        let v_star = 0.22615592487621305;
        let gap = |v: f64| rupture_gap(&pair, v * 2.5e-3f64.powi(3)).unwrap();
        let (below, at, above) = (gap(v_star * 0.999), gap(v_star), gap(v_star * 1.001));
        assert!(below < at && at < above, "{below:e} {at:e} {above:e}");
        // S_rup grows as V^(1/3) and slower: a step of 0.1 % in V moves it by less than 0.04 %.
        assert!(rel(above, below) < 8e-4, "{below:e} {above:e}");
    }

    #[test]
    fn past_rupture_and_bad_input_are_errors() {
        let pair = Pair::spheres(1e-3, 1e-3, 0.0, 0.0);
        let branch = Branch::solve(&pair, 1e-12).unwrap();
        assert!(matches!(
            branch.force(1.001 * branch.rupture_gap(), SIGMA),
            Err(YoungLaplaceError::Ruptured { .. })
        ));
        assert!(branch.force(0.999 * branch.rupture_gap(), SIGMA).unwrap() > 0.0);
        assert_eq!(branch.force(-1e-6, SIGMA), branch.force(0.0, SIGMA));
        for (pair, v) in [
            (Pair::spheres(-1e-3, 1e-3, 0.0, 0.0), 1e-12),
            (Pair::spheres(1e-3, 0.0, 0.0, 0.0), 1e-12),
            (Pair::spheres(1e-3, 1e-3, 1.6, 0.0), 1e-12),
            (Pair::spheres(1e-3, 1e-3, 0.0, 0.0), 0.0),
            (Pair::spheres(1e-3, 1e-3, 0.0, 0.0), f64::NAN),
        ] {
            assert!(
                matches!(
                    rupture_gap(&pair, v),
                    Err(YoungLaplaceError::InvalidInput(_))
                ),
                "{pair:?} {v}"
            );
        }
        assert!(matches!(
            force(&pair, 1e-12, 0.0, -1.0),
            Err(YoungLaplaceError::InvalidInput(_))
        ));
        assert!(matches!(
            force(&pair, 1e-12, f64::NAN, SIGMA),
            Err(YoungLaplaceError::InvalidInput(_))
        ));
    }
}
