//! The liquid bookkeeping: conservation over many random formation/rupture steps, scaling that
//! never makes a holding negative, independence of pair order and thread split, the packing
//! used for MPI migration and restarts, and the kernel against the bridge laws it calls.

use wetdem::bridge::formation::sphere_sphere_volumes;
use wetdem::bridge::transfer::{TransferPartner, TransferShape};
use wetdem::bridge::*;
use wetdem::liquid::*;

/// xorshift64*: a fixed, dependency-free random stream so every run sees the same scenes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545F4914F6CDD1D)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn transfer(shape: &TransferShape, v_star: f64) -> f64 {
    // Any ratio in [0, 1] that depends on the shape tests the bookkeeping.
    (0.35 + 0.3 * v_star.min(1.0) + 0.1 * shape.theta_i - 0.05 * shape.ratio.min(2.0))
        .clamp(0.0, 1.0)
}

fn laws(formation: FormationCriterion) -> Laws {
    Laws {
        capillary: CapillaryModel::Rabinovich,
        tables: Default::default(),
        viscous: Viscous {
            eta: 0.01,
            ..Viscous::default()
        },
        rupture: Rupture::default(),
        formation,
        sigma: 0.07,
    }
}

/// The kernel over these laws: Rabinovich's capillary law, the one [`laws`] names.
fn law_set(laws: &Laws) -> LawSet<Rabinovich> {
    assert_eq!(laws.capillary, CapillaryModel::Rabinovich);
    LawSet::new(Rabinovich { small_gap: false }, laws)
}

/// A bridge of `volume` between two equal spheres of contact angle `theta`, shared equally.
fn equal_spheres_bridge(volume: f64, theta: f64) -> Bridge {
    Bridge {
        volume,
        element: 0,
        shape: TransferShape {
            partner: TransferPartner::Sphere,
            ratio: 1.0,
            theta_i: theta,
            theta_j: theta,
        },
        first_share: 0.5 * volume,
    }
}

/// Partners on the z axis, the second moving at `v_z` relative to the first, neither spinning.
fn along_z(v_z: f64) -> Relative {
    Relative {
        n: Vec3::new(0.0, 0.0, 1.0),
        v: Vec3::new(0.0, 0.0, v_z),
        w_s: Vec3::zeros(),
    }
}

#[derive(Clone)]
struct Scene {
    bodies: Vec<Body>,
    liquid: Liquid,
}

fn scene(rng: &mut Rng, n: usize) -> Scene {
    let bodies = (0..n)
        .map(|k| {
            let radius = rng.uniform(1e-4, 4e-4);
            Body {
                tag: 1000 + 7 * k as u64,
                radius,
                theta: rng.uniform(0.0, 0.6),
                liquid: film::liquid_for_thickness(radius, rng.uniform(0.0, 6e-6)),
            }
        })
        .collect();
    let mut liquid = Liquid::new();
    liquid.add_wall(1e-5, 2e-13);
    liquid.add_wall(3e-6, 0.0);
    Scene { bodies, liquid }
}

/// One interaction of a step: which bodies (indices) or wall, at which gap.
#[derive(Clone, Copy)]
enum Visit {
    Pair(usize, usize, f64),
    Wall(usize, WallId, u64, f64),
}

fn random_visits(rng: &mut Rng, n: usize) -> Vec<Visit> {
    let mut visits = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            if rng.below(3) == 0 {
                visits.push(Visit::Pair(a, b, rng.uniform(-2e-6, 2.5e-5)));
            }
        }
        for w in 0..2 {
            if rng.below(2) == 0 {
                visits.push(Visit::Wall(
                    a,
                    w,
                    rng.next() % 5,
                    rng.uniform(-2e-6, 2.5e-5),
                ));
            }
        }
    }
    visits
}

struct Step<'a> {
    visits: &'a [Visit],
    removed: &'a [usize],
}

/// Runs one step the way an engine does, with the visits in the given order, split over
/// `threads` event buffers merged in reverse; pairs are presented in `flip` order.
/// The random scenes' walls: wall 0 a large plane, the others wires of 50 um.
fn site(wall: WallId, element: u64) -> WallSite {
    let size = if wall == 0 {
        WallSize::Large
    } else {
        WallSize::Wire { radius: 5e-5 }
    };
    WallSite {
        wall,
        element,
        theta: 0.3,
        size,
    }
}

fn run_step(
    laws: &LawSet<impl CapillaryLaw>,
    s: &mut Scene,
    step: &Step,
    order: &[usize],
    threads: usize,
    flip: bool,
) -> StepOutcome {
    let mut buffers: Vec<StepEvents> = (0..threads).map(|_| StepEvents::default()).collect();
    for (k, &i) in order.iter().enumerate() {
        let events = &mut buffers[k % threads];
        let n = Vec3::new(0.0, 0.0, 1.0);
        let rel = Relative {
            n,
            v: Vec3::new(0.01, 0.0, 0.02),
            w_s: Vec3::zeros(),
        };
        match step.visits[i] {
            Visit::Pair(a, b, gap) => {
                let (a, b, rel) = if flip {
                    (
                        b,
                        a,
                        Relative {
                            n: -n,
                            v: -rel.v,
                            ..rel
                        },
                    )
                } else {
                    (a, b, rel)
                };
                laws.particles(&s.liquid, &s.bodies[a], &s.bodies[b], gap, &rel, events);
            }
            Visit::Wall(a, wall, element, gap) => {
                laws.wall(
                    &s.liquid,
                    &s.bodies[a],
                    &site(wall, element),
                    gap,
                    &rel,
                    events,
                );
            }
        }
    }
    let mut events = StepEvents::default();
    for b in buffers.into_iter().rev() {
        events.merge(b);
    }
    for &r in step.removed {
        events.remove_particle(s.bodies[r].tag, s.bodies[r].liquid);
    }
    let outcome = s.liquid.finish_step(events, &transfer, Unvisited::Rupture);
    for c in &outcome.particles {
        let body = s
            .bodies
            .iter_mut()
            .find(|b| b.tag == c.tag)
            .expect("a change for a known particle");
        body.liquid = c.apply(body.liquid);
    }
    let gone: Vec<u64> = step.removed.iter().map(|&r| s.bodies[r].tag).collect();
    for b in s.bodies.iter_mut().filter(|b| gone.contains(&b.tag)) {
        b.liquid = 0.0;
    }
    outcome
}

