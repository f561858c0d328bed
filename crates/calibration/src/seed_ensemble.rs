//! Seed ensembles: the whole pipeline of every mixture repeated over K genesis seeds, and the
//! sample mean ± standard deviation of every calibrated quantity and prediction over them.
//!
//! One genesis seed moves a quick beam's strength by up to a factor of two, so a calibrated
//! value without its spread over specimens says little. Member k of an ensemble with base
//! seed s uses the genesis seed s + k·[`SEED_STRIDE`] (beam s + 2k, prism s + 2k + 1, so no two
//! specimens share a random stream); the indentation data stay those of the base seed, so the
//! ensemble samples the specimens alone. Member 0 is the plain run: `--seeds 1` is the
//! single-seed pipeline, bit for bit.
//!
//! Statistics over the n members that have a value (in seed order, so the sums do not depend
//! on where the members ran): mean x̄ = Σxᵢ/n and the sample standard deviation
//! s = √(Σ(xᵢ − x̄)²/(n − 1)) (two passes; undefined for n = 1). The members are run by
//! `mesodem-runner` (`run_ensemble`, over threads or MPI ranks).

use serde::{Deserialize, Serialize};

use crate::indentation_stage::IndentationSource;
use crate::mixture_preset::MixturePreset;
use crate::mixture_summary::MixtureSummary;
use crate::pipeline_config::PipelineConfig;

/// Genesis-seed increment between ensemble members (a mixture's beam and prism take seeds s
/// and s + 1, see `specimens::mixture_specimens`).
pub const SEED_STRIDE: u64 = 2;

/// The genesis seeds of a `count`-member ensemble on `base`.
#[must_use]
pub fn genesis_seeds(base: u64, count: usize) -> Vec<u64> {
    (0..count as u64)
        .map(|k| base.wrapping_add(k.wrapping_mul(SEED_STRIDE)))
        .collect()
}

/// The configuration of the member with genesis seed `seed`: `config` with that seed and the
/// indentation source fixed to that of `config.seed`.
#[must_use]
pub fn member_config(config: &PipelineConfig, seed: u64) -> PipelineConfig {
    let mut c = config.clone();
    c.indentation
        .get_or_insert(IndentationSource::Synthetic { seed: config.seed });
    c.seed = seed;
    c
}

/// Sample statistics of one quantity over an ensemble (SI units, as the quantity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Statistic {
    /// What it is (`flexural_strength`, …).
    pub quantity: String,
    /// Its SI unit (`Pa`, `rad`, `1`).
    pub unit: String,
    /// Members with a value.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1); `None` for one member.
    pub sd: Option<f64>,
    /// Smallest and largest member value.
    pub range: [f64; 2],
    /// The member values, in seed order (`None` where a member has none).
    pub values: Vec<Option<f64>>,
}

impl Statistic {
    /// Mean, sample standard deviation and range of `values` (module doc); `None` when no
    /// member has a value.
    #[must_use]
    pub fn of(quantity: &str, unit: &str, values: Vec<Option<f64>>) -> Option<Self> {
        let x: Vec<f64> = values.iter().flatten().copied().collect();
        let n = x.len();
        if n == 0 {
            return None;
        }
        let (mean, sd) = crate::forward_check::mean_sd(&x);
        let sd = (n > 1).then_some(sd);
        let range = x
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &v| {
                [lo.min(v), hi.max(v)]
            });
        Some(Self {
            quantity: quantity.to_string(),
            unit: unit.to_string(),
            n,
            mean,
            sd,
            range,
            values,
        })
    }
}

/// One calibrated quantity or prediction of a mixture: name, SI unit, how to read it from a
/// summary, and its experimental and paper references (for the report).
pub struct Quantity {
    /// Its name in `summary.json` (`flexural_strength`, …).
    pub name: &'static str,
    /// Its SI unit (`Pa`, `rad`, `1`).
    pub unit: &'static str,
    /// Its label in the report's tables.
    pub label: &'static str,
    /// Its value in a mixture's summary.
    pub value: fn(&MixtureSummary) -> Option<f64>,
    /// The experiment's value, if any.
    pub experiment: fn(&MixturePreset) -> Option<f64>,
    /// The paper's value, if any.
    pub paper: fn(&MixturePreset) -> Option<f64>,
}

