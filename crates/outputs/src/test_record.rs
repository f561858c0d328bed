//! A run record for the tests of the report and the output files: `protocol` at the tensile
//! strength σt (c 150 MPa, φ 0.2 rad) with the peak stress and the curve given, nothing else
//! measured.

use mesodem_calibration::{RunRecord, Strengths};
use mesodem_protocols::{Protocol, StopReason};

pub(crate) fn test_record(
    protocol: Protocol,
    tensile_strength: f64,
    peak_stress: f64,
    curve: Vec<[f64; 2]>,
) -> RunRecord {
    RunRecord {
        protocol,
        strengths: Strengths {
            tensile_strength,
            cohesion: 150e6,
            friction_angle: 0.2,
        },
        peak_stress,
        peak_strain: 1e-4,
        modulus: None,
        region_modulus: None,
        poisson_ratio: None,
        stop: StopReason::PostPeakDrop,
        particles: 10,
        steps: 10,
        seating_cycles: 0,
        wall_seconds: 0.0,
        particle_steps_per_second: 0.0,
        broken: [0, 0],
        curve,
        expected_error: None,
        confined: None,
    }
}
