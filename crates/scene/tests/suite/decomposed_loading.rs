//! A decomposed scene with grips (DOF constraints set by the loading) and checkpoints that
//! resume on another rank count (issue 30; docs/scale-out.md, "Implemented so far").

use crate::common::{assert_bitwise_equal, jittered, material, platen_prism, shake};
use mesodem_contact::FlatJointedMaterial;
use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_integrator::{EnergyLedger, IntegratorParams};
use mesodem_scene::decomposition::{DecomposedStateOf, RankWalls};
use mesodem_scene::{
    DecomposedScene, Grips, Loading, PartState, Scene, SceneError, ThreadComm, Walls,
};

const R: f64 = 1e-3;

/// Speed of each grip (m/s).
const GRIP_SPEED: f64 = 0.1;

type Pulled = Scene<FlatJointedMaterial, (), (), Grips>;

/// The grip members: the bottom and the top three rows.
fn grip_members(p: &Particles) -> [Vec<ParticleId>; 2] {
    let (lo, hi) = p
        .position
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x.y), b.max(x.y)));
    let pick = |f: &dyn Fn(f64) -> bool| -> Vec<ParticleId> {
        (0..p.len() as u32)
            .filter(|&i| f(p.position[i as usize].y))
            .map(ParticleId)
            .collect()
    };
    [pick(&|y| y <= lo + 5.0 * R), pick(&|y| y >= hi - 5.0 * R)]
}

fn bonded<W: Walls, D: Loading>(
    mut s: Scene<FlatJointedMaterial, W, (), D>,
) -> Scene<FlatJointedMaterial, W, (), D> {
    assert!(s.install_bonds_within(0.1 * R).unwrap() > 1500);
    let dt = s.stable_time_step(&Default::default()).unwrap();
    s.set_time_step(dt).unwrap();
    s
}

/// A bonded, shaken 24 × 30 prism (720 disks) pulled apart by grips at 0.1 m/s each.
fn pulled() -> Pulled {
    let mut p = jittered(24, 30, R, 7);
    shake(&mut p, 0.2, 3);
    let [bottom, top] = grip_members(&p);
    let n = p.len();
    let mut grips = Grips::new();
    grips
        .add(bottom, Vec2::new(0.0, -GRIP_SPEED), 0.0, n)
        .unwrap();
    grips.add(top, Vec2::new(0.0, GRIP_SPEED), 0.0, n).unwrap();
    bonded(
        Scene::builder(p, material())
            .loading(grips)
            .skin(0.05 * R)
            .integrator(IntegratorParams::new().with_damping(0.1).unwrap())
            .time_step(1e-7)
            .build()
            .unwrap(),
    )
}

/// What a run leaves (rank 0's copy; the replicated figures checked equal on every rank).
#[derive(Debug)]
struct Outcome {
    particles: Particles,
    /// Per step: both grips' reaction force x, y and torque, as bits.
    grips: Vec<[u64; 6]>,
    ledger: EnergyLedger,
    /// (step, body 1, body 2, element) of every break, and whether it joined two ranks.
    cracks: Vec<((u64, u32, u32, usize), bool)>,
}

fn assert_same(a: &Outcome, b: &Outcome) {
    assert_bitwise_equal(&a.particles, &b.particles);
    assert_eq!(a.grips, b.grips);
    assert_eq!(a.ledger, b.ledger);
    let keys = |o: &Outcome| o.cracks.iter().map(|c| c.0).collect::<Vec<_>>();
    assert_eq!(keys(a), keys(b));
}

fn across_faces(o: &Outcome) -> usize {
    o.cracks.iter().filter(|c| c.1).count()
}

/// Steps a decomposed rank and collects its outcome; `grips` are the members whose summed
/// reaction is recorded after every step.
fn finish<W: RankWalls, D: Loading + Clone>(
    d: &mut DecomposedScene<FlatJointedMaterial, W, (), ThreadComm, D>,
    steps: u64,
    grips: &[Vec<ParticleId>],
    mut history: Vec<[u64; 6]>,
) -> Result<Outcome, SceneError> {
    for _ in 0..steps {
        d.step()?;
        let mut row = [0; 6];
        for (k, g) in grips.iter().enumerate() {
            let r = d.total_reaction(g)?;
            row[3 * k..3 * k + 3]
                .copy_from_slice(&[r.force.x, r.force.y, r.torque].map(f64::to_bits));
        }
        history.push(row);
    }
    let cracks = d
        .gather_cracks()?
        .into_iter()
        .map(|c| {
            let k = c.crack;
            (
                (k.step, k.particles.0.0, k.particles.1.0, k.element),
                c.ranks.0 != c.ranks.1,
            )
        })
        .collect();
    Ok(Outcome {
        particles: d.gather_particles()?,
        grips: history,
        ledger: *d.ledger(),
        cracks,
    })
}

/// `program` on `ranks` in-process ranks: rank 0's outcome, after checking that every rank
/// holds the same reactions and ledger.
fn on_ranks(
    ranks: usize,
    program: impl Fn(ThreadComm) -> Result<Outcome, SceneError> + Sync,
) -> Outcome {
    let per_rank: Vec<Outcome> = ThreadComm::run(ranks, program)
        .unwrap()
        .into_iter()
        .collect::<Result<_, _>>()
        .unwrap();
    for r in &per_rank[1..] {
        assert_eq!(
            r.grips, per_rank[0].grips,
            "every rank holds the same reactions"
        );
        assert_eq!(
            r.ledger, per_rank[0].ledger,
            "every rank holds the same ledger"
        );
    }
    per_rank.into_iter().next().unwrap()
}

