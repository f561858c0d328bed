//! The micro → meso pipeline of Yang et al. (2026, §4.3) for one mixture: (a) indentation →
//! (c, φ) family, (b) flexure → σ_t (grid and root finder), (c) compression → c (with its φ),
//! (d) tension prediction. Each stage is its own library call (the stage files of this
//! crate); this file only chains them, times them and collects what the report needs
//! ([`MixtureSummary`], settings in [`PipelineConfig`]).

use std::time::Instant;

use mesodem_protocols::Protocol;
use serde::{Deserialize, Serialize};

use crate::compression_stage::{CompressionMatch, coarse_compression, match_cohesion};
use crate::deformability_stage::{DeformabilityCalibration, calibrate_mixture_specimens};
use crate::error::Result;
use crate::flexure_stage::calibrate_flexure;
use crate::indentation_stage::{
    FamilySource, IndentationSource, IndentationStage, invert_indentation, paper_family,
    spanning_pairs,
};
use crate::lab_rig::LabRig;
use crate::lab_runs::LabRunOutcomes;
use crate::mixture_preset::MixturePreset;
use crate::mixture_summary::{
    LAB_CONFINING_STRESSES, LedgerRuns, MixtureCalibration, MixtureSummary, StageTime,
};
use crate::multi_fidelity::CoarseSolution;
use crate::pipeline_config::PipelineConfig;
use crate::progress::Progress;
use crate::rig_configs::RigConfigs;
use crate::run_context::RunContext;
use crate::run_ranks::RunRanks;
use crate::run_record::{RunOutcome, RunRecord};
use crate::run_store::RunStore;
use crate::run_watch::RunWatcher;
use crate::specimens::{MixtureSpecimens, beam_specimen, mixture_specimens, prism_specimen};
use crate::stage_reuse::StageStores;
use crate::strengths::{FamilyMember, Strengths};
use crate::tension_stage::predict_tension;

/// Records the wall time of `stage` since `*t` in `times`, and restarts `*t`.
fn lap(times: &mut Vec<StageTime>, stage: &str, t: &mut Instant) {
    times.push(StageTime {
        stage: stage.to_string(),
        seconds: t.elapsed().as_secs_f64(),
    });
    *t = Instant::now();
}

/// Runs stages (a)–(d) for `preset` (module doc).
pub fn run_mixture(
    preset: &MixturePreset,
    config: &PipelineConfig,
    progress: &dyn Progress,
) -> Result<MixtureCalibration> {
    MixtureJob::new(preset, config, progress).run()
}

/// One mixture's pipeline: what each of its stages reads. [`MixtureJob::run`] runs it whole;
/// [`MixtureJob::prepare`] and [`MixtureJob::finish`] are its two halves, for a caller that
/// runs the flexure grid in between elsewhere (`mesodem-runner`'s `run_pipelines`).
#[derive(Clone, Copy)]
pub struct MixtureJob<'a> {
    /// The mixture.
    pub preset: &'a MixturePreset,
    /// The pipeline's settings.
    pub config: &'a PipelineConfig,
    /// Progress receiver.
    pub progress: &'a dyn Progress,
    /// Where every finished stage and run is kept, and taken from when already there
    /// ([`RunStore`]: the ledger of `mesodem-runner`); `None`: everything is made
    /// afresh.
    pub store: Option<&'a dyn RunStore>,
    /// Watches the loading stage of every run of stages (b)–(d) ([`RunWatcher`]: the
    /// in-memory VTK frames of `mesodem-outputs`); `None`: runs are not watched. The coarse
    /// pipeline of a multi-fidelity run is never watched.
    pub watcher: Option<&'a dyn RunWatcher>,
    /// The ranks every DEM run of stages (b)–(d) steps on, decomposed ([`RunRanks`],
    /// `--ranks-per-run`; the coarse pipeline's runs too); `None`: plain scenes. Needs
    /// [`PipelineConfig::decomposed`], no watcher and no lab tests; trajectory reuse is off
    /// ([`CalibrationError::NotDecomposable`] otherwise). The deformability stage makes no
    /// DEM run (static solves), so it is the same either way.
    ///
    /// [`CalibrationError::NotDecomposable`]: crate::CalibrationError::NotDecomposable
    pub ranks: Option<&'a dyn RunRanks>,
}

