//! The scene's own particle order: a scene given its particles in random order moves them to
//! a Morton order, stays bitwise reproducible across thread counts, keeps speaking in the
//! caller's ids, and gives the same physics as a scene given the same disks sorted.

use crate::common::{assert_bitwise_equal, determinism_stepping, hex_lattice, material, shake};
use mesodem_contact::FlatJointedMaterial;
use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_integrator::{Constraints, DofSet};
use mesodem_scene::Scene;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

const R: f64 = 1e-3;

/// `p` with particle `perm[k]` listed as particle k.
fn permuted(p: &Particles, perm: &[usize]) -> Particles {
    let mut q = Particles::new(p.thickness);
    for &k in perm {
        let id = q
            .push(
                p.position[k],
                p.radius[k],
                p.mass[k],
                p.inertia[k],
                p.phase[k],
            )
            .unwrap();
        q.velocity[id.index()] = p.velocity[k];
        q.spin[id.index()] = p.spin[k];
    }
    q
}

/// A 60 × 50 lattice (3,000 disks, above the reordering threshold), agitated by `v` (m/s),
/// and a random listing order of it.
fn lattice(v: f64) -> (Particles, Vec<usize>) {
    let mut p = hex_lattice(60, 50, R, 2500.0);
    shake(&mut p, v, 7);
    let mut perm: Vec<usize> = (0..p.len()).collect();
    perm.shuffle(&mut ChaCha8Rng::seed_from_u64(3));
    (p, perm)
}

fn bonded(p: Particles, threads: usize) -> Scene<FlatJointedMaterial> {
    let mut s = determinism_stepping(Scene::builder(p, material()), R, threads)
        .build()
        .unwrap();
    s.install_bonds_within(1e-6 * R).unwrap();
    s
}

fn is_identity(order: &[u32]) -> bool {
    order.iter().enumerate().all(|(k, &id)| id as usize == k)
}

#[test]
fn a_shuffled_scene_reorders_and_keeps_the_callers_ids() {
    let (p, perm) = lattice(1e-3);
    let shuffled = permuted(&p, &perm);
    let s = bonded(shuffled.clone(), 1);
    assert!(
        !is_identity(s.storage_order()),
        "a randomly listed packing should be reordered at the first rebuild"
    );
    // nothing has moved yet: the caller sees exactly what it gave, in its own ids
    assert_bitwise_equal(s.particles(), &shuffled);
    // every contact is reported in caller ids with i < j, and touches in the caller's data
    for (_, i, j, _, _) in s.contacts().iter() {
        assert!(i < j);
        let d = shuffled.position[j.index()] - shuffled.position[i.index()];
        assert!(d.length() < 2.0 * R * (1.0 + 1e-6));
    }
    let states = s.contacts().to_states();
    assert!(
        states
            .windows(2)
            .all(|w| (w[0].0, w[0].1) < (w[1].0, w[1].1))
    );
    // a specimen saved from it loads into a scene that keeps the caller's order
    let again = Scene::builder(shuffled, material())
        .contacts(states)
        .build()
        .unwrap();
    assert_eq!(again.contacts().active_count(), s.contacts().active_count());
}

#[test]
fn a_reordered_scene_is_bitwise_equal_on_one_and_two_threads() {
    // strong agitation: joints break, contacts form, the list is rebuilt many times
    let (p, perm) = lattice(1.0);
    let run = |threads: usize| {
        let mut s = bonded(permuted(&p, &perm), threads);
        s.run(600, &mut []).unwrap();
        s
    };
    let (a, b) = (run(1), run(2));
    assert!(!is_identity(a.storage_order()));
    assert_eq!(a.storage_order(), b.storage_order());
    assert_bitwise_equal(a.particles(), b.particles());
    assert_eq!(
        a.ledger().balance_error().to_bits(),
        b.ledger().balance_error().to_bits()
    );
    assert_eq!(a.cracks(), b.cracks());
    assert_eq!(a.rebuilds(), b.rebuilds());
    assert!(!a.cracks().is_empty(), "the test should break joints");
    assert!(a.rebuilds() > 1);
}

#[test]
fn shuffled_and_sorted_listings_give_the_same_trajectory() {
    let (p, perm) = lattice(1e-3);
    let mut sorted = bonded(p.clone(), 1);
    let mut shuffled = bonded(permuted(&p, &perm), 2);
    assert_eq!(
        sorted.contacts().active_count(),
        shuffled.contacts().active_count()
    );
    let steps = 400;
    sorted.run(steps, &mut []).unwrap();
    shuffled.run(steps, &mut []).unwrap();
    let (a, b) = (sorted.particles(), shuffled.particles());
    // the two differ only in the order of the floating-point sums (per-particle contact sums,
    // energy sums) and in which body of a pair is body 1, i.e. in rounding. Positions carry
    // the rounding of the coordinates themselves (ε·|x|); forces, hence velocities and the
    // kinetic energy, come from gaps |x_j − x_i| − R_i − R_j that cancel 2R down to the
    // motion δ, so their rounding is ε·2R/δ relative to the velocities that made them (the
    // initial agitation: local damping has since slowed the particles down)
    let (mut moved, mut size, mut speed) = (0.0f64, 0.0f64, 0.0f64);
    let (mut dx, mut dv) = (0.0f64, 0.0f64);
    for (k, &i) in perm.iter().enumerate() {
        size = size.max(a.position[i].abs().max_element());
        speed = speed.max(p.velocity[i].length());
        moved = moved.max((a.position[i] - p.position[i]).length());
        dx = dx.max((a.position[i] - b.position[k]).length());
        dv = dv.max((a.velocity[i] - b.velocity[k]).length());
    }
    let tol_x = 32.0 * f64::EPSILON * size;
    let conditioning = 32.0 * f64::EPSILON * 2.0 * R / moved;
    println!(
        "largest displacement {moved:.3e} m; differences {dx:.3e} m (tol {tol_x:.1e}), \
         {dv:.3e} m/s (tol {:.1e})",
        conditioning * speed
    );
    assert!(moved > 1e3 * tol_x, "the particles should move");
    assert!(
        dx <= tol_x,
        "position difference {dx:e} m, tolerance {tol_x:e} m"
    );
    assert!(dv <= conditioning * speed, "velocity difference {dv:e} m/s");
    let (ea, eb) = (sorted.ledger().kinetic(), shuffled.ledger().kinetic());
    println!("kinetic energy {ea:e} J and {eb:e} J");
    assert!((ea - eb).abs() <= 2.0 * conditioning * ea.abs());
    assert_eq!(sorted.cracks().len(), shuffled.cracks().len());
}

