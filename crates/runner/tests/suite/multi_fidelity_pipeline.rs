//! The multi-fidelity pipeline (`PipelineConfig::coarse`) on quick specimens, with the coarse
//! scale equal to the fine one: each fine stage's first run is then the coarse answer's run on
//! the same specimen, bit for bit, so a coarse stage that met its tolerance settles its fine
//! stage in exactly one run. Resumed from its ledger (the coarse pipeline in the sub-ledger
//! `coarse/`), the pipeline gives the same summary without running anything.
//!
//! The same ledger carried without its specimen entries (as `docs/` keeps Paper-scale
//! ledgers: manifest, stage and run entries, `specimens.json`): the specimens are regenerated
//! from their seeds, match their recorded fingerprints, and the summary is the same with no
//! run made again; a fingerprint that does not match is refused by name. With `lab_tests` the
//! fine pipeline also splits the prism's largest disk at the calibrated strengths, compresses
//! the prism at four confining stresses, pulls it into the softening branch (its G_F bit for
//! bit that of a direct `run_tension` to 5 % of the peak) and compresses it under the
//! lateral-strain-rate servo into the post-peak; the coarse pipeline, without lab tests, has
//! none of these. The lab tests' files of the output folder (curves CSV, figures, VTK) hold
//! the runs' own figures (G_F by the trapezoidal rule over the CSV's rows, the servo's peak
//! and set-point error), and the resumed pipeline writes them byte for byte again. The lab
//! tests report one progress line a run, with its record's peak.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use mesodem_calibration::testing::{trimmed_quick, without_timings};
use mesodem_calibration::{
    MixturePreset, MixtureSummary, NoProgress, PipelineConfig, Progress, SpecimenScale, material,
};
use mesodem_outputs::{FrameStore, SeriesReplay, plan_series, write_series};
use mesodem_runner::{
    LedgerError, LedgerFolder, ResumeMode, RunnerError, SPECIMEN_RECORD, run_mixtures_in,
};

fn config() -> PipelineConfig {
    let mut c = trimmed_quick(11, 3, 2);
    c.coarse = Some(SpecimenScale::Quick);
    c.lab_tests = true;
    c
}

