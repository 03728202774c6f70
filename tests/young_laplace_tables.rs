//! The `young-laplace` capillary law against the Young-Laplace solver it is tabulated from:
//! within 0.5 % at random bridges over the ranges of Table 4 (both materials, every class pair,
//! walls, mixed angles, V* from formation to the largest the solver resolves).

use proptest::prelude::*;
use wetdem::bridge::capillary::{CapillaryLaw, Rabinovich};
use wetdem::bridge::tables::{Family, YoungLaplace, TARGET_ERROR, V_STAR_MIN};
use wetdem::bridge::young_laplace::Branch;
use wetdem::bridge::Pair;

const SIGMA: f64 = 0.07275;

/// Every bridge of Table 4: POM (40 deg) and glass (15 deg) spheres of 3, 5, 7 and 10 mm with
/// each other and with the steel walls and wires (45 deg, planes for the force); and one pair
/// of the two materials, for unequal angles on unequal spheres.
fn table4_pairs() -> Vec<Pair> {
    let radii = [1.5e-3, 2.5e-3, 3.5e-3, 5e-3];
    let (pom, glass, steel) = (40f64.to_radians(), 15f64.to_radians(), 45f64.to_radians());
    let mut pairs = Vec::new();
    for (ta, tb) in [(pom, pom), (glass, glass)] {
        for (i, &ra) in radii.iter().enumerate() {
            for &rb in &radii[i..] {
                pairs.push(Pair::spheres(ra, rb, ta, tb));
            }
        }
    }
    pairs.push(Pair::spheres(2.5e-3, 3.5e-3, glass, pom));
    for theta in [pom, glass] {
        for &r in &radii {
            pairs.push(Pair::wall(r, theta, steel));
        }
    }
    pairs
}

fn law() -> &'static YoungLaplace {
    static LAW: std::sync::OnceLock<YoungLaplace> = std::sync::OnceLock::new();
    LAW.get_or_init(|| {
        let families: Vec<Family> = table4_pairs().iter().map(|p| Family::of(p).0).collect();
        // Built afresh, not read from a cache: this checks what the code builds now.
        let law = YoungLaplace::build_in(&families, None);
        assert!(law.failures().is_empty(), "{:?}", law.failures());
        law
    })
}

/// Each table's stated bound, and where it misses the target, the place: between a sphere and
/// a steel plane (45 deg) the solver's rupture gap jumps where its fold search meets the bend of
/// the meridian (validation/models.md, section 2), near V* = 0.18 for glass (15 deg) and near
/// V* = 1.5e-3 for POM (40 deg), and those two tables say so rather than claim their target.
#[test]
fn every_table_states_its_error_and_all_but_the_two_wall_ones_meet_the_target() {
    let on_steel =
        |theta: f64| Family::of(&Pair::wall(1.0, theta.to_radians(), 45f64.to_radians())).0;
    let (glass_on_steel, pom_on_steel) = (on_steel(15.0), on_steel(40.0));
    for t in law().tables() {
        eprintln!(
            "{:?}: nodes {:?}, error {:.2e} at (V*, S*) = {:?}, V* up to {:.3}",
            t.family,
            t.nodes(),
            t.error(),
            t.worst(),
            t.v_star_max
        );
        assert!(t.error().is_finite());
        assert_eq!(t.meets_target(), t.error() <= TARGET_ERROR);
        assert!(
            t.meets_target() || t.family == glass_on_steel || t.family == pom_on_steel,
            "{:?}",
            t.family
        );
    }
}

/// Where the law has no table for a bridge it gives Rabinovich's force and reports the bridge
/// outside its fit (engines warn): past a table's largest volume, for a family it was not built
/// for, and for a family the solver cannot tabulate. Equal spheres of 89.5 deg are one: their
/// bridges have no neck between the bodies even at V* = 1e-7 (validation/models.md, section 2).
#[test]
fn without_a_table_the_law_falls_back_to_rabinovich_and_says_so() {
    let rabinovich = Rabinovich { small_gap: false };
    let pom = 40f64.to_radians();
    let inside = Pair::spheres(2.5e-3, 2.5e-3, pom, pom);
    let r3 = 2.5e-3f64.powi(3);
    let table = law()
        .tables()
        .iter()
        .find(|t| t.family == Family::of(&inside).0)
        .expect("a table");
    // Inside, the table's force, which differs from Rabinovich's.
    let volume = 1e-3 * r3;
    assert!(law().in_fit_range(&inside, volume));
    let (exact, fallback) = (
        law().force(&inside, volume, 1e-5, SIGMA),
        rabinovich.force(&inside, volume, 1e-5, SIGMA),
    );
    assert!(
        ((exact - fallback) / exact).abs() > 1e-2,
        "{exact} {fallback}"
    );
    let mut outside = vec![(inside, 1.5 * table.v_star_max * r3)];
    outside.push((
        Pair::spheres(2.5e-3, 2.5e-3, 30f64.to_radians(), 30f64.to_radians()),
        volume,
    ));
    let convex = 89.5f64.to_radians();
    let convex = Pair::spheres(2.5e-3, 2.5e-3, convex, convex);
    let untabulated = YoungLaplace::build_in(&[Family::of(&convex).0], None);
    assert_eq!(untabulated.failures().len(), 1);
    assert!(untabulated.tables().is_empty());
    assert!(!untabulated.in_fit_range(&convex, volume));
    assert_eq!(
        untabulated.force(&convex, volume, 1e-5, SIGMA),
        rabinovich.force(&convex, volume, 1e-5, SIGMA)
    );
    for (pair, volume) in outside {
        assert!(!law().in_fit_range(&pair, volume));
        for gap in [0.0, 1e-5, 1e-4] {
            assert_eq!(
                law().force(&pair, volume, gap, SIGMA),
                rabinovich.force(&pair, volume, gap, SIGMA)
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn the_tabulated_force_is_within_half_a_percent_of_the_solver(
        which in 0usize..1000,
        ln_v in 0.0f64..1.0,
        fraction in 0.0f64..1.0,
        swap in any::<bool>(),
    ) {
        let pairs = table4_pairs();
        let pair = pairs[which % pairs.len()];
        let pair = if swap { pair.swapped() } else { pair };
        let (family, r_1) = Family::of(&pair);
        let table = law().tables().iter().find(|t| t.family == family).expect("a table");
        let v_star = (V_STAR_MIN.ln() + ln_v * (table.v_star_max.ln() - V_STAR_MIN.ln())).exp();
        let volume = v_star * r_1.powi(3);
        let branch = Branch::solve(&pair, volume).expect("the solver resolves the bridge");
        let rupture = branch.rupture_gap();
        let tabulated = table.rupture_gap(v_star).expect("inside the table") * r_1;
        let gap = fraction * rupture;
        let exact = branch.force(gap, SIGMA).expect("a stable bridge");
        let force = law().force(&pair, volume, gap, SIGMA);
        // Where a table misses its target it says so: the law reports those bridges outside
        // the fit.
        let met = table.meets_target_at(v_star);
        prop_assert_eq!(law().in_fit_range(&pair, volume), met);
        if met {
            prop_assert!(((tabulated - rupture) / rupture).abs() < 5e-3, "rupture {tabulated} against {rupture}");
            prop_assert!(((force - exact) / exact).abs() < 5e-3, "{force} against {exact} at V* = {v_star:e}, S = {gap:e}");
        }
    }
}
