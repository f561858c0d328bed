//! Throughput of the scene step on a packing read from a file, every touching pair bonded with
//! the flat joint (N_r = 2), timed at 1 and 2 threads; the same disks and bonds can be written
//! for LAMMPS (`benches/lammps/`).
//!
//! ```text
//! cargo run --release -p mesodem-scene --example packing_throughput -- \
//!     [--packing FILE] [--steps N] [--particles N] [--seed S] [--write DIR] [--sorted]
//!     [--threads T] [--agitation F] [--capacity 2|8]
//! ```
//!
//! `FILE` holds one disk per line, `x y r` in SI units (`#` starts a comment). Without it a
//! seeded random packing of `--particles` disks (default 25,000) is generated: a hexagonal
//! lattice of spacing 2 mm, radii drawn in 0.992–1.0 mm, centres jittered by up to
//! ±1 µm, listed in random order (so the scene's own spatial ordering is exercised;
//! `--sorted` lists them row by row instead). A pair is *touching* when its gap is ≤ 1 % of
//! the mean radius. `--write DIR` writes `DIR/disks.txt` (`x y r`), `DIR/disks.data` (a
//! LAMMPS data file, atom style bpm/sphere, with the bonds and the initial velocities),
//! `DIR/disks_unbonded.data` (atom style sphere, no bonds) and `DIR/params.lmp` (time step,
//! stiffnesses, skin as LAMMPS variables).
//!
//! `--agitation F` multiplies the initial velocities (default 1): with F ≈ 1000 joints break
//! within tens of steps and new contacts form, which exercises the element loop, the linear
//! law and contact creation (for bitwise before/after checks of those paths; the LAMMPS files
//! always get F = 1).
//!
//! The environment variable `MESODEM_SKIN` (m) replaces the default Verlet skin (0.1 R̄), for
//! experiments only: the LAMMPS files always get the skin the run used.
//!
//! Timed: `--steps` steps (default 2,000) after 10 warm-up steps, at 1 and 2 threads, or only
//! at `T` threads with `--threads T` (for A/B timings and profiles). Printed: wall and CPU time,
//! particle-steps/s, ns per contact-step, and the 2-thread speed-up.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader};
use std::time::Instant;

use mesodem_contact::FlatJointedMaterial;
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::Scene;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shared::{cpu_seconds, material};

mod shared;

type Error = Box<dyn std::error::Error>;

/// Density (kg/m³), disk thickness (m), paste E* (Pa) and κ*.
const RHO: f64 = 2500.0;
const E_PASTE: f64 = 29e9;
const KAPPA_PASTE: f64 = 2.3;

/// A disk `(x, y, r)` in m.
type Disk = (f64, f64, f64);

struct Args {
    packing: Option<String>,
    steps: u64,
    particles: usize,
    seed: u64,
    write: Option<String>,
    sorted: bool,
    threads: Option<usize>,
    agitation: f64,
    /// Element slots of each joint state (`FlatJointState<N>`): 8 (the default) or 2.
    capacity: usize,
}

fn parse_args() -> Result<Args, Error> {
    let mut a = Args {
        packing: None,
        steps: 2_000,
        capacity: 8,
        particles: 25_000,
        seed: 1,
        write: None,
        sorted: false,
        threads: None,
        agitation: 1.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--packing" => a.packing = Some(value()?),
            "--steps" => a.steps = value()?.parse()?,
            "--particles" => a.particles = value()?.parse()?,
            "--seed" => a.seed = value()?.parse()?,
            "--write" => a.write = Some(value()?),
            "--sorted" => a.sorted = true,
            "--threads" => a.threads = Some(value()?.parse()?),
            "--agitation" => a.agitation = value()?.parse()?,
            "--capacity" => a.capacity = value()?.parse()?,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    Ok(a)
}

/// Reads `x y r` lines (SI); blank lines and `#` comments are skipped.
fn read_packing(path: &str) -> Result<Vec<Disk>, Error> {
    let mut disks = Vec::new();
    for (k, line) in BufReader::new(std::fs::File::open(path)?)
        .lines()
        .enumerate()
    {
        let line = line?;
        let text = line.split('#').next().unwrap_or("").trim();
        if text.is_empty() {
            continue;
        }
        let v: Vec<f64> = text
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()?;
        if v.len() != 3 {
            return Err(format!("{path}:{}: expected `x y r`", k + 1).into());
        }
        disks.push((v[0], v[1], v[2]));
    }
    Ok(disks)
}

/// A seeded random packing: hexagonal lattice of spacing 2 mm, radii 0.992–1.0 mm, centres
/// jittered by up to ±1 µm, in random order unless `sorted`. About 72 % of the lattice
/// neighbours are within the touching gap (≈ 2.2 joints per disk).
fn generate(n: usize, seed: u64, sorted: bool) -> Vec<Disk> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = 1e-3;
    let nx = ((n as f64 * 3f64.sqrt() / 2.0).sqrt().round() as usize).max(1);
    let mut disks: Vec<Disk> = (0..n)
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            let x = 2.0 * a * i as f64 + if j % 2 == 1 { a } else { 0.0 };
            let y = 3f64.sqrt() * a * j as f64;
            let jx = rng.gen_range(-1e-3..1e-3) * a;
            let jy = rng.gen_range(-1e-3..1e-3) * a;
            (x + jx, y + jy, a * rng.gen_range(0.992..1.0))
        })
        .collect();
    if !sorted {
        disks.shuffle(&mut rng);
    }
    disks
}