#[test]
fn fine_stages_start_at_the_coarse_answer_and_the_ledger_resumes_without_its_specimens() {
    let preset = MixturePreset::m20l30();
    let dir = std::env::temp_dir().join(format!("mesodem-mf-{}", std::process::id()));
    let run_reported = |mode, frames: &[FrameStore], progress: &dyn Progress| {
        let presets = std::slice::from_ref(&preset);
        let folder = LedgerFolder::open(&dir, presets, &config(), mode)?;
        run_mixtures_in(presets, &config(), progress, &folder, frames)
    };
    let run = |mode| run_reported(mode, &[], &NoProgress);
    let t = std::time::Instant::now();
    // watched: every run's frames kept in memory, the lab tests' runs included
    let frames = FrameStore::per_mixture(1, 4);
    let lines = Recorded::default();
    let r = run_reported(ResumeMode::Fresh, &frames, &lines).unwrap();
    let s = &r[0].summary;
    assert_eq!(lines.of("M20L30 lab tests"), lab_lines(s));
    let c = s.coarse.as_deref().expect("the coarse summary is kept");
    eprintln!(
        "multi-fidelity quick/quick {:.1} s: coarse σt {:.3} MPa ({} runs, {:?}), c {:.1} MPa ({} runs); fine {} / {} runs",
        t.elapsed().as_secs_f64(),
        c.calibrated.tensile_strength / 1e6,
        c.flexure_runs.len(),
        c.flexure_root.stop,
        c.calibrated.cohesion / 1e6,
        c.compression_runs.len(),
        s.flexure_runs.len(),
        s.compression_runs.len()
    );
    assert_eq!(c.scale, SpecimenScale::Quick);
    assert!(c.coarse.is_none());
    // flexure: the first fine run is at the coarse σt and gives the coarse response bitwise
    let first = &s.flexure_root.evaluations[0];
    assert_eq!(
        first.parameter.to_bits(),
        c.flexure_root.parameter.to_bits()
    );
    assert_eq!(first.response.to_bits(), c.flexure_root.response.to_bits());
    if c.flexure_root.within_tolerance() {
        assert_eq!(s.flexure_runs.len(), 1, "{:?}", s.flexure_root);
        assert_eq!(
            s.calibrated.tensile_strength.to_bits(),
            c.calibrated.tensile_strength.to_bits()
        );
    }
    // compression: the first fine run is the coarse choice's run
    let fine_first = &s.compression_runs[0];
    assert_eq!(
        fine_first.strengths.cohesion.to_bits(),
        c.calibrated.cohesion.to_bits()
    );
    if s.calibrated.tensile_strength.to_bits() == c.calibrated.tensile_strength.to_bits() {
        assert_eq!(
            fine_first.peak_stress.to_bits(),
            c.compression.peak_stress.to_bits()
        );
        let coarse_settled = c
            .compression_root
            .as_ref()
            .is_some_and(|r| r.within_tolerance_or_noise())
            || !c.compression_bracketed;
        if coarse_settled {
            assert_eq!(s.compression_runs.len(), 1, "{:?}", s.compression_runs);
            assert_eq!(
                s.calibrated.cohesion.to_bits(),
                c.calibrated.cohesion.to_bits()
            );
            assert_eq!(s.compression_bracketed, c.compression_bracketed);
        }
    }
    // the report names both scales' runs per stage
    assert_eq!(s.runs_per_stage()[1], s.compression_runs.len());
    // the lab tests: a splitting run at the calibrated strengths, in the fine pipeline only
    let split = s
        .splitting
        .as_ref()
        .expect("--lab-tests runs the Brazilian test");
    assert!(c.splitting.is_none());
    assert_eq!(split.protocol, mesodem_protocols::Protocol::Brazilian);
    assert!(split.peak_stress.is_finite() && split.peak_stress > 0.0);
    assert_eq!(
        split.strengths.tensile_strength.to_bits(),
        s.calibrated.tensile_strength.to_bits()
    );
    eprintln!(
        "splitting {:.2} MPa, direct tension {:.2} MPa",
        split.peak_stress / 1e6,
        s.tension.peak_stress / 1e6
    );
    // and the confined series, one biaxial run per confining stress, σ1 rising with σ3
    assert!(c.confined.is_empty());
    let sigma: Vec<[f64; 2]> = s
        .confined
        .iter()
        .map(|r| {
            let c = r.confined.expect("a biaxial record holds its confinement");
            c.strength_point.expect("every confined run has a peak")
        })
        .collect();
    assert_eq!(
        s.confined
            .iter()
            .map(|r| r.confined.unwrap().confining_stress)
            .collect::<Vec<_>>(),
        mesodem_calibration::LAB_CONFINING_STRESSES.to_vec()
    );
    eprintln!("confined (σ3, σ1) at the peaks: {sigma:?}");
    assert!(sigma.iter().all(|p| p[1].is_finite() && p[1] > p[0]));
    let opening = lab_rigs(&r[0], c);
    let files = lab_files(&r, &dir.join("out-fresh"), &opening);
    // resumed: everything from the ledger, the same summary
    let t = std::time::Instant::now();
    let again = run(ResumeMode::Continue).unwrap();
    let resumed = t.elapsed().as_secs_f64();
    assert!(dir.join("resume/m0_M20L30/coarse/runs").is_dir());
    assert_eq!(without_timings(&again[0].summary), without_timings(s));
    eprintln!("resumed in {resumed:.2} s");
    // the lab tests' files from the ledger: the same bytes
    assert_eq!(lab_files(&again, &dir.join("out-resumed"), &opening), files);
    lab_series(&dir, &r, &frames, &again);

    // carried without the specimen entries: regenerated, checked, nothing re-run
    let mixture = dir.join("resume/m0_M20L30");
    let runs_before = run_entries(&mixture);
    let specimen_entries = ["beam.entry", "prism.entry", "deformed.entry"];
    for sub in [mixture.clone(), mixture.join("coarse")] {
        for f in specimen_entries {
            std::fs::remove_file(sub.join(f)).unwrap();
        }
        assert!(sub.join(SPECIMEN_RECORD).is_file());
    }
    let carried = run(ResumeMode::Continue).unwrap();
    assert_eq!(without_timings(&carried[0].summary), without_timings(s));
    assert_eq!(run_entries(&mixture), runs_before, "no run was made again");

    // a regenerated specimen that is not the recorded one is refused, by name
    let record = mixture.join(SPECIMEN_RECORD);
    let text = std::fs::read_to_string(&record).unwrap();
    let mut map: std::collections::BTreeMap<String, String> = serde_json::from_str(&text).unwrap();
    let recorded = map["prism"].clone();
    map.insert("prism".into(), "0123456789abcdef".into());
    std::fs::write(&record, serde_json::to_string(&map).unwrap()).unwrap();
    std::fs::remove_file(mixture.join("prism.entry")).unwrap();
    let err = run(ResumeMode::Continue).unwrap_err();
    match &err {
        RunnerError::Ledger(LedgerError::SpecimenMismatch {
            specimen,
            recorded: r,
            now,
            ..
        }) => {
            assert_eq!(specimen, "prism");
            assert_eq!(r, "0123456789abcdef");
            assert_eq!(*now, recorded);
        }
        other => panic!("expected a specimen mismatch, got {other}"),
    }
    assert!(err.to_string().contains("prism"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every progress call, as (stage, what): `begin N`, the message of each unit, `end`.
#[derive(Default)]
struct Recorded(std::sync::Mutex<Vec<(String, String)>>);

impl Recorded {
    fn push(&self, stage: &str, what: String) {
        self.0.lock().unwrap().push((stage.to_string(), what));
    }

    /// The calls of `stage`, in order.
    fn of(&self, stage: &str) -> Vec<String> {
        let lines = self.0.lock().unwrap();
        lines
            .iter()
            .filter(|(s, _)| s == stage)
            .map(|(_, w)| w.clone())
            .collect()
    }
}

impl Progress for Recorded {
    fn begin(&self, stage: &str, total: u64) {
        self.push(stage, format!("begin {total}"));
    }
    fn advance(&self, stage: &str, message: &str) {
        self.push(stage, message.to_string());
    }
    fn end(&self, stage: &str) {
        self.push(stage, "end".to_string());
    }
}

/// The lab tests' progress lines the summary's records imply: one a run, in the pipeline's
/// order, each with the record's peak.
fn lab_lines(s: &MixtureSummary) -> Vec<String> {
    let line = |what: &str, peak: f64| format!("{what}: peak {:.2} MPa", peak / 1e6);
    let mut v = vec!["begin 7".to_string()];
    v.push(line(
        "Brazilian splitting",
        s.splitting.as_ref().unwrap().peak_stress,
    ));
    for (r, sigma3) in s
        .confined
        .iter()
        .zip(mesodem_calibration::LAB_CONFINING_STRESSES)
    {
        v.push(line(
            &format!("biaxial at σ3 {:.0} MPa", sigma3 / 1e6),
            r.peak_stress,
        ));
    }
    v.push(line(
        "softening tension",
        s.softening.as_ref().unwrap().record.peak_stress,
    ));
    v.push(line(
        "servo compression",
        s.servo_compression.as_ref().unwrap().record.peak_stress,
    ));
    v.push("end".to_string());
    v
}

/// The lab tests on their own rigs: the tension into the softening branch, whose G_F is bit
/// for bit that of `run_tension` (not the pipeline's route: no lean scene, no store) to 5 % of
/// the peak at the calibrated strengths on the calibrated prism, and the servo compression;
/// the coarse pipeline `c`, run without lab tests, has neither (nor in its JSON). Returns
/// the direct run's crack opening per sample.
fn lab_rigs(fine: &mesodem_calibration::MixtureCalibration, c: &MixtureSummary) -> Vec<f64> {
    use mesodem_protocols::{Protocol, StopReason, TensionConfig, run_tension};
    let s = &fine.summary;
    assert!(c.softening.is_none() && c.servo_compression.is_none());
    let json = serde_json::to_string(c).unwrap();
    assert!(!json.contains("softening") && !json.contains("servo_compression"));
    let soft = s
        .softening
        .as_ref()
        .expect("--lab-tests runs the tension into the softening branch");
    assert_eq!(soft.record.protocol, Protocol::Tension);
    assert_eq!(soft.reading.post_peak_fraction.to_bits(), 0.05f64.to_bits());
    let g = soft
        .reading
        .fracture_energy
        .expect("the run has a softening branch");
    assert!(g.value.is_finite() && g.value > 0.0, "{g:?}");
    let prism = &fine.specimens.prism.specimen;
    let law = material(
        &prism.provenance.law,
        &s.calibrated,
        s.protocols.joint_friction,
        s.protocols.interface_strength_factor,
    )
    .unwrap();
    let cfg = TensionConfig {
        post_peak_fraction: 0.05,
        ..s.protocols.tension.clone()
    };
    let direct = run_tension(prism, law, &cfg).unwrap();
    let opening = direct.crack_opening.as_ref().unwrap();
    let dg = opening.fracture_energy.unwrap();
    let bits = |g: &mesodem_protocols::FractureEnergy| {
        [
            g.value,
            g.opening_at_peak,
            g.final_opening,
            g.final_stress_fraction,
        ]
        .map(f64::to_bits)
    };
    assert_eq!(bits(&g), bits(&dg));
    assert_eq!(
        soft.reading.gauge_length.map(f64::to_bits),
        Some(opening.gauge_length.to_bits())
    );
    assert_eq!(soft.record.steps, direct.measurements.steps);
    // the prediction is the same run stopped at 50 %: the same peak
    assert_eq!(
        soft.record.peak_stress.to_bits(),
        s.tension.peak_stress.to_bits()
    );
    if soft.record.stop == StopReason::PostPeakDrop {
        assert!(g.final_stress_fraction < 0.05, "{g:?}");
    }
    eprintln!(
        "softening: G_F {:.3} J/m², σ end/peak {:.4}, w end {:.3} µm, w at the peak {:.4} µm, L_g {:.3} mm, stop {:?}, {} steps",
        g.value,
        g.final_stress_fraction,
        1e6 * g.final_opening,
        1e6 * g.opening_at_peak,
        1e3 * opening.gauge_length,
        soft.record.stop,
        soft.record.steps
    );
    let servo = s
        .servo_compression
        .as_ref()
        .expect("--lab-tests runs the servo compression");
    assert_eq!(servo.record.protocol, Protocol::Compression);
    assert_eq!(
        servo.record.strengths.cohesion.to_bits(),
        s.calibrated.cohesion.to_bits()
    );
    let reading = &servo.reading;
    let tracking = reading
        .tracking
        .as_ref()
        .expect("the servo took over at 30 MPa");
    let energy = reading
        .post_peak_energy
        .expect("the curve goes past its peak");
    let lowest = servo.post_peak.lowest_stress_fraction.unwrap();
    assert!(lowest < 1.0 && energy.dissipated.is_finite());
    assert_eq!(
        servo.post_peak.reached,
        servo.record.stop == StopReason::PostPeakDrop
    );
    eprintln!(
        "servo: peak {:.2} MPa (axial control {:.2} MPa), post-peak reached {} (stop {:?}), lowest σ/peak {:.3}, D after the peak {:.4e} J, set-point error rms {:.3} / max {:.3} ({} windows; quiet {:.3} / {:.3}, {}), K/U at the peak {:.2e}, max after {:?} (quiet {:?}), {} steps",
        servo.record.peak_stress / 1e6,
        s.compression.peak_stress / 1e6,
        servo.post_peak.reached,
        servo.record.stop,
        lowest,
        energy.dissipated,
        tracking.all.rms,
        tracking.all.max,
        tracking.all.windows,
        tracking.quiet.rms,
        tracking.quiet.max,
        tracking.quiet.windows,
        reading.kinetic_ratio.at_peak,
        reading.kinetic_ratio.max_after_peak.map(|k| k.ratio),
        reading.kinetic_ratio.max_quiet_after_peak,
        servo.record.steps
    );
    // the stage table counts the two lab-rig runs with the lab tests, each under its own key
    // (they share protocol and strengths with the tension and compression stages' runs)
    let [.., (stage, lab)] = s.stage_runs();
    assert_eq!(stage, "lab tests");
    assert_eq!(lab.len(), 1 + s.confined.len() + 2);
    let seconds: f64 = lab.iter().map(|(_, r)| r.wall_seconds).sum();
    let expected = s
        .splitting
        .iter()
        .chain(&s.confined)
        .map(|r| r.wall_seconds)
        .sum::<f64>()
        + soft.record.wall_seconds
        + servo.record.wall_seconds;
    assert_eq!(seconds.to_bits(), expected.to_bits());
    // the report's sections (g) and (h), in MPa and µm
    let report = mesodem_outputs::report_markdown(&mesodem_outputs::Summary {
        meta: mesodem_outputs::RunMeta {
            command: "test".into(),
            threads: 1,
            ranks: 1,
            wall_seconds: 0.0,
            version: String::new(),
            notes: Vec::new(),
        },
        mixtures: vec![s.clone()],
        ensemble: None,
    });
    let row = format!(
        "| {:.1} | {:.3} | {:.2} |",
        g.value,
        g.final_stress_fraction,
        1e6 * g.final_opening
    );
    assert!(report.contains("### (g) Beyond the paper: direct tension into the softening branch"));
    assert!(report.contains(&row), "{row} not in the report");
    assert!(report.contains("### (h) Beyond the paper: servo-controlled compression"));
    assert!(report.contains(&format!(
        "| {} | {:.3} |",
        if servo.post_peak.reached { "yes" } else { "no" },
        lowest
    )));
    opening.opening.clone()
}

/// The cells of a CSV's rows under its header `header`.
fn csv_rows(text: &str, header: &str) -> Vec<Vec<String>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header));
    lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn number(cell: &str) -> f64 {
    cell.parse()
        .unwrap_or_else(|e| panic!("{cell:?} is not a number: {e}"))
}

/// Writes the output folder of `results` into `out` and checks the lab tests' files of its
/// mixture against its summary: the softening CSV's rows are the record's curve with the
/// crack opening `opening` of the direct run, and their trapezoidal ∫σ dw from the first row
/// at the peak is the reading's G_F bit for bit; the servo CSV's largest stress is the
/// record's peak, its control switches at the gains' switch sample and its set-point errors
/// give the tracking's rms; the figures are SVG with their series; each run has its VTK set.
/// Returns the lab files' bytes by name.
fn lab_files(
    results: &[mesodem_calibration::MixtureCalibration],
    out: &Path,
    opening: &[f64],
) -> BTreeMap<String, Vec<u8>> {
    let written =
        mesodem_outputs::write_outputs(out, results, &crate::common::test_meta()).unwrap();
    let s = &results[0].summary;
    let slug = s.preset.slug();
    let read = |rel: &str| {
        let p = out.join(rel);
        assert!(written.contains(&p), "{rel} not among the files written");
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{rel}: {e}"))
    };
    // softening: σ, ε and w per sample, G_F over the rows
    let soft = s.softening.as_ref().unwrap();
    let rows = csv_rows(
        &read(&format!("curves/{slug}_softening.csv")),
        "strain,stress_Pa,crack_opening_m",
    );
    assert_eq!(rows.len(), soft.record.curve.len());
    assert_eq!(opening.len(), rows.len());
    let (mut stress, mut w) = (Vec::new(), Vec::new());
    for ((row, p), o) in rows.iter().zip(&soft.record.curve).zip(opening) {
        let v: Vec<f64> = row.iter().map(|c| number(c)).collect();
        assert_eq!(bits(&v), bits(&[p[0], p[1], *o]), "{row:?}");
        stress.push(v[1]);
        w.push(v[2]);
    }
    let top = stress.iter().copied().fold(f64::MIN, f64::max);
    let peak = stress
        .iter()
        .position(|x| x.to_bits() == top.to_bits())
        .unwrap();
    let gf: f64 = (peak + 1..stress.len())
        .map(|k| 0.5 * (stress[k - 1] + stress[k]) * (w[k] - w[k - 1]))
        .sum();
    let g = soft.reading.fracture_energy.unwrap();
    assert_eq!(gf.to_bits(), g.value.to_bits(), "{gf} vs {}", g.value);
    let svg = read(&format!("{slug}_softening.svg"));
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains(&format!("G_F = {:.1} J/m²", g.value)),
        "G_F not in the figure"
    );
    assert!(svg.contains("crack opening w (µm)"));
    // servo: the whole curve with time, lateral strain, platen speed and set-point error
    let servo = s.servo_compression.as_ref().unwrap();
    let tracking = servo.reading.tracking.as_ref().unwrap();
    let rows = csv_rows(
        &read(&format!("curves/{slug}_servo.csv")),
        "time_s,axial_strain,lateral_strain,stress_Pa,platen_speed_m_per_s,control,window_rate_per_s,set_point_error,window_quiet",
    );
    assert_eq!(rows.len(), servo.record.curve.len());
    let col = |k: usize| -> Vec<&str> { rows.iter().map(|r| r[k].as_str()).collect() };
    let stress: Vec<f64> = col(3).into_iter().map(number).collect();
    let top = stress.iter().copied().fold(f64::MIN, f64::max);
    assert_eq!(top.to_bits(), servo.record.peak_stress.to_bits());
    let time: Vec<f64> = col(0).into_iter().map(number).collect();
    assert!(time.windows(2).all(|t| t[1] > t[0]), "time rises");
    assert!(col(2).iter().all(|c| number(c).is_finite()));
    assert!(col(4).iter().skip(1).all(|c| number(c).is_finite()) && rows[0][4].is_empty());
    assert_eq!(
        col(5).iter().position(|&c| c == "lateral"),
        Some(tracking.gains.switch_index)
    );
    let errors: Vec<f64> = col(7)
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(number)
        .collect();
    assert_eq!(errors.len(), tracking.windows.len());
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    assert!(
        (rms - tracking.all.rms).abs() <= 1e-12 * tracking.all.rms.max(1e-300),
        "{rms} vs {}",
        tracking.all.rms
    );
    let svg = read(&format!("{slug}_servo.svg"));
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for series in [
        "lateral strain (−)",
        "axial strain",
        "switch to lateral control at",
        &format!("peak {:.1} MPa", servo.record.peak_stress / 1e6),
    ] {
        assert!(svg.contains(series), "{series} not in the servo figure");
    }
    // the Brazilian's curve and figure, and every lab run's VTK set
    let split = read(&format!("curves/{slug}_brazilian.csv"));
    assert_eq!(
        split.lines().count(),
        1 + s.splitting.as_ref().unwrap().curve.len()
    );
    assert!(read(&format!("{slug}_brazilian.svg")).contains("splitting strength"));
    let mut stems = vec![
        format!("{slug}_brazilian"),
        format!("{slug}_softening"),
        format!("{slug}_servo"),
    ];
    for r in &s.confined {
        let s3 = r.confined.unwrap().confining_stress;
        stems.push(format!("{slug}_biaxial_{:.0}MPa", s3 / 1e6));
    }
    for stem in &stems {
        for part in ["particles", "network", "cracks"] {
            let v = read(&format!("vtk/{stem}_{part}.vtk"));
            assert!(v.starts_with("# vtk DataFile"), "{stem}_{part}.vtk");
        }
    }
    let lab = results[0].lab.as_ref().expect("the lab runs are kept");
    let cracks = read(&format!("vtk/{slug}_softening_cracks.vtk"));
    let n = lab.softening.cracks.len();
    assert!(n > 0 && cracks.contains(&format!("POINTS {n} double")));
    written
        .iter()
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            ["brazilian", "biaxial", "envelope", "softening", "servo"]
                .iter()
                .any(|t| name.contains(t))
        })
        .map(|p| {
            let rel = p.strip_prefix(out).unwrap().display().to_string();
            (rel, std::fs::read(p).unwrap())
        })
        .collect()
}