const fn q(
    name: &'static str,
    unit: &'static str,
    label: &'static str,
    value: fn(&MixtureSummary) -> Option<f64>,
    experiment: fn(&MixturePreset) -> Option<f64>,
    paper: fn(&MixturePreset) -> Option<f64>,
) -> Quantity {
    Quantity {
        name,
        unit,
        label,
        value,
        experiment,
        paper,
    }
}

fn none(_: &MixturePreset) -> Option<f64> {
    None
}

/// Every calibrated quantity and prediction the report's tables give, in their order.
pub const QUANTITIES: [Quantity; 14] = [
    q(
        "tensile_strength",
        "Pa",
        "σt (MPa)",
        |s| Some(s.calibrated.tensile_strength),
        none,
        |p| p.paper.map(|x| x.strengths.tensile_strength),
    ),
    q(
        "cohesion",
        "Pa",
        "c (MPa)",
        |s| Some(s.calibrated.cohesion),
        none,
        |p| p.paper.map(|x| x.strengths.cohesion),
    ),
    q(
        "friction_angle",
        "rad",
        "φ (°)",
        |s| Some(s.calibrated.friction_angle),
        none,
        |p| p.paper.map(|x| x.strengths.friction_angle),
    ),
    q(
        "modulus_factor",
        "1",
        "E* factor (× Table 4)",
        |s| s.deformability.as_ref().map(|d| d.modulus_factor),
        none,
        none,
    ),
    q(
        "stiffness_ratio",
        "1",
        "κ*",
        |s| s.deformability.as_ref().map(|d| d.stiffness_ratio),
        none,
        none,
    ),
    q(
        "flexural_strength",
        "Pa",
        "flexural strength (MPa, as matched: `flexural_reading`)",
        |s| Some(s.flexural_strength_read),
        |p| Some(p.targets.flexural_strength),
        none,
    ),
    q(
        "flexural_strength_astm",
        "Pa",
        "flexural strength (MPa, ASTM total load)",
        |s| Some(s.flexural_strength),
        none,
        none,
    ),
    q(
        "compressive_strength",
        "Pa",
        "compressive strength (MPa)",
        |s| Some(s.compression.peak_stress),
        |p| Some(p.targets.compressive_strength),
        none,
    ),
    q(
        "compressive_peak_strain",
        "1",
        "strain at compressive peak (%)",
        |s| Some(s.compression.peak_strain),
        |p| Some(p.targets.failure_strain_mid()),
        none,
    ),
    q(
        "elastic_modulus_region",
        "Pa",
        "E, central region (GPa)",
        |s| s.compression.region_modulus,
        |p| Some(p.targets.elastic_modulus),
        none,
    ),
    q(
        "elastic_modulus_platens",
        "Pa",
        "E, platens (GPa)",
        |s| s.compression.modulus,
        |p| Some(p.targets.elastic_modulus),
        none,
    ),
    q(
        "poisson_ratio",
        "1",
        "Poisson ratio",
        |s| s.compression.poisson_ratio,
        |p| Some(p.targets.poisson_ratio),
        none,
    ),
    q(
        "tensile_strength_predicted",
        "Pa",
        "tensile strength, predicted (MPa)",
        |s| Some(s.tension.peak_stress),
        none,
        |p| p.paper.map(|x| x.tensile_prediction),
    ),
    q(
        "tensile_peak_strain",
        "1",
        "strain at tensile peak (%)",
        |s| Some(s.tension.peak_strain),
        none,
        |p| p.paper.map(|x| x.tensile_prediction_strain),
    ),
];

/// One mixture's ensemble: every member's summary and the statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixtureEnsemble {
    /// The mixture.
    pub name: String,
    /// Statistics of every calibrated quantity and prediction with a value.
    pub statistics: Vec<Statistic>,
    /// The members' summaries, in seed order (member 0 is also in `Summary::mixtures`).
    pub members: Vec<MixtureSummary>,
}

