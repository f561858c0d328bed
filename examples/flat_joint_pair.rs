//! A flat-joint pair through tension, bending and breakage (the demo main job until the
//! calibration pipeline lands).
//!
//! Two paste grains of radius 0.5 mm with the M20L30 parameters of Yang et al. (2026):
//! σ_t = 15 MPa, c = 180 MPa, φ = 11.35°, μ = 0, N_r = 4; E* and κ* from the affine estimate
//! for E = 35 GPa, ν = 0.2. Run with `cargo run --release --example flat_joint_pair`.

use clap::Parser;
use mesodem::contact::*;
use mesodem::core::{Phase, Vec2};

const RADIUS: f64 = 0.5e-3;

/// A flat-joint pair (M20L30 paste) through tension, bending and breakage; prints each phase.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {}

fn main() {
    let Args {} = Args::parse();
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), ContactError> {
    let est = estimate_deformability(35e9, 0.2, 4.0, 0.16, 1.0)?;
    let paste = ElasticProps::new(est.modulus, est.stiffness_ratio)?;
    let params = FlatJointParams::new(
        PhaseTable::uniform(paste),
        15e6,
        180e6,
        11.35f64.to_radians(),
        0.0,
    )?
    .with_elements(4)?;
    let joint = FlatJoint::new(params)?;
    println!(
        "flat joint: E* = {:.2} GPa (estimate), κ* = {:.2}, σt = 15 MPa, c = 180 MPa, φ = 11.35°, N_r = 4",
        est.modulus / 1e9,
        est.stiffness_ratio
    );

    // 1. Direct tension: open the joint at 1 nm per step until it breaks.
    println!("\n1. tension: opening δ, normal force F_n (tension +), elements bonded");
    let mut rig = PairRig::new(RADIUS, RADIUS, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = joint.install(&rig.kinematics());
    let mut peak = 0.0f64;
    for step in 1..=400 {
        let r = joint.respond(
            &rig.step(Vec2::ZERO, 0.0, Vec2::new(1e-9, 0.0), 0.0),
            &mut st,
        );
        peak = peak.max(r.normal_force);
        if step % 40 == 0 || !r.events.is_empty() {
            println!(
                "   δ = {:6.1} nm   F_n = {:9.2} N   bonded {}/4 {}",
                step as f64,
                r.normal_force,
                st.bonded_count(),
                describe(&r.events)
            );
        }
        if st.bonded == 0 {
            break;
        }
    }
    let area = 2.0 * RADIUS;
    println!(
        "   peak F_n = {peak:.2} N = σt·A = {:.2} N (A = 2Rt = {:.1} mm²)",
        15e6 * area,
        area * 1e6
    );

    // 2. Bending: rotate body 2 counter-clockwise; edge elements break first (partial damage).
    println!("\n2. bending: relative rotation θ, moment M, elements bonded");
    let mut rig = PairRig::new(RADIUS, RADIUS, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = joint.install(&rig.kinematics());
    let dtheta = 1e-6;
    for step in 1..=4000 {
        let r = joint.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, dtheta), &mut st);
        if step % 500 == 0 || !r.events.is_empty() {
            println!(
                "   θ = {:8.2e} rad   M = {:9.4} N·m   F_n = {:9.2} N   bonded {}/4 {}",
                st.bend(),
                r.moment,
                r.normal_force,
                st.bonded_count(),
                describe(&r.events)
            );
        }
    }
    let bonded = -st.kn * 2.0 / 3.0 * RADIUS.powi(3) * st.bend();
    println!("   an intact joint would carry M = −k_n·I·θ = {bonded:.4} N·m");

    // 3. After breakage: a fully unbonded joint still resists rotation through compression.
    println!("\n3. broken joint under compression and rotation");
    let mut rig = PairRig::new(RADIUS, RADIUS, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = joint.install_with(&rig.kinematics(), Bonding::Unbonded);
    let r = joint.respond(
        &rig.step(Vec2::ZERO, 0.0, Vec2::new(-20e-9, 0.0), 0.0),
        &mut st,
    );
    println!(
        "   closed 20 nm: F_n = {:.2} N (compression), M = {:.2e} N·m",
        r.normal_force, r.moment
    );
    let r = joint.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, 1e-4), &mut st);
    println!(
        "   then rotated 1e-4 rad: F_n = {:.2} N, M = {:.4} N·m (restoring), shear {:.1} N (μ = 0)",
        r.normal_force, r.moment, r.shear_force
    );
    let r = joint.respond(
        &rig.step(Vec2::ZERO, 0.0, Vec2::new(40e-9, 0.0), 0.0),
        &mut st,
    );
    println!(
        "   opened 40 nm: F_n = {:.2} N, M = {:.2} N·m (no tension)",
        r.normal_force, r.moment
    );
    Ok(())
}

fn describe(events: &BreakEvents) -> String {
    let list: Vec<String> = events.iter().map(|(e, m)| format!("e{e}:{m:?}")).collect();
    if list.is_empty() {
        String::new()
    } else {
        format!("broke: {}", list.join(", "))
    }
}