fn run<W: RankWalls, D: Loading + Clone>(
    scene: &Scene<FlatJointedMaterial, W, (), D>,
    ranks: usize,
    threads: usize,
    steps: u64,
    grips: &[Vec<ParticleId>],
) -> Outcome {
    on_ranks(ranks, |comm| {
        let mut d = DecomposedScene::new(scene, comm)?;
        d.set_threads(threads)?;
        finish(&mut d, steps, grips, Vec::new())
    })
}

const STEPS: u64 = 900;

/// The members of each grip of a pulled scene, whose summed reactions the runs record.
fn grips_of(scene: &Pulled) -> Vec<Vec<ParticleId>> {
    let grips = scene.loading().grips();
    grips.iter().map(|g| g.particles.clone()).collect()
}

#[test]
fn grips_pull_bitwise_equal_on_one_two_and_three_ranks_and_break_bonds_across_faces() {
    let scene = pulled();
    let grips = grips_of(&scene);
    let one = run(&scene, 1, 1, STEPS, &grips);
    let two = run(&scene, 2, 1, STEPS, &grips);
    let three = run(&scene, 3, 2, STEPS, &grips);
    assert_same(&one, &two);
    assert_same(&one, &three);
    println!(
        "{} breaks ({} across faces on 2 ranks, {} on 3)",
        one.cracks.len(),
        across_faces(&two),
        across_faces(&three)
    );
    assert!(one.cracks.len() > 50, "the prism must break");
    assert!(across_faces(&two) > 0 && across_faces(&three) > 0);
    // the plain scene (caller order below 2,048 disks): the same particles, and grip
    // reactions equal up to the rounding of its sums
    let mut plain = pulled();
    let mut top = Vec::new();
    for _ in 0..STEPS {
        plain.step().unwrap();
        top.push(plain.loading().reaction(1, plain.constraints()).force.y);
    }
    assert_bitwise_equal(&one.particles, plain.particles());
    let peak = top.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    assert!(peak > 0.0);
    for (row, f) in one.grips.iter().zip(&top) {
        assert!((f64::from_bits(row[4]) - f).abs() <= 1e-12 * peak);
    }
}

/// `before` steps on 2 ranks, a checkpoint through bytes, then `after` steps on `ranks`.
fn resumed<W: RankWalls + PartState, D: Loading + Clone + PartState>(
    scene: &Scene<FlatJointedMaterial, W, (), D>,
    before: u64,
    after: u64,
    ranks: usize,
    grips: &[Vec<ParticleId>],
) -> Outcome {
    let saved = ThreadComm::run(2, |comm| -> Result<_, SceneError> {
        let mut d = DecomposedScene::new(scene, comm)?;
        let o = finish(&mut d, before, grips, Vec::new())?;
        Ok((o.grips, postcard::to_allocvec(&d.checkpoint()?).unwrap()))
    })
    .unwrap();
    let (history, bytes) = saved.into_iter().next().unwrap().unwrap();
    on_ranks(ranks, |comm| {
        let state: DecomposedStateOf<FlatJointedMaterial, W, D> =
            postcard::from_bytes(&bytes).unwrap();
        let mut d = DecomposedScene::restore(scene, state, comm)?;
        finish(&mut d, after, grips, history.clone())
    })
}

#[test]
fn a_checkpoint_on_two_ranks_resumes_bitwise_on_one_and_three() {
    let (before, after) = (400, 500);
    let scene = pulled();
    let grips = grips_of(&scene);
    let whole = run(&scene, 1, 1, before + after, &grips);
    let steps: Vec<u64> = whole.cracks.iter().map(|c| c.0.0).collect();
    println!(
        "{} breaks, steps {:?} .. {:?}",
        steps.len(),
        steps.first(),
        steps.last()
    );
    assert!(
        whole.cracks.iter().any(|c| c.0.0 >= before),
        "breaks after the restart"
    );
    for ranks in [1, 3] {
        assert_same(&whole, &resumed(&scene, before, after, ranks, &grips));
    }
    let scene = platen_prism(R);
    let whole = run(&scene, 1, 1, before + after, &[]);
    assert!(whole.cracks.iter().any(|c| c.0.0 >= before));
    for ranks in [1, 3] {
        assert_same(&whole, &resumed(&scene, before, after, ranks, &[]));
    }
}

#[test]
fn a_checkpoint_that_does_not_fit_is_a_typed_error() {
    let scene = pulled();
    let state = ThreadComm::run(1, |comm| {
        DecomposedScene::new(&scene, comm)
            .unwrap()
            .checkpoint()
            .unwrap()
    })
    .unwrap()
    .remove(0);
    let refused =
        |s: DecomposedStateOf<FlatJointedMaterial, (), Grips>, what: &str| -> SceneError {
            ThreadComm::run(1, |comm| {
                DecomposedScene::restore(&scene, s.clone(), comm).err()
            })
            .unwrap()
            .remove(0)
            .unwrap_or_else(|| panic!("{what} accepted"))
        };
    let mut bad = state.clone();
    bad.format += 1;
    assert!(matches!(
        refused(bad, "format"),
        SceneError::SnapshotFormat { .. }
    ));
    let mut bad = state.clone();
    bad.contacts.reverse();
    assert!(matches!(
        refused(bad, "reversed contacts"),
        SceneError::InvalidSnapshot { .. }
    ));
    let mut bad = state.clone();
    bad.particles.radius.pop();
    assert!(matches!(
        refused(bad, "a short radius array"),
        SceneError::InvalidSnapshot { .. }
    ));
    let mut bad = state;
    bad.loading.pop();
    assert!(refused(bad, "a grip fewer").to_string().contains("grip"));
}
