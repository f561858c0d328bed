//! What the throughput examples and the step benchmark share: the bonded assembly, its
//! flat-jointed material, the process's and the thread's CPU clocks and the load average
//! (`mesodem-protocols`' `paper_prism_ranks` example takes the clocks too).
#![allow(dead_code)] // each user takes what it needs

use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, PhaseTable,
};
use mesodem_core::{Particles, Phase, Vec2};

/// A hexagonal lattice of touching disks (R = 1 mm), 20 % aggregate, with a small
/// deterministic agitation so that every joint works.
pub fn assembly(n: usize) -> Particles {
    let r = 1e-3;
    let nx = ((n as f64 * 2.5).sqrt().round() as usize).max(1);
    let mut p = Particles::new(1.0);
    for k in 0..n {
        let (i, j) = (k % nx, k / nx);
        let x = 2.0 * r * i as f64 + if j % 2 == 1 { r } else { 0.0 };
        let phase = if (i * 7 + j * 3) % 5 == 0 {
            Phase::Aggregate
        } else {
            Phase::Paste
        };
        let at = Vec2::new(x, 3f64.sqrt() * r * j as f64);
        let id = p.push_disk(at, r, 2500.0, phase).expect("valid disk");
        let s = ((k as f64) * 0.618_034).fract() - 0.5;
        p.velocity[id.index()] = Vec2::new(1e-3 * s, -1e-3 * s);
    }
    p
}

/// The flat-jointed material of the benchmark: N_r = 2, paste and aggregate phases.
pub fn material() -> Result<FlatJointedMaterial, mesodem_contact::ContactError> {
    let table = PhaseTable {
        paste: ElasticProps::new(29e9, 2.3)?,
        aggregate: ElasticProps::new(60e9, 2.0)?,
    };
    let joint =
        FlatJoint::new(FlatJointParams::new(table, 15e6, 180e6, 0.5, 0.0)?.with_elements(2)?)?;
    let linear = LinearLaw::deformability(table, 0.5)?;
    Ok(FlatJointedMaterial { joint, linear })
}

/// The 1-, 5- and 15-minute load averages, as `/proc/loadavg` gives them ("n/a" without it).
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "n/a".into())
}

/// CPU time of this process so far (s), user + system, or NaN where `/proc` is not there.
pub fn cpu_seconds() -> f64 {
    stat_cpu_seconds("/proc/self/stat")
}

/// CPU time of the calling thread so far (s), user + system, or NaN without `/proc`.
pub fn thread_cpu_seconds() -> f64 {
    stat_cpu_seconds("/proc/thread-self/stat")
}

/// User + system time (s) of a `/proc/…/stat` file.
fn stat_cpu_seconds(path: &str) -> f64 {
    let Ok(stat) = std::fs::read_to_string(path) else {
        return f64::NAN;
    };
    // fields after the parenthesised command name; utime and stime are fields 14 and 15
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let mut fields = after.split_whitespace().skip(11);
    let mut tick = || fields.next().and_then(|f| f.parse::<f64>().ok());
    match (tick(), tick()) {
        // clock ticks of 10 ms (USER_HZ = 100 on Linux)
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}
