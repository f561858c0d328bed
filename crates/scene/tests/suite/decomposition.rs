//! The decomposed scene (docs/scale-out.md): 1, 2 and 3 in-process ranks give bitwise the
//! same particles, forces, platen reactions, ledger and cracks; bonds break across slab faces;
//! particles migrate; the thread count per rank changes nothing; below the reorder threshold a
//! rank equals the plain `Scene::step`; bad rank counts and slabs are typed errors.

use crate::common;
use crate::common::{
    PlatenReactions, RunFigures, assert_bitwise_equal, material, platen_law, platen_prism,
    rank_zero,
};
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_integrator::{Constraints, DofSet};
use mesodem_scene::decomposition::RankWalls;
use mesodem_scene::{DecomposedScene, Scene, SceneError, ThreadComm, WallSet};

const R: f64 = 1e-3;

type Prism = Scene<FlatJointedMaterial, WallSet<LinearLaw>>;

/// A bonded, shaken 30 × 24 prism (720 disks) between two platens closing at 1 m/s each.
fn prism() -> Prism {
    platen_prism(R)
}

/// What a decomposed run leaves, from rank 0, with what the ranks saw of the migration.
#[derive(Debug)]
struct Outcome {
    run: RunFigures,
    /// Particles received at rebuilds, over all ranks.
    arrivals: u64,
    /// Owned particles per rank at the end.
    owned: Vec<usize>,
}

/// `steps` steps of `scene` on `ranks` in-process ranks of `threads` workers each.
fn decomposed<W: RankWalls + PlatenReactions>(
    scene: &Scene<FlatJointedMaterial, W>,
    ranks: usize,
    threads: usize,
    steps: u64,
) -> Outcome {
    let per_rank = ThreadComm::run(ranks, |comm| {
        let mut d = DecomposedScene::new(scene, comm).unwrap();
        d.set_threads(threads).unwrap();
        let mut platens = Vec::new();
        for _ in 0..steps {
            d.step().unwrap();
            platens.push(d.walls().reactions());
        }
        let seen = (d.arrivals(), d.owned_count());
        (RunFigures::gathered(&mut d, platens), seen)
    })
    .unwrap();
    let (run, seen) = rank_zero(per_rank);
    let arrivals = seen.iter().map(|s| s.0).sum();
    let owned = seen.iter().map(|s| s.1).collect();
    Outcome {
        run,
        arrivals,
        owned,
    }
}

/// Breaks between particles owned by different ranks.
fn across_faces(o: &Outcome) -> usize {
    o.run
        .cracks
        .iter()
        .filter(|c| c.ranks.0 != c.ranks.1)
        .count()
}

const STEPS: u64 = 700;

#[test]
fn one_two_and_three_ranks_are_bitwise_equal_and_break_bonds_across_faces() {
    let scene = prism();
    let one = decomposed(&scene, 1, 1, STEPS);
    let two = decomposed(&scene, 2, 1, STEPS);
    let three = decomposed(&scene, 3, 1, STEPS);
    one.run.assert_same(&two.run);
    one.run.assert_same(&three.run);
    println!(
        "{} breaks ({} across faces on 2 ranks, {} on 3), {} rebuilds, {} / {} arrivals, owned {:?}",
        one.run.cracks.len(),
        across_faces(&two),
        across_faces(&three),
        one.run.rebuilds,
        two.arrivals,
        three.arrivals,
        three.owned
    );
    assert!(one.run.cracks.len() > 20, "the prism should crack");
    assert!(across_faces(&two) > 0 && across_faces(&three) > 0);
    assert_eq!(across_faces(&one), 0);
    let f = f64::from_bits(one.run.platens.last().unwrap()[1]);
    assert!(f < -1e4, "the bottom platen is pushed down: {f} N");
    assert!(one.run.rebuilds > 1);
}

