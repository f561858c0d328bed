//! Expected-error bands from a work–precision study, for a pipeline to print next to each run.

use std::sync::OnceLock;

use mesodem_protocols::Protocol;
use serde::{Deserialize, Serialize};

use crate::{Knob, KnobValues, SweepResults};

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
    /// Peak stress, strain at peak, modulus: the study cannot bound this error (see
    /// [`ErrorBands::expected`]); the figure above it is then only what the study saw, not a
    /// bound.
    #[serde(default)]
    pub unresolved: [bool; 3],
}

impl ExpectedError {
    /// The largest of the three.
    #[must_use]
    pub fn headline(&self) -> f64 {
        self.peak_stress.max(self.peak_strain).max(self.modulus)
    }

    /// The largest of the resolved ones (`None` when none is resolved).
    #[must_use]
    pub fn resolved_headline(&self) -> Option<f64> {
        [self.peak_stress, self.peak_strain, self.modulus]
            .into_iter()
            .zip(self.unresolved)
            .filter(|(_, u)| !u)
            .map(|(e, _)| e)
            .reduce(f64::max)
    }
}

/// The trajectory noise of a protocol in a study: the relative changes of peak stress, strain
/// at peak and modulus when the reference is repeated with a 0.1 % longer time step (the
/// `noise_floor` run). Bond breakage amplifies any perturbation; differences below this are
/// not resolved by one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// Protocol.
    pub protocol: Protocol,
    /// Peak stress.
    pub peak_stress: f64,
    /// Strain at peak.
    pub peak_strain: f64,
    /// Secant modulus.
    pub modulus: f64,
}

/// The error bands of one or more studies: each protocol's reference setting and the measured
/// errors of each swept knob value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorBands {
    /// Where the figures come from (command, specimen, date).
    pub source: String,
    /// Reference setting of each protocol.
    pub references: Vec<(Protocol, KnobValues)>,
    /// Measured errors.
    pub bands: Vec<ErrorBand>,
    /// Each protocol's trajectory noise (empty in files written before it was recorded).
    #[serde(default)]
    pub noise_floors: Vec<NoiseFloor>,
}

/// The bands of the study in `docs/performance.md` ("Work–precision"), as the
/// `work_precision` example wrote them (`--bands`; the command is in the file's `source`).
const STUDY_BANDS: &str = include_str!("../data/quick_study_bands.json");

impl ErrorBands {
    /// The bands of `results` (rows with a knob; the reference of each study).
    #[must_use]
    pub fn from_results(results: &[SweepResults], source: &str) -> Self {
        let mut references = Vec::new();
        let mut bands = Vec::new();
        let mut noise_floors = Vec::new();
        for rep in results {
            let Some(reference) = rep.rows.first() else {
                continue;
            };
            references.push((rep.protocol, reference.setting));
            if let Some((s, e, m)) = rep
                .rows
                .iter()
                .find(|r| r.label == crate::NOISE_FLOOR_LABEL)
                .and_then(|n| Some((n.peak_stress_error?, n.peak_strain_error?, n.modulus_error?)))
            {
                noise_floors.push(NoiseFloor {
                    protocol: rep.protocol,
                    peak_stress: s,
                    peak_strain: e,
                    modulus: m,
                });
            }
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
            noise_floors,
        }
    }