/// One step in the visits' own order on one thread: the reference a split run must reach.
fn run_in_order(
    laws: &LawSet<impl CapillaryLaw>,
    s: &mut Scene,
    visits: &[Visit],
    removed: &[usize],
) -> StepOutcome {
    let order: Vec<usize> = (0..visits.len()).collect();
    run_step(laws, s, &Step { visits, removed }, &order, 1, false)
}

/// Every body of a split run holds what the single store's does, to rounding of `total`.
fn assert_same_holdings(one: &[Body], split: &[Body], total: f64) {
    for (x, y) in one.iter().zip(split) {
        assert!(y.liquid >= 0.0);
        assert!(
            (x.liquid - y.liquid).abs() <= 1e-13 * total,
            "{} vs {}",
            x.liquid,
            y.liquid
        );
    }
}

fn particle_total(s: &Scene) -> f64 {
    s.bodies.iter().map(|b| b.liquid).sum()
}

#[test]
fn liquid_is_conserved_over_random_formation_and_rupture() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let mut s = scene(&mut rng, 24);
    let initial = particle_total(&s) + s.liquid.ledger(0.0).total();
    let (mut formed, mut ruptured, mut scaled_to_zero) = (0, 0, 0);
    for step in 0..400 {
        let visits = random_visits(&mut rng, s.bodies.len());
        let removed: Vec<usize> = if step % 97 == 96 {
            vec![rng.below(s.bodies.len())]
        } else {
            vec![]
        };
        let out = run_in_order(&laws, &mut s, &visits, &removed);
        formed += out.formed;
        ruptured += out.ruptured;
        assert_eq!(out.transfer_clamped, 0);
        for b in &s.bodies {
            assert!(
                b.liquid >= 0.0,
                "step {step}: particle {} holds {}",
                b.tag,
                b.liquid
            );
            scaled_to_zero += (b.liquid == 0.0) as usize;
        }
        assert!(s.liquid.walls().iter().all(|w| w.liquid >= 0.0));
        assert!(s
            .liquid
            .bridges
            .sorted()
            .iter()
            .all(|(_, b)| b.volume > 0.0));
        let ledger = s.liquid.ledger(particle_total(&s));
        assert!(
            ledger.drift(initial) < 1e-12,
            "step {step}: drift {}",
            ledger.drift(initial)
        );
    }
    assert!(
        formed > 500 && ruptured > 500,
        "formed {formed}, ruptured {ruptured}"
    );
    assert!(
        scaled_to_zero > 0,
        "the run never exhausted a particle, so scaling went untested"
    );
    assert!(s.liquid.removed() > 0.0);
}

#[test]
fn results_do_not_depend_on_pair_order_or_thread_split() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let mut rng = Rng(42);
    let start = scene(&mut rng, 16);
    let steps: Vec<(Vec<Visit>, Vec<usize>)> = (0..150)
        .map(|k| {
            (
                random_visits(&mut rng, 16),
                if k % 50 == 49 { vec![k % 16] } else { vec![] },
            )
        })
        .collect();
    let mut reference = start.clone();
    let mut shuffled = start;
    for (visits, removed) in &steps {
        let step = Step { visits, removed };
        let order: Vec<usize> = (0..visits.len()).collect();
        let mut other = order.clone();
        for k in (1..other.len()).rev() {
            other.swap(k, rng.below(k + 1));
        }
        let a = run_step(&laws, &mut reference, &step, &order, 1, false);
        let b = run_step(&laws, &mut shuffled, &step, &other, 3, true);
        assert_eq!(a, b);
        for (x, y) in reference.bodies.iter().zip(&shuffled.bodies) {
            assert_eq!(x.liquid.to_bits(), y.liquid.to_bits());
        }
        assert_eq!(
            reference.liquid.bridges.sorted(),
            shuffled.liquid.bridges.sorted()
        );
        assert_eq!(reference.liquid.walls(), shuffled.liquid.walls());
    }
}

#[test]
fn scaling_keeps_a_holding_from_going_negative() {
    let laws = law_set(&laws(FormationCriterion::Contact));
    let r = 1e-4;
    // A centre touching 12 neighbours at once: 12 caps ask for more than it holds.
    let mut centre = Body {
        tag: 5,
        radius: r,
        theta: 0.1,
        liquid: 4e-15,
    };
    let mut neighbours: Vec<Body> = (0..12)
        .map(|k| Body {
            tag: 100 + k,
            radius: r * (1.0 + 0.1 * k as f64),
            theta: 0.2,
            liquid: 5e-14,
        })
        .collect();
    let mut liquid = Liquid::new();
    let mut events = StepEvents::default();
    let rel = Relative {
        n: Vec3::x(),
        v: Vec3::zeros(),
        w_s: Vec3::zeros(),
    };
    let mut requested = 0.0;
    for nb in &neighbours {
        requested += sphere_sphere_volumes(centre.radius, centre.liquid, nb.radius, nb.liquid).0;
        assert!(laws
            .particles(&liquid, &centre, nb, 0.0, &rel, &mut events)
            .is_none());
    }
    assert!(
        requested > centre.liquid,
        "{requested} vs {}",
        centre.liquid
    );
    let before = centre.liquid + neighbours.iter().map(|b| b.liquid).sum::<f64>();
    let out = liquid.finish_step(events, &transfer, Unvisited::Rupture);
    assert_eq!(out.formed, 12);
    for c in &out.particles {
        if c.tag == centre.tag {
            centre.liquid = c.apply(centre.liquid);
        } else {
            let nb = neighbours.iter_mut().find(|b| b.tag == c.tag).unwrap();
            nb.liquid = c.apply(nb.liquid);
        }
    }
    assert_eq!(centre.liquid, 0.0);
    assert!(neighbours.iter().all(|b| b.liquid > 0.0));
    let after =
        centre.liquid + neighbours.iter().map(|b| b.liquid).sum::<f64>() + liquid.bridges.volume();
    assert!((after - before).abs() <= 1e-15 * before);
}

