//! One bracket from the command line:
//! `cargo run --release -p mesodem-yield-design --example bracket -- GEOMETRY INDENTER CRITERION N_CONTACT N_OUTSIDE N_DEPTH EXTENT DEPTH GRADING`
//! with GEOMETRY `plane|axi`, INDENTER `flat|cone`, CRITERION `tresca|dp:ALPHA|scs:ALPHA:ETA|mt:ALPHA:ETA`.

use mesodem_yield_design::{
    DruckerPrager, IndentationProblem, Indenter, MeshParams, Morphology, PorousDruckerPrager,
    StrengthCriterion, Symmetry, Tresca,
};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() != 9 {
        return Err("expected 9 arguments (see the file's doc line)".into());
    }
    let symmetry = if a[0] == "axi" {
        Symmetry::Axisymmetric
    } else {
        Symmetry::PlaneStrain
    };
    let indenter = if a[1] == "cone" {
        Indenter::berkovich_equivalent()
    } else {
        Indenter::FlatPunch
    };
    let parts: Vec<&str> = a[2].split(':').collect();
    let f = |i: usize| -> Result<f64, Box<dyn std::error::Error>> { Ok(parts[i].parse()?) };
    let criterion: Box<dyn StrengthCriterion> = match parts[0] {
        "tresca" => Box::new(Tresca::new(1.0)?),
        "dp" => Box::new(DruckerPrager::new(1.0, f(1)?)?),
        "scs" => Box::new(PorousDruckerPrager::new(
            1.0,
            f(1)?,
            f(2)?,
            Morphology::SelfConsistent,
        )?),
        "mt" => Box::new(PorousDruckerPrager::new(
            1.0,
            f(1)?,
            f(2)?,
            Morphology::MoriTanaka,
        )?),
        other => return Err(format!("unknown criterion {other}").into()),
    };
    let mesh = MeshParams {
        n_contact: a[3].parse()?,
        n_outside: a[4].parse()?,
        n_depth: a[5].parse()?,
        extent: a[6].parse()?,
        depth: a[7].parse()?,
        grading: a[8].parse()?,
    };
    let p = IndentationProblem {
        symmetry,
        indenter,
        criterion: criterion.as_ref(),
        mesh,
    };
    let b = p.bracket()?;
    println!(
        "lower {:.5} ({} tri, {} it, {:.2} s)  upper {:.5} ({} it, {:.2} s)  gap {:.2} %",
        b.lower.hardness,
        b.lower.triangles,
        b.lower.iterations,
        b.lower.seconds,
        b.upper.hardness,
        b.upper.iterations,
        b.upper.seconds,
        100.0 * b.gap()
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
