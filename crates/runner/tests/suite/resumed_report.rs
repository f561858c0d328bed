//! The report of a resumed pipeline (issue 27): its stage table counts the runs read back
//! from the ledger and sums the runs' own recorded wall seconds beside this stretch's laps,
//! and at Paper scale the VTK series of those runs are skipped (named), not replayed.
//!
//! The quick pipeline runs once with its ledger; removing the entries of every run after the
//! flexure stage leaves the ledger a pipeline cut between flexure and compression leaves
//! (every piece is deterministic, so the entries are the same bits), and the resume reads the
//! flexure runs back and makes the rest. The recorded seconds of the stages read back equal
//! the uninterrupted run's record sums exactly (the records are the same entries), and the
//! counts of runs taken from the ledger are the entries left. A run read back and replayed
//! writes the VTK series the uninterrupted pipeline kept, file for file.

use mesodem_calibration::testing::{trimmed_quick, without_timings};
use mesodem_calibration::{LedgerRuns, MixturePreset, NoProgress, PipelineConfig, StageCost};
use mesodem_outputs::{FrameStore, SeriesReplay, plan_series, write_outputs, write_series};
use mesodem_runner::{LedgerFolder, RESUME_DIR, ResumeMode, run_mixtures_in};

use crate::common::test_meta;

fn config() -> PipelineConfig {
    trimmed_quick(11, 3, 2)
}

fn row<'a>(rows: &'a [StageCost], stage: &str) -> &'a StageCost {
    rows.iter()
        .find(|r| r.stage == stage)
        .unwrap_or_else(|| panic!("no {stage} row in {rows:?}"))
}

