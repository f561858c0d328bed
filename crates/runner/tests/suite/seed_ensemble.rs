//! A two-seed ensemble of one mixture on tiny specimens, end to end: the members are the
//! pipelines of their own genesis seeds (distinct specimens, shared indentation data), the
//! statistics are the closed forms of the members' values, and a real calibration crosses the
//! ranks' wire format bit for bit (what `mpirun -np N` relies on; `.ci/run` checks the whole
//! run on 1 and 2 ranks).

use crate::common::test_meta;
use mesodem_calibration::*;
use mesodem_calibration::{
    MixtureCalibration, NoProgress, PipelineConfig, SEED_STRIDE, SpecimenScale,
};
use mesodem_outputs::{Summary, write_ensemble_outputs};
use mesodem_runner::{SingleProcess, assemble, run_ensemble, run_local};

/// The quick pipeline cut to a few DEM runs: no deformability solve, three pairs, short root
/// finders (the statistics and the transport do not need converged calibrations).
fn small_config(seed: u64) -> PipelineConfig {
    let mut c = PipelineConfig::paper(SpecimenScale::Quick, seed);
    c.deformability = None;
    c.indentation_params.pairs = 3;
    c.indentation_params.inversion.alpha_step = 0.05;
    c.flexure.max_iterations = 3;
    c.compression.max_iterations = 2;
    c
}

#[test]
fn a_two_seed_ensemble_gives_its_members_statistics_and_crosses_the_wire_exactly() {
    let preset = MixturePreset::m20l30();
    let base = 11;
    let t = std::time::Instant::now();
    let e = run_ensemble(
        std::slice::from_ref(&preset),
        &small_config(base),
        2,
        &[],
        &SingleProcess,
        &NoProgress,
    )
    .unwrap()
    .expect("one process is rank 0");
    eprintln!("two-member ensemble in {:.1} s", t.elapsed().as_secs_f64());
    let summary = e.summary.as_ref().expect("two seeds give statistics");
    assert_eq!(summary.seeds, vec![base, base + SEED_STRIDE]);
    let m = &summary.mixtures[0];
    assert_eq!(m.members.len(), 2);
    let (a, b) = (&m.members[0], &m.members[1]);
    // member 0 is the calibration the output folder shows; each member has its own specimens
    assert_eq!(e.calibrations.len(), 1);
    assert_eq!(e.calibrations[0].summary, *a);
    assert_eq!((a.seed, b.seed), (base, base + SEED_STRIDE));
    assert_eq!(a.specimen_seeds[1].0, a.specimen_seeds[0].0 + 1);
    assert_ne!(a.specimen_seeds[0].0, b.specimen_seeds[0].0);
    assert_ne!(a.specimen_seeds[1].0, b.specimen_seeds[0].0);
    // ... and the same indentation data
    assert_eq!(a.indentation, b.indentation);
    eprintln!(
        "flexural strength (as matched) {:.3} / {:.3} MPa, compression {:.1} / {:.1} MPa",
        a.flexural_strength_read / 1e6,
        b.flexural_strength_read / 1e6,
        a.compression.peak_stress / 1e6,
        b.compression.peak_stress / 1e6
    );

    // two members: mean (x + y)/2, sample sd |x − y|/√2
    for (q, x, y) in [
        (
            "flexural_strength",
            a.flexural_strength_read,
            b.flexural_strength_read,
        ),
        (
            "flexural_strength_astm",
            a.flexural_strength,
            b.flexural_strength,
        ),
        (
            "compressive_strength",
            a.compression.peak_stress,
            b.compression.peak_stress,
        ),
        (
            "tensile_strength_predicted",
            a.tension.peak_stress,
            b.tension.peak_stress,
        ),
        (
            "tensile_strength",
            a.calibrated.tensile_strength,
            b.calibrated.tensile_strength,
        ),
    ] {
        let s = m.statistic(q).unwrap();
        assert_eq!(s.n, 2, "{q}");
        assert_eq!(s.mean.to_bits(), ((x + y) / 2.0).to_bits(), "{q}");
        let sd = (x - y).abs() / 2f64.sqrt();
        assert!(
            (s.sd.unwrap() - sd).abs() <= 4.0 * f64::EPSILON * sd.max(1.0),
            "{q}"
        );
        let bits = |v: &[Option<f64>]| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(
            s.range.map(f64::to_bits),
            [x.min(y), x.max(y)].map(f64::to_bits),
            "{q}"
        );
        assert_eq!(bits(&s.values), bits(&[Some(x), Some(y)]), "{q}");
    }
    // the deformability stage was off: its quantities have no statistic
    assert!(m.statistic("modulus_factor").is_none());

    // a rank's message with a real calibration decodes to the same value, bit for bit
    let c = &e.calibrations[0];
    let bytes = run_local(0, 1, 1, |_| Ok(c.clone())).unwrap();
    let back: Vec<MixtureCalibration> = assemble(&[bytes], &["M20L30".into()]).unwrap();
    assert_eq!(back[0], *c);
    let bits = |o: &MixtureCalibration| {
        o.flexure
            .particles_final
            .position
            .iter()
            .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&back[0]), bits(c));

    // the outputs carry the ensemble: JSON reads back equal, the report has the table
    let dir = std::env::temp_dir().join(format!("mesodem_ensemble_{}", std::process::id()));
    let meta = test_meta();
    write_ensemble_outputs(&dir, &e.calibrations, e.summary.as_ref(), &meta).unwrap();
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let read: Summary = serde_json::from_str(&json).unwrap();
    assert_eq!(read.ensemble.as_ref(), e.summary.as_ref());
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## Seed ensemble") && report.contains("ASTM total load"));
    let _ = std::fs::remove_dir_all(&dir);
}
