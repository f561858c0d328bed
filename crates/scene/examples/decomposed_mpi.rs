//! The decomposed scene over MPI ranks (feature `mpi`): a bonded lattice compressed between two
//! platens, stepped on the ranks `mpirun` starts, summarised by a digest of every particle's
//! bits and of the platen reactions of every step. The digest is the same for any rank count,
//! on slabs (the default) or on Pₓ × P_y cells (`--cells PxXPy`, Pₓ · P_y ranks), and the same
//! as the in-process ranks' (`--thread-ranks R`, no MPI).
//!
//! ```text
//! cargo build --release -p mesodem-scene --features mpi --example decomposed_mpi
//! mpirun --allow-run-as-root -np 3 target/release/examples/decomposed_mpi [--steps N]
//! mpirun --allow-run-as-root -np 4 target/release/examples/decomposed_mpi --cells 2x2
//! target/release/examples/decomposed_mpi --thread-ranks 2 [--steps N]
//! target/release/examples/decomposed_mpi --thread-ranks 4 --cells 2x2
//! ```
//!
//! (`--allow-run-as-root` only as root.) Rank 0 prints the rank count, the breaks and the
//! digest (FNV-1a over the postcard bytes of the gathered particles, in global-id order, with
//! every f64 verbatim: positions, velocities, rotations, spins, forces, torques and the fixed
//! properties; then the two platens' force and moment per step).

use mesodem_contact::{FlatJointedMaterial, LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::{Vec2, WallId};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::decomposition::launch::{RankProgram, fnv1a, launch, rank_args};
use mesodem_scene::{DecomposedScene, RankComm, Scene, WallSet};
use shared::{assembly, material};

mod shared;

type Error = mesodem_scene::decomposition::launch::LaunchError;
type Prism = Scene<FlatJointedMaterial, WallSet<LinearLaw>>;

/// 2,000 bonded disks, agitated, between platens closing at 2 m/s each.
fn prism() -> Result<Prism, Error> {
    let mut p = assembly(2_000);
    for (k, v) in p.velocity.iter_mut().enumerate() {
        // a stronger agitation than the benchmark's, so that joints break
        *v *= 2000.0 * (1.0 + (k % 7) as f64);
    }
    let (lo, hi) = p
        .position
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x.y), b.max(x.y)));
    let r = 1e-3;
    let law = LinearLaw::new(LinearParams::new(
        LinearStiffness::Constant {
            normal: 3e10,
            shear: 1e10,
        },
        0.0,
        0.0,
    )?)?;
    let mut walls = WallSet::new(law);
    let bottom = walls.add_segment(Vec2::new(-1.0, lo - r), Vec2::new(1.0, lo - r))?;
    let top = walls.add_segment(Vec2::new(-1.0, hi + r), Vec2::new(1.0, hi + r))?;
    walls.set_velocity(bottom, Vec2::new(0.0, 2.0))?;
    walls.set_velocity(top, Vec2::new(0.0, -2.0))?;
    let mut s = Scene::builder(p, material()?)
        .walls(walls)
        .integrator(IntegratorParams::new().with_damping(0.1)?)
        .build()?;
    s.install_bonds_within(1e-9)?;
    let dt = s.stable_time_step(&Default::default())?;
    s.set_time_step(dt)?;
    Ok(s)
}

/// The prism stepped `steps` times.
struct Run {
    prism: Prism,
    steps: u64,
}

impl RankProgram for Run {
    /// Steps the prism on `comm`'s ranks; rank 0's summary line.
    fn run_on<C: RankComm>(&self, comm: C) -> Result<Option<String>, Error> {
        let steps = self.steps;
        let mut d = DecomposedScene::new(&self.prism, comm)?;
        let mut reactions = Vec::new();
        for _ in 0..steps {
            d.step()?;
            for w in [WallId(0), WallId(1)] {
                let (f, m) = d.walls().reaction(w).unwrap_or_default();
                reactions.extend([f.x, f.y, m]);
            }
        }
        let p = d.gather_particles()?;
        let cracks = d.gather_cracks()?;
        let across = cracks.iter().filter(|c| c.ranks.0 != c.ranks.1).count();
        // every particle's bits (postcard writes each f64 verbatim) and the reactions' bits
        let digest = fnv1a(postcard::to_stdvec(&(&p, &reactions))?);
        Ok((d.rank() == 0).then(|| {
            format!(
                "{} rank(s), {} particles, {steps} steps: {} breaks ({across} across faces), digest {digest:016x}",
                d.ranks(),
                p.len(),
                cracks.len()
            )
        }))
    }
}

fn run() -> Result<(), Error> {
    let args = rank_args(600)?;
    launch(
        &Run {
            prism: prism()?,
            steps: args.steps,
        },
        args.thread_ranks,
        args.cells,
    )
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
