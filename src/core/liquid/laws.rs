//! The law set of a scene and the per-bridge kernel: form, act or rupture.

use super::step::{Formation, StepEvents};
use super::store::{Bridge, BridgeConstants, BridgeHint, BridgeKey, Tag, WallId};
use super::Liquid;
use crate::bridge::capillary::usable;
use crate::bridge::formation::{large_wall_volumes, small_wall_volumes, sphere_sphere_volumes};
use crate::bridge::rupture::capillary_number;
use crate::bridge::tables::YoungLaplace;
use crate::bridge::transfer::{TransferPartner, TransferShape};
use crate::bridge::{
    film, CapillaryLaw, CapillaryModel, CapillaryVisitor, FormationCriterion, Pair, Relative,
    Rupture, RuptureCriterion, Vec3, Viscous,
};

/// The laws of one scene, as read from a scene file or a LIGGGHTS fix line; the default is
/// each kind's default law, the same in both engines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Laws {
    pub capillary: CapillaryModel,
    /// The tables of the capillary law and of the rupture criterion `young-laplace` (empty
    /// when neither is).
    pub tables: YoungLaplace,
    pub viscous: Viscous,
    pub rupture: Rupture,
    pub formation: FormationCriterion,
    /// Surface tension, N/m.
    pub sigma: f64,
}

/// [`Laws`] with the capillary law fixed at compile time and viscous terms dropped when they
/// cannot act (eta = 0, or both off).
#[derive(Clone, Debug)]
pub struct LawSet<C: CapillaryLaw> {
    pub capillary: C,
    viscous: Option<Viscous>,
    pub rupture: Rupture,
    /// What the rupture criterion `young-laplace` reads (empty for the others).
    rupture_tables: YoungLaplace,
    pub formation: FormationCriterion,
    pub sigma: f64,
    eta: f64,
}

/// Engines hand their per-step loop to [`Laws::dispatch`]; `visit` then runs monomorphised for
/// the scene's capillary law.
pub trait LawSetVisitor {
    type Out;
    fn visit<C: CapillaryLaw>(self, laws: LawSet<C>) -> Self::Out;
}

impl Laws {
    /// Whether the capillary law or the rupture criterion reads Young-Laplace tables.
    pub fn needs_tables(&self) -> bool {
        self.capillary == CapillaryModel::YoungLaplace
            || self.rupture.criterion == RuptureCriterion::YoungLaplace
    }

    /// A bound on the static rupture gap of any bridge of at most `volume` between spheres of
    /// radius at most `r_max` and contact angles at most `theta_max`, or such a sphere and a
    /// wall (the closed-form gaps grow with the radius and the angles; the tables' bound
    /// holds whatever the radii).
    pub fn rupture_gap_bound(&self, r_max: f64, theta_max: f64, volume: f64) -> f64 {
        let closed = [
            Pair::spheres(r_max, r_max, theta_max, theta_max),
            Pair::wall(r_max, theta_max, theta_max),
        ]
        .iter()
        .map(|p| self.rupture.gap(p, volume, 0.0))
        .fold(0.0, f64::max);
        if self.rupture.criterion == RuptureCriterion::YoungLaplace {
            closed.max(self.tables.rupture_gap_bound(volume))
        } else {
            closed
        }
    }

    pub fn dispatch<V: LawSetVisitor>(&self, visitor: V) -> V::Out {
        struct Adapter<V>(V, Laws);
        impl<V: LawSetVisitor> CapillaryVisitor for Adapter<V> {
            type Out = V::Out;
            fn visit<C: CapillaryLaw>(self, law: C) -> V::Out {
                self.0.visit(LawSet::new(law, &self.1))
            }
        }
        match self.capillary {
            CapillaryModel::YoungLaplace => visitor.visit(LawSet::new(self.tables.clone(), self)),
            closed => closed.dispatch(Adapter(visitor, self.clone())),
        }
    }
}

/// One particle as the kernel sees it. `liquid` is its holding at the start of the step (the
/// engine changes it only from [`StepOutcome`](super::StepOutcome)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    pub tag: Tag,
    pub radius: f64,
    /// Contact angle, radians.
    pub theta: f64,
    pub liquid: f64,
}

/// A film is never thicker than its liquid spread flat over the sphere (L >= 4 pi r^2 h).
fn flat_film_of(radius: f64, liquid: f64) -> f64 {
    liquid.max(0.0) / (4.0 * std::f64::consts::PI * radius * radius)
}

