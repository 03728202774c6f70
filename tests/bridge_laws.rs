//! The bridge laws against independent truths: analytic limits (validation/models.md section 7), YADE's
//! published regression values, the cap geometry the laws are built on, symmetry, and
//! stability over the whole input range.

use proptest::prelude::*;
use std::f64::consts::PI;
use wetdem::bridge::formation::{large_wall_volumes, small_wall_volumes, sphere_sphere_volumes};
use wetdem::bridge::rupture::capillary_number;
use wetdem::bridge::*;

const ALL_LAWS: [CapillaryModel; 5] = CapillaryModel::CLOSED_FORMS;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// YADE's check script (validation/models.md section 7): 19 um sphere, theta 10 deg, S is the full gap.
#[test]
fn yade_regression_willett_full() {
    let pair = Pair::spheres(19e-6, 35e-6, deg(10.0), deg(10.0));
    let f = WillettFull.force(&pair, 2.0e-19, 2.4846e-7, 0.027);
    assert!(rel(f, 2.07328148666e-07) < 1e-9, "{f:e}");
}

#[test]
fn yade_regression_willett_simple() {
    let pair = Pair::spheres(19e-6, 32.5e-6, deg(10.0), deg(10.0));
    let f = WillettSimple.force(&pair, 12e-19, 2.48485e-7, 0.024);
    assert!(rel(f, 6.78192074e-07) < 1e-9, "{f:e}");
}

#[test]
fn yade_regression_rabinovich() {
    let pair = Pair::spheres(19e-6, 27.5e-6, deg(10.0), deg(10.0));
    let f = Rabinovich { small_gap: false }.force(&pair, 36e-19, 2.48535e-7, 0.028);
    assert!(rel(f, 1.58617796928e-06) < 1e-9, "{f:e}");
}

#[test]
fn radii_follow_the_spec() {
    let p = Pair::spheres(1.0, 3.0, 0.0, 0.0);
    assert_eq!(p.r_h(), 1.5);
    assert_eq!(p.r_star(), 0.75);
    let w = Pair::wall(2.0, 0.1, 0.3);
    assert_eq!(
        (w.r_h(), w.r_star(), w.sphere_equivalent_radius()),
        (2.0, 2.0, 4.0)
    );
    assert!((w.theta_mean() - 0.2).abs() < 1e-15);
}

/// At S = 0 Rabinovich's meniscus term is `2 pi sigma R_h cos(theta)` exactly; the tension term
/// `2 pi sigma R_h sin(phi) sin(theta + phi)` vanishes as the bridge shrinks, bounded by
/// `phi (sin(theta) + phi)` relative to the full circle force.
#[test]
fn rabinovich_contact_limit_sphere_sphere_and_wall() {
    let sigma = 0.072;
    for theta in [0.0, 20.0, 45.0, 70.0] {
        let th = deg(theta);
        for (r_i, r_j) in [(1e-3, 1e-3), (19e-6, 35e-6), (1e-4, 2e-3)] {
            let pair = Pair::spheres(r_i, r_j, th, th);
            let r_h = pair.r_h();
            let v = 1e-12 * r_h.powi(3);
            let phi = (2.0 * Rabinovich::immersion_depth(&pair, v, 0.0) / r_h).sqrt();
            let bound = phi * (th.sin() + phi) / th.cos() * 1.0001;
            let limit = 2.0 * PI * sigma * r_h * th.cos();
            for small_gap in [false, true] {
                let f = Rabinovich { small_gap }.force(&pair, v, 0.0, sigma);
                assert!(
                    f >= limit && rel(f, limit) <= bound,
                    "theta {theta} f {f:e} limit {limit:e}"
                );
            }
            let wall = Pair::wall(r_i, th, th);
            let v = 1e-12 * r_i.powi(3);
            let phi = (2.0 * Rabinovich::immersion_depth(&wall, v, 0.0) / r_i).sqrt();
            let bound = 2.0 * phi * (th.sin() + phi) / th.cos();
            let limit = 4.0 * PI * sigma * r_i * th.cos();
            let f = Rabinovich { small_gap: false }.force(&wall, v, -1e-9, sigma);
            assert!(f >= limit && rel(f, limit) <= bound, "wall theta {theta}");
        }
    }
}

