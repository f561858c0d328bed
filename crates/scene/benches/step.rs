//! Criterion benchmark of the scene step: 25,000-particle fully bonded flat-joint assembly
//! (N_r = 2), 1 and 2 threads. `cargo bench -p mesodem-scene --bench step`.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, LinearParams,
    LinearStiffness, PhaseTable,
};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::Scene;

const N: usize = 25_000;
const STEPS: u64 = 20;

fn assembly() -> Particles {
    let r = 1e-3;
    let nx = 250;
    let mut p = Particles::new(1.0);
    for k in 0..N {
        let (i, j) = (k % nx, k / nx);
        let x = 2.0 * r * i as f64 + if j % 2 == 1 { r } else { 0.0 };
        let phase = if (i * 7 + j * 3) % 5 == 0 {
            Phase::Aggregate
        } else {
            Phase::Paste
        };
        let id = p
            .push_disk(Vec2::new(x, 3f64.sqrt() * r * j as f64), r, 2500.0, phase)
            .unwrap();
        let s = ((k as f64) * 0.618_034).fract() - 0.5;
        p.velocity[id.index()] = Vec2::new(1e-3 * s, -1e-3 * s);
    }
    p
}

fn material() -> FlatJointedMaterial {
    let table = PhaseTable {
        paste: ElasticProps::new(29e9, 2.3).unwrap(),
        aggregate: ElasticProps::new(60e9, 2.0).unwrap(),
    };
    let joint = FlatJoint::new(
        FlatJointParams::new(table, 15e6, 180e6, 0.5, 0.0)
            .unwrap()
            .with_elements(2)
            .unwrap(),
    )
    .unwrap();
    let linear =
        LinearLaw::new(LinearParams::new(LinearStiffness::Deformability(table), 0.5, 0.0).unwrap())
            .unwrap();
    FlatJointedMaterial { joint, linear }
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("scene_step_bonded_25k");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64 * STEPS));
    for threads in [1usize, 2] {
        let mut s = Scene::builder(assembly(), material())
            .skin(1e-4)
            .threads(threads)
            .integrator(IntegratorParams::new().with_damping(0.1).unwrap())
            .build()
            .unwrap();
        s.install_bonds_within(1e-9).unwrap();
        s.run(10, &mut []).unwrap();
        g.bench_function(format!("{threads}_threads_{STEPS}_steps"), |b| {
            b.iter(|| s.run(STEPS, &mut []).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
