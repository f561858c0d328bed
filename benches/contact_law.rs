//! Throughput of one contact-law `respond`: the flat joint for N_r = 2, 4, 8 and the linear law,
//! in ns per contact (criterion reports time per element of the batch).
//!
//! `cargo bench --bench contact_law`

#![allow(missing_docs)] // criterion_group! generates an undocumented function
use criterion::{BenchmarkId, Criterion, Throughput, black_box, criterion_group, criterion_main};
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

const BATCH: usize = 1024;

/// A batch of bonded pairs with varied sizes, each given a small opening, shear and rotation
/// so that every element stays bonded (strengths high) and all branches run.
fn batch() -> Vec<ContactKinematics> {
    (0..BATCH)
        .map(|i| {
            let f = i as f64 / BATCH as f64;
            let r1 = 0.2e-3 * (1.0 + f);
            let r2 = 0.3e-3 * (2.0 - f);
            let angle = 6.0 * f;
            let n = Vec2::from_angle(angle);
            let disk = |x: Vec2, r: f64, v: Vec2, w: f64| DiskState {
                position: x,
                velocity: v,
                spin: w,
                radius: r,
                mass: 1e-3,
                phase: Phase::Paste,
            };
            let a = disk(Vec2::ZERO, r1, Vec2::ZERO, 0.0);
            let b = disk(
                n * (r1 + r2 + 1e-9 * (f - 0.5)),
                r2,
                Vec2::new(1e-3, -2e-3),
                0.1 - 0.2 * f,
            );
            ContactKinematics::disk_disk(&a, &b, 1.0, 1e-8)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let kins = batch();
    let props = PhaseTable::uniform(ElasticProps::new(40e9, 3.0).unwrap());
    let mut group = c.benchmark_group("respond");
    group.throughput(Throughput::Elements(BATCH as u64));
    for n in [2usize, 4, 8] {
        let params = FlatJointParams::new(props, 1e12, 1e12, 0.2, 0.0)
            .unwrap()
            .with_elements(n)
            .unwrap();
        let joint = FlatJoint::new(params).unwrap();
        let mut states: Vec<_> = kins.iter().map(|k| joint.install(k)).collect();
        group.bench_with_input(BenchmarkId::new("flat_joint", n), &n, |bench, _| {
            bench.iter(|| {
                let mut acc = 0.0;
                for (k, s) in kins.iter().zip(states.iter_mut()) {
                    acc += joint.respond(black_box(k), s).moment;
                }
                black_box(acc)
            })
        });
    }
    let linear =
        LinearLaw::new(LinearParams::new(LinearStiffness::Deformability(props), 0.5, 0.0).unwrap())
            .unwrap();
    let mut states: Vec<_> = kins.iter().map(|k| linear.new_state(k)).collect();
    group.bench_function("linear", |bench| {
        bench.iter(|| {
            let mut acc = 0.0;
            for (k, s) in kins.iter().zip(states.iter_mut()) {
                acc += linear.respond(black_box(k), s).normal_force;
            }
            black_box(acc)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
