//! Throughput of the decomposed step (docs/scale-out.md) on the bonded benchmark assembly:
//! the plain scene at 1 and 2 threads, then the decomposed scene on 1 and 2 in-process ranks
//! (threads of this process, one worker each), the ranks' results checked bitwise equal.
//!
//! ```text
//! cargo run --release -p mesodem-scene --example decomposed_throughput -- \
//!     [--particles N] [--steps N] [--skip-plain]
//! ```
//!
//! Defaults: 25,000 disks (the hexagonal lattice of `shared::assembly`, every touching pair
//! bonded with the N_r = 2 flat joint), 2,000 timed steps after 10 warm-up steps. Printed per
//! run: wall and CPU time of the timed steps (the process's), particle-steps per wall second,
//! the load average before and after, and for the decomposed runs each rank's particles,
//! ghosts and own CPU time (its thread's: what its wall time would be on a core of its own).
//! On a loaded machine only the CPU times compare.

use std::time::Instant;

use mesodem_contact::FlatJointedMaterial;
use mesodem_integrator::IntegratorParams;
use mesodem_scene::decomposition::launch::each_flag;
use mesodem_scene::{DecomposedScene, Scene, ThreadComm};
use shared::{assembly, cpu_seconds, load_average, material, thread_cpu_seconds};

mod shared;

type Error = Box<dyn std::error::Error>;

/// Warm-up steps before the clock starts (the first neighbour rebuild among them).
const WARM_UP: u64 = 10;

/// The bonded scene at `threads` threads, at its stable time step.
fn scene(n: usize, threads: usize) -> Result<Scene<FlatJointedMaterial>, Error> {
    let mut s = Scene::builder(assembly(n), material()?)
        .threads(threads)
        .integrator(IntegratorParams::new().with_damping(0.1)?)
        .build()?;
    s.install_bonds_within(1e-6 * 1e-3)?;
    let dt = s.stable_time_step(&mesodem_integrator::TimeStepParams::default())?;
    s.set_time_step(dt)?;
    Ok(s)
}

/// Wall and CPU seconds of `f`.
fn timed(f: impl FnOnce() -> Result<(), Error>) -> Result<(f64, f64), Error> {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    f()?;
    Ok((t0.elapsed().as_secs_f64(), cpu_seconds() - c0))
}

fn report(what: &str, n: usize, steps: u64, (wall, cpu): (f64, f64), before: &str) {
    println!(
        "| {what} | {wall:.2} | {cpu:.2} | {:.2e} | {before} → {} |",
        (n as f64) * steps as f64 / wall,
        load_average()
    );
}

fn run() -> Result<(), Error> {
    let mut particles = 25_000usize;
    let mut steps = 2_000u64;
    let mut plain = true;
    each_flag(|flag, value| {
        match flag {
            "--particles" => particles = value()?.parse()?,
            "--steps" => steps = value()?.parse()?,
            "--skip-plain" => plain = false,
            other => return Err(format!("unknown argument {other}").into()),
        }
        Ok(())
    })?;
    let base = scene(particles, 1)?;
    println!(
        "{particles} disks, {} joints, {steps} steps after {WARM_UP} warm-up",
        base.contacts().active_count()
    );
    println!("| run | wall (s) | CPU (s) | particle-steps per wall s | load average |");
    println!("|---|---|---|---|---|");
    for threads in [1, 2].into_iter().filter(|_| plain) {
        let mut s = scene(particles, threads)?;
        s.run(WARM_UP, &mut [])?;
        let before = load_average();
        let t = timed(|| Ok(s.run(steps, &mut [])?))?;
        report(
            &format!("plain, {threads} thread(s)"),
            particles,
            steps,
            t,
            &before,
        );
    }
    let mut reference = None;
    for ranks in [1, 2] {
        let out = ThreadComm::run(ranks, |comm| -> Result<_, String> {
            let mut d = DecomposedScene::new(&base, comm).map_err(|e| e.to_string())?;
            d.run(WARM_UP).map_err(|e| e.to_string())?;
            let before = load_average();
            let c0 = thread_cpu_seconds();
            let t = timed(|| Ok(d.run(steps)?)).map_err(|e| e.to_string())?;
            let own_cpu = thread_cpu_seconds() - c0;
            let p = d.gather_particles().map_err(|e| e.to_string())?;
            Ok((t, before, p, d.ghost_count(), d.owned_count(), own_cpu))
        })?;
        let (t, before, p, _, _, _) = out[0].clone()?;
        // each rank's own CPU time: the wall time of the step on a core of its own
        let ghosts: Vec<String> = out
            .iter()
            .map(|r| {
                r.as_ref()
                    .map(|r| format!("{} own / {} ghosts, {:.2} s CPU", r.4, r.3, r.5))
                    .unwrap_or_default()
            })
            .collect();
        report(
            &format!("decomposed, {ranks} rank(s) [{}]", ghosts.join(", ")),
            particles,
            steps,
            t,
            &before,
        );
        match &reference {
            None => reference = Some(p),
            Some(r) => {
                let same = format!("{r:?}") == format!("{p:?}");
                println!("2 ranks bitwise equal to 1 rank: {same}");
                if !same {
                    return Err("the decomposed runs differ".into());
                }
            }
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