#[test]
fn willett_simple_contact_limit_is_exact() {
    let sigma = 0.02;
    for theta in [0.0, 30.0, 60.0] {
        let th = deg(theta);
        let pair = Pair::spheres(2e-5, 7e-5, th, th);
        let f = WillettSimple.force(&pair, 1e-3 * pair.r_h().powi(3), 0.0, sigma);
        assert!(rel(f, 2.0 * PI * sigma * pair.r_h() * th.cos()) < 1e-14);
        let wall = Pair::wall(2e-5, th, th);
        let f = WillettSimple.force(&wall, 1e-18, 0.0, sigma);
        assert!(rel(f, 4.0 * PI * sigma * 2e-5 * th.cos()) < 1e-14);
    }
}

/// Weigert-Ripperger's toroid reduces to `2 pi sigma R cos(theta)` for a vanishing bridge at
/// contact; Willett's fitted contact force rises towards it as the bridge shrinks (finite
/// bridges pull less than the vanishing-volume limit).
#[test]
fn toroidal_and_fitted_laws_approach_the_contact_limit() {
    let sigma = 0.05;
    for theta in [0.0, 20.0, 40.0] {
        let th = deg(theta);
        let pair = Pair::spheres(1e-3, 1e-3, th, th);
        let limit = 2.0 * PI * sigma * pair.r_h() * th.cos();
        let tiny = 1e-14 * pair.r_h().powi(3);
        assert!(rel(WeigertRipperger.force(&pair, tiny, 0.0, sigma), limit) < 1e-3);
        let wall = Pair::wall(1e-3, th, th);
        let limit_wall = 4.0 * PI * sigma * 1e-3 * th.cos();
        assert!(
            rel(
                WeigertRipperger.force(&wall, 1e-14 * 1e-9, 0.0, sigma),
                limit_wall
            ) < 1e-3
        );
        let mut last = 0.0;
        for v_star in [1e-2, 1e-3, 1e-4] {
            let f = WillettFull.force(&pair, v_star * pair.r_h().powi(3), 0.0, sigma);
            assert!(f > last && f < limit, "theta {theta} V* {v_star}");
            last = f;
        }
        assert!(rel(last, limit) < 0.07, "theta {theta}");
    }
}

/// The immersion depth obeys the cap-volume relations it comes from (the paper's eq. 17 and the
/// sphere-plane analogue), including at gaps where the naive form cancels.
#[test]
fn immersion_depth_matches_cap_volume() {
    for gap in [0.0, 1e-9, 1e-6, 1e-4, 1e-2] {
        let pair = Pair::spheres(1e-3, 3e-3, 0.0, 0.0);
        let r = pair.r_h();
        let v = 1e-13;
        let d = Rabinovich::immersion_depth(&pair, v, gap);
        assert!(
            rel(2.0 * PI * r * (d * d + gap * d), v) < 1e-13,
            "gap {gap}"
        );
        let phi2 = 2.0 * d / r;
        assert!(
            rel(
                PI * phi2 * r * r * gap + 0.5 * PI * phi2 * phi2 * r.powi(3),
                v
            ) < 1e-13
        );
        let wall = Pair::wall(1e-3, 0.0, 0.0);
        let d = Rabinovich::immersion_depth(&wall, v, gap);
        assert!(
            rel(PI * 1e-3 * (d * d + 2.0 * gap * d), v) < 1e-13,
            "wall gap {gap}"
        );
    }
}

#[test]
fn rabinovich_small_gap_agrees_with_exact_as_gap_closes() {
    let pair = Pair::spheres(1e-4, 2.5e-4, deg(15.0), deg(25.0));
    let wall = Pair::wall(1e-4, deg(15.0), deg(25.0));
    let v = 1e-3 * pair.r_h().powi(3);
    let mut last = f64::INFINITY;
    for gap in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let mut worst: f64 = 0.0;
        for p in [pair, wall] {
            let exact = Rabinovich { small_gap: false }.force(&p, v, gap, 0.03);
            let small = Rabinovich { small_gap: true }.force(&p, v, gap, 0.03);
            worst = worst.max(rel(small, exact));
        }
        assert!(worst < last, "gap {gap}: {worst}");
        last = worst;
    }
    assert!(last < 1e-5);
    for p in [pair, wall] {
        let a = Rabinovich { small_gap: false }.force(&p, v, 0.0, 0.03);
        let b = Rabinovich { small_gap: true }.force(&p, v, 0.0, 0.03);
        assert_eq!(a, b);
    }
}

