//! Bitwise reproducibility: 1 vs 2 threads, and absent parts vs present parts that exert nothing.

use crate::common::{
    assert_bitwise_equal, assert_same_run, determinism_stepping, hex_lattice, material, shake,
};
use mesodem_contact::{LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::Vec2;
use mesodem_scene::{Gravity, Scene, WallSet, Walls};

const R: f64 = 1e-3;

fn assembly() -> mesodem_core::Particles {
    let mut p = hex_lattice(50, 40, R, 2500.0);
    // strong random motion: joints break, broken ones separate and are deleted, new linear
    // contacts form — every branch of the store is exercised
    shake(&mut p, 1.0, 42);
    p
}

#[test]
fn one_and_two_threads_are_bitwise_equal() {
    let run = |threads: usize| {
        let mut s = determinism_stepping(Scene::builder(assembly(), material()), R, threads)
            .build()
            .unwrap();
        let installed = s.install_bonds_within(1e-6 * R).unwrap();
        assert!(installed > 5000);
        s.run(1000, &mut []).unwrap();
        s
    };
    let a = run(1);
    let b = run(2);
    assert_same_run(&a, &b);
    assert_eq!(a.stats().ratio.to_bits(), b.stats().ratio.to_bits());
    assert_eq!(a.rebuilds(), b.rebuilds());
    println!(
        "cracks {}, rebuilds {}, active contacts {}, relative balance error {:.2e}",
        a.cracks().len(),
        a.rebuilds(),
        a.stats().contacts,
        a.ledger().relative_balance_error()
    );
    assert!(!a.cracks().is_empty(), "the test should break joints");
    assert!(
        a.rebuilds() > 1,
        "the test should rebuild the neighbour list"
    );
}

#[test]
fn absent_and_idle_parts_give_identical_results() {
    let steps = 300;
    let base = |p| Scene::builder(p, material()).skin(0.05 * R).time_step(5e-8);
    let mut plain = base(assembly()).build().unwrap();
    let mut grav = base(assembly())
        .gravity(Gravity::new(Vec2::ZERO).unwrap())
        .build()
        .unwrap();
    let wall_law = LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Constant {
                normal: 1e8,
                shear: 1e8,
            },
            0.5,
            0.0,
        )
        .unwrap(),
    )
    .unwrap();
    let mut walls = WallSet::new(wall_law);
    walls
        .add_segment(Vec2::new(-1.0, -1.0), Vec2::new(1.0, -1.0))
        .unwrap(); // 1 m below
    walls.add_circle(Vec2::new(5.0, 5.0), 0.1).unwrap();
    let mut walled = base(assembly()).walls(walls).build().unwrap();
    for s in [
        plain.install_bonds_within(1e-6 * R),
        grav.install_bonds_within(1e-6 * R),
        walled.install_bonds_within(1e-6 * R),
    ] {
        assert!(s.unwrap() > 5000);
    }
    plain.run(steps, &mut []).unwrap();
    grav.run(steps, &mut []).unwrap();
    walled.run(steps, &mut []).unwrap();
    assert_bitwise_equal(plain.particles(), grav.particles());
    assert_bitwise_equal(plain.particles(), walled.particles());
    assert_eq!(walled.wall_contacts().active_count(), 0);
    assert_eq!(walled.walls().count(), 2);
    assert_eq!(std::mem::size_of::<()>(), 0);
}

/// Several integrator and contact chunks, constrained particles on chunk boundaries, walls,
/// gravity and grips: still bitwise equal for 1 and 2 threads.
#[test]
fn all_parts_one_and_two_threads_are_bitwise_equal() {
    use mesodem_core::ParticleId;
    use mesodem_integrator::{DofSet, INTEGRATOR_CHUNK};
    use mesodem_scene::Grips;
    let run = |threads: usize| {
        let mut p = hex_lattice(100, 50, R, 2500.0);
        shake(&mut p, 1.0, 7);
        let n = p.len();
        let wall_law = LinearLaw::new(
            LinearParams::new(
                LinearStiffness::Constant {
                    normal: 1e7,
                    shear: 1e7,
                },
                0.5,
                0.0,
            )
            .unwrap(),
        )
        .unwrap();
        let mut walls = WallSet::new(wall_law);
        let floor = walls
            .add_segment(Vec2::new(-0.01, -R), Vec2::new(0.25, -R))
            .unwrap();
        walls.set_velocity(floor, Vec2::new(0.0, 0.5)).unwrap();
        walls.add_circle(Vec2::new(0.1, 0.1), 5.0 * R).unwrap();
        let mut grips = Grips::new();
        let top: Vec<ParticleId> = (n - 100..n).map(|i| ParticleId(i as u32)).collect();
        grips.add(top, Vec2::new(0.0, 0.2), 1e-6, n).unwrap();
        let mut c = mesodem_integrator::Constraints::new();
        for i in [
            INTEGRATOR_CHUNK - 1,
            INTEGRATOR_CHUNK,
            2 * INTEGRATOR_CHUNK + 1,
        ] {
            c.set(ParticleId(i as u32), DofSet::FIXED, n).unwrap();
        }
        let scene = Scene::builder(p, material())
            .walls(walls)
            .gravity(Gravity::STANDARD)
            .loading(grips)
            .constraints(c);
        let mut s = determinism_stepping(scene, R, threads).build().unwrap();
        s.install_bonds_within(1e-6 * R).unwrap();
        s.run(300, &mut []).unwrap();
        s
    };
    let a = run(1);
    let b = run(2);
    assert_same_run(&a, &b);
    assert_eq!(a.walls().walls(), b.walls().walls());
    assert!(a.stats().wall_contacts > 0 && !a.cracks().is_empty());
}
