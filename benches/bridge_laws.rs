//! Time per bridge evaluation: each capillary law alone, and the combination an engine runs per
//! bridge and step (capillary + Pitois + Goldman + the static rupture check, whose gap the
//! engines keep with the bridge).

use criterion::measurement::WallTime;
use criterion::{
    black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput,
};
use wetdem::bridge::transfer::TransferShape;
use wetdem::bridge::*;

struct Combined<'a, 'b> {
    c: &'a mut BenchmarkGroup<'b, WallTime>,
    name: &'static str,
}

const GAPS: usize = 64;

/// A sweep of gaps across the bridge's life, so branch prediction sees a realistic mix.
fn gaps(pair: &Pair, volume: f64) -> Vec<f64> {
    let s_rup = Rupture::default().gap(pair, volume, 0.0);
    (0..GAPS)
        .map(|k| s_rup * (k as f64 / (GAPS - 4) as f64 - 0.02))
        .collect()
}

impl CapillaryVisitor for Combined<'_, '_> {
    type Out = ();
    fn visit<C: CapillaryLaw>(self, law: C) {
        let pair = Pair::spheres(1e-3, 1.5e-3, 0.35, 0.35);
        let volume = 2e-3 * pair.r_h().powi(3);
        let gaps = gaps(&pair, volume);
        let viscous = Viscous {
            eta: 0.1,
            normal: NormalViscous::Pitois,
            tangential: TangentialViscous::Goldman,
            s_min_factor: 0.001,
        };
        let s_rup = Rupture::default().gap(&pair, volume, 0.0);
        let rel = Relative {
            n: Vec3::new(0.0, 0.6, 0.8),
            v: Vec3::new(0.01, -0.02, 0.03),
            w_s: Vec3::new(1e-4, 0.0, -2e-4),
        };
        let constants = pair.constants();
        let terms = law.volume_terms(&pair, volume);
        self.c
            .bench_function(format!("combined/{}", self.name), |b| {
                b.iter(|| {
                    let mut acc = Vec3::zeros();
                    for &gap in &gaps {
                        if gap > black_box(s_rup) {
                            continue;
                        }
                        let f =
                            law.force_with(black_box(&pair), &constants, &terms, volume, gap, 0.07);
                        let v = viscous.force_with(&pair, &constants, volume, gap, &rel);
                        acc += f * rel.n + v.force_i + v.torque_i;
                    }
                    acc
                })
            });
    }
}

/// One capillary law alone over a bridge's gaps, called as the engines call it: the bridge's
/// constants (the pair's and the law's volume terms) kept, the formation checks done once.
struct Alone<'a, 'b> {
    c: &'a mut BenchmarkGroup<'b, WallTime>,
    name: &'static str,
    pair: Pair,
    tag: &'static str,
}
impl CapillaryVisitor for Alone<'_, '_> {
    type Out = ();
    fn visit<C: CapillaryLaw>(self, law: C) {
        let volume = 2e-3 * self.pair.r_h().powi(3);
        let gaps = gaps(&self.pair, volume);
        let pair = self.pair;
        let constants = pair.constants();
        let terms = law.volume_terms(&pair, volume);
        self.c
            .bench_function(format!("capillary/{}/{}", self.tag, self.name), |b| {
                b.iter(|| {
                    gaps.iter()
                        .map(|&g| {
                            law.force_with(black_box(&pair), &constants, &terms, volume, g, 0.07)
                        })
                        .sum::<f64>()
                })
            });
    }
}