/// The agitation velocity of disk `k` (m/s), |v| ≤ 0.7 mm/s, so that every joint works.
fn agitation(k: usize) -> Vec2 {
    let s = ((k as f64) * 0.618_034).fract() - 0.5;
    Vec2::new(1e-3 * s, -1e-3 * s)
}

/// Particles of the packing (one in five aggregate, by index), at their agitation velocities.
fn particles(disks: &[Disk], factor: f64) -> Result<Particles, Error> {
    let mut p = Particles::new(1.0);
    for (k, &(x, y, r)) in disks.iter().enumerate() {
        let phase = if k % 5 == 0 {
            Phase::Aggregate
        } else {
            Phase::Paste
        };
        let id = p.push_disk(Vec2::new(x, y), r, RHO, phase)?;
        p.velocity[id.index()] = factor * agitation(k);
    }
    Ok(p)
}

/// Gap below which a pair counts as touching: 1 % of the mean radius.
fn touch_gap(disks: &[Disk]) -> f64 {
    0.01 * disks.iter().map(|d| d.2).sum::<f64>() / disks.len().max(1) as f64
}

/// A bonded flat-jointed scene of the packing at `threads` threads, the initial velocities
/// scaled by `factor`.
fn scene<const N: usize>(
    disks: &[Disk],
    threads: usize,
    factor: f64,
) -> Result<Scene<FlatJointedMaterial<N>>, Error> {
    let law = material()?.resized::<N>()?;
    let mut b = Scene::builder(particles(disks, factor)?, law).threads(threads);
    if let Some(skin) = std::env::var("MESODEM_SKIN")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        b = b.skin(skin);
    }
    let mut s = b
        .integrator(IntegratorParams::new().with_damping(0.1)?)
        .build()?;
    s.install_bonds_within(touch_gap(disks))?;
    let dt = s.stable_time_step(&mesodem_integrator::TimeStepParams::default())?;
    s.set_time_step(dt)?;
    Ok(s)
}

