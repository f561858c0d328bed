//! Protocols on a decomposed scene (`decomposed_loading`): 1, 2 and 3 in-process ranks give
//! bitwise the same compression and tension results, with bonds breaking across the slab
//! faces.

use crate::common::quick_prism;
use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::*;
use mesodem_scene::ThreadComm;
use mesodem_scene::decomposition::Slabs;

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

/// The result of `run` on `ranks` in-process ranks, after checking every rank got the same.
fn on<R, F>(ranks: usize, run: F) -> R
where
    R: serde::Serialize + Send,
    F: Fn(ThreadComm) -> Result<R, ProtocolError> + Sync,
{
    let t0 = std::time::Instant::now();
    let mut all = ThreadComm::run(ranks, run)
        .unwrap()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    for r in &all[1..] {
        assert_eq!(bits(r), bits(&all[0]), "every rank gets the same result");
    }
    eprintln!("{ranks} rank(s): {:.1} s", t0.elapsed().as_secs_f64());
    all.remove(0)
}

/// Breaks between particles whose centres started in different slabs of `ranks`.
fn across_faces(prism: &GeneratedSpecimen, m: &Measurements, ranks: usize) -> usize {
    let slabs = Slabs::equal_counts(&prism.particles.position, ranks).unwrap();
    let slab = |i: mesodem_core::ParticleId| slabs.owner(prism.particles.position[i.index()].x);
    m.cracks
        .iter()
        .filter(|c| slab(c.particles.0) != slab(c.particles.1))
        .count()
}

/// At most 3000 steps, sampled every `sample_every`.
fn quick_run(sample_every: u64) -> RunConfig {
    RunConfig {
        max_steps: 3000,
        sample_every,
        ..RunConfig::default()
    }
}

/// Prints the one-rank run's figures and checks that the prism broke.
fn report_broken(m: &Measurements) {
    eprintln!(
        "stop {:?}, {} steps, {} breaks, peak {:?}",
        m.stop,
        m.steps,
        m.cracks.len(),
        m.peak.map(|p| p.stress)
    );
    assert!(m.cracks.len() > 20, "the prism must break");
}

/// Checks that `run` on 2 and 3 ranks gives bitwise `one` (its 1-rank result, measurements
/// `m`), with breaks across the slab faces.
fn same_on_two_and_three<R, F>(prism: &GeneratedSpecimen, one: &R, m: &Measurements, run: F)
where
    R: serde::Serialize + Send,
    F: Fn(ThreadComm) -> Result<R, ProtocolError> + Sync + Copy,
{
    for ranks in [2, 3] {
        let r = on(ranks, run);
        assert_eq!(bits(&r), bits(one), "{ranks} ranks");
        let across = across_faces(prism, m, ranks);
        eprintln!("{ranks} ranks: {across} breaks across faces");
        assert!(across > 0);
    }
}

#[test]
fn quick_prism_compression_is_bitwise_equal_on_one_two_and_three_ranks() {
    let (prism, law) = quick_prism();
    let cfg = CompressionConfig {
        platen_velocity: 0.5,
        ramp_time: 2e-6,
        run: quick_run(50),
        ..CompressionConfig::default()
    };
    let run = |comm: ThreadComm| run_compression_decomposed(prism, law, law.linear, &cfg, comm);
    let one = on(1, run);
    let m = &one.measurements;
    report_broken(m);
    same_on_two_and_three(prism, &one, m, run);
}

#[test]
fn quick_prism_tension_is_bitwise_equal_on_one_two_and_three_ranks() {
    let (prism, law) = quick_prism();
    let cfg = TensionConfig {
        grip_velocity: 0.25,
        ramp_time: 2e-6,
        run: quick_run(25),
        ..TensionConfig::default()
    };
    let run = |comm: ThreadComm| run_tension_decomposed(prism, law, &cfg, comm);
    let one = on(1, run);
    let m = &one.measurements;
    report_broken(m);
    assert!(m.peak.is_some_and(|p| p.index > 0), "a rising branch");
    // below the plain scene's reorder threshold the particles and breaks are the plain run's
    // bits; the stresses differ by the summation order (gathered forces, exact grip sums)
    let plain = run_tension(prism, law, &cfg).unwrap();
    assert_eq!(bits(&plain.measurements.cracks), bits(&m.cracks));
    assert_eq!(plain.curve.len(), one.curve.len());
    let peak = m.peak.unwrap().stress;
    for ((a, b), (sa, sb)) in plain
        .curve
        .iter()
        .zip(&one.curve)
        .zip(plain.samples.iter().zip(&one.samples))
    {
        assert_eq!(a.strain.to_bits(), b.strain.to_bits());
        assert!((a.stress - b.stress).abs() <= 1e-9 * peak);
        assert!((sa.grip_stress - sb.grip_stress).abs() <= 1e-9 * peak);
    }
    assert!(one.samples.iter().any(|s| s.grip_stress > 0.5 * peak));
    same_on_two_and_three(prism, &one, m, run);
}