#[test]
fn constraints_loads_and_edits_use_the_callers_ids() {
    let (p, perm) = lattice(1e-3);
    let shuffled = permuted(&p, &perm);
    let mut s = bonded(shuffled.clone(), 2);
    assert!(!is_identity(s.storage_order()));
    let n = shuffled.len();
    // fix caller particle 5; move caller particle 17 by hand
    let fixed = ParticleId(5);
    let mut c = Constraints::new();
    c.set(fixed, DofSet::FIXED, n).unwrap();
    *s.constraints_mut() = c;
    let pushed = 17;
    s.particles_mut().velocity[pushed] = Vec2::new(0.1, 0.0);
    s.step().unwrap();
    let q = s.particles();
    assert_eq!(q.position[5], shuffled.position[5]);
    let dx = q.position[pushed] - shuffled.position[pushed];
    assert!(
        dx.x > 0.9 * 0.1 * s.dt(),
        "the edited particle moved: {dx:?}"
    );
    // the fixed particle carries the reaction, reported under its caller id
    s.run(20, &mut []).unwrap();
    assert!(s.constraints().reaction(fixed).force.length() > 0.0);
    assert_eq!(s.particles().position[5], shuffled.position[5]);
    // per-particle stiffness is indexed by caller ids too
    let k = s.stiffness_per_particle();
    let contacts_of = |id: u32| {
        s.contacts()
            .iter()
            .filter(|c| c.1.0 == id || c.2.0 == id)
            .count()
    };
    for id in [0u32, 5, 17, 1234] {
        assert_eq!(k[id as usize].translational > 0.0, contacts_of(id) > 0);
    }
}

#[test]
fn a_snapshot_of_a_reordered_scene_restores_bitwise() {
    let (p, perm) = lattice(0.5);
    let shuffled = permuted(&p, &perm);
    let mut a = bonded(shuffled.clone(), 1);
    a.run(100, &mut []).unwrap();
    let state = a.snapshot();
    assert!(!is_identity(&state.storage_order));
    // the snapshot speaks in caller ids: its particles are the caller view
    assert_bitwise_equal(&state.particles, a.particles());
    let mut b = determinism_stepping(Scene::builder(shuffled, material()), R, 2)
        .build()
        .unwrap();
    b.restore(state).unwrap();
    a.run(200, &mut []).unwrap();
    b.run(200, &mut []).unwrap();
    assert_eq!(a.storage_order(), b.storage_order());
    assert_bitwise_equal(a.particles(), b.particles());
    assert_eq!(a.cracks(), b.cracks());
}

#[test]
fn ids_stay_stable_when_a_decayed_order_is_renewed() {
    // a row-by-row lattice is local enough: the scene keeps the caller's order
    let (p, perm) = lattice(1e-9);
    let mut s = Scene::builder(p.clone(), material())
        .skin(0.05 * R)
        .build()
        .unwrap();
    assert!(is_identity(s.storage_order()));
    // the caller relabels the disks at random (as if motion had scrambled them): the next
    // rebuild finds the order decayed and renews it
    let mut expected = p.clone();
    for (k, &i) in perm.iter().enumerate() {
        expected.position[k] = p.position[i];
    }
    s.particles_mut().position.clone_from(&expected.position);
    let before = s.rebuilds();
    let k = s.stiffness_per_particle();
    assert_eq!(s.rebuilds(), before + 1);
    assert!(
        !is_identity(s.storage_order()),
        "the decayed order should be renewed"
    );
    // the caller's ids still name the disks it placed, bitwise
    assert_bitwise_equal(s.particles(), &expected);
    // the stiffness per particle is indexed by the caller's ids: the same as a scene given
    // the relabelled disks from the start (up to the order of its sums)
    let fresh = Scene::builder(expected.clone(), material())
        .skin(0.05 * R)
        .build()
        .unwrap()
        .stiffness_per_particle();
    for (a, b) in k.iter().zip(&fresh) {
        assert!((a.translational - b.translational).abs() <= 1e-12 * b.translational.abs());
    }
    // every contact joins two touching disks in the caller's numbering
    s.step().unwrap();
    let q = s.particles();
    let mut touching = 0;
    for (_, i, j, _, _) in s.contacts().iter() {
        let d = q.position[j.index()] - q.position[i.index()];
        assert!(d.length() <= 2.0 * R * (1.0 + 1e-9));
        touching += 1;
    }
    assert!(touching > 1000, "{touching} contacts");
    for (a, b) in q.position.iter().zip(&expected.position) {
        assert!(a.distance(*b) < 1e-6 * R);
    }
}
