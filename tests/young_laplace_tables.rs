//! The `young-laplace` capillary law against the Young-Laplace solver it is tabulated from:
//! within 0.5 % at random bridges over the ranges of Table 4 (both materials, every class pair,
//! walls, mixed angles, V* from formation to the largest the solver resolves).

use proptest::prelude::*;
use wetdem::bridge::capillary::CapillaryLaw;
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

/// Each table's stated bound, and where it misses the target, the place: between a glass sphere
/// (15 deg) and a steel plane (45 deg) the solver's rupture gap bends sharply near V* = 0.18
/// (validation/models.md), and that table says so rather than claim its target.
#[test]
fn every_table_states_its_error_and_all_but_the_glass_wall_one_meet_the_target() {
    let glass_on_steel = Family::of(&Pair::wall(1.0, 15f64.to_radians(), 45f64.to_radians())).0;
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
            t.meets_target() || t.family == glass_on_steel,
            "{:?}",
            t.family
        );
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
        prop_assert!(((tabulated - rupture) / rupture).abs() < 5e-3, "rupture {tabulated} against {rupture}");
        let gap = fraction * rupture;
        let exact = branch.force(gap, SIGMA).expect("a stable bridge");
        let force = law().force(&pair, volume, gap, SIGMA);
        prop_assert_eq!(law().in_fit_range(&pair, volume), table.meets_target());
        if table.meets_target() {
            prop_assert!(((force - exact) / exact).abs() < 5e-3, "{force} against {exact} at V* = {v_star:e}, S = {gap:e}");
        }
    }
}
