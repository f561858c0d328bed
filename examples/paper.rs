//! The paper end to end (Yang et al., Appl. Sci. 2026, 16, 1230, §4.3): for M20L30 and
//! F17.5M7.5L5, indentation → (c, φ) family (SYNTHETIC grid from Table 3 by default), flexure
//! → σt (grid in parallel + Brent), compression → c, tension prediction, and an output folder
//! with report.md, summary.json, CSV curves, SVG figures and VTK files.
//!
//! Usage: `cargo run --release --example paper -- [--quick] [--scale standard|paper]
//! [--out DIR] [--seed N] [--threads N] [--indentation DIR] [--family inversion|paper|both]
//! [--paper-grid] [--hardness reconstruction|limit-analysis]
//! [--flexural-reading one-punch|total-load] [--mixture FILE]… [--frames N]
//! [--seeds K] [--quiet] [--resume DIR] [--replay-series] [--ranks-per-run N]` (`--help` for
//! all).
//!
//! Inputs, the output folder and the thread count are checked before any DEM work; every
//! finished stage and run goes into `DIR/resume/` as it completes, and `--resume DIR` (with
//! the same other flags) continues a run that was cut off (`docs/robustness.md`; one seed, one
//! process). At `--scale paper` the VTK series of calibrated runs taken from the ledger are
//! not replayed (each replay is a Paper run of up to ~2 core-hours) unless
//! `--replay-series`; the log and the report name the series skipped. Built with
//! `--features mpi`, `mpirun -np N target/release/examples/paper …` spreads the (mixture,
//! seed) pipelines over N ranks; rank 0 writes the outputs (docs/guide.md).
//!
//! With `--ranks-per-run N` every DEM run of the pipeline (flexure, compression, tension, the
//! coarse pipeline's too) steps on a scene decomposed over N ranks: under `mpirun -np R` (R a
//! multiple of N) the ranks form R / N run groups that take the (mixture, seed) pipelines in
//! turn; in one process each run steps on N in-process ranks. The results are the same bits
//! for any N and R; they differ from those of plain runs (no option) by rounding. No VTK
//! series (`--frames` is turned off, with a note), no trajectory reuse; `--lab-tests` is
//! refused (docs/guide.md, "One run over several ranks").

use std::path::PathBuf;
use std::time::Instant;

