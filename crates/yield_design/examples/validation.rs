//! The exact-solution table of `docs/indentation.md §"Validation against exact solutions"`
//! (fine meshes, a few minutes):
//! `cargo run --release -p mesodem-yield-design --example validation [-- FILTER]`
//! (with FILTER, only the cases whose name contains it).

use mesodem_yield_design::{
    DruckerPrager, IndentationProblem, Indenter, MeshParams, Morphology, PorousDruckerPrager,
    StrengthCriterion, Symmetry, Tresca,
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
    // Prandtl with friction: Drucker–Prager matched to Mohr–Coulomb in plane strain
    // (α = √3 sinφ/√(3 + sin²φ), c_s = √3 c cosφ/√(3 + sin²φ)); p/c_s = N_c c/c_s
    let mc = |deg: f64| {
        let phi = deg.to_radians();
        let (s, c) = phi.sin_cos();
        let root = (3.0 + s * s).sqrt();
        let nq = (std::f64::consts::PI * phi.tan()).exp()
            * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan().powi(2);
        let exact = (nq - 1.0) / phi.tan() / (3f64.sqrt() * c / root);
        (DruckerPrager::new(1.0, 3f64.sqrt() * s / root), exact)
    };
    let (f10, f20, f30) = (mc(10.0), mc(20.0), mc(30.0));
    let (dp10, dp20, dp30) = (f10.0?, f20.0?, f30.0?);
    let r10 = format!("N_c c/c_s = {:.4} (Prandtl, phi = 10)", f10.1);
    let r20 = format!("N_c c/c_s = {:.4} (Prandtl, phi = 20)", f20.1);
    let r30 = format!("N_c c/c_s = {:.4} (Prandtl, phi = 30)", f30.1);
    let ps_friction = mesh([24, 32, 32], 8.0, 6.0, 20.0);
    let cone = Indenter::berkovich_equivalent();
    let flat = Indenter::FlatPunch;
    let (ps, axi) = (Symmetry::PlaneStrain, Symmetry::Axisymmetric);
    let fine_ps = mesh([24, 32, 32], 4.0, 3.0, 40.0);
    let fine_axi = mesh([16, 24, 24], 4.0, 3.0, 30.0);
    let cone_fine = mesh([16, 24, 24], 8.0, 6.0, 30.0);
    let cone_mesh = mesh([12, 16, 16], 8.0, 6.0, 20.0); // the table's mesh
    let cases: Vec<(
        &str,
        Symmetry,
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
            "Prandtl strip punch, DP = MC phi 10",
            ps,
            flat,
            &dp10,
            ps_friction,
            &r10,
        ),
        (
            "Prandtl strip punch, DP = MC phi 20",
            ps,
            flat,
            &dp20,
            ps_friction,
            &r20,
        ),
        (
            "Prandtl strip punch, DP = MC phi 30",
            ps,
            flat,
            &dp30,
            ps_friction,
            &r30,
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
    let filter = std::env::args().nth(1).unwrap_or_default();
    for (name, g, i, c, m, reference) in cases.into_iter().filter(|c| c.0.contains(&filter)) {
        let b = IndentationProblem {
            symmetry: g,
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
