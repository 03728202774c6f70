//! Time per step of the native engine on the full charge's wet bed: Table 4 case 2 (4038 POM
//! spheres, M = 5 %) at t = 0.45 s, 0.1 s after the release, where about 13k bridges hold.
//! This is the phase that sets a wet case's run time (validation/performance.md).
//!
//! The bed is reached once by running the case (a few minutes) and kept as a checkpoint in
//! `target/bench-bed/`; every measured iteration starts again from it, so that each advances
//! the same steps. `WETDEM_BED_STEPS` sets the steps per iteration (default 100).
//! `WETDEM_BED_FROM=PATH` times instead the state in any native run's checkpoint (a
//! campaign's `checkpoint.bin` late in a case, say, when few spheres are left), with the scene
//! it holds.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use wetdem::dem::checkpoint;
use wetdem::dem::engine::State;
use wetdem::dem::scene::Scene;

const BED_TIME: f64 = 0.45;

fn bed(scene: &Scene) -> State {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/bench-bed/case02.bin");
    if let Some((state, ())) = checkpoint::load(&file, &scene.source).expect("bed checkpoint") {
        return state;
    }
    eprintln!("wet_bed: running case 2 to t = {BED_TIME} s once (minutes), kept in {file:?}");
    let mut engine = scene.engine(2).expect("case 2 builds");
    while engine.time < BED_TIME {
        engine.advance().expect("case 2 runs");
    }
    std::fs::create_dir_all(file.parent().expect("a directory")).expect("bench directory");
    checkpoint::save(&file, &scene.source, &engine, &()).expect("bed checkpoint written");
    engine.state()
}

fn wet_bed(c: &mut Criterion) {
    // Run as a test (`cargo test --benches`, without `--bench`), the benchmark takes two steps
    // of the built-in wet scene from its start instead of making the bed.
    let benchmarking = std::env::args().any(|a| a == "--bench");
    let from = std::env::var_os("WETDEM_BED_FROM").map(PathBuf::from);
    let (scene, state, default_steps) = if let (true, Some(from)) = (benchmarking, &from) {
        let text = checkpoint::scene_of(from).expect("a run's checkpoint");
        let scene = Scene::parse(&text, &from.display().to_string()).expect("its scene");
        let (state, ()) = checkpoint::load(from, &text)
            .expect("a run's checkpoint")
            .expect("present");
        (scene, state, 100)
    } else if benchmarking {
        let scene = Scene::case(2).expect("Table 4 case 2");
        let state = bed(&scene);
        (scene, state, 100)
    } else {
        let scene = Scene::builtin();
        let state = scene.engine(1).expect("the built-in scene builds").state();
        (scene, state, 2)
    };
    let steps: u64 = std::env::var("WETDEM_BED_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_steps);
    let mut group = c.benchmark_group(match &from {
        Some(from) => format!("run state of {}", from.display()),
        None => "wet bed, case 2".into(),
    });
    group.sample_size(10);
    for threads in [1, 2] {
        let mut engine = scene.engine(threads).expect("the scene builds");
        engine.restore(state.clone());
        group.throughput(Throughput::Elements(steps * engine.particles.len() as u64));
        group.bench_function(format!("{steps} steps, {threads} threads"), |b| {
            b.iter_custom(|iterations| {
                let mut spent = Duration::ZERO;
                for _ in 0..iterations {
                    engine.restore(state.clone());
                    let started = Instant::now();
                    // On the pool once, as a screening run steps.
                    engine.on_pool(|engine| {
                        for _ in 0..steps {
                            engine.advance().expect("the bed runs");
                        }
                    });
                    spent += started.elapsed();
                }
                spent
            })
        });
    }
    group.finish();
}

criterion_group!(benches, wet_bed);
criterion_main!(benches);