#[test]
fn every_law_decays_with_gap_in_range() {
    let pair = Pair::spheres(1e-4, 1e-4, deg(10.0), deg(10.0));
    let v = 1e-3 * pair.r_h().powi(3);
    let s_rup = Rupture::default().gap(&pair, v, 0.0);
    for model in ALL_LAWS {
        let mut last = model.force(&pair, v, 0.0, 0.07);
        for k in 1..=50 {
            let f = model.force(&pair, v, s_rup * k as f64 / 50.0, 0.07);
            assert!(f > 0.0 && f <= last * (1.0 + 1e-12), "{model} at step {k}");
            last = f;
        }
    }
}

#[test]
fn swapping_partners_changes_nothing_but_sign() {
    let pair = Pair::spheres(2e-5, 9e-5, deg(5.0), deg(40.0));
    let swapped = pair.swapped();
    let v = 3e-3 * pair.r_h().powi(3);
    for model in ALL_LAWS {
        for gap in [0.0, 1e-7, 1e-6] {
            assert_eq!(
                model.force(&pair, v, gap, 0.03),
                model.force(&swapped, v, gap, 0.03),
                "{model}"
            );
        }
    }
    for criterion in [
        RuptureCriterion::Lian,
        RuptureCriterion::Willett,
        RuptureCriterion::WillettUnequal,
        RuptureCriterion::Auto,
    ] {
        let r = Rupture {
            criterion,
            dynamic: true,
        };
        assert_eq!(r.gap(&pair, v, 0.01), r.gap(&swapped, v, 0.01));
    }
    let n = Vec3::new(1.0, 2.0, -0.5).normalize();
    let rel_ij = Relative {
        n,
        v: Vec3::new(0.3, -0.1, 0.7),
        w_s: Vec3::new(-2e-4, 1e-4, 3e-4),
    };
    let rel_ji = Relative {
        n: -n,
        v: -rel_ij.v,
        w_s: rel_ij.w_s,
    };
    for normal in [
        NormalViscous::Off,
        NormalViscous::Pitois,
        NormalViscous::AdamsPerchard,
    ] {
        for tangential in [
            TangentialViscous::Off,
            TangentialViscous::Goldman,
            TangentialViscous::Simple,
        ] {
            let visc = Viscous {
                eta: 0.1,
                normal,
                tangential,
                s_min_factor: 0.001,
            };
            for gap in [0.0, 1e-7, 5e-6, 1e-3] {
                let a = visc.force(&pair, v, gap, &rel_ij);
                let b = visc.force(&swapped, v, gap, &rel_ji);
                assert!((a.force_i + b.force_i).norm() <= 1e-14 * a.force_i.norm());
                assert!((a.torque_i - b.torque_j).norm() <= 1e-14 * a.torque_i.norm().max(1e-300));
                assert!((a.torque_j - b.torque_i).norm() <= 1e-14 * a.torque_j.norm().max(1e-300));
            }
        }
    }
}