/// Writes the disks, a LAMMPS data file with the bonds and velocities, and the parameters.
fn write_lammps<const N: usize>(
    dir: &str,
    disks: &[Disk],
    s: &Scene<FlatJointedMaterial<N>>,
) -> Result<(), Error> {
    std::fs::create_dir_all(dir)?;
    let mut txt = String::from("# x y r (m), one disk per line\n");
    for &(x, y, r) in disks {
        writeln!(txt, "{x:.17e} {y:.17e} {r:.17e}")?;
    }
    std::fs::write(format!("{dir}/disks.txt"), txt)?;
    let bonds: Vec<(u32, u32)> = {
        let mut b: Vec<(u32, u32)> = s
            .contacts()
            .iter()
            .map(|(_, i, j, _, _)| (i.0, j.0))
            .collect();
        b.sort_unstable();
        b
    };
    let (lo, hi) = disks.iter().fold(
        (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &(x, y, r)| {
            (
                lo.min(Vec2::new(x - r, y - r)),
                hi.max(Vec2::new(x + r, y + r)),
            )
        },
    );
    let pad = 0.1 * (hi - lo).max_element();
    // the bonded file (atom style bpm/sphere) and the unbonded one (atom style sphere)
    for bonded in [true, false] {
        let mut d = String::from("mesodem packing_throughput: disks");
        d.push_str(if bonded {
            ", bonds of every touching pair\n\n"
        } else {
            "\n\n"
        });
        writeln!(d, "{} atoms\n1 atom types", disks.len())?;
        if bonded {
            writeln!(d, "{} bonds\n1 bond types", bonds.len())?;
            writeln!(d, "3 extra bond per atom\n24 extra special per atom")?;
        }
        writeln!(d, "\n{:.17e} {:.17e} xlo xhi", lo.x - pad, hi.x + pad)?;
        writeln!(d, "{:.17e} {:.17e} ylo yhi", lo.y - pad, hi.y + pad)?;
        let style = if bonded { "bpm/sphere" } else { "sphere" };
        writeln!(d, "-0.5 0.5 zlo zhi\n\nAtoms # {style}\n")?;
        for (k, &(x, y, r)) in disks.iter().enumerate() {
            // bpm/sphere: id type molecule diameter density x y z; sphere: no molecule; the
            // density is reset to a disk's by the input script
            let molecule = if bonded { " 1" } else { "" };
            let dia = 2.0 * r;
            writeln!(
                d,
                "{} 1{molecule} {dia:.17e} {RHO} {x:.17e} {y:.17e} 0",
                k + 1
            )?;
        }
        d.push_str("\nVelocities\n\n");
        for k in 0..disks.len() {
            let v = agitation(k);
            writeln!(d, "{} {:.17e} {:.17e} 0 0 0 0", k + 1, v.x, v.y)?;
        }
        if bonded {
            d.push_str("\nBonds\n\n");
            for (b, &(i, j)) in bonds.iter().enumerate() {
                writeln!(d, "{} 1 {} {}", b + 1, i + 1, j + 1)?;
            }
        }
        let name = if bonded {
            "disks.data"
        } else {
            "disks_unbonded.data"
        };
        std::fs::write(format!("{dir}/{name}"), d)?;
    }
    let r_mean = disks.iter().map(|d| d.2).sum::<f64>() / disks.len().max(1) as f64;
    // joint stiffnesses of the paste: k_n = E*·t (width 2R over length 2R), k_s = k_n/κ*,
    // bending and twisting k_n·(2R)²/12
    let kn = E_PASTE;
    let kb = kn * (2.0 * r_mean).powi(2) / 12.0;
    let p = format!(
        "# written by mesodem packing_throughput\nvariable dt equal {:.17e}\n\
         variable kn equal {kn:.6e}\nvariable ks equal {:.6e}\nvariable kb equal {kb:.6e}\n\
         variable rho equal {RHO}\nvariable skin equal {:.6e}\nvariable joints equal {}\n",
        s.dt(),
        kn / KAPPA_PASTE,
        s.params().skin,
        bonds.len(),
    );
    std::fs::write(format!("{dir}/params.lmp"), p)?;
    println!("wrote {dir}/disks.txt, disks.data, disks_unbonded.data, params.lmp");
    Ok(())
}

/// A hash of every bit of the particles' positions, velocities, rotations and spins and of the
/// step report, so that two builds (or thread counts) can be checked for bitwise equal results.
fn state_hash<const N: usize>(s: &Scene<FlatJointedMaterial<N>>) -> u64 {
    let p = s.particles();
    let r = s.stats();
    let vectors = p
        .position
        .iter()
        .chain(&p.velocity)
        .flat_map(|v| [v.x, v.y]);
    let scalars = p.rotation.iter().chain(&p.spin).copied();
    let report = [
        r.ratio,
        r.mean_unbalanced,
        r.mean_contact_force,
        r.kinetic_energy,
    ];
    // FNV-1a over the 64-bit words
    vectors
        .chain(scalars)
        .chain(report)
        .fold(0xcbf2_9ce4_8422_2325, |h, v| {
            (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
        })
}

fn run() -> Result<(), Error> {
    let args = parse_args()?;
    match args.capacity {
        8 => time::<8>(&args),
        2 => time::<2>(&args),
        c => Err(format!("--capacity {c}: 2 or 8 (the joint state's element slots)").into()),
    }
}

/// The timed runs on joint states of capacity `N` (N_r = 2 fits both).
fn time<const N: usize>(args: &Args) -> Result<(), Error> {
    let disks = match &args.packing {
        Some(path) => read_packing(path)?,
        None => generate(args.particles, args.seed, args.sorted),
    };
    let n = disks.len();
    let steps = args.steps;
    if let Some(dir) = &args.write {
        write_lammps(dir, &disks, &scene::<N>(&disks, 1, 1.0)?)?;
    }
    println!("joint-state capacity N = {N}");
    println!(
        "| threads | particles | joints | steps | dt s | wall s | cpu s | particle-steps/s | ns/contact-step | state hash | contacts at end | cracks |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut base = 0.0;
    let counts = args.threads.map_or(vec![1usize, 2], |t| vec![t]);
    for &threads in &counts {
        let mut s = scene::<N>(&disks, threads, args.agitation)?;
        let joints = s.contacts().active_count();
        s.run(10, &mut [])?;
        let (t0, c0) = (Instant::now(), cpu_seconds());
        s.run(steps, &mut [])?;
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let contacts = s.stats().contacts as f64;
        println!(
            "| {threads} | {n} | {joints} | {steps} | {:.3e} | {wall:.3} | {cpu:.2} | {:.3e} | {:.1} | {:016x} | {} | {} |",
            s.dt(),
            n as f64 * steps as f64 / wall,
            wall * 1e9 / (contacts * steps as f64),
            state_hash(&s),
            s.stats().contacts,
            s.cracks().len(),
        );
        if threads == 1 {
            base = wall;
        } else if base > 0.0 {
            println!("\nspeed-up on 2 threads: {:.2}x", base / wall);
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
