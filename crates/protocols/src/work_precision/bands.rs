//! Expected-error bands from a work–precision study, for a pipeline to print next to each run.

use serde::{Deserialize, Serialize};

use super::{Knob, Protocol, Setting, SweepReport};

/// The measured error of one knob value in a study (relative errors against the reference).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorBand {
    /// Protocol.
    pub protocol: Protocol,
    /// Knob.
    pub knob: Knob,
    /// Its value.
    pub value: f64,
    /// Relative error of the peak stress.
    pub peak_stress: f64,
    /// Relative error of the strain at peak.
    pub peak_strain: f64,
    /// Relative error of the secant modulus.
    pub modulus: f64,
    /// Particle-steps of the run over the reference's.
    pub work_ratio: f64,
}

/// The expected relative errors of a setting.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ExpectedError {
    /// Peak stress.
    pub peak_stress: f64,
    /// Strain at peak.
    pub peak_strain: f64,
    /// Secant modulus.
    pub modulus: f64,
    /// A knob lies outside the studied range, or was not studied: the band is then the one at
    /// the nearest studied value (or nothing) and understates the error.
    pub extrapolated: bool,
}

impl ExpectedError {
    /// The largest of the three.
    #[must_use]
    pub fn headline(&self) -> f64 {
        self.peak_stress.max(self.peak_strain).max(self.modulus)
    }
}

/// The error bands of one or more studies: each protocol's reference setting and the measured
/// errors of each swept knob value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorBands {
    /// Where the figures come from (command, specimen, date).
    pub source: String,
    /// Reference setting of each protocol.
    pub references: Vec<(Protocol, Setting)>,
    /// Measured errors.
    pub bands: Vec<ErrorBand>,
}

/// Reference settings of the study in `docs/performance.md` ("Work–precision").
const STUDY_REFERENCES: [(Protocol, Setting); 2] = [
    (
        Protocol::Tension,
        Setting {
            time_step_safety: 0.4,
            velocity_factor: 0.5,
            damping: 0.1,
            elements: 8,
            particle_scale: 2.0,
        },
    ),
    (
        Protocol::Compression,
        Setting {
            time_step_safety: 0.4,
            velocity_factor: 0.5,
            damping: 0.1,
            elements: 8,
            particle_scale: 2.0,
        },
    ),
];
/// (protocol, knob, value, [peak stress, strain at peak, modulus] errors, work ratio) of the
/// study in `docs/performance.md`.
const STUDY: [(Protocol, Knob, f64, [f64; 3], f64); 32] = [
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.6,
        [7.911e-05, 2.470e-04, 8.903e-05],
        0.667,
    ),
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.8,
        [3.742e-05, 3.937e-06, 3.325e-05],
        0.500,
    ),
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.95,
        [1.009e-04, 1.574e-04, 9.355e-05],
        0.420,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        1.0,
        [2.980e-03, 3.336e-03, 4.158e-03],
        0.510,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        2.0,
        [8.355e-03, 8.783e-03, 1.216e-02],
        0.265,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        4.0,
        [1.628e-02, 1.717e-02, 1.738e-02],
        0.143,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        8.0,
        [5.690e-02, 6.920e-02, 2.601e-03],
        0.076,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        16.0,
        [3.866e-02, 5.522e-02, 2.734e-02],
        0.041,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.05,
        [7.342e-05, 1.295e-04, 3.929e-04],
        0.998,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.3,
        [7.188e-05, 6.045e-04, 8.549e-04],
        1.061,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.7,
        [2.058e-03, 2.610e-03, 2.108e-03],
        1.100,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        1.0,
        [4.183e-02, 1.129e-01, 1.472e-03],
        1.350,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        2.0,
        [7.076e-03, 7.187e-03, 1.490e-04],
        1.150,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        4.0,
        [2.289e-03, 2.641e-03, 6.865e-06],
        1.005,
    ),
    (
        Protocol::Tension,
        Knob::Resolution,
        1.4,
        [7.697e-03, 6.736e-02, 5.725e-02],
        2.284,
    ),
    (
        Protocol::Tension,
        Knob::Resolution,
        2.8,
        [3.109e-01, 3.769e-01, 1.045e-01],
        0.715,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.6,
        [8.401e-03, 9.401e-03, 8.188e-04],
        0.682,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.8,
        [1.394e-02, 9.694e-03, 1.139e-03],
        0.495,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.95,
        [2.303e-02, 3.435e-02, 3.075e-03],
        0.436,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        1.0,
        [1.365e-02, 9.694e-03, 4.094e-03],
        0.521,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        2.0,
        [3.591e-02, 5.102e-02, 2.233e-03],
        0.294,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        4.0,
        [4.224e-02, 2.551e-02, 8.854e-03],
        0.143,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        8.0,
        [1.197e-01, 1.121e-01, 6.747e-03],
        0.104,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        16.0,
        [1.388e-01, 1.090e-01, 1.794e-02],
        0.059,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.05,
        [2.395e-02, 2.730e-02, 5.558e-03],
        0.970,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.3,
        [1.337e-01, 7.551e-02, 4.273e-03],
        1.208,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.7,
        [3.458e-01, 5.806e-01, 6.701e-03],
        1.609,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        1.0,
        [1.888e+00, 1.646e+00, 1.010e-02],
        2.608,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        2.0,
        [4.975e-01, 4.566e-01, 4.627e-03],
        1.454,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        4.0,
        [1.597e-01, 1.173e-01, 1.212e-03],
        1.136,
    ),
    (
        Protocol::Compression,
        Knob::Resolution,
        1.4,
        [3.361e-02, 4.449e-03, 2.596e-02],
        3.189,
    ),
    (
        Protocol::Compression,
        Knob::Resolution,
        2.8,
        [3.062e-01, 2.771e-01, 1.876e-02],
        0.528,
    ),
];
/// Provenance of [`STUDY`].
const STUDY_SOURCE: &str = "cargo run --release --example work_precision (quick study, 2 shared \
    cores, load average 4-6): tension and compression on the quick genesis prisms (seed 7, \
    M20L30, largest joint cluster); flexure not tabulated yet";