/// Pitois with X = 1 (Adams-Perchard, or a bridge much larger than the gap) is Reynolds'
/// lubrication force `6 pi eta R*^2 v/S` between two spheres.
#[test]
fn pitois_reduces_to_reynolds() {
    let pair = Pair::spheres(1e-3, 4e-3, 0.0, 0.0);
    let r_star = pair.r_star();
    let eta = 0.1;
    let gap = 1e-5;
    let n = Vec3::new(0.0, 0.0, 1.0);
    let approach = Relative {
        n,
        v: Vec3::new(0.0, 0.0, 0.02),
        w_s: Vec3::zeros(),
    };
    let reynolds = 6.0 * PI * eta * r_star * r_star * 0.02 / gap;
    let off = |normal| Viscous {
        eta,
        normal,
        tangential: TangentialViscous::Off,
        s_min_factor: 0.0,
    };
    let ap = off(NormalViscous::AdamsPerchard).force(&pair, 1e-12, gap, &approach);
    assert!(
        rel(-ap.force_i.z, reynolds) < 1e-14,
        "repulsive on approach"
    );
    assert_eq!((ap.force_i.x, ap.force_i.y), (0.0, 0.0));
    let pitois = off(NormalViscous::Pitois).force(&pair, 1e6, gap, &approach);
    assert!(rel(-pitois.force_i.z, reynolds) < 1e-8);
    let small = off(NormalViscous::Pitois).force(&pair, 1e-14, gap, &approach);
    let x = 1.0 - 1.0 / (1.0 + 1e-14 / (PI * r_star * gap * gap)).sqrt();
    assert!(rel(-small.force_i.z, reynolds * x * x) < 1e-12);
    let separating = Relative {
        v: -approach.v,
        ..approach
    };
    assert!(
        off(NormalViscous::Pitois)
            .force(&pair, 1.0, gap, &separating)
            .force_i
            .z
            > 0.0
    );
    // S_min keeps contact finite: S = S_min there.
    let at_contact = Viscous {
        s_min_factor: 0.001,
        ..off(NormalViscous::AdamsPerchard)
    }
    .force(&pair, 1e-12, -1e-6, &approach);
    assert!(
        rel(
            -at_contact.force_i.z,
            6.0 * PI * eta * r_star * 0.02 / 0.001
        ) < 1e-12
    );
}

/// Goldman's sliding and rolling resistances, both regimes, against the closed forms; the log
/// coefficient is clamped at zero far out; the simple variant shares one coefficient.
#[test]
fn goldman_tangential_regimes_and_torques() {
    let pair = Pair::spheres(1e-3, 1e-3, 0.0, 0.0);
    let r = pair.r_star();
    let eta = 0.01;
    let n = Vec3::new(1.0, 0.0, 0.0);
    let slide = Relative {
        n,
        v: Vec3::new(0.5, 0.1, 0.0),
        w_s: Vec3::zeros(),
    };
    let roll = Relative {
        n,
        v: Vec3::zeros(),
        w_s: Vec3::new(0.0, 0.0, 1e-3),
    };
    let g = Viscous {
        eta,
        normal: NormalViscous::Off,
        tangential: TangentialViscous::Goldman,
        s_min_factor: 0.0,
    };
    let k = 6.0 * PI * eta * r;
    for gap in [0.01 * r, 0.5 * r] {
        let f = g.force(&pair, 1.0, gap, &slide);
        let c = 8.0 / 15.0 * (r / gap).ln() + 0.9588;
        assert!((f.force_i - (-k * c * Vec3::new(0.0, 0.1, 0.0))).norm() < 1e-14 * k * c);
        assert!((f.torque_i - (1e-3 * n).cross(&f.force_i)).norm() < 1e-20);
        assert_eq!(f.torque_i, f.torque_j);
        let f = g.force(&pair, 1.0, gap, &roll);
        let w_x_n = roll.w_s.cross(&n);
        let c = if gap < 0.1 * r {
            k * (2.0 / 15.0 * (r / gap).ln() - 0.2526)
        } else {
            let q = r / (gap + r);
            k / 8.0 * q.powi(4) * (1.0 - 3.0 * q / 8.0)
        };
        assert!(
            (f.force_i + c * w_x_n).norm() < 1e-12 * c * w_x_n.norm(),
            "gap {gap}"
        );
    }
    let far = g.force(&pair, 1.0, 10.0 * r, &slide);
    assert_eq!(far.force_i, Vec3::zeros());
    let simple = Viscous {
        tangential: TangentialViscous::Simple,
        ..g
    };
    let both = Relative {
        w_s: roll.w_s,
        ..slide
    };
    let f = simple.force(&pair, 1.0, 0.01 * r, &both);
    let c = 8.0 / 15.0 * 100f64.ln() + 0.9588;
    let expect = -k * c * (Vec3::new(0.0, 0.1, 0.0) + both.w_s.cross(&n));
    assert!((f.force_i - expect).norm() < 1e-13 * expect.norm());
    let wall = simple.force(&Pair::wall(1e-3, 0.0, 0.0), 1.0, 0.01 * r, &both);
    assert_eq!(wall.torque_j, Vec3::zeros());
}

