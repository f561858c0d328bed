//! Compression on a decomposed scene over MPI ranks (feature `mpi`;
//! [`mesodem_protocols::run_compression_decomposed`]): the quick genesis prism of the paper's
//! mixture loaded to breaking between its platens on the ranks `mpirun` starts, summarised by
//! a digest of the serialized `CompressionResult` (postcard bytes). The digest is the same for
//! any rank count, and the same as the in-process ranks' (`--thread-ranks R`, no MPI).
//!
//! ```text
//! cargo build --release -p mesodem-protocols --features mpi --example decomposed_compression_mpi
//! mpirun --allow-run-as-root -np 3 target/release/examples/decomposed_compression_mpi [--steps N]
//! target/release/examples/decomposed_compression_mpi --thread-ranks 2 [--steps N]
//! ```
//!
//! (`--allow-run-as-root` only as root.) Rank 0 prints the rank count, the steps, the breaks,
//! the peak and the digest (FNV-1a, 64 bits, over the result's bytes).

use mesodem_contact::{FlatJoint, FlatJointParams, FlatJointedMaterial};
use mesodem_packing::{GeneratedSpecimen, GenesisParams, Geometry, Paste, paper_mixture, presets};
use mesodem_protocols::{CompressionConfig, RunConfig, run_compression_decomposed};
use mesodem_scene::RankComm;
use mesodem_scene::decomposition::launch::{RankProgram, fnv1a, launch, rank_args};

type Error = mesodem_scene::decomposition::launch::LaunchError;

/// The quick genesis prism of M20L30 (paste median doubled, the calibration's quick scale),
/// seed 5, and its material with σt = 15 MPa, c = 100 MPa, φ = 0.35 rad.
fn specimen() -> Result<(GeneratedSpecimen, FlatJointedMaterial), Error> {
    let mix = paper_mixture(Paste::M20L30, 2.0 * presets::PASTE_MEDIAN)?;
    let prism = mesodem_packing::generate(&GenesisParams::paper(Geometry::QUICK_PRISM, mix, 5)?)?;
    let base = prism.provenance.law;
    let joint = FlatJoint::new(FlatJointParams {
        tensile_strength: 15e6,
        cohesion: 100e6,
        friction_angle: 0.35,
        ..*base.joint.params()
    })?;
    Ok((prism, FlatJointedMaterial { joint, ..base }))
}

/// The compression of a specimen, `steps` steps at most.
struct Run {
    prism: GeneratedSpecimen,
    law: FlatJointedMaterial,
    steps: u64,
}

impl RankProgram for Run {
    /// Runs the compression on `comm`'s ranks; rank 0's summary line.
    fn run_on<C: RankComm>(&self, comm: C) -> Result<Option<String>, Error> {
        let Run { prism, law, steps } = self;
        let (law, steps) = (*law, *steps);
        let rank = comm.rank();
        let ranks = comm.ranks();
        let cfg = CompressionConfig {
            platen_velocity: 0.5,
            ramp_time: 2e-6,
            run: RunConfig {
                max_steps: steps,
                sample_every: 50,
                ..RunConfig::default()
            },
            ..CompressionConfig::default()
        };
        let r = run_compression_decomposed(prism, law, law.linear, &cfg, comm)?;
        let digest = fnv1a(postcard::to_stdvec(&r)?);
        let m = &r.measurements;
        Ok((rank == 0).then(|| {
            format!(
                "{ranks} rank(s), {} particles, {} steps: {} breaks, peak {:.4e} Pa, digest {digest:016x}",
                prism.particles.len(),
                m.steps,
                m.cracks.len(),
                m.peak.map_or(f64::NAN, |p| p.stress),
            )
        }))
    }
}

fn run() -> Result<(), Error> {
    let (steps, thread_ranks) = rank_args(3000)?;
    let (prism, law) = specimen()?;
    launch(&Run { prism, law, steps }, thread_ranks)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