#[test]
fn a_resumed_report_counts_the_runs_read_back_and_their_recorded_seconds() {
    let preset = MixturePreset::m20l30();
    let dir = std::env::temp_dir().join(format!("mesodem-resumed-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let presets = std::slice::from_ref(&preset);
    let run = |mode, frames: &[FrameStore]| {
        let folder = LedgerFolder::open(&dir, presets, &config(), mode).unwrap();
        run_mixtures_in(presets, &config(), &NoProgress, &folder, frames).unwrap()
    };

    // uninterrupted: nothing from the ledger, so nothing new in summary.json; its frames kept
    let full_frames = FrameStore::per_mixture(1, 4);
    let full_calibrations = run(ResumeMode::Fresh, &full_frames);
    let full = full_calibrations[0].summary.clone();
    assert_eq!(full.from_ledger, None);
    let json = serde_json::to_string(&full).unwrap();
    assert!(!json.contains("from_ledger"), "{json}");
    let full_rows = full.stage_costs();
    let flexure_runs = full.stage_runs()[0].1.len();
    for r in &full_rows {
        assert_eq!(r.from_ledger, 0, "{r:?}");
    }
    let record_sum = |records: &[(_, &mesodem_calibration::RunRecord)]| -> f64 {
        records.iter().map(|(_, r)| r.wall_seconds).sum()
    };
    assert_eq!(
        row(&full_rows, "flexure").recorded_seconds,
        Some(record_sum(&full.stage_runs()[0].1))
    );
    assert_eq!(row(&full_rows, "flexure").runs, Some(flexure_runs));

    // cut between flexure and compression: only the flexure runs' entries are left
    let runs_dir = dir.join(RESUME_DIR).join("m0_M20L30").join("runs");
    let mut left = 0;
    for e in std::fs::read_dir(&runs_dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("flexure-") {
            left += 1;
        } else {
            std::fs::remove_file(&p).unwrap();
        }
    }
    assert_eq!(left, flexure_runs, "one entry per distinct flexure run");

    let frames = FrameStore::per_mixture(1, 4);
    let resumed = run(ResumeMode::Continue, &frames);
    let s = &resumed[0].summary;
    assert_eq!(without_timings(s), without_timings(&full));
    assert_eq!(
        s.from_ledger,
        Some(LedgerRuns {
            flexure: flexure_runs,
            ..LedgerRuns::default()
        })
    );
    let rows = s.stage_costs();
    // the stages read back record what they cost when they were made, bit for bit
    for stage in ["genesis", "deformability", "flexure"] {
        assert_eq!(
            row(&rows, stage).recorded_seconds.map(f64::to_bits),
            row(&full_rows, stage).recorded_seconds.map(f64::to_bits),
            "{stage}"
        );
    }
    assert_eq!(row(&rows, "flexure").from_ledger, flexure_runs);
    // the stages made again: their own records, none from the ledger
    for (k, stage) in ["compression", "tension"].into_iter().enumerate() {
        let r = row(&rows, stage);
        assert_eq!(r.from_ledger, 0);
        assert_eq!(
            r.recorded_seconds,
            Some(record_sum(&s.stage_runs()[k + 1].1))
        );
        assert_eq!(r.runs, row(&full_rows, stage).runs);
    }

    // the report says so
    write_outputs(&dir, &resumed, &test_meta()).unwrap();
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let table = report.find("### Stage wall times").unwrap();
    let reuse = report.find("### Trajectory reuse").unwrap();
    eprintln!("{}", &report[table..reuse]);
    let total: usize = rows.iter().filter_map(|r| r.runs).sum();
    let line = format!(
        "**Resumed pipeline**: {flexure_runs} of its {total} DEM runs were read back from the ledger"
    );
    assert!(report.contains(&line), "{report}");
    assert!(report.contains("- This pipeline was resumed (`--resume`)"));
    let flexure_row = format!(
        "| flexure | {:.1} | {:.1} | {flexure_runs} | {flexure_runs} |",
        row(&rows, "flexure").seconds,
        row(&rows, "flexure").recorded_seconds.unwrap()
    );
    assert!(report.contains(&flexure_row), "{flexure_row}\n{report}");
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"from_ledger\""));

    // the VTK series: the flexure run was read back (no frames kept), the others were watched
    let plan = plan_series(&resumed, &frames, SeriesReplay::Skip);
    assert_eq!(plan.kept, ["M20L30_compression", "M20L30_tension"]);
    assert_eq!(plan.skipped, ["M20L30_flexure"]);
    assert!(plan.replayed.is_empty());
    let notice = plan.notice().unwrap();
    assert!(
        notice.contains("M20L30_flexure") && notice.contains("--replay-series"),
        "{notice}"
    );
    let files = write_series(&dir, &resumed, &frames, 4, SeriesReplay::Skip, &NoProgress).unwrap();
    let vtk = dir.join("vtk");
    assert!(files.contains(&vtk.join("M20L30_compression.pvd")));
    assert!(files.contains(&vtk.join("M20L30_tension.pvd")));
    assert!(!vtk.join("M20L30_flexure.pvd").exists());
    let replaying = plan_series(&resumed, &frames, SeriesReplay::Replay);
    assert_eq!(replaying.replayed, ["M20L30_flexure"]);
    assert_eq!(replaying.notice(), None);

    // replayed, the flexure series is the uninterrupted pipeline's, file for file
    let (kept_dir, replay_dir) = (dir.join("uninterrupted"), dir.join("replayed"));
    let kept = write_series(
        &kept_dir,
        &full_calibrations,
        &full_frames,
        4,
        SeriesReplay::Skip,
        &NoProgress,
    )
    .unwrap();
    write_series(
        &replay_dir,
        &resumed,
        &frames,
        4,
        SeriesReplay::Replay,
        &NoProgress,
    )
    .unwrap();
    let flexure: Vec<_> = kept
        .iter()
        .filter_map(|p| p.strip_prefix(&kept_dir).ok())
        .filter(|p| p.to_string_lossy().contains("M20L30_flexure"))
        .collect();
    assert!(
        flexure.len() >= 5,
        "the .pvd and at least 4 frames: {flexure:?}"
    );
    for name in flexure {
        let a = std::fs::read(kept_dir.join(name)).unwrap();
        let b = std::fs::read(replay_dir.join(name))
            .unwrap_or_else(|e| panic!("{} not replayed: {e}", name.display()));
        assert!(a == b, "{} differs", name.display());
    }

    // resumed once more, everything is read back: every run counted, the same records
    let again = run(ResumeMode::Continue, &[]).remove(0).summary;
    let again_rows = again.stage_costs();
    for (a, b) in again_rows.iter().zip(&rows) {
        assert_eq!(a.from_ledger, a.runs.unwrap_or(0), "{a:?}");
        assert_eq!(
            a.recorded_seconds.map(f64::to_bits),
            b.recorded_seconds.map(f64::to_bits),
            "{a:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