#[test]
fn no_liquid_no_force() {
    let pair = Pair::spheres(1e-4, 1e-4, 0.2, 0.2);
    let rel_v = Relative {
        n: Vec3::x(),
        v: Vec3::new(1.0, 1.0, 0.0),
        w_s: Vec3::zeros(),
    };
    for v in [0.0, -1e-12, f64::NAN] {
        for model in ALL_LAWS {
            assert_eq!(model.force(&pair, v, 1e-7, 0.07), 0.0);
        }
        assert_eq!(
            Viscous {
                eta: 1.0,
                ..Viscous::default()
            }
            .force(&pair, v, 1e-7, &rel_v),
            ViscousForce::ZERO
        );
        assert_eq!(Rupture::default().gap(&pair, v, 0.0), 0.0);
    }
    let dry = Viscous {
        eta: 0.0,
        ..Viscous::default()
    };
    assert!(!dry.is_active());
    assert_eq!(dry.force(&pair, 1e-12, 1e-7, &rel_v), ViscousForce::ZERO);
}

#[test]
fn rupture_criteria() {
    let th = deg(20.0);
    let pair = Pair::spheres(1e-4, 1e-4, th, th);
    let v = 1e-3 * pair.r_h().powi(3);
    let lian = Rupture {
        criterion: RuptureCriterion::Lian,
        dynamic: false,
    }
    .gap(&pair, v, 0.0);
    assert!(rel(lian, (1.0 + th / 2.0) * v.cbrt()) < 1e-14);
    let w = Rupture {
        criterion: RuptureCriterion::Willett,
        dynamic: false,
    };
    let vs: f64 = 1e-3;
    let expect = 1e-4 * (1.0 + th / 2.0) * (vs.cbrt() + 0.1 * vs.powf(2.0 / 3.0));
    assert!(rel(w.gap(&pair, v, 0.0), expect) < 1e-13);
    // Equal radii: the unequal form is the equal one.
    let u = Rupture {
        criterion: RuptureCriterion::WillettUnequal,
        dynamic: false,
    };
    assert!(rel(u.gap(&pair, v, 0.0), expect) < 1e-13);
    assert_eq!(Rupture::default().gap(&pair, v, 0.0), w.gap(&pair, v, 0.0));
    // Unequal radii, larger radius r_a on the bottom of r_b/r_a.
    let p2 = Pair::spheres(1e-4, 3e-4, deg(10.0), deg(30.0));
    let r_h = p2.r_h();
    let vs2 = v / r_h.powi(3);
    let expect2 = r_h
        * (1.0 + deg(40.0) / 8.0 * (1.0 + 1.0 / 3.0))
        * (vs2.cbrt() + (1.0 / 6.0 - 0.4) * vs2.powf(2.0 / 3.0));
    assert!(rel(u.gap(&p2, v, 0.0), expect2) < 1e-13);
    assert_eq!(Rupture::default().gap(&p2, v, 0.0), u.gap(&p2, v, 0.0));
    // Pitois' dynamic factor.
    let ca = capillary_number(0.1, 0.5, 0.025);
    assert!(rel(ca, 2.0) < 1e-15);
    let dynamic = Rupture {
        criterion: RuptureCriterion::Willett,
        dynamic: true,
    };
    assert!(rel(dynamic.gap(&pair, v, ca), expect * (1.0 + 2f64.sqrt())) < 1e-13);
    assert_eq!(dynamic.gap(&pair, v, -1.0), w.gap(&pair, v, 0.0));
}

#[test]
fn film_thickness_round_trip() {
    for r in [1e-6, 1e-4, 2e-3] {
        for h_rel in [1e-12, 1e-8, 1e-4, 1e-2, 0.3, 3.0] {
            let h = h_rel * r;
            let l = film::liquid_for_thickness(r, h);
            assert!(rel(film::thickness(r, l), h) < 1e-13, "r {r} h {h}");
            let shell = 4.0 * PI / 3.0 * ((r + h).powi(3) - r.powi(3));
            if h_rel >= 1e-4 {
                assert!(rel(l, shell) < 1e-9);
            }
        }
    }
    assert_eq!(film::thickness(1e-3, 0.0), 0.0);
    assert_eq!(film::thickness(1e-3, -1.0), 0.0);
}

