//! Compression and flexure on a decomposed scene over MPI ranks (feature `mpi`;
//! [`mesodem_protocols::run_compression_decomposed`],
//! [`mesodem_protocols::run_flexure_decomposed`]): the quick genesis prism of the paper's
//! mixture loaded to breaking between its platens, then the quick genesis beam seated on its
//! supports and broken under its punches, on the ranks `mpirun` starts. Each run is
//! summarised by a digest of its result and its final global state without the partition's
//! bookkeeping (postcard bytes of the `DecomposedRun`'s result and
//! `state.partition_free()`: particles, joint states, walls, ledger, breaks). The digests are
//! the same for any rank count, on slabs (the default) or on Pₓ × P_y cells (`--cells PxXPy`,
//! Pₓ · P_y ranks), and the same as the in-process ranks' (`--thread-ranks R`, no MPI).
//!
//! ```text
//! cargo build --release -p mesodem-protocols --features mpi --example decomposed_protocols_mpi
//! mpirun --allow-run-as-root -np 3 target/release/examples/decomposed_protocols_mpi [--steps N]
//! mpirun --allow-run-as-root -np 4 target/release/examples/decomposed_protocols_mpi --cells 2x2
//! target/release/examples/decomposed_protocols_mpi --thread-ranks 2 [--steps N]
//! target/release/examples/decomposed_protocols_mpi --thread-ranks 4 --cells 2x2
//! ```
//!
//! (`--allow-run-as-root` only as root.) Rank 0 prints one line per test: the rank count, the
//! steps, the breaks, the peak and the digest (FNV-1a, 64 bits, over the run's bytes).

use mesodem_contact::{FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw};
use mesodem_packing::{GeneratedSpecimen, GenesisParams, Geometry, Paste, paper_mixture, presets};
use mesodem_protocols::{
    CompressionConfig, DecomposedRun, FlexureConfig, Measurements, RunConfig,
    run_compression_decomposed, run_flexure_decomposed,
};
use mesodem_scene::RankComm;
use mesodem_scene::decomposition::DecomposedState;
use mesodem_scene::decomposition::launch::{RankProgram, fnv1a, launch, rank_args};
use serde::Serialize;

type Error = mesodem_scene::decomposition::launch::LaunchError;

/// A quick genesis specimen of M20L30 (paste median doubled, the calibration's quick scale)
/// on `geometry`, seed `seed`, and its material with σt, c (Pa) and φ = 0.35 rad.
fn specimen(
    geometry: Geometry,
    seed: u64,
    sigma_t: f64,
    cohesion: f64,
) -> Result<(GeneratedSpecimen, FlatJointedMaterial), Error> {
    let mix = paper_mixture(Paste::M20L30, 2.0 * presets::PASTE_MEDIAN)?;
    let s = mesodem_packing::generate(&GenesisParams::paper(
        geometry,
        mix,
        seed,
        mesodem_packing::DEFAULT_INSTALLATION_GAP,
    )?)?;
    let base = s.provenance.law;
    let joint = FlatJoint::new(FlatJointParams {
        tensile_strength: sigma_t,
        cohesion,
        friction_angle: 0.35,
        ..*base.joint.params()
    })?;
    Ok((s, FlatJointedMaterial { joint, ..base }))
}

/// The compression of the prism and the flexure of the beam, `steps` loading steps at most.
struct Run {
    prism: (GeneratedSpecimen, FlatJointedMaterial),
    beam: (GeneratedSpecimen, FlatJointedMaterial),
    steps: u64,
}

/// Rank 0's line for one test: its run `r` (measurements `m`) on `ranks` ranks of `s`, and
/// the digest of the result and the final state without the partition's bookkeeping.
fn line<R: Serialize, S, WS, WP, DP>(
    test: &str,
    ranks: usize,
    s: &GeneratedSpecimen,
    r: DecomposedRun<R, DecomposedState<S, WS, WP, DP>>,
    m: impl Fn(&R) -> &Measurements,
) -> Result<String, Error>
where
    DecomposedState<S, WS, WP, DP>: Serialize,
{
    let digest = fnv1a(postcard::to_stdvec(&(&r.result, r.state.partition_free()))?);
    let m = m(&r.result);
    Ok(format!(
        "{test}: {ranks} rank(s), {} particles, {} steps: {} breaks, peak {:.4e} Pa, digest {digest:016x}",
        s.particles.len(),
        m.steps,
        m.cracks.len(),
        m.peak.map_or(f64::NAN, |p| p.stress),
    ))
}

impl RankProgram for Run {
    /// Runs both tests in turn on `comm`'s ranks; rank 0's two lines.
    fn run_on<C: RankComm>(&self, mut comm: C) -> Result<Option<String>, Error> {
        let (rank, ranks) = (comm.rank(), comm.ranks());
        let run = RunConfig {
            max_steps: self.steps,
            sample_every: 50,
            ..RunConfig::default()
        };
        let (prism, law) = &self.prism;
        let cfg = CompressionConfig {
            platen_velocity: 0.5,
            ramp_time: 2e-6,
            run: run.clone(),
            ..CompressionConfig::default()
        };
        let r = run_compression_decomposed(prism, *law, law.linear, &cfg, &mut comm)?;
        let compression = line("compression", ranks, prism, r, |r| &r.measurements)?;
        let (beam, law) = &self.beam;
        let m = law.joint.params().materials;
        let cfg = FlexureConfig {
            punch_velocity: 0.5,
            seat_damping: Some(0.7),
            seat_tolerance: 1e-3,
            post_peak_fraction: 0.1,
            run,
            ..FlexureConfig::default()
                .scaled(Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width)
        };
        let supports = LinearLaw::deformability(m, 0.5)?;
        let r = run_flexure_decomposed(beam, *law, supports, &cfg, &mut comm)?;
        let flexure = line("flexure", ranks, beam, r, |r| &r.measurements)?;
        Ok((rank == 0).then(|| format!("{compression}\n{flexure}")))
    }
}

fn run() -> Result<(), Error> {
    let args = rank_args(3000)?;
    let run = Run {
        prism: specimen(Geometry::QUICK_PRISM, 5, 15e6, 100e6)?,
        beam: specimen(Geometry::QUICK_FLEXURE, 2, 5e6, 100e6)?,
        steps: args.steps,
    };
    launch(&run, args.thread_ranks, args.cells)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
