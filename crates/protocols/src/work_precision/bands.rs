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
const STUDY_REFERENCES: [(Protocol, Setting); 3] = [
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
    (
        Protocol::Flexure,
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
const STUDY: [(Protocol, Knob, f64, [f64; 3], f64); 47] = [
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.6,
        [5.497e-04, 1.133e-03, 3.154e-06],
        0.666,
    ),
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.8,
        [4.021e-05, 1.991e-06, 7.583e-06],
        0.500,
    ),
    (
        Protocol::Tension,
        Knob::TimeStepSafety,
        0.95,
        [2.661e-04, 1.208e-04, 1.189e-05],
        0.421,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        1.0,
        [8.433e-04, 8.122e-04, 1.101e-04],
        0.566,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        2.0,
        [2.520e-03, 2.469e-03, 2.674e-04],
        0.350,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        4.0,
        [6.292e-03, 6.234e-03, 3.366e-04],
        0.241,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        8.0,
        [1.116e-02, 1.137e-02, 6.023e-04],
        0.182,
    ),
    (
        Protocol::Tension,
        Knob::LoadingVelocity,
        16.0,
        [1.575e-02, 1.644e-02, 9.091e-04],
        0.141,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.05,
        [1.171e-05, 7.197e-07, 1.771e-05],
        0.999,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.3,
        [3.842e-06, 7.618e-07, 5.970e-07],
        1.001,
    ),
    (
        Protocol::Tension,
        Knob::Damping,
        0.7,
        [1.563e-04, 1.552e-04, 5.592e-06],
        1.039,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        1.0,
        [1.384e-01, 1.386e-01, 1.283e-05],
        1.406,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        2.0,
        [6.185e-02, 6.221e-02, 1.720e-05],
        1.054,
    ),
    (
        Protocol::Tension,
        Knob::FlatJointElements,
        4.0,
        [2.459e-02, 2.468e-02, 5.440e-06],
        1.021,
    ),
    (
        Protocol::Tension,
        Knob::Resolution,
        1.4,
        [5.334e-02, 9.733e-02, 4.869e-02],
        1.989,
    ),
    (
        Protocol::Tension,
        Knob::Resolution,
        2.8,
        [1.254e-01, 2.021e-01, 9.809e-02],
        0.721,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.6,
        [1.758e-01, 2.174e-01, 4.361e-04],
        0.804,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.8,
        [1.366e-01, 2.781e-01, 4.904e-03],
        0.365,
    ),
    (
        Protocol::Compression,
        Knob::TimeStepSafety,
        0.95,
        [2.346e-01, 8.272e-02, 2.358e-03],
        0.455,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        1.0,
        [2.054e-01, 4.871e-02, 9.732e-05],
        0.535,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        2.0,
        [1.021e-01, 2.314e-01, 5.099e-04],
        0.269,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        4.0,
        [2.361e-01, 2.832e-02, 1.628e-05],
        0.166,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        8.0,
        [3.293e-01, 3.448e-01, 2.088e-03],
        0.103,
    ),
    (
        Protocol::Compression,
        Knob::LoadingVelocity,
        16.0,
        [1.485e-01, 9.976e-02, 1.839e-02],
        0.047,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.05,
        [6.252e-02, 2.086e-02, 6.768e-03],
        1.018,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.3,
        [4.016e-01, 4.555e-01, 5.124e-03],
        1.449,
    ),
    (
        Protocol::Compression,
        Knob::Damping,
        0.7,
        [3.139e-01, 8.597e-02, 1.438e-03],
        1.141,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        1.0,
        [2.233e+00, 1.165e+00, 5.519e-02],
        2.172,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        2.0,
        [1.706e+00, 8.996e-01, 1.379e-01],
        1.875,
    ),
    (
        Protocol::Compression,
        Knob::FlatJointElements,
        4.0,
        [2.856e-01, 1.140e-01, 8.838e-03],
        1.116,
    ),
    (
        Protocol::Compression,
        Knob::Resolution,
        1.4,
        [1.301e-01, 3.050e-01, 1.376e-01],
        1.859,
    ),
    (
        Protocol::Compression,
        Knob::Resolution,
        2.8,
        [3.260e-01, 1.618e-01, 4.774e-01],
        0.628,
    ),
    (
        Protocol::Flexure,
        Knob::TimeStepSafety,
        0.6,
        [3.042e-02, 1.036e-02, 1.086e-02],
        0.661,
    ),
    (
        Protocol::Flexure,
        Knob::TimeStepSafety,
        0.8,
        [3.853e-03, 4.242e-03, 9.088e-03],
        0.499,
    ),
    (
        Protocol::Flexure,
        Knob::TimeStepSafety,
        0.95,
        [2.417e-02, 9.756e-03, 1.649e-02],
        0.423,
    ),
    (
        Protocol::Flexure,
        Knob::LoadingVelocity,
        1.0,
        [1.880e-02, 3.679e-03, 3.629e-02],
        0.565,
    ),
    (
        Protocol::Flexure,
        Knob::LoadingVelocity,
        2.0,
        [5.885e-04, 8.612e-04, 1.250e-01],
        0.345,
    ),
    (
        Protocol::Flexure,
        Knob::LoadingVelocity,
        4.0,
        [3.893e-02, 1.683e-03, 2.047e-01],
        0.236,
    ),
    (
        Protocol::Flexure,
        Knob::LoadingVelocity,
        8.0,
        [2.069e-01, 1.570e-02, 1.432e-03],
        0.183,
    ),
    (
        Protocol::Flexure,
        Knob::LoadingVelocity,
        16.0,
        [1.244e-01, 3.130e-02, 8.467e-02],
        0.156,
    ),
    (
        Protocol::Flexure,
        Knob::Damping,
        0.05,
        [8.872e-03, 5.005e-03, 3.774e-02],
        0.999,
    ),
    (
        Protocol::Flexure,
        Knob::Damping,
        0.3,
        [6.108e-02, 3.706e-03, 3.634e-03],
        1.003,
    ),
    (
        Protocol::Flexure,
        Knob::Damping,
        0.7,
        [6.679e-02, 3.572e-03, 9.638e-03],
        1.009,
    ),
    (
        Protocol::Flexure,
        Knob::FlatJointElements,
        1.0,
        [2.575e-01, 4.585e-01, 2.418e-03],
        1.449,
    ),
    (
        Protocol::Flexure,
        Knob::FlatJointElements,
        2.0,
        [2.115e-01, 1.740e-01, 4.682e-04],
        1.157,
    ),
    (
        Protocol::Flexure,
        Knob::FlatJointElements,
        4.0,
        [5.370e-02, 4.579e-02, 9.440e-03],
        1.047,
    ),
    (
        Protocol::Flexure,
        Knob::Resolution,
        1.4,
        [1.173e+00, 2.572e-01, 1.172e+00],
        2.272,
    ),
];
/// Provenance of [`STUDY`].
const STUDY_SOURCE: &str = "cargo run --release --example work_precision (quick study, \
    2026-12-17, 2 cores, load average 1.1-1.3): quick genesis prisms and beam (seed 7, M20L30, \
    paste median doubled, largest joint cluster; beam supports mu = 0.5)";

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