use clap::{Parser, ValueEnum};
use mesodem_calibration::{
    FamilySource, FlexuralReading, HardnessCoefficients, IndentationSource, MixturePreset,
    PAPER_GRID, PipelineConfig, PorousScheme, SpecimenScale, SupportKind,
};
use mesodem_outputs::{
    FrameStore, OutputError, RunMeta, SeriesReplay, plan_series, write_ensemble_outputs,
    write_family_comparison, write_series,
};
use mesodem_runner::{
    LedgerFolder, ResumeMode, RunnerError, for_stdout, preflight, read_mixture, run_ensemble,
    run_ensemble_decomposed, run_mixtures_decomposed_in, run_mixtures_in, thread_count, world,
};

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Family {
    /// The admissible family of the indentation inversion.
    Inversion,
    /// The paper's published (c, φ) ranges (c 100–200 MPa; φ 10–20° / 23–27°).
    Paper,
    /// Both calibrations, one after the other, in `OUT/inversion` and `OUT/paper-family`, and
    /// the two side by side in `OUT/families.md`.
    Both,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Hardness {
    /// mesodem's reconstruction of the published fits (UNCONFIRMED; docs/indentation.md
    /// §"Hardness scaling constraints").
    Reconstruction,
    /// The table computed by mesodem limit analysis
    /// (`docs/indentation.md §"Hardness by limit analysis"`).
    LimitAnalysis,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Reading {
    /// σ = (P/2)L/(bd²), one punch's force: the reading the paper's numbers imply.
    OnePunch,
    /// σ = PL/(bd²), the total punch load (ASTM C1609).
    TotalLoad,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Scale {
    /// Half the paper's lengths, paste doubled (about 5 min on 2 cores).
    Standard,
    /// The paper's specimens (hours): calibrated at Standard scale first, each stage then
    /// started from the Standard solution (multi-fidelity; --single-fidelity turns it off).
    Paper,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Coarse {
    /// The quick test specimens.
    Quick,
    /// Half the paper's lengths, paste doubled.
    Standard,
}

/// Reproduce Yang et al. (2026) end to end.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Quick mode: the small test specimens, same pipeline (about 20 s on 2 cores).
    #[arg(long)]
    quick: bool,
    /// Specimen scale when not --quick.
    #[arg(long, value_enum, default_value = "standard")]
    scale: Scale,
    /// Output folder.
    #[arg(long, default_value = "paper-output")]
    out: PathBuf,
    /// Seed of the genesis and the synthetic indentation grid.
    #[arg(long, default_value_t = 2026)]
    seed: u64,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// A folder of indentation curve files used for both mixtures instead of the synthetic grid.
    #[arg(long)]
    indentation: Option<PathBuf>,
    /// Run the paper's 20-run flexure grid (5 pairs × σt 5, 10, 15, 20 MPa) before the root
    /// finder (default: the root finder alone).
    #[arg(long)]
    paper_grid: bool,
    /// Which (c, φ) family the flexure and compression stages walk.
    #[arg(long, value_enum, default_value = "inversion")]
    family: Family,
    /// Hardness-scaling coefficients of the indentation inversion.
    #[arg(long, value_enum, default_value = "reconstruction")]
    hardness: Hardness,
    /// How the flexural target is read from the punch load.
    #[arg(long, value_enum, default_value = "one-punch")]
    flexural_reading: Reading,
    /// Mixture preset files (JSON or TOML) instead of the paper's two mixtures.
    #[arg(long = "mixture")]
    mixtures: Vec<PathBuf>,
    /// Frames of each VTK time series (vtk/*.pvd) of the calibrated flexure, compression and
    /// tension runs: every run keeps N to 2N frames in memory and the accepted ones are
    /// written; runs taken from a ledger (a resumed pipeline) are replayed with about N,
    /// except at --scale paper (see --replay-series); 0: no series.
    #[arg(long, default_value_t = 30)]
    frames: u64,
    /// With --scale paper: replay the calibrated runs taken from the ledger (or continued from
    /// a checkpoint) to write their VTK series, each a Paper-scale run of up to about 2
    /// core-hours. Without it their series are skipped, with a notice in the log and the
    /// report naming them; below the Paper scale they are always replayed.
    #[arg(long)]
    replay_series: bool,
    /// Genesis seeds of the ensemble (seed, seed + 2, …): mean ± sd of every calibrated
    /// quantity and prediction in report.md and summary.json; 1: the single-seed run.
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// No progress output (bars on a terminal, one line per stage and run otherwise).
    #[arg(long)]
    quiet: bool,
    /// With --scale paper: calibrate every stage at the paper's scale from its own bracket,
    /// without first calibrating at Standard scale (the multi-fidelity default).
    #[arg(long, conflicts_with = "coarse")]
    single_fidelity: bool,
    /// Multi-fidelity at any scale: calibrate at this coarser scale first and start each
    /// stage from its solution (default: standard for --scale paper, none otherwise).
    #[arg(long, value_enum)]
    coarse: Option<Coarse>,
    /// Also run the tests beyond the paper at the calibrated strengths: the Brazilian splitting
    /// of the prism's largest disk, reported beside the direct tension, and the confined
    /// (biaxial) compression of the prism at σ3 = 0, 10, 20, 40 MPa with its Mohr–Coulomb and
    /// Hoek–Brown envelopes, the direct tension into the softening branch (to 5 % of the peak)
    /// with its fracture energy G_F, and the compression under the lateral-strain-rate servo
    /// into the post-peak; each writes its curves CSV, figures and final VTK set
    /// (docs/guide.md §4).
    #[arg(long)]
    lab_tests: bool,
    /// Seat the flexure beam on a pin and a roller, the lab's rig, instead of two frictional
    /// circles (docs/validation.md, "The flexure rig"); with --support-friction 0 the roller
    /// and the punches are frictionless.
    #[arg(long)]
    pin_and_roller: bool,
    /// Coulomb friction of the flexure supports and punches and of the Brazilian platens
    /// (default 0.5; below 0.5 a beam on frictional circles may not balance without
    /// --pin-and-roller).
    #[arg(long, value_name = "MU")]
    support_friction: Option<f64>,
    /// Continue the run whose output folder is DIR (instead of --out) from its finished
    /// stages and runs; refused if any input changed.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    resume: Option<PathBuf>,
    /// Each DEM run on a scene decomposed over this many ranks (`mpirun -np R` with R a
    /// multiple of it: R / N pipelines at a time; without MPI, N in-process ranks a run). The
    /// results are the same bits for every N and R; without the option the runs are plain
    /// scenes, whose figures differ from the decomposed ones by rounding. Turns the VTK series
    /// off; refuses --lab-tests.
    #[arg(long, value_name = "N", conflicts_with = "lab_tests")]
    ranks_per_run: Option<usize>,
}

#[derive(Debug, thiserror::Error)]
enum Error {
    #[error(transparent)]
    Runner(#[from] RunnerError),
    #[error("cannot start the thread pool: {0}")]
    Threads(String),
    #[error(
        "--resume needs one genesis seed (--seeds 1) in one process, got {seeds} seeds on \
         {ranks} ranks: ensembles are not resumable yet"
    )]
    NotResumable { seeds: usize, ranks: usize },
}

impl From<OutputError> for Error {
    fn from(e: OutputError) -> Self {
        Self::Runner(e.into())
    }
}

fn run() -> Result<(), Error> {
    let args = Args::parse();
    let start = Instant::now();
    let threads = thread_count(args.threads)?;
    let world = world()?;
    let (rank, ranks) = (world.rank(), world.ranks());
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .map_err(|e| Error::Threads(e.to_string()))?;
    let scale = match (args.quick, args.scale) {
        (true, _) => SpecimenScale::Quick,
        (false, Scale::Standard) => SpecimenScale::Standard,
        (false, Scale::Paper) => SpecimenScale::Paper,
    };
    let mut config = PipelineConfig::paper(scale, args.seed);
    config.lab_tests = args.lab_tests;
    if args.pin_and_roller {
        config.supports = SupportKind::PinAndRoller;
    }
    config.support_friction = args.support_friction;
    config.decomposed = args.ranks_per_run.is_some();
    config.coarse = match (args.coarse, scale) {
        (Some(Coarse::Quick), _) => Some(SpecimenScale::Quick),
        (Some(Coarse::Standard), _) => Some(SpecimenScale::Standard),
        (None, SpecimenScale::Paper) if !args.single_fidelity => Some(SpecimenScale::Standard),
        (None, _) => None,
    };
    config.indentation = args.indentation.clone().map(IndentationSource::Folder);
    if args.paper_grid {
        config.flexure.grid_tensile_strengths = PAPER_GRID.to_vec();
    }
    if let Hardness::LimitAnalysis = args.hardness {
        config.indentation_params.coefficients =
            HardnessCoefficients::limit_analysis(PorousScheme::SelfConsistent);
    }
    config.flexural_reading = match args.flexural_reading {
        Reading::OnePunch => FlexuralReading::OnePunch,
        Reading::TotalLoad => FlexuralReading::TotalLoad,
    };
    let presets = if args.mixtures.is_empty() {
        MixturePreset::paper_mixtures()
    } else {
        args.mixtures
            .iter()
            .map(|p| read_mixture(p))
            .collect::<Result<Vec<_>, _>>()?
    };
    let (out, mode) = match &args.resume {
        Some(dir) => (dir.clone(), ResumeMode::Continue),
        None => (args.out.clone(), ResumeMode::Fresh),
    };
    let families: Vec<(FamilySource, PathBuf)> = match args.family {
        Family::Inversion => vec![(FamilySource::Inversion, out.clone())],
        Family::Paper => vec![(FamilySource::Paper, out.clone())],
        Family::Both => vec![
            (FamilySource::Inversion, out.join("inversion")),
            (FamilySource::Paper, out.join("paper-family")),
        ],
    };
    // one seed in one process keeps the ledger; ensembles and ranks run without it
    let ledgered = args.seeds == 1 && ranks == 1;
    if args.resume.is_some() && !ledgered {
        return Err(Error::NotResumable {
            seeds: args.seeds,
            ranks,
        });
    }
    if rank == 0 {
        for (family, dir) in &families {
            config.family = *family;
            preflight(&presets, &config, dir)?;
        }
        println!(
            "mesodem paper pipeline: {} mixture(s) × {} seed(s), {scale:?} specimens, seed {}, {threads} thread(s) × {ranks} rank(s)",
            presets.len(),
            args.seeds,
            args.seed
        );
    }
    // frames of decomposed runs are not recorded yet, and the series' replays are plain runs
    let frames_per_series = match args.ranks_per_run {
        Some(_) => 0,
        None => args.frames,
    };
    if let (Some(n), 0) = (args.ranks_per_run, rank) {
        let groups = if ranks > 1 { ranks / n.max(1) } else { 1 };
        println!(
            "--ranks-per-run {n}: every DEM run decomposed over {n} rank(s), {groups} run group(s); no trajectory reuse{}",
            if args.frames > 0 {
                "; no VTK series (--frames is off: frames of decomposed runs are not recorded yet)"
            } else {
                ""
            }
        );
    }
    let progress = for_stdout(args.quiet || rank != 0);
    let mut files = Vec::new();
    let mut all = Vec::new();
    for (family, dir) in &families {
        config.family = *family;
        let frames = FrameStore::per_mixture(presets.len(), frames_per_series);
        let (results, summary) = if ledgered {
            let folder = LedgerFolder::open(dir, &presets, &config, mode)?;
            let r = match args.ranks_per_run {
                Some(n) => run_mixtures_decomposed_in(&presets, &config, &*progress, &folder, n)?,
                None => run_mixtures_in(&presets, &config, progress.as_ref(), &folder, &frames)?,
            };
            (r, None)
        } else {
            let ensemble = match args.ranks_per_run {
                Some(n) => run_ensemble_decomposed(
                    &presets,
                    &config,
                    args.seeds,
                    n,
                    world.as_ref(),
                    progress.as_ref(),
                )?,
                None => run_ensemble(
                    &presets,
                    &config,
                    args.seeds,
                    &frames,
                    world.as_ref(),
                    progress.as_ref(),
                )?,
            };
            let Some(ensemble) = ensemble else {
                continue; // not rank 0: rank 0 writes the outputs
            };
            (ensemble.calibrations, ensemble.summary)
        };
        // at Paper scale the series of runs read back from the ledger are not replayed unless
        // asked: say which, in the log and the report, before the report is written
        let replay = SeriesReplay::for_scale(scale, args.replay_series);
        let notice = (frames_per_series > 0)
            .then(|| plan_series(&results, &frames, replay).notice())
            .flatten();
        if let Some(n) = &notice {
            println!("{n}");
        }
        let meta = RunMeta {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            threads,
            ranks,
            wall_seconds: start.elapsed().as_secs_f64(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            notes: notice.into_iter().collect(),
        };
        let e = summary.as_ref();
        files.extend(write_ensemble_outputs(dir, &results, e, &meta)?);
        for m in e.iter().flat_map(|e| &e.mixtures) {
            println!("{}", m.headline());
        }
        if frames_per_series > 0 {
            files.extend(write_series(
                dir,
                &results,
                &frames,
                frames_per_series,
                replay,
                progress.as_ref(),
            )?);
        }
        all.push(results);
    }
    if rank != 0 {
        return Ok(());
    }
    if let [inversion, paper] = all.as_slice() {
        let inv: Vec<_> = inversion.iter().map(|r| r.summary.clone()).collect();
        let pap: Vec<_> = paper.iter().map(|r| r.summary.clone()).collect();
        files.push(write_family_comparison(&out, &inv, &pap)?);
    }
    for r in all.iter().flatten() {
        let s = &r.summary;
        let t = &s.preset.targets;
        println!(
            "{:<12} {:<9} σt {:6.2} MPa  c {:6.1} MPa  φ {:5.2}°  | flexure {:6.2} (target {:.1})  compression {:6.1} (target {:.0})  tension {:5.2} MPa at {:.4} %",
            s.preset.name,
            format!("{:?}", s.family),
            s.calibrated.tensile_strength / 1e6,
            s.calibrated.cohesion / 1e6,
            s.calibrated.friction_angle.to_degrees(),
            s.flexural_reading.read(s.flexural_strength) / 1e6,
            t.flexural_strength / 1e6,
            s.compression.peak_stress / 1e6,
            t.compressive_strength / 1e6,
            s.tension.peak_stress / 1e6,
            100.0 * s.tension.peak_strain
        );
    }
    println!(
        "{} files in {} ({:.1} s)",
        files.len(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
