//! Forward check against the paper's PFC2D model (docs/validation.md, "Forward check"): the
//! paper's calibrated strengths on mesodem's specimens, after the deformability stage, for
//! several genesis seeds; prints a Markdown table per mixture and writes the rows as JSON.
//!
//! Usage: `cargo run --release --example forward_check -- [--scale quick|standard|paper]
//! [--seeds 5,7,11] [--mixture M20L30|F17.5M7.5L5|both] [--protocols flexure,compression,tension]
//! [--no-deformability] [--out FILE] [--checkpoint-dir DIR [--checkpoint-every STEPS]]
//! [--installation-gap RATIO] [--residual-friction MU] [--elements N] [--interface-strength F]
//! [--support-friction MU] [--pin-and-roller] [--ranks-per-run N] [--run-threads N]`. The gap,
//! the residual friction, N_r, the paste–aggregate (ITZ) strength factor, the supports'
//! friction and the pin-and-roller seating are probes of modelling choices (docs/validation.md,
//! "Modelling choices"); a checkpoint folder is per probe. `--run-threads N` steps each DEM run
//! on N worker threads (the rows are the same bits; one Paper-scale run then uses N cores).
//!
//! With `--ranks-per-run N` every DEM run steps on a scene decomposed over N ranks: under
//! `mpirun -np R` (feature `mpi`, R a multiple of N) the ranks form R / N run groups that take
//! the (mixture, seed) runs in turn, and rank 0 prints and writes the rows; without MPI each
//! run steps on N in-process ranks (docs/guide.md, "One run over several ranks").
//!
//! With `--checkpoint-dir` every loading stage writes a checkpoint there every
//! `--checkpoint-every` steps (one file per mixture, seed and test) and a later call with the
//! same flags continues from it: the specimens are regenerated bitwise from their seeds and
//! the result is bitwise that of an uninterrupted run (`mesodem_protocols::checkpoint`).

use std::path::PathBuf;

use clap::{Parser, ValueEnum};
use mesodem_calibration::{
    CalibrationError, Checkpoints, DeformabilityParams, ForwardOptions, MixturePreset,
    SpecimenScale, forward_run, forward_table,
};
use mesodem_packing::InstallationGap;
use mesodem_protocols::Protocol;
use mesodem_runner::{RunnerError, distribute_decomposed};
use mesodem_scene::RankComm;
use rayon::prelude::*;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Test {
    Flexure,
    Compression,
    Tension,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Scale {
    Quick,
    Standard,
    Paper,
}

/// The paper's strengths on mesodem's specimens, several seeds.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Specimen scale.
    #[arg(long, value_enum, default_value = "standard")]
    scale: Scale,
    /// Genesis seeds (comma-separated), run in parallel.
    #[arg(long, value_delimiter = ',', default_value = "5,7,11")]
    seeds: Vec<u64>,
    /// M20L30, F17.5M7.5L5 or both.
    #[arg(long, default_value = "both")]
    mixture: String,
    /// Keep the affine estimate of the contact moduli (no deformability stage).
    #[arg(long)]
    no_deformability: bool,
    /// Tests to run (comma-separated; the others are reported as not run).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "flexure,compression,tension"
    )]
    protocols: Vec<Test>,
    /// JSON file for the rows.
    #[arg(long, default_value = "forward-check.json")]
    out: PathBuf,
    /// Folder for checkpoints of the loading stages (resumed from when present).
    #[arg(long)]
    checkpoint_dir: Option<PathBuf>,
    /// Steps between two checkpoints of a loading stage.
    #[arg(long, default_value_t = 100_000)]
    checkpoint_every: u64,
    /// Probe: installation gap g_i as a fraction of the paste's number-median diameter
    /// (default: the preset's, 0.2).
    #[arg(long)]
    installation_gap: Option<f64>,
    /// Probe: residual friction coefficient μ of unbonded elements (default: the preset's, 0).
    #[arg(long)]
    residual_friction: Option<f64>,
    /// Probe: elements N_r along each flat joint, 1 to 8 (default: PFC2D's 2).
    #[arg(long)]
    elements: Option<usize>,
    /// Probe: interface (ITZ) strength factor β of the paste–aggregate joints, their σ_t and c
    /// β times the paper's (default: the paper's 1, every phase pair the same strengths).
    #[arg(long)]
    interface_strength: Option<f64>,
    /// Probe: Coulomb friction of the flexure supports and punches (default: 0.5).
    #[arg(long)]
    support_friction: Option<f64>,
    /// Probe: seat the flexure beam on a pin and a roller (the left support's disk held
    /// horizontally) instead of two frictional supports; `--support-friction` sets the walls'
    /// μ (0: a frictionless roller).
    #[arg(long)]
    pin_and_roller: bool,
    /// Each DEM run on a scene decomposed over this many ranks (`mpirun -np R` with R a
    /// multiple of it: R / N runs at a time; without MPI, N in-process ranks). The rows are the
    /// same bits for every N and R, wall times aside; without the option the runs are plain
    /// scenes, whose figures differ from the decomposed ones by rounding.
    #[arg(long)]
    ranks_per_run: Option<usize>,
    /// Worker threads of each DEM run's step (default 1, the pipeline's); the rows are the
    /// same bits for every count, wall times aside. With one mixture and one seed it puts a
    /// single Paper-scale run on every core.
    #[arg(long)]
    run_threads: Option<usize>,
}

