//! The calibration's runs on flat-joint states of capacity 2 (`dem_runs::lean_scene`, which
//! `run_protocol` takes for the paper's N_r = 2) give bitwise the results of capacity 8: the
//! specimen's stored bytes, compression and tension results (their postcard bytes) and the
//! curve of a `run_protocol` run.

use crate::common::quick_prism;
use mesodem_calibration::{
    RigConfigs, SpecimenScale, Strengths, lean_scene, material, run_protocol, wall_law,
};
use mesodem_contact::MaterialContact;
use mesodem_protocols::{Protocol, run_compression, run_tension};

/// Strengths that break joints early on the quick prism.
const S: Strengths = Strengths {
    tensile_strength: 8e6,
    cohesion: 80e6,
    friction_angle: 0.5,
};

/// The quick prism of seed 3.
fn prism() -> &'static mesodem_packing::GeneratedSpecimen {
    &quick_prism(3).specimen
}

#[test]
fn capacity_two_runs_compression_and_tension_bitwise_as_capacity_eight() {
    let prism = prism();
    let base = &prism.provenance.law;
    assert_eq!(base.joint.params().elements, 2, "the paper's N_r");
    let law8 = material(base, &S, 0.0, 1.0).unwrap();
    let (law2, prism2) = lean_scene(prism, &law8).expect("every joint has N_r = 2");
    let joints = prism
        .contacts
        .iter()
        .filter(|c| matches!(c.state, MaterialContact::Joint(_)))
        .count();
    assert!(joints > 100, "{joints} joints");
    // the specimen file and the law are the same bytes in either capacity
    assert_eq!(
        postcard::to_stdvec(&prism).unwrap(),
        postcard::to_stdvec(&prism2).unwrap()
    );
    assert_eq!(
        postcard::to_stdvec(&law8).unwrap(),
        postcard::to_stdvec(&law2).unwrap()
    );

    let settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    let walls = wall_law(base, settings.platen_friction).unwrap();
    let c8 = run_compression(prism, law8, walls, &settings.compression).unwrap();
    let c2 = run_compression(&prism2, law2, walls, &settings.compression).unwrap();
    breaks_joints("compression", &c8.measurements);
    assert_eq!(
        postcard::to_stdvec(&c8).unwrap(),
        postcard::to_stdvec(&c2).unwrap()
    );

    // tension, the capacity-2 run on 2 threads against the capacity-8 run on 1
    let mut two_threads = settings.tension.clone();
    two_threads.run.threads = 2;
    let t8 = run_tension(prism, law8, &settings.tension).unwrap();
    let t2 = run_tension(&prism2, law2, &two_threads).unwrap();
    breaks_joints("tension", &t8.measurements);
    assert_eq!(
        postcard::to_stdvec(&t8.measurements).unwrap(),
        postcard::to_stdvec(&t2.measurements).unwrap()
    );
    assert_eq!(
        postcard::to_stdvec(&t8.curve).unwrap(),
        postcard::to_stdvec(&t2.curve).unwrap()
    );

    // run_protocol, which takes the capacity-2 route here (lean_scene is Some above), gives
    // the capacity-8 curve
    let o = run_protocol(Protocol::Tension, prism, &S, &settings).unwrap();
    let curve8: Vec<[u64; 2]> = t8
        .curve
        .iter()
        .map(|p| [p.strain.to_bits(), p.stress.to_bits()])
        .collect();
    let curve: Vec<[u64; 2]> = o.record.curve.iter().map(|p| p.map(f64::to_bits)).collect();
    assert_eq!(curve, curve8);
    assert_eq!(
        o.record.broken,
        [t8.measurements.breaks.tension, t8.measurements.breaks.shear]
    );
}

/// A law or a joint of more than 2 elements keeps the default capacity.
#[test]
fn joints_of_more_elements_keep_the_default_capacity() {
    let prism = prism();
    let law = material(&prism.provenance.law, &S, 0.0, 1.0).unwrap();
    assert!(lean_scene(prism, &law).is_some());
    let mut wide = law;
    wide.joint =
        mesodem_contact::FlatJoint::new(law.joint.params().with_elements(4).unwrap()).unwrap();
    assert!(lean_scene(prism, &wide).is_none());
    let mut odd = prism.clone();
    let joint = odd
        .contacts
        .iter_mut()
        .find_map(|c| match &mut c.state {
            MaterialContact::Joint(j) => Some(j),
            MaterialContact::Linear(_) => None,
        })
        .unwrap();
    joint.elements = 4;
    assert!(lean_scene(&odd, &law).is_none());
}

/// Prints a run's steps and breaks, and asserts that it broke joints (so that the comparison
/// covers breakage, not only the elastic branch).
fn breaks_joints(name: &str, m: &mesodem_protocols::Measurements) {
    let broken = m.breaks.tension + m.breaks.shear;
    eprintln!(
        "{name}: {} steps, {broken} breaks, stop {:?}",
        m.steps, m.stop
    );
    assert!(broken > 10, "the run must break joints: {broken}");
}