    /// The bands measured for `docs/performance.md` (the quick study): the data file
    /// `data/quick_study_bands.json`, compiled in and parsed on first use.
    ///
    /// # Panics
    /// Never for the committed file (`the_study_bands_file_parses` checks it); a hand-edited
    /// file that is not [`ErrorBands`] JSON panics on first use.
    #[must_use]
    pub fn study() -> &'static Self {
        static BANDS: OnceLock<ErrorBands> = OnceLock::new();
        BANDS.get_or_init(|| {
            Self::from_json(STUDY_BANDS)
                .unwrap_or_else(|e| panic!("data/quick_study_bands.json: {e}"))
        })
    }

    /// Bands from their JSON form (the file the `work_precision` example writes).
    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// The expected errors of `protocol` run at `setting`: for each numerical knob that
    /// differs from the reference, the measured error interpolated between the studied values
    /// (linearly in ln(value) for the safety factor, the velocity factor and the particle
    /// scale, linearly in the value for damping) on the envelope that never decreases away
    /// from the reference; the knobs' errors are added (first-order, conservative), and no
    /// figure is below the protocol's noise floor. `None` when the protocol was not studied.
    ///
    /// N_r is not counted: it is a parameter of the model (PFC's default 2 is the paper's
    /// model), not a discretisation of it, and the study's N_r = 8 reference is another
    /// model (study finding 4, `docs/performance.md`).
    ///
    /// A quantity is **unresolved** when, along a counted knob, the studied errors between
    /// the reference and the setting do not grow with the distance from the reference: once
    /// above twice the noise floor ν (smaller differences are noise), an error more than ν
    /// below a nearer one means the response does not converge toward the reference in that
    /// knob (trajectory chaos: on the quick prisms every compression knob moves the peak by
    /// 6–40 % without a trend), so no band can be read from the study.
    #[must_use]
    pub fn expected(&self, protocol: Protocol, setting: &KnobValues) -> Option<ExpectedError> {
        let reference = self
            .references
            .iter()
            .find(|(p, _)| *p == protocol)
            .map(|(_, s)| *s)?;
        let noise = self
            .noise_floors
            .iter()
            .find(|n| n.protocol == protocol)
            .map_or([0.0; 3], |n| [n.peak_stress, n.peak_strain, n.modulus]);
        let mut out = ExpectedError::default();
        for knob in Knob::ALL {
            let (v, r) = (setting.value(knob), reference.value(knob));
            if knob == Knob::FlatJointElements || (v - r).abs() <= 1e-12 * r.abs().max(1e-12) {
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
            for (i, flag) in out.unresolved.iter_mut().enumerate() {
                *flag |= not_convergent(&side, r, v, i, noise[i]);
            }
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
        out.peak_stress = out.peak_stress.max(noise[0]);
        out.peak_strain = out.peak_strain.max(noise[1]);
        out.modulus = out.modulus.max(noise[2]);
        Some(out)
    }
}

/// Whether quantity `i`'s studied errors along one knob (`side`, nearest the reference `r`
/// first) fail to grow with the distance from `r` up to the setting `v` (the first studied
/// value at or beyond `v` included): [`ErrorBands::expected`].
fn not_convergent(side: &[(f64, [f64; 3])], r: f64, v: f64, i: usize, noise: f64) -> bool {
    let reach = side
        .iter()
        .position(|(value, _)| (value - r).abs() >= (v - r).abs())
        .map_or(side.len(), |k| k + 1);
    let seen: Vec<f64> = side[..reach]
        .iter()
        .map(|(_, e)| e[i])
        .filter(|&e| e > 2.0 * noise)
        .collect();
    seen.windows(2).any(|w| w[1] < w[0] - noise)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed file parses, has a reference for each protocol and only bands of
    /// studied protocols, with finite non-negative errors.
    #[test]
    fn the_study_bands_file_parses() {
        let b = ErrorBands::from_json(STUDY_BANDS).unwrap();
        assert_eq!(b.references.len(), 3);
        assert!(!b.bands.is_empty());
        for band in &b.bands {
            assert!(b.references.iter().any(|(p, _)| *p == band.protocol));
            for e in [band.peak_stress, band.peak_strain, band.modulus] {
                assert!(e.is_finite() && e >= 0.0, "{band:?}");
            }
        }
        assert_eq!(&b, ErrorBands::study());
    }
}

#[cfg(test)]
mod resolution_tests {
    use super::*;

    fn bands(errors: &[(f64, f64)], noise: f64) -> ErrorBands {
        ErrorBands {
            source: "test".into(),
            references: vec![(
                Protocol::Compression,
                KnobValues::PAPER.with(Knob::TimeStepSafety, 0.4),
            )],
            bands: errors
                .iter()
                .map(|&(value, e)| ErrorBand {
                    protocol: Protocol::Compression,
                    knob: Knob::TimeStepSafety,
                    value,
                    peak_stress: e,
                    peak_strain: e,
                    modulus: e,
                    work_ratio: 1.0,
                })
                .collect(),
            noise_floors: vec![NoiseFloor {
                protocol: Protocol::Compression,
                peak_stress: noise,
                peak_strain: noise,
                modulus: noise,
            }],
        }
    }

    fn at(b: &ErrorBands, safety: f64) -> ExpectedError {
        let s = KnobValues::PAPER.with(Knob::TimeStepSafety, safety);
        b.expected(Protocol::Compression, &s).unwrap()
    }

    /// Errors that grow away from the reference give a band; errors that fall again by more
    /// than the noise floor (the quick prisms' compression peaks: 17.6 % at safety 0.6, 13.7 %
    /// at 0.8, noise 2.3 %) do not; differences within twice the noise are noise.
    #[test]
    fn a_band_is_resolved_only_where_the_errors_converge() {
        let growing = bands(&[(0.6, 0.01), (0.8, 0.05), (0.95, 0.2)], 0.002);
        let e = at(&growing, 0.8);
        assert_eq!(e.unresolved, [false; 3]);
        assert!((e.peak_stress - 0.05).abs() < 1e-15);

        let chaotic = bands(&[(0.6, 0.176), (0.8, 0.137), (0.95, 0.235)], 0.023);
        assert_eq!(at(&chaotic, 0.8).unresolved, [true; 3]);
        assert_eq!(at(&chaotic, 0.8).resolved_headline(), None);
        // up to 0.6 the one studied value cannot contradict itself
        assert_eq!(at(&chaotic, 0.6).unresolved, [false; 3]);

        let noisy = bands(&[(0.6, 0.030), (0.8, 0.004), (0.95, 0.024)], 0.021);
        let e = at(&noisy, 0.8);
        assert_eq!(e.unresolved, [false; 3]);
        assert!((e.peak_stress - 0.030).abs() < 1e-15, "{e:?}");
        // the reference itself: the noise floor
        assert!((at(&noisy, 0.4).peak_stress - 0.021).abs() < 1e-15);
    }

    /// N_r is a model parameter: a setting that differs from the reference only in N_r has
    /// the reference's band.
    #[test]
    fn flat_joint_elements_are_not_a_numerical_error() {
        let mut b = bands(&[(0.6, 0.01)], 0.002);
        b.bands.push(ErrorBand {
            protocol: Protocol::Compression,
            knob: Knob::FlatJointElements,
            value: 2.0,
            peak_stress: 1.7,
            peak_strain: 0.9,
            modulus: 0.14,
            work_ratio: 1.0,
        });
        let reference = b.references[0].1;
        let e = b
            .expected(
                Protocol::Compression,
                &reference.with(Knob::FlatJointElements, 2.0),
            )
            .unwrap();
        assert!(
            (e.headline() - 0.002).abs() < 1e-15 && !e.extrapolated,
            "{e:?}"
        );
    }
}