#[test]
fn one_rank_equals_the_plain_scene_below_the_reorder_threshold() {
    let scene = prism();
    let one = decomposed(&scene, 1, 1, STEPS);
    let mut plain = prism();
    let mut platens = Vec::new();
    for _ in 0..STEPS {
        plain.step().unwrap();
        platens.push(plain.walls().reactions());
    }
    assert_eq!(plain.storage_order()[..5], [0, 1, 2, 3, 4]);
    assert_bitwise_equal(plain.particles(), &one.run.particles);
    let cracks: Vec<_> = one.run.cracks.iter().map(|c| c.crack).collect();
    assert_eq!(plain.cracks(), &cracks[..]);
    // reactions: exact fixed-point sums against floating-point ones, equal to rounding
    for (a, b) in platens.iter().zip(&one.run.platens) {
        for k in 0..6 {
            let (x, y) = (f64::from_bits(a[k]), f64::from_bits(b[k]));
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
    let (x, y) = (
        plain.ledger().boundary_work(),
        one.run.ledger.boundary_work(),
    );
    assert!((x - y).abs() <= 1e-9 * x.abs(), "{x} vs {y}");
}

#[test]
fn particles_migrate_across_slab_faces_and_the_run_stays_bitwise() {
    // a bonded bar flying along +x at 20 m/s: 5 mm (two and a half diameters) in 1,500 steps
    let s = common::flying_bar(R, Vec2::new(20.0, 0.0));
    let one = decomposed(&s, 1, 1, 1500);
    let two = decomposed(&s, 2, 1, 1500);
    let three = decomposed(&s, 3, 1, 1500);
    one.run.assert_same(&two.run);
    one.run.assert_same(&three.run);
    println!(
        "arrivals: {} on 2 ranks, {} on 3; owned at the end {:?}, {:?}",
        two.arrivals, three.arrivals, two.owned, three.owned
    );
    assert_eq!(one.arrivals, 0);
    assert!(two.arrivals >= 5 && three.arrivals >= 10);
    // the bar has left the first slab behind
    assert!(three.owned[0] < 200 / 3 && three.owned[2] > 200 / 3);
}

#[test]
fn a_stretched_bond_across_a_face_keeps_its_ghosts_beyond_the_width_rule() {
    // two bonded disks flying apart on a soft, unbreakable spring: their gap reaches about
    // 4 R, past the per-particle layer (a ghost within R_face + R + range + skin of the face)
    let mut p = Particles::new(1.0);
    for (x, v) in [(0.0, -3.2), (2.0 * R, 3.2)] {
        let id = p
            .push_disk(Vec2::new(x, 0.0), R, 2500.0, mesodem_core::Phase::Paste)
            .unwrap();
        p.velocity[id.index()] = Vec2::new(v, 0.0);
    }
    let law = common::BondSpring {
        kn: 1e4,
        ks: 1e4,
        strength: f64::INFINITY,
    };
    let mut s = Scene::builder(p, law).time_step(1e-5).build().unwrap();
    assert_eq!(s.install_bonds_within(1e-9).unwrap(), 1);
    let run = |ranks: usize| {
        ThreadComm::run(ranks, |comm| {
            let mut d = DecomposedScene::new(&s, comm).unwrap();
            let (mut widest, mut ghosts) = (0.0f64, Vec::new());
            for _ in 0..400 {
                d.step().unwrap();
                let p = d.local_particles();
                if p.len() == 2 {
                    widest = widest.max((p.position[1] - p.position[0]).length() - 2.0 * R);
                }
                ghosts.push(d.ghost_count());
            }
            (d.gather_particles().unwrap(), widest, ghosts, d.rebuilds())
        })
        .unwrap()
    };
    let one = run(1);
    let two = run(2);
    assert_bitwise_equal(&one[0].0, &two[0].0);
    let x = &one[0].0.position;
    let end_gap = (x[1] - x[0]).length() - 2.0 * R;
    println!(
        "widest gap {:.2} R, final gap {:.2} R, {} rebuilds",
        two[0].1 / R,
        end_gap / R,
        two[0].3
    );
    assert!(two[0].1 > 3.5 * R);
    assert!(two.iter().all(|r| r.2.iter().all(|&g| g == 1)));
    assert!(two[0].3 > 10);
    // the bond held: free, the disks would be 25 R apart
    assert!(two[0].1 < 5.0 * R && end_gap < two[0].1);
}

#[test]
fn the_thread_count_per_rank_changes_nothing() {
    let scene = prism();
    let a = decomposed(&scene, 2, 1, 300);
    let b = decomposed(&scene, 2, 3, 300);
    let c = decomposed(&scene, 1, 2, 300);
    a.run.assert_same(&b.run);
    a.run.assert_same(&c.run);
}

#[test]
fn bad_rank_counts_and_slabs_are_typed_errors() {
    let first_error = |s: &Prism, ranks: usize| -> SceneError {
        ThreadComm::run(ranks, |comm| DecomposedScene::new(s, comm).err())
            .unwrap()
            .into_iter()
            .next()
            .unwrap()
            .expect("refused")
    };
    let small = |positions: &[(f64, f64)]| -> Prism {
        let mut p = Particles::new(1.0);
        for &(x, y) in positions {
            p.push_disk(Vec2::new(x, y), R, 2500.0, mesodem_core::Phase::Paste)
                .unwrap();
        }
        Scene::builder(p, material())
            .walls(WallSet::new(platen_law()))
            .time_step(1e-7)
            .build()
            .unwrap()
    };
    assert!(matches!(
        ThreadComm::world(0),
        Err(SceneError::RankCount {
            ranks: 0,
            limit: 1,
            ..
        })
    ));
    let two = small(&[(0.0, 0.0), (2.0 * R, 0.0)]);
    let e = first_error(&two, 3);
    assert!(
        matches!(
            e,
            SceneError::RankCount {
                ranks: 3,
                limit: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("3 rank(s)") && e.to_string().contains("limit 2"));
    let column = small(&[(0.0, 0.0), (0.0, 2.0 * R), (0.0, 4.0 * R)]);
    let e = first_error(&column, 2);
    assert!(
        matches!(e, SceneError::EmptySlab { rank: 0, ranks: 2 }),
        "{e}"
    );
    // three disks in a row: the middle slab is one diameter wide, less than 2 R_max + skin
    let row = small(&[(0.0, 0.0), (2.0 * R, 0.0), (4.0 * R, 0.0)]);
    let e = first_error(&row, 3);
    assert!(
        matches!(e, SceneError::SlabTooNarrow { rank: 1, .. }),
        "{e}"
    );
    // DOF constraints are taken over (tests/decomposed_loading.rs), an unknown id refused
    let mut c = Constraints::new();
    c.set(ParticleId(0), DofSet::FIXED, 2).unwrap();
    let mut fixed = small(&[(0.0, 0.0), (2.0 * R, 0.0)]);
    *fixed.constraints_mut() = c;
    let built = ThreadComm::run(1, |comm| DecomposedScene::new(&fixed, comm).is_ok()).unwrap();
    assert_eq!(built, vec![true]);
}