impl<'a> MixtureJob<'a> {
    /// A job without a store or a watcher.
    #[must_use]
    pub fn new(
        preset: &'a MixturePreset,
        config: &'a PipelineConfig,
        progress: &'a dyn Progress,
    ) -> Self {
        Self {
            preset,
            config,
            progress,
            store: None,
            watcher: None,
            ranks: None,
        }
    }

    /// Stages (a)–(d): with a store, the result is bitwise that of [`run_mixture`], wall
    /// times of the stages aside.
    pub fn run(&self) -> Result<MixtureCalibration> {
        let prepared = self.prepare()?;
        self.finish(prepared, None)
    }
}

/// A pipeline through its preparation: stage (a), the specimens and the deformability stage,
/// with the rig settings: what the DEM strength stages (b)–(d) start from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreparedMixture {
    /// Stage (a), with the family the strength stages walk.
    pub indentation: IndentationStage,
    /// The inversion's family range (see [`MixtureSummary::inversion_family_range`]).
    pub inversion_family_range: Option<[[f64; 2]; 2]>,
    /// The specimens, deformability applied.
    pub specimens: MixtureSpecimens,
    /// The deformability stage, when run.
    pub deformability: Option<DeformabilityCalibration>,
    /// Rig settings.
    pub settings: RigConfigs,
    /// Wall times of the stages so far.
    pub stage_times: Vec<StageTime>,
    /// Wall time so far (s).
    pub wall_seconds: f64,
}

impl PreparedMixture {
    /// The strengths of the paper grid's runs under `config` (pair-major, σ_t-minor; empty
    /// without a grid): the jobs [`crate::flexure_stage::flexure_grid`] runs.
    #[must_use]
    pub fn grid_strengths(&self, config: &PipelineConfig) -> Vec<Strengths> {
        crate::flexure_stage::grid_strengths(
            &self.indentation.selected,
            &config.flexure.grid_tensile_strengths,
        )
    }
}

