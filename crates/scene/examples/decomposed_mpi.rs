//! The decomposed scene over MPI ranks (feature `mpi`): a bonded lattice compressed between two
//! platens, stepped on the ranks `mpirun` starts, summarised by a digest of every particle's
//! bits and of the platen reactions of every step. The digest is the same for any rank count,
//! and the same as the in-process ranks' (`--thread-ranks R`, no MPI).
//!
//! ```text
//! cargo build --release -p mesodem-scene --features mpi --example decomposed_mpi
//! mpirun --allow-run-as-root -np 3 target/release/examples/decomposed_mpi [--steps N]
//! target/release/examples/decomposed_mpi --thread-ranks 2 [--steps N]
//! ```
//!
//! (`--allow-run-as-root` only as root.) Rank 0 prints the rank count, the breaks and the
//! digest (FNV-1a over positions, velocities, rotations, spins, forces and torques in global-id
//! order, then the two platens' force and moment per step).

use mesodem_contact::{FlatJointedMaterial, LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::{Vec2, WallId};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::decomposition::mpi::traits::Communicator;
use mesodem_scene::decomposition::{MpiComm, mpi};
use mesodem_scene::{DecomposedScene, RankComm, Scene, ThreadComm, WallSet};
use shared::{assembly, material};

mod shared;

type Error = Box<dyn std::error::Error>;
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

/// FNV-1a, 64 bits, over words.
fn fnv(words: impl Iterator<Item = u64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in words {
        for b in w.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Steps the prism on `comm`'s ranks; rank 0's summary line.
fn run_on<C: RankComm>(prism: &Prism, comm: C, steps: u64) -> Result<Option<String>, Error> {
    let mut d = DecomposedScene::new(prism, comm)?;
    let mut reactions = Vec::new();
    for _ in 0..steps {
        d.step()?;
        for w in [WallId(0), WallId(1)] {
            let (f, m) = d.walls().reaction(w).unwrap_or_default();
            reactions.extend([f.x, f.y, m].map(f64::to_bits));
        }
    }
    let p = d.gather_particles()?;
    let cracks = d.gather_cracks()?;
    let across = cracks.iter().filter(|c| c.ranks.0 != c.ranks.1).count();
    let words = (0..p.len())
        .flat_map(|i| {
            [
                p.position[i].x,
                p.position[i].y,
                p.velocity[i].x,
                p.velocity[i].y,
                p.rotation[i],
                p.spin[i],
                p.force[i].x,
                p.force[i].y,
                p.torque[i],
            ]
            .map(f64::to_bits)
        })
        .chain(reactions);
    let digest = fnv(words);
    Ok((d.rank() == 0).then(|| {
        format!(
            "{} rank(s), {} particles, {steps} steps: {} breaks ({across} across faces), digest {digest:016x}",
            d.ranks(),
            p.len(),
            cracks.len()
        )
    }))
}

fn run() -> Result<(), Error> {
    let mut steps = 600u64;
    let mut thread_ranks = None;
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--steps" => steps = value()?.parse()?,
            "--thread-ranks" => thread_ranks = Some(value()?.parse::<usize>()?),
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let prism = prism()?;
    if let Some(ranks) = thread_ranks {
        let lines = ThreadComm::run(ranks, |comm| {
            run_on(&prism, comm, steps).map_err(|e| e.to_string())
        })?;
        for line in lines {
            if let Some(l) = line? {
                println!("{l} (in-process ranks)");
            }
        }
        return Ok(());
    }
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .ok_or("MPI is already initialised")?;
    let world = universe.world();
    match run_on(&prism, MpiComm::new(&world), steps) {
        Ok(Some(line)) => println!("{line} (MPI)"),
        Ok(None) => {}
        Err(e) => {
            eprintln!("rank {}: error: {e}", world.rank());
            world.abort(1);
        }
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
