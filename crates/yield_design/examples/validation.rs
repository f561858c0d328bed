//! The exact-solution table of `docs/indentation.md` §8.3 (fine meshes, a few minutes):
//! `cargo run --release -p mesodem-yield-design --example validation`

use mesodem_yield_design::{
    DruckerPrager, Geometry, IndentationProblem, Indenter, MeshParams, Morphology,
    PorousDruckerPrager, StrengthCriterion, Tresca,
};

fn mesh(n: [usize; 3], extent: f64, depth: f64, grading: f64) -> MeshParams {
    MeshParams {
        n_contact: n[0],
        n_outside: n[1],
        n_depth: n[2],
        extent,
        depth,
        grading,
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let tresca = Tresca::new(1.0)?;
    let vm = DruckerPrager::new(1.0, 0.0)?;
    let dp001 = DruckerPrager::new(1.0, 0.01)?;
    let dp03 = DruckerPrager::new(1.0, 0.3)?;
    let scs = |a: f64, e: f64| PorousDruckerPrager::new(1.0, a, e, Morphology::SelfConsistent);
    let (s1, s0999, s051, s0505) = (
        scs(0.3, 1.0)?,
        scs(0.3, 0.999)?,
        scs(0.0, 0.51)?,
        scs(0.0, 0.505)?,
    );
    let cone = Indenter::berkovich_equivalent();
    let flat = Indenter::FlatPunch;
    let (ps, axi) = (Geometry::PlaneStrain, Geometry::Axisymmetric);
    let fine_ps = mesh([24, 32, 32], 4.0, 3.0, 40.0);
    let fine_axi = mesh([16, 24, 24], 4.0, 3.0, 30.0);
    let cone_fine = mesh([16, 24, 24], 8.0, 6.0, 30.0);
    let cone_mesh = mesh([12, 16, 16], 8.0, 6.0, 20.0); // the table's mesh
    let cases: Vec<(
        &str,
        Geometry,
        Indenter,
        &dyn StrengthCriterion,
        MeshParams,
        &str,
    )> = vec![
        (
            "Prandtl strip punch, Tresca",
            ps,
            flat,
            &tresca,
            fine_ps,
            "2 + pi = 5.1416",
        ),
        (
            "Shield circular punch, Tresca",
            axi,
            flat,
            &tresca,
            fine_axi,
            "5.69 (Shield 1955)",
        ),
        (
            "cone 70.32, von Mises (DP alpha = 0)",
            axi,
            cone,
            &vm,
            cone_fine,
            "A = 4.764 (reconstruction, UNCONFIRMED)",
        ),
        (
            "cone 70.32, von Mises (DP alpha = 0)",
            axi,
            cone,
            &vm,
            cone_mesh,
            "table mesh",
        ),
        (
            "cone 70.32, DP alpha = 0.01",
            axi,
            cone,
            &dp001,
            cone_mesh,
            "-> alpha = 0 row",
        ),
        (
            "cone 70.32, DP alpha = 0.3",
            axi,
            cone,
            &dp03,
            cone_mesh,
            "dense reference",
        ),
        (
            "cone 70.32, SCS alpha = 0.3, eta = 1",
            axi,
            cone,
            &s1,
            cone_mesh,
            "= DP alpha = 0.3 row",
        ),
        (
            "cone 70.32, SCS alpha = 0.3, eta = 0.999",
            axi,
            cone,
            &s0999,
            cone_mesh,
            "-> DP alpha = 0.3 row",
        ),
        (
            "cone 70.32, SCS alpha = 0, eta = 0.51",
            axi,
            cone,
            &s051,
            cone_mesh,
            "H ~ sqrt(2 eta - 1)",
        ),
        (
            "cone 70.32, SCS alpha = 0, eta = 0.505",
            axi,
            cone,
            &s0505,
            cone_mesh,
            "ratio to eta = 0.51 row: sqrt(0.5) = 0.7071",
        ),
    ];
    println!("| case | triangles | lower | upper | gap | reference | time (s) |");
    println!("|---|---|---|---|---|---|---|");
    for (name, g, i, c, m, reference) in cases {
        let b = IndentationProblem {
            geometry: g,
            indenter: i,
            criterion: c,
            mesh: m,
        }
        .bracket()?;
        println!(
            "| {name} | {} | {:.4} | {:.4} | {:.2} % | {reference} | {:.0} |",
            b.lower.triangles,
            b.lower.hardness,
            b.upper.hardness,
            100.0 * b.gap(),
            b.lower.seconds + b.upper.seconds
        );
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
