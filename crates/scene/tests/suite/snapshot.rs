//! Save/restore round trips: a scene restored from a (serialized) snapshot continues bitwise
//! like the scene it was taken from, for any thread count; a snapshot that does not fit the
//! scene, or is inconsistent, is a typed error and leaves the scene unchanged.

use crate::common::{assert_bitwise_equal, hex_lattice, material, shake};
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_core::{ParticleId, Vec2};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::{Gravity, Grips, Scene, SceneError, SceneStateOf, WallSet};

const R: f64 = 1e-3;
const NX: usize = 24;
const NY: usize = 16;

type Rig = Scene<FlatJointedMaterial, WallSet<LinearLaw>, Gravity, Grips>;
type State = SceneStateOf<FlatJointedMaterial, WallSet<LinearLaw>, Grips>;

/// Every part present and moving: a platen under the lattice pushing up, gravity, a grip on
/// the top row pulling up, random initial motion strong enough to break joints, form new
/// contacts and rebuild the neighbour list.
fn rig(threads: usize, skin: f64) -> Rig {
    let mut p = hex_lattice(NX, NY, R, 2500.0);
    shake(&mut p, 2.0, 7);
    let n = p.len();
    let m = material();
    let mut walls = WallSet::new(m.linear);
    let floor = walls
        .add_segment(Vec2::new(-5.0 * R, -R), Vec2::new(60.0 * R, -R))
        .unwrap();
    walls.set_velocity(floor, Vec2::new(0.0, 0.2)).unwrap();
    let mut grips = Grips::new();
    let top: Vec<ParticleId> = (n - NX..n).map(|i| ParticleId(i as u32)).collect();
    grips.add(top, Vec2::new(0.0, 0.3), 1e-6, n).unwrap();
    let mut s = Scene::builder(p, m)
        .walls(walls)
        .gravity(Gravity::STANDARD)
        .loading(grips)
        .skin(skin)
        .threads(threads)
        .integrator(IntegratorParams::new().with_damping(0.05).unwrap())
        .build()
        .unwrap();
    assert!(s.install_bonds_within(1e-6 * R).unwrap() > 500);
    s
}

fn through_postcard(state: &State) -> State {
    postcard::from_bytes(&postcard::to_stdvec(state).unwrap()).unwrap()
}

#[test]
fn a_restored_scene_continues_bitwise_for_any_thread_count() {
    let (first, rest) = (10, 400);
    let mut whole = rig(1, 0.002 * R);
    whole.run(first, &mut []).unwrap();
    let state = through_postcard(&whole.snapshot());
    let (rebuilds_half, cracks_half) = (whole.rebuilds(), whole.cracks().len());
    whole.run(rest, &mut []).unwrap();
    eprintln!(
        "rebuilds {rebuilds_half} -> {}, cracks {cracks_half} -> {}, dt {:.3e} s",
        whole.rebuilds(),
        whole.cracks().len(),
        whole.dt()
    );
    assert!(
        whole.rebuilds() > rebuilds_half,
        "the second half should rebuild the neighbour list"
    );
    assert!(
        whole.cracks().len() > cracks_half,
        "the second half should break joints"
    );
    for threads in [1, 2] {
        let mut resumed = rig(threads, 0.002 * R);
        resumed.restore(state.clone()).unwrap();
        assert_eq!(resumed.threads(), threads);
        resumed.run(rest, &mut []).unwrap();
        assert_bitwise_equal(whole.particles(), resumed.particles());
        assert_eq!(whole.step_count(), resumed.step_count());
        assert_eq!(whole.time().to_bits(), resumed.time().to_bits());
        assert_eq!(whole.cracks(), resumed.cracks());
        assert_eq!(whole.rebuilds(), resumed.rebuilds());
        assert_eq!(whole.ledger(), resumed.ledger());
        assert_eq!(
            whole.ledger().balance_error().to_bits(),
            resumed.ledger().balance_error().to_bits()
        );
        assert_eq!(whole.stats(), resumed.stats());
        assert_eq!(whole.walls(), resumed.walls());
        assert_eq!(whole.constraints(), resumed.constraints());
        // everything else, slots and candidate pairs included (the thread count is not state)
        let mut rest = resumed.snapshot();
        rest.params.threads = 1;
        assert!(whole.snapshot() == rest, "the snapshots differ");
    }
}

#[test]
fn a_state_that_does_not_fit_is_a_typed_error_and_changes_nothing() {
    let mut source = rig(1, 0.002 * R);
    source.run(50, &mut []).unwrap();
    let good = source.snapshot();
    let fresh = || rig(1, 0.002 * R);
    let check = |state: State, pick: fn(&SceneError) -> bool| {
        let mut s = fresh();
        let before = s.snapshot();
        let err = s.restore(state).unwrap_err();
        assert!(pick(&err), "unexpected error {err:?}");
        assert_eq!(s.snapshot(), before, "a failed restore changed the scene");
        err
    };

    let mut st = good.clone();
    st.format = 99;
    check(st, |e| {
        matches!(
            e,
            SceneError::SnapshotFormat {
                found: 99,
                supported: 1
            }
        )
    });

    let mut other = rig(1, 0.003 * R);
    let e = other.restore(good.clone()).unwrap_err();
    assert!(
        matches!(e, SceneError::SnapshotMismatch { what: "skin", .. }),
        "{e:?}"
    );

    let mut st = good.clone();
    st.particles.radius[3] *= 1.0 + f64::EPSILON;
    check(st, |e| {
        matches!(e, SceneError::InvalidSnapshot { index: 3, .. })
    });

    let mut st = good.clone();
    st.particles.position.pop();
    check(st, |e| {
        matches!(
            e,
            SceneError::InvalidSnapshot { .. } | SceneError::SnapshotMismatch { .. }
        )
    });

    let mut st = good.clone();
    let k = st.contacts.pairs.len() / 2;
    st.contacts.pairs[k] = (5, (NX * NY) as u32);
    check(st, |e| matches!(e, SceneError::InvalidSnapshot { .. }));

    let mut st = good.clone();
    st.contacts.pairs.swap(1, 2);
    check(st, |e| {
        matches!(e, SceneError::InvalidSnapshot { index: 2, .. })
    });

    let mut st = good.clone();
    st.contacts.slots.pop();
    check(st, |e| matches!(e, SceneError::SnapshotMismatch { .. }));

    let mut st = good.clone();
    st.wall_contacts.pairs.push((7, 0));
    st.wall_contacts.states.push(None);
    st.wall_contacts.slots.push(Default::default());
    check(st, |e| matches!(e, SceneError::InvalidSnapshot { .. }));

    let mut st = good.clone();
    st.walls.push(st.walls[0]);
    check(st, |e| {
        matches!(
            e,
            SceneError::SnapshotMismatch {
                what: "wall count",
                ..
            }
        )
    });

    let mut st = good.clone();
    st.loading[0].y = f64::NAN;
    check(st, |e| matches!(e, SceneError::InvalidSnapshot { .. }));

    let mut st = good.clone();
    st.wall_travel.clear();
    check(st, |e| matches!(e, SceneError::SnapshotMismatch { .. }));

    let mut st = good.clone();
    st.dt = 0.0;
    check(st, |e| matches!(e, SceneError::InvalidSnapshot { .. }));

    let mut st = good.clone();
    st.reference.truncate(3);
    check(st, |e| matches!(e, SceneError::SnapshotMismatch { .. }));

    // the good state itself restores
    let mut s = fresh();
    s.restore(good).unwrap();
    assert_eq!(s.step_count(), 50);
}