#[test]
fn kernel_forces_are_the_bridge_laws() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let a = Body {
        tag: 2,
        radius: 1e-4,
        theta: 0.2,
        liquid: 1e-13,
    };
    let b = Body {
        tag: 1,
        radius: 2e-4,
        theta: 0.4,
        liquid: 2e-13,
    };
    let mut liquid = Liquid::new();
    let n = Vec3::new(0.0, 0.6, 0.8);
    let rel = Relative {
        n,
        v: Vec3::new(0.01, -0.02, 0.005),
        w_s: Vec3::new(1e-5, 0.0, 0.0),
    };
    let mut events = StepEvents::default();
    laws.particles(&liquid, &a, &b, 1e-7, &rel, &mut events);
    liquid.finish_step(events, &transfer, Unvisited::Rupture);
    let bridge = *liquid
        .bridges
        .get(&BridgeKey::particles(1, 2))
        .expect("formed");
    let (ga, gb) = sphere_sphere_volumes(a.radius, a.liquid, b.radius, b.liquid);
    assert!((bridge.volume - (ga + gb)).abs() <= 1e-15 * bridge.volume);
    // Seen from the smaller tag (b).
    assert_eq!(
        bridge.shape,
        TransferShape {
            partner: TransferPartner::Sphere,
            ratio: 0.5,
            theta_i: 0.4,
            theta_j: 0.2
        }
    );
    let pair = Pair::spheres(a.radius, b.radius, a.theta, b.theta);
    let mut events = StepEvents::default();
    let f = laws
        .particles(&liquid, &a, &b, 2e-7, &rel, &mut events)
        .expect("holds");
    let cap = laws.capillary.force(&pair, bridge.volume, 2e-7, 0.07);
    let visc = Viscous {
        eta: 0.01,
        ..Viscous::default()
    }
    .force(&pair, bridge.volume, 2e-7, &rel);
    assert_eq!(f.capillary, cap);
    assert!((f.force_a - (cap * n + visc.force_i)).norm() <= 1e-15 * f.force_a.norm());
    assert_eq!((f.torque_a, f.torque_b), (visc.torque_i, visc.torque_j));
    // The other order: mirrored force, torques swapped.
    let back = Relative {
        n: -n,
        v: -rel.v,
        w_s: rel.w_s,
    };
    let g = laws
        .particles(&liquid, &b, &a, 2e-7, &back, &mut events)
        .expect("holds");
    assert!((g.force_a + f.force_a).norm() <= 1e-15 * f.force_a.norm());
    assert!((g.torque_a - f.torque_b).norm() <= 1e-15 * f.torque_b.norm().max(1e-300));
    // Beyond rupture: no force, and the liquid splits T V to the smaller tag.
    let s_rup = laws.rupture_gap(&pair, bridge.volume, &rel);
    assert!(laws
        .particles(&liquid, &a, &b, s_rup * 1.0001, &rel, &mut events)
        .is_none());
    let out = liquid.finish_step(events, &transfer, Unvisited::Rupture);
    let t = transfer(&bridge.shape, bridge.volume / pair.r_h().powi(3));
    assert_eq!(out.ruptured, 1);
    let to = |tag| {
        out.particles
            .iter()
            .find(|c| c.tag == tag)
            .unwrap()
            .returned
    };
    assert!((to(1) - t * bridge.volume).abs() <= 1e-15 * bridge.volume);
    assert!((to(1) + to(2) - bridge.volume).abs() <= 1e-15 * bridge.volume);
    assert!(liquid.bridges.is_empty());
}

#[test]
fn dry_viscosity_leaves_only_capillary_and_walls_follow_the_closest_element() {
    let laws = law_set(&Laws {
        viscous: Viscous {
            eta: 0.0,
            ..Viscous::default()
        },
        ..laws(FormationCriterion::Contact)
    });
    let p = Body {
        tag: 9,
        radius: 1e-4,
        theta: 0.0,
        liquid: 1e-13,
    };
    let mut liquid = Liquid::new();
    let wall = liquid.add_wall(2e-6, 4e-13);
    assert!((liquid.wall_film(wall) - 2e-7).abs() < 1e-22);
    let rel = Relative {
        n: Vec3::z(),
        v: Vec3::new(1.0, 0.0, 1.0),
        w_s: Vec3::new(0.0, 1e-3, 0.0),
    };
    let site = |element| WallSite {
        wall,
        element,
        theta: 0.2,
        size: WallSize::Large,
    };
    let mut events = StepEvents::default();
    laws.wall(&liquid, &p, &site(3), 0.0, &rel, &mut events);
    liquid.finish_step(events, &transfer, Unvisited::Rupture);
    let key = BridgeKey::wall(9, wall);
    let b = *liquid.bridges.get(&key).unwrap();
    let (vp, vw) = wetdem::bridge::formation::large_wall_volumes(1e-4, 1e-13, 2e-7);
    assert!((b.volume - vp - vw).abs() < 1e-15 * b.volume);
    assert!((liquid.wall_liquid(wall) - (4e-13 - vw)).abs() < 1e-27);
    assert_eq!(b.element, 3);
    let mut events = StepEvents::default();
    let f = laws
        .wall(&liquid, &p, &site(4), 1e-8, &rel, &mut events)
        .unwrap();
    let cap = laws
        .capillary
        .force(&Pair::wall(1e-4, 0.0, 0.2), b.volume, 1e-8, 0.07);
    assert_eq!(f.force_a, cap * Vec3::z());
    assert_eq!((f.torque_a, f.torque_b), (Vec3::zeros(), Vec3::zeros()));
    liquid.finish_step(events, &transfer, Unvisited::Rupture);
    assert_eq!(liquid.bridges.get(&key).unwrap().element, 4);
    // Not presented: Keep leaves it, Rupture returns its liquid.
    liquid.finish_step(StepEvents::default(), &transfer, Unvisited::Keep);
    assert_eq!(liquid.bridges.len(), 1);
    let out = liquid.finish_step(StepEvents::default(), &transfer, Unvisited::Rupture);
    assert_eq!((out.ruptured, liquid.bridges.len()), (1, 0));
}

