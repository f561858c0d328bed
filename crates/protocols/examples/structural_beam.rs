//! The structural beam of issue 30, point 4 (docs/scale-out.md, "Measured"): the paper's
//! 100 mm deep beam section over its 405 mm span, in 2-D a 400 × 100 mm strip of about
//! 1.27 M disks, built by tiling the Paper-scale genesis prism of M20L30 (20 × 40 mm, about
//! 25,500 disks) turned a quarter, `--tiles 10x5` copies, with flat joints installed over the
//! whole assembly by the genesis's rule (`mesodem_packing::tile`: a bonded joint on every pair
//! within the installation gap g_i·d₅₀, seams included), then stepped `--steps` times
//! decomposed over slabs along its length (`mesodem_scene::DecomposedScene`).
//!
//! What the beam does: it floats free, undamped, with a seeded velocity field,
//! v_k = A·(u_x, u_y), u uniform in [−1, 1)² from SplitMix64 of (seed, k), A = `--speed`
//! (default 1 mm/s), so every joint is loaded from the first step: neighbours part or close
//! by about A·steps·Δt, 6 nm over 1,000 steps at the prism's Δt = 6.0 ns (a strain of
//! 4·10⁻⁵ on the paste's d₅₀ = 0.162 mm). The law is the specimen's (the genesis joint,
//! σt = 15 MPa, c = 180 MPa), on flat-joint states of capacity 2 (N_r = 2, 128 bytes a
//! contact); at these strains no joint breaks. No supports, no gravity: over 1,000 steps
//! (6 µs) a beam on supports would not have felt its weight.
//!
//! ```text
//! cargo build --release -p mesodem-protocols --example structural_beam
//! target/release/examples/structural_beam --specimen prism.bin [--tiles 10x5] [--steps 1000] \
//!     [--ranks 2] [--threads 1] [--seed 5] [--speed 1e-3]
//! cargo build --release -p mesodem-protocols --features mpi --example structural_beam
//! mpirun --allow-run-as-root -np 2 target/release/examples/structural_beam --mpi \
//!     --specimen prism.bin [--tiles 10x5] [--steps 1000]
//! ```
//!
//! `--specimen FILE` keeps the generated prism (binary specimen file) and reads it back on the
//! next call; under `--mpi` (feature `mpi`, one process a rank) the file must exist, so that no
//! two ranks write it. Every rank builds the whole beam and keeps its slab (docs/scale-out.md,
//! "Not yet"). Printed by rank 0: particles, joints, the tiling and scene times, the time step,
//! the decomposition time, each rank's own particles, ghosts, CPU time of the steps (its
//! thread's) and peak memory, the wall and CPU time of the timed steps (all ranks' CPU),
//! particle-steps per wall second and per CPU second, the breaks, and a digest (FNV-1a of the
//! postcard bytes of the final particles in global-id order: positions, velocities,
//! rotations, spins, forces, torques), the same on any rank count. Peak memory is VmHWM of
//! `/proc/self/status` at the end: per rank under `--mpi`; with in-process ranks it is the
//! whole process's (each rank reads it at its own moment). Either way it includes the
//! construction (the tiling and the whole scene on every rank), not only the stepping.

mod paper_prism;
#[path = "../../scene/examples/shared/mod.rs"]
mod shared;

use std::path::PathBuf;
use std::time::Instant;

use mesodem_contact::FlatJointedMaterial;
use mesodem_core::Vec2;
use mesodem_integrator::{IntegratorParams, TimeStepParams};
use mesodem_packing::{Tiling, tile};
use mesodem_scene::decomposition::launch::{LaunchError, RankProgram, each_flag, fnv1a};
use mesodem_scene::{DecomposedScene, RankComm, Scene, ThreadComm};
use shared::{cpu_seconds, load_average, thread_cpu_seconds};

type Error = LaunchError;

/// The command line.
struct Args {
    columns: usize,
    rows: usize,
    steps: u64,
    ranks: usize,
    threads: usize,
    seed: u64,
    speed: f64,
    specimen: Option<PathBuf>,
    mpi: bool,
}