fn flat_film(b: &Body) -> f64 {
    flat_film_of(b.radius, b.liquid)
}

/// A gap beyond which no two of a step's particles can start a bridge: twice the thickest flat
/// film. An engine tests its pairs against it with squared distances, before any square root,
/// and skips the pairs that hold no bridge and lie beyond it; [`LawSet::form_particles`] would
/// form nothing there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormationBound {
    gap: f64,
}

impl FormationBound {
    /// The bound for particles of these radii holding this liquid.
    pub fn of(radius: &[f64], liquid: &[f64]) -> FormationBound {
        let thickest = radius
            .iter()
            .zip(liquid)
            .map(|(&r, &l)| flat_film_of(r, l))
            .fold(0.0, f64::max);
        FormationBound {
            gap: 2.0 * thickest,
        }
    }

    /// Whether two spheres of radii summing to `radsum`, their centres `r2` apart squared, are
    /// beyond the bound. The margins exceed the rounding of `sqrt(r2) - radsum`, so a pair at
    /// the threshold is left to the exact test.
    #[inline]
    pub fn excludes(&self, r2: f64, radsum: f64) -> bool {
        let limit = radsum * (1.0 + 1e-12) + self.gap * (1.0 + 1e-6);
        r2 > limit * limit
    }
}

/// How a wall element compares with the particle (validation/models.md section 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallSize {
    /// Element half-side larger than the particle radius.
    Large,
    /// A thin element such as a screen wire, of this radius.
    Wire { radius: f64 },
}

/// The closest element of one wall to a particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSite {
    pub wall: WallId,
    pub element: u64,
    /// The wall's contact angle, radians.
    pub theta: f64,
    pub size: WallSize,
}

/// Forces of one bridge: `force_a` on the first body passed (the partner gets `-force_a`),
/// torques on both (`torque_b` is zero for a wall). `capillary` is the capillary magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BridgeForce {
    pub force_a: Vec3,
    pub torque_a: Vec3,
    pub torque_b: Vec3,
    pub capillary: f64,
}

/// A bridge that holds this step, with what its forces need. [`LawSet::hold_particles`] finds
/// it and [`LawSet::act`] gives its forces, so that an engine can evaluate the laws of many
/// bridges in one loop of independent iterations, whose square roots and divisions overlap.
#[derive(Clone, Copy, Debug)]
pub struct Held<'l> {
    pair: Pair,
    constants: &'l BridgeConstants,
    volume: f64,
    gap: f64,
    rel: Relative,
}

impl<C: CapillaryLaw> LawSet<C> {
    pub fn new(capillary: C, laws: &Laws) -> Self {
        LawSet {
            capillary,
            viscous: laws.viscous.is_active().then_some(laws.viscous),
            rupture: laws.rupture,
            rupture_tables: if laws.rupture.criterion == RuptureCriterion::YoungLaplace {
                laws.tables.clone()
            } else {
                YoungLaplace::default()
            },
            formation: laws.formation,
            sigma: laws.sigma,
            eta: laws.viscous.eta.max(0.0),
        }
    }

    /// The viscous laws, `None` when they cannot act (eta = 0 or both off).
    pub fn viscous(&self) -> Option<&Viscous> {
        self.viscous.as_ref()
    }

    /// The rupture gap of `volume` for this relative velocity (Ca only matters when the
    /// criterion is dynamic).
    pub fn rupture_gap(&self, pair: &Pair, volume: f64, rel: &Relative) -> f64 {
        let ca = if self.rupture.dynamic {
            capillary_number(self.eta, rel.v.norm(), self.sigma)
        } else {
            0.0
        };
        self.rupture.gap_in(&self.rupture_tables, pair, volume, ca)
    }

    /// The forces of a bridge that holds.
    #[inline]
    pub fn act(&self, held: &Held) -> BridgeForce {
        let Held {
            pair,
            constants,
            volume,
            gap,
            rel,
        } = held;
        let capillary = self.capillary.force_with(
            pair,
            &constants.pair,
            &constants.capillary,
            *volume,
            *gap,
            self.sigma,
        );
        let mut out = BridgeForce {
            force_a: capillary * rel.n,
            torque_a: Vec3::zeros(),
            torque_b: Vec3::zeros(),
            capillary,
        };
        if let Some(viscous) = &self.viscous {
            let v = viscous.force_with(pair, &constants.pair, *volume, *gap, rel);
            out.force_a += v.force_i;
            out.torque_a = v.torque_i;
            out.torque_b = v.torque_j;
        }
        out
    }

