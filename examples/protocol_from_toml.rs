//! Runs one protocol (flexure, compression, tension or Brazilian splitting) described by a TOML
//! run file and writes its curve (CSV), record (JSON) and final crack pattern and force network
//! (VTK); a compression run under the lateral-strain servo also writes the servo's set-point
//! tracking, the energy after the peak and K/U (`compression_servo.json`, docs/guide.md).
//!
//! Usage: `cargo run --release --example protocol_from_toml -- [RUN.toml] [OUTPUT_DIR]`
//! (default run: `crates/runner/scenes/compression_quick.toml`; format: docs/guide.md;
//! `--help` for the options).

use std::path::PathBuf;

use clap::Parser;
use mesodem_calibration::ServoReading;
use mesodem_outputs::{crack_damage, cracks_vtk, curves_csv, network_vtk, particles_vtk_with};
use mesodem_runner::{RunSpec, RunnerError};

fn write(path: PathBuf, text: &str) -> Result<(), RunnerError> {
    mesodem_core::write_atomic(&path, text.as_bytes()).map_err(|e| RunnerError::output(&path, e))
}

/// The servo's figures in one line: set-point error, post-peak energy, K/U.
fn servo_line(s: &ServoReading) -> String {
    let tracking = match &s.tracking {
        Some(t) => format!(
            "set-point error rms {:.2} % / max {:.2} % over {} windows of τ = {:.3e} s (quiet: rms {:.2} % / max {:.2} % over {}), {} kicks",
            100.0 * t.all.rms,
            100.0 * t.all.max,
            t.all.windows,
            t.gains.time_constant,
            100.0 * t.quiet.rms,
            100.0 * t.quiet.max,
            t.quiet.windows,
            t.kicks.len()
        ),
        None => "switch stress not reached".into(),
    };
    let energy = match &s.post_peak_energy {
        Some(e) => format!(
            "post-peak dissipated {:.4e} J (platen work {:.4e} J, ΔU {:.4e} J, ΔK {:.4e} J)",
            e.dissipated, e.platen_work, e.stored_change, e.kinetic_change
        ),
        None => "no post-peak".into(),
    };
    let k = &s.kinetic_ratio;
    let after = match k.max_after_peak {
        Some(m) => format!("max after peak {:.3e} (sample {})", m.ratio, m.index),
        None => "none after peak".into(),
    };
    let quiet = k.max_quiet_after_peak.map_or_else(
        || "no quiet sample".into(),
        |q| format!("quiet max {q:.3e}"),
    );
    format!(
        "servo: {tracking}; {energy}; K/U at peak {:.3e}, {after}, {quiet}",
        k.at_peak
    )
}

/// Run one protocol described by a TOML run file; write its curve, record and VTK files.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// The run file (format: docs/guide.md).
    #[arg(default_value = "crates/runner/scenes/compression_quick.toml")]
    run_file: PathBuf,
    /// Output folder.
    #[arg(default_value = "protocol-output")]
    out: PathBuf,
}

fn run() -> Result<(), RunnerError> {
    let Args { run_file, out } = Args::parse();
    std::fs::create_dir_all(&out).map_err(|e| RunnerError::output(&out, e))?;
    let spec = RunSpec::from_file(&run_file)?;
    println!(
        "{}: {:?} on {} ({:?} scale, seed {})",
        run_file.display(),
        spec.protocol,
        spec.mixture,
        spec.scale,
        spec.seed
    );
    let r = spec.run()?;
    let rec = &r.outcome.record;
    println!(
        "{} particles: peak {:.2} MPa at strain {:.4} %, {} steps in {:.1} s ({:.2e} particle-steps/s), broken tension/shear {:?}",
        rec.particles,
        rec.peak_stress / 1e6,
        100.0 * rec.peak_strain,
        rec.steps + rec.seating_cycles,
        rec.wall_seconds,
        rec.particle_steps_per_second,
        rec.broken
    );
    let stem = rec.protocol.name();
    write(
        out.join(format!("{stem}_curve.csv")),
        &curves_csv(std::slice::from_ref(rec)),
    )?;
    let json = serde_json::to_string_pretty(rec)
        .map_err(|e| RunnerError::output(std::path::Path::new(stem), e))?;
    write(out.join(format!("{stem}_record.json")), &json)?;
    let servo_path = out.join(format!("{stem}_servo.json"));
    match &r.servo {
        Some(s) => {
            println!("{}", servo_line(s));
            let json =
                serde_json::to_string_pretty(s).map_err(|e| RunnerError::output(&servo_path, e))?;
            write(servo_path, &json)?;
        }
        // no servo: no servo file, and none left from an earlier run beside this record
        None => match std::fs::remove_file(&servo_path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(RunnerError::output(&servo_path, e));
            }
            _ => {}
        },
    }
    let p = &r.outcome.particles_final;
    let damage = crack_damage(p.len(), &r.outcome.cracks);
    write(
        out.join(format!("{stem}_particles.vtk")),
        &particles_vtk_with(stem, p, &damage, Some(&r.outcome.reference_positions)),
    )?;
    write(
        out.join(format!("{stem}_network.vtk")),
        &network_vtk(stem, &r.outcome.network_final),
    )?;
    write(
        out.join(format!("{stem}_cracks.vtk")),
        &cracks_vtk(stem, &r.outcome.cracks),
    )?;
    println!("outputs in {}", out.display());
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