fn args() -> Result<Args, Error> {
    let mut a = Args {
        columns: 10,
        rows: 5,
        steps: 1_000,
        ranks: 2,
        threads: 1,
        seed: 5,
        speed: 1e-3,
        specimen: None,
        mpi: false,
    };
    each_flag(|flag, value| {
        match flag {
            "--tiles" => {
                let v = value()?;
                let (x, y) = v
                    .split_once(['x', 'X'])
                    .ok_or_else(|| format!("--tiles {v}: expected NXxNY, e.g. 10x5"))?;
                (a.columns, a.rows) = (x.parse()?, y.parse()?);
            }
            "--steps" => a.steps = value()?.parse()?,
            "--ranks" => a.ranks = value()?.parse()?,
            "--threads" => a.threads = value()?.parse()?,
            "--seed" => a.seed = value()?.parse()?,
            "--speed" => a.speed = value()?.parse()?,
            "--specimen" => a.specimen = Some(PathBuf::from(value()?)),
            "--mpi" => a.mpi = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
        Ok(())
    })?;
    if !(a.speed.is_finite() && a.speed >= 0.0) {
        return Err(format!("--speed {} must be finite and >= 0", a.speed).into());
    }
    if a.mpi && !a.specimen.as_ref().is_some_and(|f| f.exists()) {
        return Err(
            "--mpi needs --specimen FILE of an existing prism (write it first without --mpi)"
                .into(),
        );
    }
    Ok(a)
}

/// SplitMix64 (Steele et al. 2014) of `x`.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in [−1, 1) from `x` (its 53 high bits).
fn unit(x: u64) -> f64 {
    (x >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

/// The peak resident set (VmHWM) of this process, MiB (NaN without `/proc`).
fn peak_memory_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// The beam's scene, stepped `steps` times on each rank.
struct Beam {
    scene: Scene<FlatJointedMaterial<2>>,
    steps: u64,
    /// The beam's line (sizes, counts, tiling and scene times), printed by rank 0.
    header: String,
    /// In-process ranks: the process's CPU clock is every rank's.
    in_process: bool,
}

/// What one rank measured: own particles, ghosts, decomposition wall (s), steps wall (s),
/// the thread's CPU of the steps (s), the process's CPU of the steps (s), VmHWM (MiB).
type RankFigures = (usize, usize, f64, f64, f64, f64, f64);

impl RankProgram for Beam {
    fn run_on<C: RankComm>(&self, comm: C) -> Result<Option<String>, Error> {
        let t0 = Instant::now();
        let mut d = DecomposedScene::new(&self.scene, comm)?;
        let decomposition = t0.elapsed().as_secs_f64();
        let (c0, p0, t1) = (thread_cpu_seconds(), cpu_seconds(), Instant::now());
        d.run(self.steps)?;
        let wall = t1.elapsed().as_secs_f64();
        let (own_cpu, process_cpu) = (thread_cpu_seconds() - c0, cpu_seconds() - p0);
        let (own, ghosts) = (d.owned_count(), d.ghost_count());
        let p = d.gather_particles()?;
        let breaks = d.gather_cracks()?.len();
        let digest = fnv1a(postcard::to_stdvec(&p)?);
        let (rank, ranks) = (d.rank(), d.ranks());
        let mut comm = d.into_comm();
        let figures: RankFigures = (
            own,
            ghosts,
            decomposition,
            wall,
            own_cpu,
            process_cpu,
            peak_memory_mib(),
        );
        let all: Vec<RankFigures> = comm
            .all_gather(&postcard::to_stdvec(&figures)?)?
            .iter()
            .map(|b| postcard::from_bytes(b))
            .collect::<Result<_, _>>()?;
        if rank != 0 {
            return Ok(None);
        }
        let n = p.len() as f64 * self.steps as f64;
        let wall = all.iter().map(|f| f.3).fold(0.0, f64::max);
        let cpu = if self.in_process {
            figures.5
        } else {
            all.iter().map(|f| f.5).sum()
        };
        let memory = if self.in_process {
            "VmHWM of the whole process"
        } else {
            "VmHWM of the rank's process"
        };
        let mut out = format!(
            "{}\n\n| rank | own particles | ghosts | decomposition (s) | steps CPU (s, its thread) | peak memory (MiB, {memory}) |\n|---|---|---|---|---|---|\n",
            self.header
        );
        for (r, f) in all.iter().enumerate() {
            out += &format!(
                "| {r} | {} | {} | {:.2} | {:.2} | {:.0} |\n",
                f.0, f.1, f.2, f.4, f.6
            );
        }
        out += &format!(
            "\n{ranks} rank(s), {} steps: wall {wall:.2} s, CPU {cpu:.2} s (all ranks), {:.3e} particle-steps per wall s, {:.3e} per CPU s; {breaks} breaks; load {}\ndigest {digest:016x}",
            self.steps,
            n / wall,
            n / cpu,
            load_average()
        );
        Ok(Some(out))
    }
}

fn run() -> Result<(), Error> {
    let a = args()?;
    let prism = paper_prism::prism(a.seed, a.specimen.as_ref())?;
    let t0 = Instant::now();
    let beam = tile(
        &prism,
        Tiling {
            columns: a.columns,
            rows: a.rows,
            quarter_turn: true,
        },
    )?;
    let tiling = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    // flat-joint states of capacity 2 (N_r = 2): 128 bytes a contact instead of 176, the
    // same bits (the calibration's `lean_scene`)
    let law = beam.provenance.law.resized::<2>()?;
    let (size, joints) = (beam.max, beam.provenance.outcome.joints);
    let contacts = beam
        .contacts
        .into_iter()
        .map(|c| Ok((c.i, c.j, c.state.resized::<2>()?)))
        .collect::<Result<_, mesodem_contact::ContactError>>()?;
    let mut particles = beam.particles;
    for (k, v) in particles.velocity.iter_mut().enumerate() {
        let h = splitmix64(a.seed ^ splitmix64(k as u64));
        *v = a.speed * Vec2::new(unit(h), unit(splitmix64(h)));
    }
    let mut scene = Scene::builder(particles, law)
        .contacts(contacts)
        .threads(a.threads)
        .integrator(IntegratorParams::new())
        .build()?;
    let dt = scene.stable_time_step(&TimeStepParams::default())?;
    scene.set_time_step(dt)?;
    let build = t1.elapsed().as_secs_f64();
    let header = format!(
        "beam {}x{} prisms turned a quarter: {:.1} × {:.1} mm, {} particles, {} joints; tiling {tiling:.2} s, scene {build:.2} s, dt {dt:.3e} s, speed {} m/s",
        a.columns,
        a.rows,
        1e3 * size.x,
        1e3 * size.y,
        scene.particles().len(),
        joints,
        a.speed
    );
    let program = Beam {
        scene,
        steps: a.steps,
        header,
        in_process: !a.mpi,
    };
    if a.mpi {
        #[cfg(feature = "mpi")]
        return mesodem_scene::decomposition::launch::launch(&program, None, None);
        #[cfg(not(feature = "mpi"))]
        return Err("--mpi needs the feature mpi (cargo build --features mpi)".into());
    }
    let lines = ThreadComm::run(a.ranks, |comm| {
        program.run_on(comm).map_err(|e| e.to_string())
    })?;
    for line in lines {
        if let Some(l) = line? {
            println!("{l}\n(in-process ranks)");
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