#[test]
fn packing_round_trips_and_rejects_bad_buffers() {
    let mut store = BridgeStore::default();
    let shape = |k: f64| TransferShape {
        partner: TransferPartner::Wire,
        ratio: 0.1 * k,
        theta_i: 0.2,
        theta_j: 0.3,
    };
    let big = u64::MAX - 3;
    for (k, key) in [
        BridgeKey::particles(7, 3),
        BridgeKey::particles(7, big),
        BridgeKey::wall(7, 2),
        BridgeKey::particles(1, 3),
    ]
    .into_iter()
    .enumerate()
    {
        store.insert(
            key,
            Bridge {
                volume: 1e-15 * (k + 1) as f64,
                element: u64::MAX - k as u64,
                shape: shape(k as f64),
                first_share: 0.4e-15 * (k + 1) as f64,
            },
        );
    }
    let before = store.sorted();
    // The wall bridges alone, in key order, without the particle bridges before them.
    let walls: Vec<BridgeKey> = store.wall_keys().copied().collect();
    assert_eq!(walls, [BridgeKey::wall(7, 2)]);
    store.insert(BridgeKey::wall(0, 0), before[0].1);
    store.insert(BridgeKey::wall(big, 1), before[0].1);
    let walls: Vec<BridgeKey> = store.wall_keys().copied().collect();
    assert_eq!(
        walls,
        [
            BridgeKey::wall(0, 0),
            BridgeKey::wall(7, 2),
            BridgeKey::wall(big, 1)
        ]
    );
    store.remove(&BridgeKey::wall(0, 0));
    store.remove(&BridgeKey::wall(big, 1));
    let mut buffer = Vec::new();
    store.pack_particle(7, &mut buffer);
    assert_eq!(buffer.len(), 1 + 3 * PACKED_BRIDGE_LEN);
    let moved = store.extract_particle(7);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&moved), bits(&buffer));
    assert_eq!(store.len(), 1);
    assert!(store.keys_of(7).is_empty() && store.keys_of(3).len() == 1);
    let mut two = moved.clone();
    BridgeStore::default().pack_particle(99, &mut two);
    assert_eq!(store.insert_packed(&two).unwrap(), moved.len());
    assert_eq!(store.insert_packed(&two[moved.len()..]).unwrap(), 1);
    assert_eq!(store.sorted(), before);
    assert_eq!(store.keys_of(3).len(), 2);

    let mut fresh = BridgeStore::default();
    assert!(matches!(
        fresh.insert_packed(&moved[..moved.len() - 1]),
        Err(PackError::Length { .. })
    ));
    assert!(matches!(
        fresh.insert_packed(&[]),
        Err(PackError::Length { .. })
    ));
    let mut bad = moved.clone();
    bad[1 + PACKED_BRIDGE_LEN + 5] = 7.0;
    assert!(matches!(
        fresh.insert_packed(&bad),
        Err(PackError::Code {
            index: 1,
            field: "partner",
            ..
        })
    ));
    let mut bad = moved.clone();
    bad[1 + 3] = f64::NAN;
    let err = fresh.insert_packed(&bad).unwrap_err();
    assert!(err.to_string().contains("volume"), "{err}");
    // A record of the older layout, whose last field was R_h (metres, far above a volume).
    let mut old_layout = moved.clone();
    old_layout[1 + PACKED_BRIDGE_LEN - 1] = 1e-4;
    assert!(matches!(
        fresh.insert_packed(&old_layout),
        Err(PackError::Share { index: 0, .. })
    ));
    assert!(fresh.is_empty(), "nothing half-inserted");
}

#[test]
fn wall_film_is_liquid_over_area() {
    let mut liquid = Liquid::new();
    let w = liquid.add_wall(0.5, 1e-6);
    assert_eq!(liquid.wall_film(w), 2e-6);
    let dry = liquid.add_wall(0.0, 0.0);
    assert_eq!(liquid.wall_film(dry), 0.0);
    assert_eq!(liquid.wall_film(17), 0.0);
    assert_eq!(liquid.ledger(3e-6).total(), 4e-6);
}