/// The lab tests' VTK series (issue 28): every lab run of the watched pipeline `fresh` kept
/// its frames, so its series is written without a replay, and the same pipeline read back from
/// the ledger (`resumed`, no frames) replays each lab run on its own rig (the Brazilian's disk,
/// each biaxial run's σ3, the softening and servo rigs) into the same files, byte for byte.
fn lab_series(
    dir: &Path,
    fresh: &[mesodem_calibration::MixtureCalibration],
    frames: &[FrameStore],
    resumed: &[mesodem_calibration::MixtureCalibration],
) {
    let s = &fresh[0].summary;
    let slug = s.preset.slug();
    let mut stems = vec![format!("{slug}_brazilian")];
    for r in &s.confined {
        let s3 = r.confined.unwrap().confining_stress;
        stems.push(format!("{slug}_biaxial_{:.0}MPa", s3 / 1e6));
    }
    stems.extend([format!("{slug}_softening"), format!("{slug}_servo")]);
    let plan = plan_series(fresh, frames, SeriesReplay::Skip);
    assert_eq!(plan.kept[3..], stems[..], "{plan:?}");
    assert!(plan.replayed.is_empty() && plan.skipped.is_empty());
    let (kept_dir, replay_dir) = (dir.join("series-kept"), dir.join("series-replayed"));
    let kept = write_series(&kept_dir, fresh, frames, 4, SeriesReplay::Skip, &NoProgress).unwrap();
    let replay = plan_series(resumed, &[], SeriesReplay::Replay);
    assert_eq!(replay.replayed[3..], stems[..]);
    write_series(
        &replay_dir,
        resumed,
        &[],
        4,
        SeriesReplay::Replay,
        &NoProgress,
    )
    .unwrap();
    for stem in &stems {
        let pvd = format!("vtk/{stem}.pvd");
        let listed = std::fs::read_to_string(kept_dir.join(&pvd)).unwrap();
        let vtu: Vec<_> = kept
            .iter()
            .filter_map(|p| p.strip_prefix(&kept_dir).ok())
            .filter(|p| {
                p.starts_with(format!("vtk/{stem}")) && p.extension().is_some_and(|e| e == "vtu")
            })
            .collect();
        assert!(vtu.len() >= 4, "{stem}: {} frames", vtu.len());
        assert_eq!(listed.matches("<DataSet ").count(), vtu.len(), "{stem}.pvd");
        for name in vtu.iter().copied().chain([Path::new(&pvd)]) {
            let a = std::fs::read(kept_dir.join(name)).unwrap();
            let b = std::fs::read(replay_dir.join(name))
                .unwrap_or_else(|e| panic!("{} not replayed: {e}", name.display()));
            assert!(a == b, "{} differs", name.display());
        }
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every run entry of a mixture folder and its sub-folders with its modification time.
fn run_entries(dir: &Path) -> Vec<(PathBuf, SystemTime)> {
    let mut out = Vec::new();
    for sub in [dir.join("runs"), dir.join("coarse/runs")] {
        for e in std::fs::read_dir(sub).unwrap() {
            let p = e.unwrap().path();
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            out.push((p, t));
        }
    }
    out.sort();
    out
}