impl ErrorBands {
    /// The bands of `reports` (rows with a knob; the reference of each report).
    #[must_use]
    pub fn from_reports(reports: &[SweepReport], source: &str) -> Self {
        let mut references = Vec::new();
        let mut bands = Vec::new();
        for rep in reports {
            let Some(reference) = rep.rows.first() else {
                continue;
            };
            references.push((rep.protocol, reference.setting));
            for r in &rep.rows {
                let (Some(knob), Some(s), Some(e), Some(m)) = (
                    r.knob,
                    r.peak_stress_error,
                    r.peak_strain_error,
                    r.modulus_error,
                ) else {
                    continue;
                };
                bands.push(ErrorBand {
                    protocol: rep.protocol,
                    knob,
                    value: r.value,
                    peak_stress: s,
                    peak_strain: e,
                    modulus: m,
                    work_ratio: r.particle_steps / reference.particle_steps.max(1.0),
                });
            }
        }
        Self {
            source: source.to_owned(),
            references,
            bands,
        }
    }

    /// The bands measured for `docs/performance.md` (quick study, constants in this file).
    #[must_use]
    pub fn study() -> Self {
        Self {
            source: STUDY_SOURCE.to_owned(),
            references: STUDY_REFERENCES.to_vec(),
            bands: STUDY
                .iter()
                .map(|&(protocol, knob, value, e, work_ratio)| ErrorBand {
                    protocol,
                    knob,
                    value,
                    peak_stress: e[0],
                    peak_strain: e[1],
                    modulus: e[2],
                    work_ratio,
                })
                .collect(),
        }
    }

    /// The expected errors of `protocol` run at `setting`: for each knob that differs from the
    /// reference, the measured error interpolated between the studied values (linearly in
    /// ln(value) for the safety factor, the velocity factor and the particle scale, linearly in
    /// the value for damping and N_r) on the envelope that never decreases away from the
    /// reference; the knobs' errors are added (first-order, conservative). `None` when the
    /// protocol was not studied.
    #[must_use]
    pub fn expected(&self, protocol: Protocol, setting: &Setting) -> Option<ExpectedError> {
        let reference = self
            .references
            .iter()
            .find(|(p, _)| *p == protocol)
            .map(|(_, s)| *s)?;
        let mut out = ExpectedError::default();
        for knob in Knob::ALL {
            let (v, r) = (setting.value(knob), reference.value(knob));
            if (v - r).abs() <= 1e-12 * r.abs().max(1e-12) {
                continue;
            }
            let log = matches!(
                knob,
                Knob::TimeStepSafety | Knob::LoadingVelocity | Knob::Resolution
            );
            let x = |a: f64| if log { a.max(1e-300).ln() } else { a };
            // the studied values on v's side of the reference, nearest first, with the
            // reference itself at zero error
            let mut side: Vec<(f64, [f64; 3])> = self
                .bands
                .iter()
                .filter(|b| b.protocol == protocol && b.knob == knob)
                .filter(|b| (b.value - r) * (v - r) > 0.0)
                .map(|b| (b.value, [b.peak_stress, b.peak_strain, b.modulus]))
                .collect();
            if side.is_empty() {
                out.extrapolated = true;
                continue;
            }
            side.sort_by(|a, b| (a.0 - r).abs().total_cmp(&(b.0 - r).abs()));
            let mut pts = vec![(r, [0.0; 3])];
            for (value, e) in side {
                let prev = pts[pts.len() - 1].1;
                pts.push((value, [0, 1, 2].map(|i| e[i].max(prev[i]))));
            }
            let last = pts[pts.len() - 1];
            let e = if (v - r).abs() >= (last.0 - r).abs() {
                out.extrapolated |= (v - last.0).abs() > 1e-12 * v.abs();
                last.1
            } else {
                let k = pts
                    .windows(2)
                    .position(|w| (v - r).abs() <= (w[1].0 - r).abs())
                    .unwrap_or(0);
                let (a, b) = (pts[k], pts[k + 1]);
                let t = ((x(v) - x(a.0)) / (x(b.0) - x(a.0))).clamp(0.0, 1.0);
                [0, 1, 2].map(|i| a.1[i] + t * (b.1[i] - a.1[i]))
            };
            out.peak_stress += e[0];
            out.peak_strain += e[1];
            out.modulus += e[2];
        }
        Some(out)
    }
}
