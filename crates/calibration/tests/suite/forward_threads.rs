//! The forward check's row does not depend on the worker threads of each DEM run's step
//! (`ForwardOptions::run_threads`, `forward_check --run-threads`), and a thread count out of
//! range is a typed error.

use mesodem_calibration::{ForwardOptions, ForwardRow, MixturePreset, SpecimenScale, forward_run};
use mesodem_protocols::Protocol;

fn bits(r: &ForwardRow) -> Vec<u64> {
    let mut b: Vec<u64> = [r.particles[0], r.particles[1]].map(|n| n as u64).to_vec();
    b.extend(
        [
            r.compression,
            r.compression_strain,
            r.modulus,
            r.platen_modulus,
            r.poisson,
            r.tension,
        ]
        .map(f64::to_bits),
    );
    b
}

#[test]
fn a_forward_row_is_the_same_bits_on_one_and_two_threads_a_run() {
    let preset = MixturePreset::m20l30();
    let protocols = [Protocol::Compression];
    let row = |run_threads| {
        let options = ForwardOptions {
            protocols: &protocols,
            run_threads,
            ..ForwardOptions::default()
        };
        forward_run(&preset, SpecimenScale::Quick, 5, &options, None)
    };
    let one = row(None).unwrap();
    let two = row(Some(2)).unwrap();
    assert!(
        one.compression.is_finite() && one.compression > 0.0,
        "{one:?}"
    );
    assert_eq!(bits(&one), bits(&two));
    let e = row(Some(0)).unwrap_err();
    assert!(e.to_string().contains("threads"), "{e}");
}