#[test]
fn formation_volumes() {
    // Equal spheres give the cap of the large-wall case; the two shares swap with the spheres.
    let (a, b) = sphere_sphere_volumes(1e-3, 2e-10, 1e-3, 2e-10);
    let (p, _) = large_wall_volumes(1e-3, 2e-10, 0.0);
    assert!(rel(a, p) < 1e-14 && a == b);
    assert!(rel(a, 1e-10 * (1.0 - 0.75f64.sqrt())) < 1e-14);
    let (x, y) = sphere_sphere_volumes(1e-3, 1e-9, 4e-3, 3e-9);
    let (y2, x2) = sphere_sphere_volumes(4e-3, 3e-9, 1e-3, 1e-9);
    assert_eq!((x, y), (x2, y2));
    assert!(rel(x, 0.5e-9 * (1.0 - (1.0f64 - 0.64).sqrt())) < 1e-14);
    assert!(rel(y, 1.5e-9 * (1.0 - (1.0f64 - 0.04).sqrt())) < 1e-14);
    let (_, w) = large_wall_volumes(1e-3, 0.0, 1e-6);
    assert!(rel(w, 1e-6 * PI * 1e-6 / 4.0) < 1e-14);
    let (p, w) = small_wall_volumes(1e-3, 6e-9, 2.5e-4, 1e-6);
    assert!(rel(p, 6e-9 * 2.5e-4 / 6e-3) < 1e-14);
    assert!(rel(w, 2.0 * 1e-6 * 1e-3 * 2.5e-4) < 1e-14);
    assert_eq!(sphere_sphere_volumes(1e-3, -1.0, 1e-3, -1.0), (0.0, 0.0));
    assert!(FormationCriterion::Film.reached(1e-6, 6e-7, 5e-7));
    assert!(!FormationCriterion::Film.reached(1e-6, 4e-7, 5e-7));
    assert!(!FormationCriterion::Contact.reached(1e-9, 1e-6, 1e-6));
    assert!(FormationCriterion::Contact.reached(0.0, 0.0, 0.0));
}

#[test]
fn model_names_round_trip() {
    for model in ALL_LAWS {
        assert_eq!(model.to_string().parse::<CapillaryModel>().unwrap(), model);
    }
    let err = "young".parse::<CapillaryModel>().unwrap_err();
    assert!(err.to_string().contains("young") && err.to_string().contains("willett-simple"));
}

#[test]
fn willett_fit_range_is_reported_and_outside_stays_finite() {
    let inside = Pair::spheres(1e-4, 1e-4, deg(30.0), deg(30.0));
    assert!(WillettFull.in_fit_range(&inside, 1e-2 * 1e-12));
    assert!(!WillettFull.in_fit_range(&inside, 0.2 * 1e-12));
    let steep = Pair::spheres(1e-4, 1e-4, deg(70.0), deg(70.0));
    assert!(!CapillaryModel::Willett.in_fit_range(&steep, 1e-2 * 1e-12));
    // Below V* of about 1e-5 the fit's contact force passes 2 pi R sigma, the perfectly
    // wetting bridge's: reported as outside the fit.
    let wetting = Pair::spheres(1e-4, 1e-4, 0.0, 0.0);
    let r = wetting.r_h();
    for (v_star, inside) in [(1e-3, true), (1e-4, true), (1e-6, false), (1e-8, false)] {
        let v = v_star * r.powi(3);
        let over =
            WillettFull.force(&wetting, v, 0.0, 0.07) > 2.0 * std::f64::consts::PI * r * 0.07;
        assert_eq!(WillettFull.in_fit_range(&wetting, v), inside, "V* {v_star}");
        assert_eq!(over, !inside, "V* {v_star}");
    }
    assert!(CapillaryModel::Rabinovich.in_fit_range(&steep, 1.0));
    for v_star in [1e-30, 1e-9, 0.3, 2.0, 50.0] {
        for theta in [0.0, 60.0, 80.0, 89.0] {
            let p = Pair::spheres(1e-4, 1e-4, deg(theta), deg(theta));
            let v = v_star * 1e-12;
            let contact = WillettFull.force(&p, v, 0.0, 0.07);
            for gap in [0.0, 1e-9, 1e-6, 1e-4, 1e-2, 1.0] {
                let f = WillettFull.force(&p, v, gap, 0.07);
                assert!(
                    f.is_finite() && f >= 0.0 && f <= contact,
                    "V* {v_star} theta {theta} gap {gap}"
                );
            }
        }
    }
}