impl MixtureEnsemble {
    /// The statistics of `members` (one mixture, seed order).
    #[must_use]
    pub fn of(members: Vec<MixtureSummary>) -> Self {
        let statistics = QUANTITIES
            .iter()
            .filter_map(|q| Statistic::of(q.name, q.unit, members.iter().map(q.value).collect()))
            .collect();
        Self {
            name: members
                .first()
                .map(|m| m.preset.name.clone())
                .unwrap_or_default(),
            statistics,
            members,
        }
    }

    /// One line for a console: σt, c and the three strengths as mean ± sd (MPa).
    #[must_use]
    pub fn headline(&self) -> String {
        let part = |q: &str, label: &str| {
            self.statistic(q).map(|s| {
                let sd =
                    s.sd.map_or_else(|| "–".into(), |d| format!("{:.2}", d / 1e6));
                format!("{label} {:.2} ± {sd}", s.mean / 1e6)
            })
        };
        let parts: Vec<String> = [
            ("tensile_strength", "σt"),
            ("cohesion", "c"),
            ("flexural_strength", "flexure"),
            ("compressive_strength", "compression"),
            ("tensile_strength_predicted", "tension"),
        ]
        .iter()
        .filter_map(|(q, l)| part(q, l))
        .collect();
        format!(
            "{:<12} over {} seeds (MPa, mean ± sd): {}",
            self.name,
            self.members.len(),
            parts.join(", ")
        )
    }

    /// The statistic of `quantity`, if any member has it.
    #[must_use]
    pub fn statistic(&self, quantity: &str) -> Option<&Statistic> {
        self.statistics.iter().find(|s| s.quantity == quantity)
    }
}

/// The ensemble part of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    /// Genesis seeds of the members.
    pub seeds: Vec<u64>,
    /// One per mixture, in input order.
    pub mixtures: Vec<MixtureEnsemble>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_match_the_closed_forms() {
        // 1, 2, 3, 4: mean 5/2, Σ(x − x̄)² = 5, s = √(5/3)
        let v = [1.0, 2.0, 3.0, 4.0].map(Some).to_vec();
        let st = Statistic::of("x", "Pa", v).unwrap();
        assert_eq!((st.n, st.mean.to_bits()), (4, 2.5f64.to_bits()));
        assert!((st.sd.unwrap() - (5.0f64 / 3.0).sqrt()).abs() <= 4.0 * f64::EPSILON);
        assert_eq!(st.range.map(f64::to_bits), [1.0f64, 4.0].map(f64::to_bits));
        // members without a value are left out; one value has no sd
        let st = Statistic::of("x", "Pa", vec![None, Some(7.0), None]).unwrap();
        assert!(st.n == 1 && st.sd.is_none());
        assert!(Statistic::of("x", "Pa", vec![None]).is_none());
        // a shift leaves s unchanged (two-pass form, no cancellation at this offset)
        let shifted = [1.0, 2.0, 3.0, 4.0].map(|x| Some(x + 1e6)).to_vec();
        let s2 = Statistic::of("x", "Pa", shifted).unwrap().sd.unwrap();
        assert!((s2 - (5.0f64 / 3.0).sqrt()).abs() <= 1e6 * 4.0 * f64::EPSILON);
    }

    #[test]
    fn seeds_give_each_specimen_its_own_stream_and_member_zero_is_the_plain_run() {
        let s = genesis_seeds(2026, 4);
        assert_eq!(s, vec![2026, 2028, 2030, 2032]);
        // beam s, prism s + 1: all eight distinct
        let mut all: Vec<u64> = s.iter().flat_map(|&x| [x, x + 1]).collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 8);
        let plain = PipelineConfig::paper(mesodem_packing::SpecimenScale::Quick, 2026);
        let m0 = member_config(&plain, s[0]);
        assert_eq!(m0.seed, plain.seed);
        assert_eq!(
            m0.indentation,
            Some(IndentationSource::Synthetic { seed: 2026 })
        );
        // later members keep the base seed's indentation data
        assert_eq!(member_config(&plain, s[3]).indentation, m0.indentation);
    }
}
