//! One job, two ratios (docs/scale-out.md, "Measured"): the Paper-scale genesis prism of
//! M20L30 (20 × 40 mm at the paper's resolution, about 25,000 disks) in compression, decomposed
//! on 1 and then on 2 in-process ranks of this process, then as one plain scene on 1 and then
//! on 2 threads, `--steps` loading steps each (default 2,000; sampled at the start and at the
//! end only); the two decomposed runs are checked bitwise equal, and so are the two plain ones
//! (a plain run differs from a decomposed one by rounding: the sums' order).
//!
//! ```text
//! cargo run --release -p mesodem-protocols --example paper_prism_ranks -- \
//!     [--steps N] [--seed S] [--specimen FILE]
//! ```
//!
//! The plain runs' rows give the whole process's CPU time only.
//!
//! `--specimen FILE` keeps the generated prism (binary specimen file) and reads it back on
//! the next call. Printed: the genesis time, then per rank count the wall and CPU time of the
//! whole run (the process's: decomposition, first rebuild, steps, two gathers), each rank's
//! own CPU time (its thread's: what its wall time would be on a core of its own) and the load
//! average before and after. On a loaded machine only the CPU times compare.

mod paper_prism;
#[path = "../../scene/examples/shared/mod.rs"]
mod shared;

use std::path::PathBuf;
use std::time::Instant;

use mesodem_protocols::{
    CompressionConfig, RunConfig, run_compression, run_compression_decomposed,
};
use mesodem_scene::ThreadComm;
use mesodem_scene::decomposition::launch::each_flag;
use shared::{cpu_seconds, load_average, thread_cpu_seconds};

type Error = Box<dyn std::error::Error>;

fn run() -> Result<(), Error> {
    let (mut steps, mut seed, mut file) = (2_000u64, 5u64, None);
    each_flag(|flag, value| {
        match flag {
            "--steps" => steps = value()?.parse()?,
            "--seed" => seed = value()?.parse()?,
            "--specimen" => file = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown argument {other}").into()),
        }
        Ok(())
    })?;
    let prism = paper_prism::prism(seed, file.as_ref())?;
    let law = prism.provenance.law;
    let cfg = CompressionConfig {
        run: RunConfig {
            max_steps: steps,
            sample_every: steps,
            ..RunConfig::default()
        },
        ..CompressionConfig::default()
    };
    println!(
        "{} disks, {} joints, {steps} steps\n\n| ranks | wall (s) | CPU (s) | per rank CPU (s) | load before → after |\n|---|---|---|---|---|",
        prism.particles.len(),
        prism.contacts.len()
    );
    let mut first = None;
    for ranks in [1, 2] {
        let before = load_average();
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let on_ranks = ThreadComm::run(ranks, |comm| {
            let c = thread_cpu_seconds();
            let r = run_compression_decomposed(&prism, law, law.linear, &cfg, comm);
            (r, thread_cpu_seconds() - c)
        })?;
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let mut per_rank = Vec::new();
        let mut bytes = Vec::new();
        for (r, c) in on_ranks {
            let r = r?;
            bytes.push(postcard::to_stdvec(&(&r.result, r.state.partition_free()))?);
            per_rank.push(format!("{c:.2}"));
        }
        if bytes.iter().any(|b| *b != bytes[0]) || first.as_ref().is_some_and(|f| *f != bytes[0]) {
            return Err("the ranks' runs differ".into());
        }
        first.get_or_insert(bytes.swap_remove(0));
        println!(
            "| {ranks} | {wall:.2} | {cpu:.2} | {} | {before} → {} |",
            per_rank.join(", "),
            load_average()
        );
    }
    let mut plain = None;
    for threads in [1, 2] {
        let before = load_average();
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let mut on_threads = cfg.clone();
        on_threads.run.threads = threads;
        let mut r = run_compression(&prism, law, law.linear, &on_threads)?;
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        r.config.run.threads = 1; // the result echoes its configuration: compare the rest
        let b = postcard::to_stdvec(&r)?;
        if plain.as_ref().is_some_and(|p| *p != b) {
            return Err("the plain runs on 1 and 2 threads differ".into());
        }
        plain.get_or_insert(b);
        println!(
            "| plain, {threads} thread(s) | {wall:.2} | {cpu:.2} | – | {before} → {} |",
            load_average()
        );
    }
    println!(
        "\n1 and 2 ranks: bitwise the same result and final state; 1 and 2 threads: bitwise the same result"
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