fn capillary_laws(criterion: &mut Criterion) {
    let mut group = criterion.benchmark_group("bridge");
    // Throughput counts single evaluations, so criterion's element rate is per bridge.
    group.throughput(Throughput::Elements(GAPS as u64));
    let c = &mut group;
    for model in CapillaryModel::CLOSED_FORMS {
        model.dispatch(Alone {
            c,
            name: model.name(),
            pair: Pair::spheres(1e-3, 1.5e-3, 0.35, 0.35),
            tag: "spheres",
        });
    }
    for model in [
        CapillaryModel::Rabinovich,
        CapillaryModel::RabinovichSmallGap,
    ] {
        let pair = Pair::wall(1e-3, 0.35, 0.5);
        let volume = 2e-12;
        let gaps = gaps(&pair, volume);
        c.bench_function(
            format!("capillary/wall/{}/dispatch-per-call", model.name()),
            |b| {
                b.iter(|| {
                    gaps.iter()
                        .map(|&g| model.force(black_box(&pair), volume, g, 0.07))
                        .sum::<f64>()
                })
            },
        );
    }
    for model in CapillaryModel::CLOSED_FORMS {
        model.dispatch(Combined {
            c,
            name: model.name(),
        });
    }
    // The exact law, from tables of the two families above.
    let (spheres, wall) = (
        Pair::spheres(1e-3, 1.5e-3, 0.35, 0.35),
        Pair::wall(1e-3, 0.35, 0.5),
    );
    let exact =
        tables::YoungLaplace::build(&[tables::Family::of(&spheres).0, tables::Family::of(&wall).0]);
    for (pair, tag) in [(spheres, "spheres"), (wall, "wall")] {
        Alone {
            c,
            name: "young-laplace",
            pair,
            tag,
        }
        .visit(exact.clone());
    }
    Alone {
        c,
        name: "rabinovich",
        pair: wall,
        tag: "wall",
    }
    .visit(Rabinovich { small_gap: false });
    Combined {
        c,
        name: "young-laplace",
    }
    .visit(exact);
    group.finish();
}

/// The liquid kernel on a store of 10 000 live bridges: one pass presenting every bridge
/// (look-up, rupture check, capillary + Pitois + Goldman), then the step's finish.
fn liquid_step(criterion: &mut Criterion) {
    use wetdem::liquid::*;
    const N: u64 = 10_000;
    struct Run<'a>(&'a mut Criterion);
    impl LawSetVisitor for Run<'_> {
        type Out = ();
        fn visit<C: CapillaryLaw>(self, laws: LawSet<C>) {
            let bodies: Vec<Body> = (0..N + 1)
                .map(|tag| Body {
                    tag,
                    radius: 1e-3 * (1.0 + 0.3 * (tag % 3) as f64),
                    theta: 0.3,
                    liquid: 1e-11,
                })
                .collect();
            let rel = Relative {
                n: Vec3::z(),
                v: Vec3::new(0.01, 0.0, 0.02),
                w_s: Vec3::zeros(),
            };
            let mut liquid = Liquid::new();
            let mut events = StepEvents::default();
            for k in 0..N as usize {
                laws.particles(&liquid, &bodies[k], &bodies[k + 1], 0.0, &rel, &mut events);
            }
            liquid.finish_step(events, &|_: &TransferShape, _: f64| 0.5, Unvisited::Keep);
            assert_eq!(liquid.bridges.len(), N as usize);
            let mut group = self.0.benchmark_group("liquid");
            group.throughput(Throughput::Elements(N));
            // Bodies k and k + 1, 1 um apart.
            let bridge = |liquid: &Liquid, k: usize, events: &mut StepEvents| {
                laws.particles(liquid, &bodies[k], &bodies[k + 1], 1e-6, &rel, events)
            };
            group.bench_function("kernel-existing-bridges", |b| {
                b.iter(|| {
                    let mut events = StepEvents::default();
                    let mut acc = Vec3::zeros();
                    for k in 0..N as usize {
                        if let Some(f) = bridge(&liquid, k, &mut events) {
                            acc += f.force_a;
                        }
                    }
                    (acc, events)
                })
            });
            group.bench_function("kernel-and-finish", |b| {
                b.iter(|| {
                    let mut events = StepEvents::default();
                    for k in 0..N as usize {
                        bridge(&liquid, k, &mut events);
                    }
                    liquid.finish_step(events, &|_: &TransferShape, _: f64| 0.5, Unvisited::Rupture)
                })
            });
            group.finish();
        }
    }
    let laws = Laws {
        capillary: CapillaryModel::Rabinovich,
        tables: Default::default(),
        viscous: Viscous {
            eta: 0.1,
            ..Viscous::default()
        },
        rupture: Rupture::default(),
        formation: FormationCriterion::Film,
        sigma: 0.07,
    };
    laws.dispatch(Run(criterion));
}

criterion_group!(benches, capillary_laws, liquid_step);
criterion_main!(benches);
