//! Work–precision study of the three protocols (Yang et al. 2026, mixture M20L30): a converged
//! reference, then time-step safety, loading velocity, damping, flat-joint elements N_r and
//! particle size swept one at a time; CSV, SVG, recommended defaults and error bands (JSON).
//! Specimens: the quick genesis presets (prisms 4 × 8 mm, beam 9 × 2 mm), floaters and islands
//! removed (largest joint-connected cluster); the beam's supports and punches have Coulomb
//! friction 0.5, as the calibration's rig.
//!
//! `cargo run --release --example work_precision` (quick study, minutes on 2 cores);
//! `--quick` smoke run; `--full` the fuller study; `--out DIR` (default target/work_precision);
//! `--bands FILE` also writes the error bands as the study crate's data file
//! (`crates/study/data/quick_study_bands.json`, docs/performance.md). Built with
//! `--features mpi`, `mpirun -np N target/release/examples/work_precision …` spreads the runs
//! over N ranks (rank 0 writes); the results are those of one process, wall times aside.

use std::path::PathBuf;
use std::sync::{Mutex, PoisonError};

use clap::Parser;
use mesodem_runner::{RunnerError, run_sweep_jobs, world};
use mesodem_study::*;

/// Work–precision study of flexure, compression and tension (M20L30).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// Smoke run: coarse reference, few values, no resolution sweep.
    #[arg(long)]
    quick: bool,
    /// Fuller study: finer reference, wider sweeps (hours on 2 cores).
    #[arg(long, conflicts_with = "quick")]
    full: bool,
    /// Output folder.
    #[arg(long, default_value = "target/work_precision")]
    out: PathBuf,
    /// Protocols, comma-separated.
    #[arg(long, default_value = "tension,compression,flexure")]
    protocols: String,
    /// Also write the error bands to FILE, in the study crate's data-file form.
    #[arg(long, value_name = "FILE")]
    bands: Option<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
enum Error {
    #[error(transparent)]
    Protocol(#[from] mesodem_protocols::ProtocolError),
    #[error(transparent)]
    Runner(#[from] RunnerError),
    #[error("{0}")]
    Other(String),
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Error> {
    let args = Args::parse();
    let exec = world()?;
    let level = match (args.quick, args.full) {
        (true, _) => StudyLevel::Smoke,
        (_, true) => StudyLevel::Full,
        _ => StudyLevel::Quick,
    };
    if exec.rank() == 0 {
        std::fs::create_dir_all(&args.out).map_err(|e| Error::Other(e.to_string()))?;
    }
    let (mut names, mut sweeps, mut caches) = (Vec::new(), Vec::new(), Vec::new());
    for name in args.protocols.split(',') {
        let (shape, test) =
            quick_test(name).ok_or_else(|| Error::Other(format!("unknown protocol `{name}`")))?;
        names.push(name.to_owned());
        sweeps.push(Sweep::standard(test, level));
        caches.push(Mutex::new(SpecimenCache::new(shape)));
    }
    let mut results: Vec<SweepResults> = sweeps
        .iter()
        .map(|s| SweepResults::new(s.test.protocol()))
        .collect();
    // every protocol's sweep as one job list (then the recommended settings of each), its
    // specimens made on first use on each rank
    let plan = |jobs: Vec<Vec<SweepJob>>| -> Vec<(usize, SweepJob)> {
        let jobs = jobs.into_iter().enumerate();
        jobs.flat_map(|(i, js)| js.into_iter().map(move |j| (i, j)))
            .collect()
    };
    let case = |i: usize, s: &KnobValues| {
        let mut cache = caches[i].lock().unwrap_or_else(PoisonError::into_inner);
        cache.case(s, |scale, n| eprintln!("  scale {scale}: {n} particles"))
    };
    let rank = exec.rank();
    let observe = |r: &SweepRow| eprintln!("[rank {rank}] {r}");
    let run = |sweeps: &[Sweep], results: &mut [SweepResults], jobs: Vec<(usize, SweepJob)>| {
        let refs: Vec<&Sweep> = sweeps.iter().collect();
        run_sweep_jobs(exec.as_ref(), &refs, &jobs, case, observe, results)
    };
    run(
        &sweeps,
        &mut results,
        plan(sweeps.iter().map(Sweep::jobs).collect()),
    )?;
    let (mut recs, mut stricts) = (Vec::new(), Vec::new());
    for (sweep, results) in sweeps.iter_mut().zip(&results) {
        let strict = recommend(results, Tolerance::default());
        let tolerance = Tolerance {
            noise_floor: results.noise_floor().unwrap_or(0.0),
            ..Tolerance::default()
        };
        let rec = recommend(results, tolerance);
        // damping and N_r are model choices (Table 4; strengths calibrated at N_r = 2): kept
        let paper = KnobValues {
            particle_scale: 2.0,
            ..KnobValues::PAPER
        };
        sweep.extra = recommended_extras(paper, &rec, &strict);
        recs.push(rec);
        stricts.push(strict);
    }
    let extras = plan(sweeps.iter().map(|s| extra_jobs(&s.extra)).collect());
    run(&sweeps, &mut results, extras)?;
    if exec.rank() != 0 {
        return Ok(());
    }
    for (((name, results), rec), strict) in names.iter().zip(&mut results).zip(&recs).zip(&stricts)
    {
        results.load_average[1] = load_average();
        for row in &results.rows {
            println!("{row}");
        }
        for (label, value, why) in &results.skipped {
            println!("{name}: {label} = {value} skipped: {why}");
        }
        let stem = args.out.join(name);
        write_csv(&stem.with_extension("csv"), &results.rows)?;
        write_svg(&stem.with_extension("svg"), results)?;
        println!(
            "{name}: noise floor {:.2e}; load average {:?}",
            results.noise_floor().unwrap_or(0.0),
            results.load_average
        );
        for (r, s) in rec.iter().zip(strict) {
            println!(
                "{name}: {} = {} (work ×{:.3}, headline {:.2e}, peak {:.2e}); strict 2 %/1 %: {}",
                r.knob.name(),
                r.value,
                r.work_ratio,
                r.headline_error,
                r.peak_stress_error,
                s.value
            );
        }
    }
    let source = format!(
        "cargo run --release --example work_precision ({level:?} study, {} rank(s), load \
         average {:?}): quick genesis prisms and beam (seed 7, M20L30, paste median doubled, \
         largest joint cluster; beam supports mu = 0.5)",
        exec.ranks(),
        results.first().map(|r| r.load_average)
    );
    let bands = ErrorBands::from_results(&results, &source);
    let recs: Vec<Recommendation> = recs.into_iter().flatten().collect();
    let write = |path: &std::path::Path, text: String| {
        mesodem_core::write_atomic(path, text.as_bytes())
            .map_err(|e| Error::Other(format!("{}: {e}", path.display())))
    };
    write(
        &args.out.join("error_bands.json"),
        serde_json::to_string_pretty(&(&bands, &recs)).map_err(|e| Error::Other(e.to_string()))?,
    )?;
    if let Some(path) = &args.bands {
        write(
            path,
            serde_json::to_string_pretty(&bands).map_err(|e| Error::Other(e.to_string()))? + "\n",
        )?;
        println!("wrote {}", path.display());
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