fn run() -> Result<(), RunnerError> {
    let a = Args::parse();
    let scale = match a.scale {
        Scale::Quick => SpecimenScale::Quick,
        Scale::Standard => SpecimenScale::Standard,
        Scale::Paper => SpecimenScale::Paper,
    };
    let presets: Vec<MixturePreset> = MixturePreset::paper_mixtures()
        .into_iter()
        .filter(|p| a.mixture == "both" || p.name == a.mixture)
        .map(|mut p| {
            if let Some(ratio) = a.installation_gap {
                p = p.with_installation_gap(InstallationGap::of_paste_median(ratio))?;
            }
            if let Some(mu) = a.residual_friction {
                p = p.with_residual_friction(mu)?;
            }
            if let Some(n) = a.elements {
                p = p.with_joint_elements(n)?;
            }
            if let Some(beta) = a.interface_strength {
                p = p.with_interface_strength(beta)?;
            }
            p.validate()?;
            Ok(p)
        })
        .collect::<Result<_, CalibrationError>>()?;
    let protocols: Vec<Protocol> = a
        .protocols
        .iter()
        .map(|t| match t {
            Test::Flexure => Protocol::Flexure,
            Test::Compression => Protocol::Compression,
            Test::Tension => Protocol::Tension,
        })
        .collect();
    let deform = (!a.no_deformability).then(DeformabilityParams::default);
    if let Some(dir) = &a.checkpoint_dir {
        std::fs::create_dir_all(dir).map_err(|e| RunnerError::output(dir, e))?;
    }
    let jobs: Vec<(&MixturePreset, u64)> = presets
        .iter()
        .flat_map(|p| a.seeds.iter().map(move |&s| (p, s)))
        .collect();
    let checkpoints = a.checkpoint_dir.as_ref().map(|dir| Checkpoints {
        dir: dir.clone(),
        every_steps: a.checkpoint_every,
    });
    let options = ForwardOptions {
        deformability: deform.as_ref(),
        protocols: &protocols,
        checkpoints: checkpoints.as_ref(),
        support_friction: a.support_friction,
        pin_and_roller: a.pin_and_roller,
        run_threads: a.run_threads,
    };
    let run = |(p, s): (&MixturePreset, u64), comm: Option<&mut dyn RankComm>| {
        forward_run(p, scale, s, &options, comm)
    };
    let rows = match a.ranks_per_run {
        None => jobs
            .par_iter()
            .map(|&job| run(job, None))
            .collect::<Result<Vec<_>, _>>()?,
        Some(n) => {
            let world = mesodem_runner::world()?;
            let labels: Vec<String> = jobs
                .iter()
                .map(|(p, s)| format!("{} seed {s}", p.name))
                .collect();
            let rows = distribute_decomposed(&*world, n, &labels, |j, comm| {
                Ok(run(jobs[j], Some(comm))?)
            })?;
            // rank 0 writes; the others are done
            let Some(rows) = rows else { return Ok(()) };
            rows
        }
    };
    for p in &presets {
        let mine: Vec<_> = rows
            .iter()
            .filter(|r| r.mixture == p.name)
            .cloned()
            .collect();
        println!("{}", forward_table(p, &mine));
    }
    Ok(mesodem_outputs::write_json(&a.out, &rows)?)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