impl MixtureJob<'_> {
    /// Stages (a), genesis and deformability ([`MixtureJob::run`]'s first half).
    pub fn prepare(&self) -> Result<PreparedMixture> {
        let Self {
            preset,
            config,
            progress,
            store,
            ..
        } = *self;
        preset.validate()?;
        config.flexure.validate()?;
        self.check_decomposition()?;
        let t0 = Instant::now();
        let mut times = Vec::new();
        let mut t = Instant::now();
        let name = preset.name.as_str();
        let mut ind = self.indentation()?;
        let inversion_family_range = family_range(&ind.family);
        if config.family == FamilySource::Paper {
            let paper = preset.paper.ok_or(crate::CalibrationError::MissingInput {
                stage: "indentation",
                what: "the paper's (c, phi) ranges (`--family paper` needs one of the paper's mixtures)",
            })?;
            ind.family = paper_family(&paper, PAPER_FAMILY_MEMBERS);
            ind.selected = spanning_pairs(&ind.family, config.indentation_params.pairs);
        }
        lap(&mut times, "indentation", &mut t);

        progress.begin(&format!("{name} genesis"), 2);
        let mut specimens = match store {
            Some(l) => {
                let (scale, seed) = (config.scale, config.seed);
                MixtureSpecimens {
                    beam: l.specimen("beam", &mut || beam_specimen(preset, scale, seed))?,
                    prism: l.specimen("prism", &mut || prism_specimen(preset, scale, seed))?,
                    scale,
                }
            }
            None => mixture_specimens(preset, config.scale, config.seed)?,
        };
        progress.advance(&format!("{name} genesis"), "beam and prism");
        progress.end(&format!("{name} genesis"));
        lap(&mut times, "genesis", &mut t);

        let deformability = match (&config.deformability, store) {
            (Some(params), Some(l)) => Some(l.deformed(&mut specimens, &mut |both| {
                calibrate_mixture_specimens(preset, both, params)
            })?),
            (Some(params), None) => {
                Some(calibrate_mixture_specimens(preset, &mut specimens, params)?)
            }
            (None, _) => None,
        };
        lap(&mut times, "deformability", &mut t);

        let settings = config.rig(preset);
        Ok(PreparedMixture {
            indentation: ind,
            inversion_family_range,
            specimens,
            deformability,
            settings,
            stage_times: times,
            wall_seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Stages (b)–(d) of the prepared pipeline ([`MixtureJob::run`]'s second half): `grid`,
    /// the paper grid's records when they were run elsewhere (as `calibrate_flexure` takes them).
    pub fn finish(
        &self,
        prepared: PreparedMixture,
        grid: Option<Vec<RunRecord>>,
    ) -> Result<MixtureCalibration> {
        let (preset, config) = (self.preset, self.config);
        let t0 = Instant::now();
        let PreparedMixture {
            indentation: ind,
            inversion_family_range,
            specimens,
            deformability,
            settings,
            stage_times: mut times,
            wall_seconds: prepared_seconds,
        } = prepared;
        let mut t = Instant::now();
        let name = preset.name.as_str();
        let coarse = self.coarse_run()?;
        if coarse.is_some() {
            lap(&mut times, "coarse pipeline", &mut t);
        }
        self.check_decomposition()?;
        // the trajectory stores hold plain scenes' snapshots: none for decomposed runs
        let stores = match self.ranks {
            Some(_) => None,
            None => StageStores::new(config.trajectory_reuse)?,
        };
        let ctx = RunContext {
            store: self.store,
            watcher: self.watcher,
            reuse: stores.as_ref(),
            ranks: self.ranks,
            ..RunContext::new(&settings, self.progress)
        };
        let targets = &preset.targets;
        let flexure_prior = coarse.as_ref().map(|c| CoarseSolution {
            parameter: c.calibrated.tensile_strength,
            evaluations: c.flexure_root.evaluations.clone(),
        });
        let compression_prior = coarse.as_ref().map(|c| {
            coarse_compression(
                &ind.family,
                c.compression_root.as_ref(),
                c.calibrated.cohesion,
                &c.compression_runs,
            )
        });
        let (grid, flex) = calibrate_flexure(
            &specimens,
            &ind.selected,
            config
                .flexural_reading
                .astm_target(targets.flexural_strength),
            &config.flexure,
            &ctx,
            name,
            grid,
            flexure_prior.as_ref(),
        )?;
        lap(&mut times, "flexure", &mut t);
        let sigma_t = flex.root.parameter;

        let comp: CompressionMatch = match_cohesion(
            &specimens.prism.specimen,
            &ind.family,
            sigma_t,
            targets.compressive_strength,
            &config.compression,
            &ctx,
            &format!("{name} compression → c"),
            compression_prior.as_ref(),
        )?;
        lap(&mut times, "compression", &mut t);
        // the chosen run's strengths: `comp.chosen` at σ_t, bit for bit (the run was keyed
        // by them), not built a second time
        let calibrated = comp.best.record.strengths;
        let tension = predict_tension(
            &specimens.prism.specimen,
            &calibrated,
            &ctx,
            &format!("{name} tension"),
        )?;
        lap(&mut times, "tension", &mut t);
        let (splitting, confined, softening, servo_compression, lab) = if config.lab_tests {
            // every lab run is watched and kept (the VTK series of its loading); one progress
            // line a run, as the stages above give
            let stage = format!("{name} lab tests");
            let progress = ctx.progress;
            progress.begin(&stage, 3 + LAB_CONFINING_STRESSES.len() as u64);
            let done = |what: &str, o: &RunOutcome| {
                let peak = o.record.peak_stress / 1e6;
                progress.advance(&stage, &format!("{what}: peak {peak:.2} MPa"));
            };
            let split = ctx.run(Protocol::Brazilian, &specimens.prism.specimen, &calibrated)?;
            done("Brazilian splitting", &split);
            let mut confined = Vec::with_capacity(LAB_CONFINING_STRESSES.len());
            for sigma3 in LAB_CONFINING_STRESSES {
                let s3 = settings.with_confining_stress(sigma3);
                // each confining stress is another rig: no earlier trajectory to serve it
                let at = RunContext {
                    settings: &s3,
                    reuse: None,
                    ..ctx
                };
                let o = at.run(Protocol::Biaxial, &specimens.prism.specimen, &calibrated)?;
                done(&format!("biaxial at σ3 {:.0} MPa", sigma3 / 1e6), &o);
                confined.push(o);
            }
            // the rigs of the pipeline's tension and compression, changed (keys of their own)
            let prism = &specimens.prism.specimen;
            let unexpected = || crate::CalibrationError::MissingInput {
                stage: "lab tests",
                what: "the reading of its own rig's run",
            };
            let soft = ctx.lab_run(LabRig::Softening, prism, &calibrated)?;
            done("softening tension", &soft.outcome);
            let soft_outcome = soft.outcome.clone();
            let softening = soft.softening().ok_or_else(unexpected)?;
            let servo = ctx.lab_run(LabRig::ServoCompression, prism, &calibrated)?;
            done("servo compression", &servo.outcome);
            let servo_outcome = servo.outcome.clone();
            let servo = servo.servo().ok_or_else(unexpected)?;
            progress.end(&stage);
            lap(&mut times, "lab tests", &mut t);
            let records: Vec<RunRecord> = confined.iter().map(|o| o.record.clone()).collect();
            let lab = LabRunOutcomes {
                splitting: split,
                confined,
                softening: soft_outcome,
                servo_compression: servo_outcome,
            };
            (
                Some(lab.splitting.record.clone()),
                records,
                Some(softening),
                Some(servo),
                Some(Box::new(lab)),
            )
        } else {
            (None, Vec::new(), None, None, None)
        };

        let mut summary = MixtureSummary {
            preset: preset.clone(),
            scale: config.scale,
            seed: config.seed,
            protocols: settings,
            specimen_particles: [
                specimens.beam.skeleton.particles_kept,
                specimens.prism.skeleton.particles_kept,
            ],
            specimen_removed: [
                specimens.beam.skeleton.particles_before - specimens.beam.skeleton.particles_kept,
                specimens.prism.skeleton.particles_before - specimens.prism.skeleton.particles_kept,
            ],
            specimen_seeds: [
                (specimens.beam.seed, specimens.beam.attempts),
                (specimens.prism.seed, specimens.prism.attempts),
            ],
            genesis_seconds: [
                specimens.beam.genesis_seconds,
                specimens.prism.genesis_seconds,
            ],
            installation_gap: [
                specimens.beam.specimen.provenance.outcome.installation_gap,
                specimens.prism.specimen.provenance.outcome.installation_gap,
            ],
            joints_per_particle: [
                joints_per_particle(&specimens.beam.specimen),
                joints_per_particle(&specimens.prism.specimen),
            ],
            deformability,
            family: config.family,
            inversion_family_range,
            indentation: ind,
            flexure_grid: grid,
            flexure_root: flex.root.clone(),
            flexure_runs: flex.runs.clone(),
            compression_runs: comp.runs.clone(),
            compression_root: comp.root.clone(),
            compression_bracketed: comp.bracketed,
            calibrated,
            flexural_strength: flex.best.record.peak_stress,
            flexural_reading: config.flexural_reading,
            flexural_strength_read: config.flexural_reading.read(flex.best.record.peak_stress),
            compression: comp.best.record.clone(),
            tension: tension.record.clone(),
            stage_times: times,
            wall_seconds: prepared_seconds + t0.elapsed().as_secs_f64(),
            coarse: coarse.map(Box::new),
            splitting,
            trajectory_reuse: stores.as_ref().map(StageStores::stages).unwrap_or_default(),
            confined,
            softening,
            servo_compression,
            from_ledger: None,
        };
        summary.from_ledger = self.store.and_then(|store| ledger_runs(&summary, store));
        Ok(MixtureCalibration {
            summary,
            specimens,
            flexure: flex.best,
            compression: comp.best,
            tension,
            lab,
        })
    }
}

impl MixtureJob<'_> {
    /// `Ok` unless the job's ranks and [`PipelineConfig::decomposed`] disagree, or its
    /// decomposed runs would be watched or include the lab tests (Brazilian and biaxial runs
    /// are not decomposed yet, nor the lab rigs' tension and compression):
    /// [`CalibrationError::NotDecomposable`]. The pin-and-roller rig is a replicated DOF
    /// constraint, decomposed as the grips are.
    ///
    /// [`CalibrationError::NotDecomposable`]: crate::CalibrationError::NotDecomposable
    fn check_decomposition(&self) -> Result<()> {
        let refused = |what| Err(crate::CalibrationError::NotDecomposable { what });
        match (self.ranks.is_some(), self.config.decomposed) {
            (false, false) => Ok(()),
            (true, false) => refused("a pipeline configured for plain runs (decomposed: false)"),
            (false, true) => refused("a job without ranks (MixtureJob::ranks)"),
            (true, true) if self.watcher.is_some() => refused("watching runs (VTK frames)"),
            (true, true) if self.config.lab_tests => {
                refused("the lab tests (Brazilian, biaxial, softening and servo runs)")
            }
            (true, true) => Ok(()),
        }
    }

    /// The coarse pipeline of a multi-fidelity run ([`PipelineConfig::coarse`]), in the
    /// sub-store `coarse` of this job's store, not watched; `None` without a coarse scale.
    fn coarse_run(&self) -> Result<Option<MixtureSummary>> {
        let Some(config) = self.config.coarse_config() else {
            return Ok(None);
        };
        let store = self.store.map(|l| l.sub("coarse")).transpose()?;
        let job = MixtureJob {
            config: &config,
            store: store.as_deref(),
            watcher: None,
            ..*self
        };
        Ok(Some(job.run()?.summary))
    }
}

impl MixtureJob<'_> {
    /// Stage (a), from the store when it holds it (the pipeline's first stage; a caller may
    /// run it for every mixture before any genesis, so that its failures come first).
    pub fn indentation(&self) -> Result<IndentationStage> {
        let (preset, config) = (self.preset, self.config);
        match self.store {
            Some(l) => l.indentation(&mut || stage_a(preset, config)),
            None => stage_a(preset, config),
        }
    }
}

/// Stage (a) of `preset` under `config` (the synthetic grid of `config.seed` unless
/// `config.indentation` names a source).
fn stage_a(preset: &MixturePreset, config: &PipelineConfig) -> Result<IndentationStage> {
    let source = config
        .indentation
        .clone()
        .unwrap_or(IndentationSource::Synthetic { seed: config.seed });
    invert_indentation(&source, &preset.indentation, &config.indentation_params)
}

/// The runs of `summary`'s stages that `store` held before this stretch
/// ([`RunStore::finished_before`]); `None` when there are none.
fn ledger_runs(summary: &MixtureSummary, store: &dyn RunStore) -> Option<LedgerRuns> {
    let [f, c, t, l] = summary.stage_runs().map(|(_, records)| {
        records
            .iter()
            .filter(|(key, _)| store.finished_before(key))
            .count()
    });
    let runs = LedgerRuns {
        flexure: f,
        compression: c,
        tension: t,
        lab_tests: l,
    };
    (runs.total() > 0).then_some(runs)
}

/// Members of the paper's (c, φ) family line ([`paper_family`]).
pub const PAPER_FAMILY_MEMBERS: usize = 11;

/// `[[c_min, c_max], [φ_min, φ_max]]` of a family (Pa, rad), `None` when empty.
fn family_range(family: &[FamilyMember]) -> Option<[[f64; 2]; 2]> {
    let c = family.iter().map(|p| p.cohesion);
    let f = family.iter().map(|p| p.friction_angle);
    let lo_hi = |it: &mut dyn Iterator<Item = f64>| {
        it.fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], x| {
            [lo.min(x), hi.max(x)]
        })
    };
    (!family.is_empty()).then(|| [lo_hi(&mut c.into_iter()), lo_hi(&mut f.into_iter())])
}

/// Flat joints per particle of a (skeleton) specimen.
fn joints_per_particle(s: &mesodem_packing::GeneratedSpecimen) -> f64 {
    mesodem_packing::joints_per_particle(&s.particles, &s.contacts)
}

/// Runs [`run_mixture`] for every preset, mixtures in parallel (rayon), results in input order.
/// Each DEM run is single-threaded, so the results do not depend on the thread count.
pub fn run_mixtures(
    presets: &[MixturePreset],
    config: &PipelineConfig,
    progress: &dyn Progress,
) -> Result<Vec<MixtureCalibration>> {
    use rayon::prelude::*;
    presets
        .par_iter()
        .map(|p| run_mixture(p, config, progress))
        .collect()
}