/// Two ranks, each holding the bridges whose first particle it owns, with particle scales
/// agreed globally from the summed requests, reach the single store's result.
#[test]
fn ranks_with_global_scaling_match_one_store() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let mut rng = Rng(7);
    let mut one = scene(&mut rng, 14);
    let mut ranks = [Liquid::new(), Liquid::new()];
    let mut bodies = one.bodies.clone();
    let rank_of = |tag: Tag| (tag % 2) as usize;
    let rel = Relative {
        n: Vec3::z(),
        v: Vec3::new(0.0, 0.01, 0.0),
        w_s: Vec3::zeros(),
    };
    let initial = particle_total(&one);
    let mut scaled_steps = 0;
    for _ in 0..200 {
        // Dense: every pair close, so particles get asked for more than they hold.
        let mut visits = Vec::new();
        for a in 0..14 {
            for b in a + 1..14 {
                visits.push(Visit::Pair(a, b, rng.uniform(-2e-6, 1.5e-5)));
            }
        }
        run_in_order(&laws, &mut one, &visits, &[]);
        let mut events = [StepEvents::default(), StepEvents::default()];
        for v in &visits {
            if let Visit::Pair(a, b, gap) = *v {
                let r = rank_of(bodies[a].tag.min(bodies[b].tag));
                laws.particles(&ranks[r], &bodies[a], &bodies[b], gap, &rel, &mut events[r]);
            }
        }
        let mut requested: std::collections::BTreeMap<Tag, f64> = Default::default();
        for e in &events {
            for (tag, amount) in e.requests() {
                *requested.entry(tag).or_insert(0.0) += amount;
            }
        }
        let holding = |tag: Tag| bodies.iter().find(|b| b.tag == tag).unwrap().liquid;
        let scale = |tag: Tag| {
            requested.get(&tag).map(|&r| {
                if r > holding(tag) {
                    holding(tag) / r
                } else {
                    1.0
                }
            })
        };
        scaled_steps += requested.iter().any(|(&t, &r)| r > holding(t)) as usize;
        let mut sums: std::collections::BTreeMap<Tag, (f64, f64)> = Default::default();
        for (r, e) in events.into_iter().enumerate() {
            for c in ranks[r]
                .finish_step_scaled(e, &transfer, Unvisited::Rupture, scale)
                .particles
            {
                let s = sums.entry(c.tag).or_insert((0.0, 0.0));
                *s = (s.0 + c.withdrawn, s.1 + c.returned);
            }
        }
        for (tag, (withdrawn, returned)) in sums {
            let b = bodies.iter_mut().find(|b| b.tag == tag).unwrap();
            b.liquid = ParticleChange {
                tag,
                withdrawn,
                returned,
            }
            .apply(b.liquid);
        }
        assert_same_holdings(&one.bodies, &bodies, initial);
        let mut split: Vec<(BridgeKey, Bridge)> =
            ranks.iter().flat_map(|l| l.bridges.sorted()).collect();
        split.sort_by_key(|(k, _)| *k);
        let whole = one.liquid.bridges.sorted();
        assert_eq!(split.len(), whole.len());
        for ((ka, a), (kb, b)) in whole.iter().zip(&split) {
            assert_eq!(ka, kb);
            assert!((a.volume - b.volume).abs() <= 1e-13 * a.volume);
        }
        let total = bodies.iter().map(|b| b.liquid).sum::<f64>()
            + ranks.iter().map(|l| l.ledger(0.0).total()).sum::<f64>();
        assert!((total - initial).abs() <= 1e-12 * initial);
    }
    assert!(scaled_steps > 0, "no step needed scaling");
}

/// The transfer ratio gets the V* of its own geometry: for a wire, the wire is the second
/// sphere, so `R_h = 2 r r_w/(r + r_w)`; for a large wall `R_h = r`.
#[test]
fn transfer_sees_the_v_star_of_its_geometry() {
    let laws = law_set(&laws(FormationCriterion::Contact));
    let p = Body {
        tag: 3,
        radius: 1e-3,
        theta: 0.1,
        liquid: 1e-11,
    };
    let mut liquid = Liquid::new();
    let screen = liquid.add_wall(1e-4, 1e-12);
    let plate = liquid.add_wall(1e-3, 1e-12);
    let rel = Relative {
        n: Vec3::z(),
        v: Vec3::zeros(),
        w_s: Vec3::zeros(),
    };
    let r_w = 2e-4;
    let wire = WallSite {
        wall: screen,
        element: 1,
        theta: 0.2,
        size: WallSize::Wire { radius: r_w },
    };
    let large = WallSite {
        wall: plate,
        element: 1,
        theta: 0.2,
        size: WallSize::Large,
    };
    let mut events = StepEvents::default();
    laws.wall(&liquid, &p, &wire, 0.0, &rel, &mut events);
    laws.wall(&liquid, &p, &large, 0.0, &rel, &mut events);
    // The ratio is fixed when the bridges form, from their final volumes.
    let seen = std::cell::RefCell::new(Vec::new());
    let record = |shape: &TransferShape, v_star: f64| {
        seen.borrow_mut().push((shape.partner, shape.ratio, v_star));
        0.5
    };
    liquid.finish_step(events, &record, Unvisited::Rupture);
    let v_wire = liquid
        .bridges
        .get(&BridgeKey::wall(3, screen))
        .unwrap()
        .volume;
    let v_plate = liquid
        .bridges
        .get(&BridgeKey::wall(3, plate))
        .unwrap()
        .volume;
    let seen = seen.into_inner();
    let r_h_wire = 2.0 * 1e-3 * r_w / (1e-3 + r_w);
    assert_eq!(seen.len(), 2);
    let (partner, ratio, v) = seen[0];
    assert_eq!(partner, TransferPartner::Wire);
    assert!((ratio - 0.2).abs() < 1e-15);
    assert!((v - v_wire / r_h_wire.powi(3)).abs() <= 1e-14 * v);
    let (partner, _, v) = seen[1];
    assert_eq!(partner, TransferPartner::LargeWall);
    assert!((v - v_plate / 1e-9).abs() <= 1e-14 * v);
}

