//! Throughput of the scene step on a fully bonded flat-joint assembly (N_r = 2).
//!
//! `cargo run --release -p mesodem-scene --example bonded_throughput -- [particles] [steps]
//! [capacity]` (defaults 25,000, 2,000 and 8); runs at 1 and 2 threads and prints
//! particle-steps/s, ns per contact-step and the speed-up, then the cost of the scene alone
//! under a trivial bonded law. `capacity` is the flat-joint state's capacity N
//! (`FlatJointedMaterial<N>`): 8 (the default, `MAX_ELEMENTS`) or 2 (the benchmark's N_r, the
//! smallest state that holds it, 128 bytes a contact instead of 176); the results are bitwise
//! the same, only the memory traffic differs.
//! `... -- [particles] [steps] [capacity] witness [reps]` instead times the flat-joint law at
//! one thread with strength witnessing off and on (`Scene::witness_strengths`), alternating
//! `reps` times (default 3), to measure what recording the strength-dependent decisions costs.
//! The `cpu s` column is the CPU time of the process over the timed steps (Linux; from
//! `/proc/self/stat`, 10 ms resolution): on a shared machine a 1-thread run whose CPU time is
//! well below its wall time was time-sliced, and CPU time is the better figure.

use std::time::Instant;

use mesodem_contact::{
    ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, InstallBond,
};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::Scene;
use shared::{assembly, cpu_seconds, material};

mod shared;

/// A bonded linear normal spring with no history: the cost of the scene without the law.
struct TrivialBond(f64);

impl ContactLaw for TrivialBond {
    type State = ();
    fn new_state(&self, _: &ContactKinematics) {}
    fn respond(&self, k: &ContactKinematics, _: &mut ()) -> ContactResponse {
        let f = self.0 * k.gap;
        ContactResponse {
            force: -f * k.normal,
            normal_force: f,
            ..ContactResponse::default()
        }
    }
    fn stiffness(&self, _: &ContactKinematics, _: &()) -> ContactStiffness {
        ContactStiffness {
            normal: self.0,
            shear: 0.0,
            rotational: 0.0,
        }
    }
    fn persists(&self, _: &()) -> bool {
        true
    }
}

impl InstallBond for TrivialBond {
    fn install(&self, _: &ContactKinematics) {}
}

/// Wall and CPU seconds of a timed run.
struct Timing {
    wall: f64,
    cpu: f64,
}

/// Times `steps` steps under `law`: (timing, active contacts, cracks).
fn time_law<L: InstallBond>(
    law: L,
    n: usize,
    steps: u64,
    threads: usize,
) -> Result<(Timing, u64, usize), Box<dyn std::error::Error>> {
    time_law_witnessing(law, n, steps, threads, false)
}

/// [`time_law`] with strength witnessing on or off.
fn time_law_witnessing<L: InstallBond>(
    law: L,
    n: usize,
    steps: u64,
    threads: usize,
    witness: bool,
) -> Result<(Timing, u64, usize), Box<dyn std::error::Error>> {
    let mut s = Scene::builder(assembly(n), law)
        .skin(1e-4)
        .threads(threads)
        .integrator(IntegratorParams::new().with_damping(0.1)?)
        .build()?;
    s.install_bonds_within(1e-9)?;
    s.witness_strengths(witness);
    s.run(10, &mut [])?; // warm-up: first contact pass, buffers
    let (t0, c0) = (Instant::now(), cpu_seconds());
    s.run(steps, &mut [])?;
    Ok((
        Timing {
            wall: t0.elapsed().as_secs_f64(),
            cpu: cpu_seconds() - c0,
        },
        s.stats().contacts,
        s.cracks().len(),
    ))
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(Ok(25_000), |a| a.parse())?;
    let steps: u64 = args.next().map_or(Ok(2_000), |a| a.parse())?;
    let capacity: usize = args.next().map_or(Ok(8), |a| a.parse())?;
    if capacity != 2 && capacity != 8 {
        return Err(format!("capacity = {capacity}: 2 or 8").into());
    }
    if args.next().as_deref() == Some("witness") {
        let reps: usize = args.next().map_or(Ok(3), |a| a.parse())?;
        return witness_cost(n, steps, capacity, reps);
    }
    println!(
        "| law | threads | particles | contacts | steps | wall s | cpu s | particle-steps/s | ns/contact-step |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut base = 0.0;
    let mut summary = String::new();
    for threads in [1usize, 2] {
        let (time, contacts, cracks) = if capacity == 2 {
            time_law(material()?.resized::<2>()?, n, steps, threads)?
        } else {
            time_law(material()?, n, steps, threads)?
        };
        let (secs, cpu) = (time.wall, time.cpu);
        let ps = n as f64 * steps as f64 / secs;
        let ns = secs * 1e9 / (contacts as f64 * steps as f64);
        println!(
            "| flat joint N_r=2, N={capacity} | {threads} | {n} | {contacts} | {steps} | {secs:.3} | {cpu:.2} | {ps:.3e} | {ns:.1} |"
        );
        if threads == 1 {
            base = secs;
        } else {
            summary = format!(
                "speed-up on 2 threads: {:.2}x (cracks: {cracks})",
                base / secs
            );
        }
    }
    let (time, contacts, _) = time_law(TrivialBond(2.9e10), n, steps, 1)?;
    let (secs, cpu) = (time.wall, time.cpu);
    let ps = n as f64 * steps as f64 / secs;
    let ns = secs * 1e9 / (contacts as f64 * steps as f64);
    println!(
        "| trivial bonded spring | 1 | {n} | {contacts} | {steps} | {secs:.3} | {cpu:.2} | {ps:.3e} | {ns:.1} |"
    );
    println!("\n{summary}");
    Ok(())
}

/// Strength witnessing off and on, alternated `reps` times at one thread.
fn witness_cost(
    n: usize,
    steps: u64,
    capacity: usize,
    reps: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "| witness | rep | particles | contacts | steps | wall s | cpu s | particle-steps/s (cpu) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut best = [f64::MAX; 2];
    for rep in 0..reps {
        for witness in [false, true] {
            let (time, contacts, _) = if capacity == 2 {
                time_law_witnessing(material()?.resized::<2>()?, n, steps, 1, witness)?
            } else {
                time_law_witnessing(material()?, n, steps, 1, witness)?
            };
            let ps = n as f64 * steps as f64 / time.cpu.max(1e-9);
            let w = usize::from(witness);
            best[w] = best[w].min(time.cpu);
            println!(
                "| {} | {rep} | {n} | {contacts} | {steps} | {:.3} | {:.2} | {ps:.3e} |",
                if witness { "on" } else { "off" },
                time.wall,
                time.cpu
            );
        }
    }
    let ps = |cpu: f64| n as f64 * steps as f64 / cpu;
    println!(
        "\nbest of {reps}: off {:.3e}, on {:.3e} particle-steps/s (cpu): witnessing costs {:.1} %",
        ps(best[0]),
        ps(best[1]),
        100.0 * (best[1] / best[0] - 1.0)
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