fn viscous_all() -> Vec<Viscous> {
    let mut out = Vec::new();
    for normal in [NormalViscous::Pitois, NormalViscous::AdamsPerchard] {
        for tangential in [TangentialViscous::Goldman, TangentialViscous::Simple] {
            out.push(Viscous {
                eta: 1.0,
                normal,
                tangential,
                s_min_factor: 0.001,
            });
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Over the stress ranges (issue-level: V* 1e-7 to 0.5, partners from a wire of a twentieth
    /// of the radius to a sphere twenty times larger and a plane, contact angles to 89 deg,
    /// overlap to three rupture gaps, 10 m/s, 10 Pa s).
    #[test]
    fn every_law_is_finite_and_non_negative(
        r_i in 1e-6f64..1e-2,
        ratio in 0.05f64..20.0,
        wall in any::<bool>(),
        th_i in 0.0f64..89.0,
        th_j in 0.0f64..89.0,
        log_v_star in (1e-7f64).ln()..(0.5f64).ln(),
        gap_over_rupture in -0.5f64..3.0,
        sigma in 0.01f64..0.08,
        eta in 0.0f64..10.0,
        speed in prop::array::uniform3(-10.0f64..10.0),
        spin in prop::array::uniform3(-1e4f64..1e4),
    ) {
        let pair = if wall {
            Pair::wall(r_i, deg(th_i), deg(th_j))
        } else {
            Pair::spheres(r_i, r_i * ratio, deg(th_i), deg(th_j))
        };
        let volume = log_v_star.exp() * pair.r_h().powi(3);
        let v = Vec3::from(speed);
        let ca = capillary_number(eta, v.norm(), sigma);
        for criterion in [RuptureCriterion::Lian, RuptureCriterion::Willett, RuptureCriterion::WillettUnequal, RuptureCriterion::Auto] {
            for dynamic in [false, true] {
                let s = Rupture { criterion, dynamic }.gap(&pair, volume, ca);
                prop_assert!(s.is_finite() && s > 0.0);
            }
        }
        let gap = gap_over_rupture * Rupture::default().gap(&pair, volume, 0.0);
        for model in ALL_LAWS {
            let f = model.force(&pair, volume, gap, sigma);
            prop_assert!(f.is_finite() && f >= 0.0, "{} gave {}", model, f);
            // The jump when a bridge forms or ruptures is bounded: never more than twice the
            // contact force of a perfectly wetting bridge, 2 pi sigma R (R the sphere-equivalent
            // radius). Not the force at contact: with large angles and volumes the exact bridge,
            // and the toroid, pull harder a little apart than at contact.
            // Laws outside their fit range are only held to finite values.
            let bound = 4.0 * std::f64::consts::PI * sigma * pair.sphere_equivalent_radius();
            if model.in_fit_range(&pair, volume) {
                prop_assert!(f <= bound, "{}: {} at the gap, bound {}", model, f, bound);
            }
        }
        let rel_v = Relative { n: Vec3::new(0.0, 0.6, 0.8), v, w_s: r_i * Vec3::from(spin) };
        for visc in viscous_all() {
            let visc = Viscous { eta, ..visc };
            let f = visc.force(&pair, volume, gap, &rel_v);
            prop_assert!(f.force_i.iter().chain(f.torque_i.iter()).chain(f.torque_j.iter()).all(|x| x.is_finite()));
            // Dissipative: the force never pushes along the relative translational motion's
            // normal component.
            prop_assert!(f.force_i.dot(&rel_v.n) * rel_v.v.dot(&rel_v.n) <= 0.0);
        }
        let h = film::thickness(r_i, volume);
        prop_assert!(h.is_finite() && h >= 0.0);
    }
}

#[test]
fn invalid_geometry_gives_zero_not_nan() {
    let bad = [
        Pair::spheres(0.0, 1e-4, 0.1, 0.1),
        Pair::spheres(-1e-4, 1e-4, 0.1, 0.1),
        Pair::spheres(1e-4, f64::INFINITY, 0.1, 0.1),
        Pair::spheres(1e-4, f64::NAN, 0.1, 0.1),
        Pair::wall(0.0, 0.1, 0.1),
        Pair::wall(1e-4, f64::NAN, 0.1),
    ];
    let rel_v = Relative {
        n: Vec3::z(),
        v: Vec3::new(1.0, 0.0, 1.0),
        w_s: Vec3::x(),
    };
    for pair in bad {
        assert!(!pair.is_valid());
        for model in ALL_LAWS {
            assert_eq!(
                model.force(&pair, 1e-15, 1e-7, 0.07),
                0.0,
                "{model} {pair:?}"
            );
        }
        assert_eq!(Rupture::default().gap(&pair, 1e-15, 0.0), 0.0);
        let visc = Viscous {
            eta: 0.1,
            ..Viscous::default()
        };
        assert_eq!(visc.force(&pair, 1e-15, 1e-7, &rel_v), ViscousForce::ZERO);
    }
    // A NaN gap counts as contact.
    let pair = Pair::spheres(1e-4, 1e-4, 0.1, 0.1);
    for model in ALL_LAWS {
        assert_eq!(
            model.force(&pair, 1e-15, f64::NAN, 0.07),
            model.force(&pair, 1e-15, 0.0, 0.07)
        );
    }
}

/// Weigert-Ripperger against the exact bridge (Fig. 4a: r = 2.381 mm, V* = 1e-3, theta = 0):
/// close near contact; further out its volume correlation keeps the half-filling angle near its
/// contact value while the exact one falls, which is where the law's large errors come from;
/// the toroid itself, given the exact angle, stays close.
#[test]
fn weigert_is_close_to_young_laplace_near_contact_and_departs_through_its_filling_angle() {
    use wetdem::bridge::young_laplace::Branch;
    let pair = Pair::spheres(2.381e-3, 2.381e-3, 0.0, 0.0);
    let (volume, sigma) = (13.6e-12, 0.0206);
    let branch = Branch::solve(&pair, volume).unwrap();
    let s_rup = branch.rupture_gap();
    for fraction in [0.0, 0.025, 0.05] {
        let gap = fraction * s_rup;
        let exact = branch.force(gap, sigma).unwrap();
        let law = WeigertRipperger.force(&pair, volume, gap, sigma);
        assert!(
            rel(law, exact) < 0.05,
            "S = {fraction} S_rup: {law} vs {exact}"
        );
    }
    for fraction in [0.1, 0.25] {
        let gap = fraction * s_rup;
        let m = branch.meniscus_at(gap, sigma).unwrap();
        let toroid = WeigertRipperger::toroid_force(&pair, m.beta_1, gap, sigma);
        assert!(
            rel(toroid, m.force()) < 0.06,
            "S = {fraction} S_rup: {toroid} vs {}",
            m.force()
        );
    }
    let half = 0.5 * s_rup;
    let exact_beta = branch.meniscus_at(half, sigma).unwrap().beta_1;
    let law_beta = WeigertRipperger::filling_angle(&pair, volume, half);
    let at_contact = WeigertRipperger::filling_angle(&pair, volume, 0.0);
    assert!(law_beta > 1.5 * exact_beta, "{law_beta} vs {exact_beta}");
    assert!(law_beta > 0.95 * at_contact);
}

/// Every law's name reads back as that law, and an unknown one names the ones that exist.
#[test]
fn law_names_parse_and_unknown_names_list_the_known_ones() {
    use wetdem::bridge::{FormationCriterion, NormalViscous, RuptureCriterion, TangentialViscous};
    assert_eq!("adams-perchard".parse(), Ok(NormalViscous::AdamsPerchard));
    assert_eq!("goldman".parse(), Ok(TangentialViscous::Goldman));
    assert_eq!(
        "willett-unequal".parse(),
        Ok(RuptureCriterion::WillettUnequal)
    );
    assert_eq!("contact".parse(), Ok(FormationCriterion::Contact));
    let e = "never".parse::<RuptureCriterion>().unwrap_err().to_string();
    assert_eq!(
        e,
        "unknown rupture criterion `never` (expected lian, willett, willett-unequal, auto, young-laplace)"
    );
    let e = "stokes"
        .parse::<TangentialViscous>()
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "unknown tangential viscous law `stokes` (expected off, goldman, simple)"
    );
}