/// Two ranks with newton off: each evaluates every pair with one of its own particles (a pair
/// across the boundary on both), the wall bridges of its own particles, and a copy of each
/// wall. Owners decide their particles' scales, walls are scaled and booked from all ranks'
/// requests and changes: the ranks agree bit for bit on shared bridges and walls, and match
/// one store.
#[test]
fn newton_off_ranks_sharing_walls_match_one_store() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let mut rng = Rng(11);
    let mut one = scene(&mut rng, 16);
    // A thick film on a small wall: formations ask it for more than it holds.
    one.liquid.set_wall(0, 1e-8, 5e-13);
    let mut ranks = [one.liquid.clone(), one.liquid.clone()];
    let mut bodies = one.bodies.clone();
    let rank_of = |tag: Tag| (tag % 2) as usize;
    let rel = Relative {
        n: Vec3::new(0.0, 0.0, 1.0),
        v: Vec3::new(0.01, 0.0, 0.02),
        w_s: Vec3::zeros(),
    };
    let initial = particle_total(&one) + one.liquid.ledger(0.0).total();
    let (mut scaled_walls, mut shared_bridges) = (0, 0);
    for _ in 0..200 {
        let visits = random_visits(&mut rng, 16);
        run_in_order(&laws, &mut one, &visits, &[]);

        let mut events = [StepEvents::default(), StepEvents::default()];
        for (r, e) in events.iter_mut().enumerate() {
            for v in &visits {
                match *v {
                    Visit::Pair(a, b, gap) => {
                        if rank_of(bodies[a].tag) == r || rank_of(bodies[b].tag) == r {
                            laws.particles(&ranks[r], &bodies[a], &bodies[b], gap, &rel, e);
                        }
                    }
                    Visit::Wall(a, wall, element, gap) if rank_of(bodies[a].tag) == r => {
                        laws.wall(&ranks[r], &bodies[a], &site(wall, element), gap, &rel, e);
                    }
                    Visit::Wall(..) => {}
                }
            }
        }
        // Each owner's requests are complete: it decides, the other rank is told.
        let mut scales: std::collections::BTreeMap<Giver, f64> = Default::default();
        for (r, e) in events.iter().enumerate() {
            for (tag, requested) in e.requests() {
                if rank_of(tag) == r {
                    let holding = bodies.iter().find(|b| b.tag == tag).unwrap().liquid;
                    scales.insert(Giver::Particle(tag), formation_scale(requested, holding));
                }
            }
        }
        let wall_requests: Vec<WallChange> =
            events.iter().flat_map(|e| e.wall_requests()).collect();
        let wall_scales = [0, 1].map(|r| ranks[r].wall_scales(wall_requests.clone()));
        assert_eq!(wall_scales[0], wall_scales[1]);
        for &(wall, s) in &wall_scales[0] {
            scaled_walls += (s < 1.0) as usize;
            scales.insert(Giver::Wall(wall), s);
        }
        let mut wall_changes = Vec::new();
        for (r, e) in events.into_iter().enumerate() {
            let outcome = ranks[r].finish_step_shared(
                e,
                &transfer,
                Unvisited::Rupture,
                |g| scales.get(&g).copied(),
                |key| key.part_held(|tag| rank_of(tag) == r),
            );
            for c in outcome.particles.iter().filter(|c| rank_of(c.tag) == r) {
                let b = bodies.iter_mut().find(|b| b.tag == c.tag).unwrap();
                b.liquid = c.apply(b.liquid);
            }
            wall_changes.extend(outcome.walls);
        }
        for rank in &mut ranks {
            rank.apply_wall_changes(wall_changes.clone());
        }

        assert_eq!(ranks[0].walls(), ranks[1].walls());
        for (w, x) in one.liquid.walls().iter().zip(ranks[0].walls()) {
            assert!(
                (w.liquid - x.liquid).abs() <= 1e-13 * initial,
                "wall {} vs {}",
                w.liquid,
                x.liquid
            );
        }
        assert_same_holdings(&one.bodies, &bodies, initial);
        for (key, bridge) in one.liquid.bridges.sorted() {
            let held: Vec<&Bridge> = ranks.iter().filter_map(|l| l.bridges.get(&key)).collect();
            let expected = match key {
                BridgeKey::Particles(a, b) if rank_of(a) != rank_of(b) => 2,
                _ => 1,
            };
            assert_eq!(held.len(), expected, "{key:?}");
            if expected == 2 {
                assert_eq!(held[0], held[1], "{key:?}: the ranks disagree");
                shared_bridges += 1;
            }
            assert!((held[0].volume - bridge.volume).abs() <= 1e-13 * bridge.volume);
        }
        let held: usize = ranks.iter().map(|l| l.bridges.len()).sum();
        assert!(held >= one.liquid.bridges.len());
    }
    assert!(scaled_walls > 0, "no wall was asked for more than it held");
    assert!(shared_bridges > 0, "no bridge crossed the ranks");
}

