//! The VTK time series of a pipeline's calibrated runs and lab tests: `vtk/<run>.pvd` and its
//! `.vtu` frames, from the frames a run's store kept or by replaying the run
//! ([`write_series`]), and which runs are replayed, kept or skipped ([`plan_series`]).

use std::path::{Path, PathBuf};

use mesodem_calibration::{
    LabRig, MixtureCalibration, Progress, RigConfigs, RunKey, RunOutcome, SpecimenScale,
    TestSpecimen, run_protocol_watched,
};

use crate::error::{OutputError, Result};
use crate::frame_store::FrameStore;
use crate::lab_outputs::named_lab_runs;
use crate::recorder::FrameRecorder;

/// Whether [`write_series`] replays the calibrated runs whose frames no frame store kept (runs
/// taken from a ledger, or continued from a checkpoint, [`plan_series`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesReplay {
    /// Replay them: each is its run once more, recorded.
    Replay,
    /// Skip their series ([`SeriesPlan::notice`] names them).
    Skip,
}

impl SeriesReplay {
    /// The `paper` example's choice: below the Paper scale, replay (a replay takes seconds to
    /// minutes); at the Paper scale, where each replay is a run of up to about 2 core-hours,
    /// only when `asked` (`--replay-series`).
    #[must_use]
    pub fn for_scale(scale: SpecimenScale, asked: bool) -> Self {
        if asked || scale != SpecimenScale::Paper {
            Self::Replay
        } else {
            Self::Skip
        }
    }
}

/// What [`write_series`] does with each series (`<slug>_<test>`, in the order it writes them):
/// written from the frames a store kept, replayed, or skipped ([`plan_series`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SeriesPlan {
    /// Written from the frames the mixture's frame store kept: no replay.
    pub kept: Vec<String>,
    /// Replayed with a recorder.
    pub replayed: Vec<String>,
    /// Not written: a replay was needed and [`SeriesReplay::Skip`] was asked.
    pub skipped: Vec<String>,
}

impl SeriesPlan {
    /// One line for the log and the report naming the skipped series and how to get them;
    /// `None` when none is skipped.
    #[must_use]
    pub fn notice(&self) -> Option<String> {
        if self.skipped.is_empty() {
            return None;
        }
        Some(format!(
            "VTK series not written: {} (their runs were read back from the ledger or continued from a checkpoint, so this process kept no frames of them, and a replay at the Paper scale is a run of up to about 2 core-hours); to write them, run the command again with `--replay-series` (and `--resume DIR` in place of `--out DIR`): every run is read back from the ledger and these are replayed.",
            self.skipped.join(", ")
        ))
    }
}

/// One series of [`write_series`]: its stem, the specimen and accepted run, the run's key and
/// rig (to find its frames, or to replay it) and the mixture's frame store.
struct SeriesJob<'a> {
    stem: String,
    specimen: &'a TestSpecimen,
    outcome: &'a RunOutcome,
    key: RunKey,
    rig: RigConfigs,
    store: Option<&'a FrameStore>,
}

/// The series of `results`: flexure, compression and tension of every mixture, then its lab
/// tests' runs (`paper --lab-tests`: the Brazilian, the biaxial runs, the softening tension
/// and the servo compression, each on its own rig), in order.
fn series_jobs<'a>(
    results: &'a [MixtureCalibration],
    stores: &'a [FrameStore],
) -> Vec<SeriesJob<'a>> {
    let mut jobs = Vec::new();
    for (k, r) in results.iter().enumerate() {
        let slug = r.summary.preset.slug();
        let (beam, prism) = (&r.specimens.beam, &r.specimens.prism);
        let base = &r.summary.protocols;
        let mut job = |test: String, specimen, outcome: &'a RunOutcome, lab: Option<LabRig>| {
            let key = outcome.record.key();
            let (key, rig) = match (lab, outcome.record.confined) {
                (Some(l), _) => (key.with_lab_rig(l), l.rig(base)),
                (None, Some(c)) => (key, base.with_confining_stress(c.confining_stress)),
                (None, None) => (key, base.clone()),
            };
            jobs.push(SeriesJob {
                stem: format!("{slug}_{test}"),
                specimen,
                outcome,
                key,
                rig,
                store: stores.get(k),
            });
        };
        job("flexure".into(), beam, &r.flexure, None);
        job("compression".into(), prism, &r.compression, None);
        job("tension".into(), prism, &r.tension, None);
        for (kind, o, rig) in r.lab.as_deref().map(named_lab_runs).unwrap_or_default() {
            job(kind, prism, o, rig);
        }
    }
    jobs
}

/// What [`write_series`] with these arguments does with each series ([`SeriesPlan`]): known
/// before it runs, so the report can say which series a [`SeriesReplay::Skip`] leaves out.
#[must_use]
pub fn plan_series(
    results: &[MixtureCalibration],
    stores: &[FrameStore],
    replay: SeriesReplay,
) -> SeriesPlan {
    let mut plan = SeriesPlan::default();
    for job in series_jobs(results, stores) {
        let list = if job.store.is_some_and(|s| s.contains(&job.key)) {
            &mut plan.kept
        } else if replay == SeriesReplay::Replay {
            &mut plan.replayed
        } else {
            &mut plan.skipped
        };
        list.push(job.stem);
    }
    plan
}