    /// One particle pair at surface gap `gap`, `rel` seen from `a` (n from a to b). Either
    /// order of (a, b) gives the same bridge and mirrored forces. Returns the bridge forces
    /// when a bridge exists and holds this step; records a rupture or a formation in `events`
    /// otherwise (a new bridge acts from the next step). Reads `liquid` only.
    pub fn particles(
        &self,
        liquid: &Liquid,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        events: &mut StepEvents,
    ) -> Option<BridgeForce> {
        let mut hint = BridgeHint::UNKNOWN;
        self.particles_hinted(liquid, a, b, gap, rel, &mut hint, events)
    }

    /// [`LawSet::particles`] for an engine that keeps the pair's [`BridgeHint`] from step to
    /// step (reset to [`BridgeHint::UNKNOWN`] whenever its pair list is rebuilt).
    #[allow(clippy::too_many_arguments)]
    pub fn particles_hinted(
        &self,
        liquid: &Liquid,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        hint: &mut BridgeHint,
        events: &mut StepEvents,
    ) -> Option<BridgeForce> {
        self.hold_particles(liquid, a, b, gap, rel, hint, events)
            .map(|held| self.act(&held))
    }

    /// [`LawSet::particles_hinted`] up to the forces: the bridge when it holds, for
    /// [`LawSet::act`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn hold_particles<'l>(
        &self,
        liquid: &'l Liquid,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        hint: &mut BridgeHint,
        events: &mut StepEvents,
    ) -> Option<Held<'l>> {
        let key = BridgeKey::particles(a.tag, b.tag);
        let pair = Pair::spheres(a.radius, b.radius, a.theta, b.theta);
        if let Some((bridge, constants)) = self.lookup(liquid, &key, &pair, hint) {
            return self.existing(key, bridge, constants, 0, &pair, gap, rel, events);
        }
        if self.form_particles(a, b, gap, rel, events) {
            *hint = BridgeHint::UNKNOWN;
        }
        None
    }

    /// A particle pair known to have no bridge (arguments as in [`LawSet::particles`]): records
    /// a formation in `events` when the formation criterion is reached, and says whether it did.
    #[inline(never)]
    pub fn form_particles(
        &self,
        a: &Body,
        b: &Body,
        gap: f64,
        rel: &Relative,
        events: &mut StepEvents,
    ) -> bool {
        // When even the flat films cannot close the gap, no criterion is reached and the film
        // thicknesses (two cube roots) are not needed.
        if gap > 0.0 && gap > (flat_film(a) + flat_film(b)) * (1.0 + 1e-9) {
            return false;
        }
        let h_a = film::thickness(a.radius, a.liquid);
        let h_b = film::thickness(b.radius, b.liquid);
        if !self.formation.reached(gap, h_a, h_b) {
            return false;
        }
        let key = BridgeKey::particles(a.tag, b.tag);
        let pair = Pair::spheres(a.radius, b.radius, a.theta, b.theta);
        let (give_a, give_b) = sphere_sphere_volumes(a.radius, a.liquid, b.radius, b.liquid);
        let (first, second, give_first, give_second) = if a.tag <= b.tag {
            (a, b, give_a, give_b)
        } else {
            (b, a, give_b, give_a)
        };
        let shape = TransferShape {
            partner: TransferPartner::Sphere,
            ratio: second.radius / first.radius,
            theta_i: first.theta,
            theta_j: second.theta,
        };
        self.propose(
            key,
            &pair,
            gap,
            rel,
            [give_first, give_second],
            [first.liquid, second.liquid],
            shape,
            first.radius,
            0,
            events,
        )
    }

    /// A particle and the closest element of one wall, `rel` seen from the particle (n towards
    /// the wall, `rel.v` relative to the wall's velocity there).
    pub fn wall(
        &self,
        liquid: &Liquid,
        p: &Body,
        site: &WallSite,
        gap: f64,
        rel: &Relative,
        events: &mut StepEvents,
    ) -> Option<BridgeForce> {
        self.wall_hinted(liquid, p, site, gap, rel, BridgeHint::UNKNOWN, events)
    }

    /// [`LawSet::wall`] for an engine that knows when a particle holds no wall bridge
    /// (`hint` [`BridgeHint::NONE`]): no lookup then.
    #[allow(clippy::too_many_arguments)]
    pub fn wall_hinted(
        &self,
        liquid: &Liquid,
        p: &Body,
        site: &WallSite,
        gap: f64,
        rel: &Relative,
        mut hint: BridgeHint,
        events: &mut StepEvents,
    ) -> Option<BridgeForce> {
        let key = BridgeKey::wall(p.tag, site.wall);
        let pair = Pair::wall(p.radius, p.theta, site.theta);
        if let Some((bridge, constants)) = self.lookup(liquid, &key, &pair, &mut hint) {
            return self
                .existing(
                    key,
                    bridge,
                    constants,
                    site.element,
                    &pair,
                    gap,
                    rel,
                    events,
                )
                .map(|held| self.act(&held));
        }
        let film_w = liquid.wall_film(site.wall);
        // As for two particles: beyond the flat films, no cube root is needed.
        if gap > 0.0 && gap > (flat_film(p) + film_w) * (1.0 + 1e-9) {
            return None;
        }
        if !self
            .formation
            .reached(gap, film::thickness(p.radius, p.liquid), film_w)
        {
            return None;
        }
        let ((give_p, give_w), partner, ratio) = match site.size {
            WallSize::Large => (
                large_wall_volumes(p.radius, p.liquid, film_w),
                TransferPartner::LargeWall,
                0.0,
            ),
            WallSize::Wire { radius } => (
                small_wall_volumes(p.radius, p.liquid, radius, film_w),
                TransferPartner::Wire,
                radius / p.radius,
            ),
        };
        let shape = TransferShape {
            partner,
            ratio,
            theta_i: p.theta,
            theta_j: site.theta,
        };
        let wall_holding = liquid.wall_liquid(site.wall);
        self.propose(
            key,
            &pair,
            gap,
            rel,
            [give_p, give_w],
            [p.liquid, wall_holding],
            shape,
            p.radius,
            site.element,
            events,
        );
        None
    }

    /// The bridge of `key`, stamped as presented this step, with its constants: the pair's
    /// (angles' trigonometry, R_h, R*), the capillary law's volume terms and its rupture gap
    /// when that does not depend on the relative speed.
    #[inline]
    fn lookup<'l>(
        &self,
        liquid: &'l Liquid,
        key: &BridgeKey,
        pair: &Pair,
        hint: &mut BridgeHint,
    ) -> Option<(&'l Bridge, &'l BridgeConstants)> {
        liquid
            .bridges
            .present(key, hint, liquid.presenting_stamp(), |b| BridgeConstants {
                pair: pair.constants(),
                capillary: self.capillary.volume_terms(pair, b.volume),
                static_gap: (!self.rupture.dynamic).then(|| {
                    self.rupture
                        .gap_in(&self.rupture_tables, pair, b.volume, 0.0)
                }),
            })
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn existing<'l>(
        &self,
        key: BridgeKey,
        bridge: &Bridge,
        constants: &'l BridgeConstants,
        element: u64,
        pair: &Pair,
        gap: f64,
        rel: &Relative,
        events: &mut StepEvents,
    ) -> Option<Held<'l>> {
        // Rupture gaps are positive: a bridge at contact holds without computing its own.
        if gap > 0.0
            && gap
                > constants
                    .static_gap
                    .unwrap_or_else(|| self.rupture_gap(pair, bridge.volume, rel))
        {
            events.ruptured.push(key);
            return None;
        }
        if let BridgeKey::Wall(..) = key {
            events.held_on_walls.push((key, element));
        }
        Some(Held {
            pair: *pair,
            constants,
            volume: bridge.volume,
            gap,
            rel: *rel,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn propose(
        &self,
        key: BridgeKey,
        pair: &Pair,
        gap: f64,
        rel: &Relative,
        given: [f64; 2],
        holdings: [f64; 2],
        shape: TransferShape,
        r_first: f64,
        element: u64,
        events: &mut StepEvents,
    ) -> bool {
        let volume = given[0] + given[1];
        // What the laws need of every bridge they hold, checked once here.
        if !usable(pair, volume, self.sigma) || gap >= self.rupture_gap(pair, volume, rel) {
            return false;
        }
        if !(self.capillary.in_fit_range(pair, volume)
            && self.rupture.covers(&self.rupture_tables, pair, volume))
        {
            events.out_of_fit_range = true;
        }
        events.formed.push(Formation {
            key,
            given,
            holdings,
            shape,
            element,
            r_h: shape.r_h(r_first),
        });
        true
    }
}