/// A rank keeps only bridges with one of its own particles once atoms moved away, and with
/// `Unvisited::Keep` counts the bridges no pair presented instead of rupturing them.
#[test]
fn retain_drops_foreign_bridges_and_keep_counts_unvisited() {
    let bridge = equal_spheres_bridge(1e-12, 0.0);
    let mut liquid = Liquid::new();
    liquid.add_wall(1.0, 0.0);
    for key in [
        BridgeKey::particles(1, 2),
        BridgeKey::particles(2, 3),
        BridgeKey::particles(3, 4),
        BridgeKey::wall(4, 0),
    ] {
        liquid.bridges.insert(key, bridge);
    }
    assert_eq!(
        (liquid.bridges.count_of(2), liquid.bridges.count_of(4)),
        (2, 2)
    );
    liquid.bridges.retain_particles(|tag| tag == 1 || tag == 3);
    let keys: Vec<BridgeKey> = liquid
        .bridges
        .sorted()
        .into_iter()
        .map(|(k, _)| k)
        .collect();
    assert_eq!(
        keys,
        [
            BridgeKey::particles(1, 2),
            BridgeKey::particles(2, 3),
            BridgeKey::particles(3, 4)
        ]
    );
    assert_eq!(liquid.bridges.count_of(4), 1);

    let outcome = liquid.finish_step(StepEvents::default(), &transfer, Unvisited::Keep);
    assert_eq!(
        (outcome.unvisited, outcome.ruptured, liquid.bridges.len()),
        (3, 0, 3)
    );
    let outcome = liquid.finish_step(StepEvents::default(), &transfer, Unvisited::Rupture);
    assert_eq!(
        (outcome.unvisited, outcome.ruptured, liquid.bridges.len()),
        (0, 3, 0)
    );
}

/// A pair's hint to its bridge's place survives the place being given to another bridge: the
/// stale hint finds nothing for its own pair (and no force from the stranger), and a hint that
/// found its bridge gives the same force as a lookup by key.
#[test]
fn a_stale_bridge_hint_never_reaches_another_pairs_bridge() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let body = |tag: Tag| Body {
        tag,
        radius: 1e-4,
        theta: 0.3,
        liquid: 1e-13,
    };
    let rel = along_z(1e-3);
    let bridge = equal_spheres_bridge(1e-13, 0.3);
    let gap = 2e-6;
    let mut liquid = Liquid::new();
    liquid.bridges.insert(BridgeKey::particles(1, 2), bridge);
    let mut events = StepEvents::default();
    let mut hint = BridgeHint::UNKNOWN;
    let (a, b, c, d) = (body(1), body(2), body(3), body(4));
    let hinted = laws.particles_hinted(&liquid, &a, &b, gap, &rel, &mut hint, &mut events);
    let looked_up = laws.particles(&liquid, &a, &b, gap, &rel, &mut events);
    assert!(hinted.is_some());
    assert_eq!(hinted, looked_up);
    assert_ne!(hint, BridgeHint::UNKNOWN);
    let stale = hint;
    liquid.bridges.remove(&BridgeKey::particles(1, 2));
    liquid.bridges.insert(BridgeKey::particles(3, 4), bridge);
    // Far beyond any formation gap: nothing is proposed either.
    let far = 1e-3;
    let mut again = stale;
    let gone = laws.particles_hinted(&liquid, &a, &b, far, &rel, &mut again, &mut events);
    assert_eq!(gone, None);
    let mut borrowed = stale;
    let other = laws.particles_hinted(&liquid, &c, &d, gap, &rel, &mut borrowed, &mut events);
    assert_eq!(
        other, looked_up,
        "the bridge now in that place is 3-4's own"
    );
}

#[test]
fn placing_bridges_in_key_order_keeps_every_bridge_and_every_hint_true() {
    let laws = law_set(&laws(FormationCriterion::Film));
    let mut rng = Rng(0x5eed_0f_b41d);
    let mut liquid = Liquid::new();
    let bridge = |volume: f64| equal_spheres_bridge(volume, 0.3);
    // Formed and ruptured at random, so that places no longer follow keys and some are free.
    for _ in 0..400 {
        let key = BridgeKey::particles(rng.below(40) as Tag, 40 + rng.below(40) as Tag);
        if rng.below(3) == 0 {
            liquid.bridges.remove(&key);
        } else {
            liquid
                .bridges
                .insert(key, bridge(rng.uniform(0.5e-13, 2e-13)));
        }
    }
    let some: Vec<BridgeKey> = liquid.bridges.keys().step_by(5).copied().collect();
    for key in &some {
        liquid.bridges.remove(key);
    }
    let body = |tag: Tag| Body {
        tag,
        radius: 1e-4,
        theta: 0.3,
        liquid: 1e-13,
    };
    let rel = along_z(1e-3);
    let present = |liquid: &Liquid, key: &BridgeKey, hint: &mut BridgeHint| {
        let BridgeKey::Particles(a, b) = *key else {
            unreachable!("particle bridges only")
        };
        let mut events = StepEvents::default();
        laws.particles_hinted(liquid, &body(a), &body(b), 2e-6, &rel, hint, &mut events)
    };
    let before = liquid.bridges.sorted();
    let hints: Vec<(BridgeKey, BridgeHint)> = liquid
        .bridges
        .hints_in_key_order()
        .map(|(k, h)| (*k, h))
        .collect();
    let forces: Vec<_> = hints
        .iter()
        .map(|(k, h)| present(&liquid, k, &mut h.clone()))
        .collect();
    let generation = liquid.bridges.generation();

    liquid.bridges.place_in_key_order();
    assert_eq!(liquid.bridges.sorted(), before);
    assert_eq!(liquid.bridges.generation(), generation);
    for ((key, stale), force) in hints.iter().zip(&forces) {
        assert!(force.is_some());
        assert_eq!(
            &present(&liquid, key, &mut stale.clone()),
            force,
            "{key:?}, stale hint"
        );
    }
    for ((key, fresh), force) in liquid.bridges.hints_in_key_order().zip(&forces) {
        assert_eq!(&present(&liquid, key, &mut fresh.clone()), force, "{key:?}");
    }
    // New bridges take places of their own: none overwrites a re-placed one.
    let new = [BridgeKey::particles(90, 91), BridgeKey::particles(92, 93)];
    for key in new {
        liquid.bridges.insert(key, bridge(3e-13));
    }
    let mut expected = before.clone();
    expected.extend(new.map(|key| (key, bridge(3e-13))));
    expected.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(liquid.bridges.sorted(), expected);
    for (key, hint) in liquid.bridges.hints_in_key_order() {
        assert!(
            present(&liquid, key, &mut hint.clone()).is_some(),
            "{key:?}"
        );
    }
}