/// Writes `vtk/<slug>_<test>.pvd` and its `.vtu` frames under `vtk/<slug>_<test>/` for the
/// calibrated flexure, compression and tension runs of every mixture, and for its lab tests'
/// runs when it has them (`<test>` = `brazilian`, `biaxial_<σ3>MPa`, `softening`, `servo`).
/// A run whose frames the mixture's frame store kept (`stores[k]` for `results[k]`, [`FrameStore::per_mixture`])
/// writes them; any other (taken from a ledger, or made without a store) is replayed with a
/// [`FrameRecorder`] on the period an in-memory recorder of `frames` frames ends with
/// ([`FrameRecorder::in_memory_period`]: the runs are deterministic, so a replay is the run
/// the report shows, its peak checked against the recorded one, and writes the frames an
/// uninterrupted pipeline writes), or, with
/// [`SeriesReplay::Skip`], not written ([`plan_series`] says which). Runs are written and
/// replayed in parallel (rayon); `progress` gets one stage, `"VTK series"`. Returns the files
/// written.
pub fn write_series(
    dir: &Path,
    results: &[MixtureCalibration],
    stores: &[FrameStore],
    frames: u64,
    replay: SeriesReplay,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>> {
    use rayon::prelude::*;
    let vtk = dir.join("vtk");
    std::fs::create_dir_all(&vtk).map_err(|e| OutputError::write(&vtk, e))?;
    let jobs: Vec<SeriesJob<'_>> = series_jobs(results, stores)
        .into_iter()
        .filter(|j| replay == SeriesReplay::Replay || j.store.is_some_and(|s| s.contains(&j.key)))
        .collect();
    let stage = "VTK series";
    progress.begin(stage, jobs.len() as u64);
    let out: Result<Vec<Vec<PathBuf>>> = jobs
        .par_iter()
        .map(|job| {
            let (stem, rec) = (&job.stem, &job.outcome.record);
            if let Some(kept) = job.store.and_then(|s| s.get(&job.key)) {
                // the accepted run kept its frames: no replay
                let files = kept.write(&vtk, stem).map_err(|e| OutputError::write(&vtk, e))?;
                progress.advance(stage, &format!("{stem}: {} frames", kept.frames.len()));
                return Ok(files);
            }
            // the frames the run's in-memory recorder would have kept: the series of the
            // uninterrupted pipeline, file for file
            let period = FrameRecorder::in_memory_period(rec.steps, frames);
            let mut recorder = FrameRecorder::new(&vtk, stem, period);
            let again = run_protocol_watched(
                rec.protocol,
                &job.specimen.specimen,
                &rec.strengths,
                &job.rig,
                Some(&mut recorder),
            )?;
            if again.record.peak_stress.to_bits() != rec.peak_stress.to_bits()
                || again.record.steps != rec.steps
            {
                return Err(OutputError::write(
                    &recorder.collection_path(),
                    format!(
                        "the replay differs from the recorded run: peak {} vs {} Pa, {} vs {} steps",
                        again.record.peak_stress, rec.peak_stress, again.record.steps, rec.steps
                    ),
                ));
            }
            progress.advance(
                stage,
                &format!("{stem}: {} frames", recorder.frame_count()),
            );
            Ok(recorder.written().to_vec())
        })
        .collect();
    progress.end(stage);
    Ok(out?.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::{SeriesPlan, SeriesReplay};
    use mesodem_calibration::SpecimenScale;

    #[test]
    fn runs_read_back_are_replayed_below_the_paper_scale_or_when_asked() {
        for scale in [SpecimenScale::Quick, SpecimenScale::Standard] {
            for asked in [false, true] {
                assert_eq!(SeriesReplay::for_scale(scale, asked), SeriesReplay::Replay);
            }
        }
        assert_eq!(
            SeriesReplay::for_scale(SpecimenScale::Paper, false),
            SeriesReplay::Skip
        );
        assert_eq!(
            SeriesReplay::for_scale(SpecimenScale::Paper, true),
            SeriesReplay::Replay
        );
    }

    #[test]
    fn the_notice_names_the_skipped_series_and_the_flag() {
        let mut plan = SeriesPlan {
            kept: vec!["M20L30_tension".into()],
            replayed: vec![],
            skipped: vec![],
        };
        assert_eq!(plan.notice(), None);
        plan.skipped = vec!["M20L30_flexure".into(), "M20L30_compression".into()];
        let n = plan.notice().unwrap();
        assert!(n.starts_with("VTK series not written: M20L30_flexure, M20L30_compression ("));
        assert!(n.contains("`--replay-series`") && n.contains("`--resume DIR`"));
        assert!(!n.contains('\n'), "one line");
    }
}