/// Pitois' dynamic criterion in the kernel: a bridge parting fast holds past its static gap up
/// to `S_rup (1 + sqrt(Ca))`, one at rest ruptures past `S_rup` (Willett's, eqs. 31 to 33).
#[test]
fn a_moving_bridge_holds_to_its_dynamic_gap_and_one_at_rest_to_its_static_gap() {
    let mut dynamic = laws(FormationCriterion::Film);
    dynamic.rupture.dynamic = true;
    let (kernel, eta, sigma) = (law_set(&dynamic), dynamic.viscous.eta, dynamic.sigma);
    let (r, theta, volume) = (1e-3, 0.3, 1e-10);
    let body = |tag: Tag| Body {
        tag,
        radius: r,
        theta,
        liquid: volume,
    };
    let (a, b) = (body(1), body(2));
    let s_rup = Rupture::default().gap(&Pair::spheres(r, r, theta, theta), volume, 0.0);
    let speed = 1.0;
    let factor = 1.0 + wetdem::bridge::rupture::capillary_number(eta, speed, sigma).sqrt();
    assert!(
        factor > 1.1,
        "the test needs a factor well above 1: {factor}"
    );
    let key = BridgeKey::particles(1, 2);
    let outcome = |gap: f64, v: f64| {
        let mut liquid = Liquid::new();
        liquid
            .bridges
            .insert(key, equal_spheres_bridge(volume, theta));
        let mut events = StepEvents::default();
        let force = kernel.particles(&liquid, &a, &b, gap, &along_z(-v), &mut events);
        let out = liquid.finish_step(events, &transfer, Unvisited::Keep);
        (
            force.is_some(),
            out.ruptured == 1 && liquid.bridges.is_empty(),
        )
    };
    let held = (true, false);
    let ruptured = (false, true);
    assert_eq!(outcome(0.99 * s_rup, 0.0), held);
    assert_eq!(outcome(1.01 * s_rup, 0.0), ruptured);
    assert_eq!(outcome(1.01 * s_rup, speed), held);
    assert_eq!(outcome(0.99 * factor * s_rup, speed), held);
    assert_eq!(outcome(1.01 * factor * s_rup, speed), ruptured);
}

#[test]
fn pairs_beyond_the_formation_bound_never_form_a_bridge() {
    for formation in [FormationCriterion::Film, FormationCriterion::Contact] {
        let laws = law_set(&laws(formation));
        let mut rng = Rng(0x5eed_f11e);
        let mut excluded = 0;
        for _ in 0..200 {
            let s = scene(&mut rng, 8);
            let radius: Vec<f64> = s.bodies.iter().map(|b| b.radius).collect();
            let held: Vec<f64> = s.bodies.iter().map(|b| b.liquid).collect();
            let bound = FormationBound::of(&radius, &held);
            let thickest = s.bodies.iter().map(|b| film::thickness(b.radius, b.liquid));
            let reach = 2.0 * thickest.fold(0.0, f64::max);
            for (i, a) in s.bodies.iter().enumerate() {
                for b in &s.bodies[i + 1..] {
                    // Gaps around the films' reach, where the bound must decide.
                    let gap = rng.uniform(-0.2, 2.5) * reach;
                    let radsum = a.radius + b.radius;
                    let r2 = (radsum + gap) * (radsum + gap);
                    let rel = along_z(rng.uniform(-1e-2, 1e-2));
                    let mut events = StepEvents::default();
                    let formed = laws.form_particles(a, b, gap, &rel, &mut events);
                    if bound.excludes(r2, radsum) {
                        excluded += 1;
                        assert!(!formed, "gap {gap} beyond the bound formed a bridge");
                    }
                }
            }
        }
        assert!(
            excluded > 1000,
            "the sweep must reach past the bound ({excluded})"
        );
    }
}

/// The laws take every bridge they hold as one that could form (a valid pair, a finite volume
/// above zero), checked once when the kernel proposes it: a pair the laws cannot evaluate never
/// forms one, touching and wet as it is, with a particle or with a wall.
#[test]
fn a_pair_the_laws_cannot_evaluate_never_forms_a_bridge() {
    let laws = law_set(&laws(FormationCriterion::Contact));
    let body = |tag, radius: f64, theta: f64| Body {
        tag,
        radius,
        theta,
        liquid: 1e-10,
    };
    let good = body(1, 1e-3, 0.5);
    let rel = along_z(0.0);
    let liquid = Liquid::new();
    // The good pair forms: the sweep below tests the bodies, not the setting.
    let mut events = StepEvents::default();
    assert!(laws.form_particles(&good, &body(2, 1e-3, 0.5), 0.0, &rel, &mut events));
    let broken = [
        body(2, 1e-3, f64::NAN),
        body(2, 1e-3, f64::INFINITY),
        body(2, f64::NAN, 0.5),
        body(2, f64::INFINITY, 0.5),
    ];
    for b in &broken {
        let mut events = StepEvents::default();
        assert!(
            !laws.form_particles(&good, b, 0.0, &rel, &mut events),
            "{b:?} formed a bridge"
        );
        let mut liquid = liquid.clone();
        let wall = liquid.add_wall(1.0, 0.0);
        let site = WallSite {
            wall,
            element: 0,
            theta: 0.5,
            size: WallSize::Large,
        };
        let mut events = StepEvents::default();
        assert!(laws
            .wall(&liquid, b, &site, 0.0, &rel, &mut events)
            .is_none());
        assert!(
            events.proposed_wall_bridges().next().is_none(),
            "{b:?} formed a wall bridge"
        );
    }
}
