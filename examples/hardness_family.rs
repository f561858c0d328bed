//! The admissible (c, φ) family of the paper's synthetic indentation grids (pipeline stage (a),
//! seed 2026, default inversion settings) under each hardness-scaling table, beside the paper's
//! ranges (Yang et al. 2026 §4.3.1):
//!
//! `cargo run --release --example hardness_family [-- SEED]`

use mesodem_calibration::{
    IndentationSource, IndentationStageParams, MixturePreset, invert_indentation,
};
use mesodem_indentation::elastic_scaling::PorousScheme;
use mesodem_indentation::hardness_scaling::HardnessCoefficients;

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let seed: u64 = std::env::args().nth(1).map_or(Ok(2026), |s| s.parse())?;
    let tables = [
        (
            "limit analysis",
            HardnessCoefficients::limit_analysis(PorousScheme::SelfConsistent),
        ),
        (
            "reconstruction (UNCONFIRMED)",
            HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent),
        ),
    ];
    println!(
        "| mixture | table | members | c (MPa) | phi (deg) | alpha | best alpha | best c_s (MPa) | best h_s (GPa) | eta at best | paper c (MPa) | paper phi (deg) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut profiles = Vec::new();
    for preset in MixturePreset::paper_mixtures() {
        for (name, table) in &tables {
            let params = IndentationStageParams {
                coefficients: table.clone(),
                ..IndentationStageParams::default()
            };
            let st = invert_indentation(
                &IndentationSource::Synthetic { seed },
                &preset.indentation,
                &params,
            )?;
            let f = &st.family;
            let range = |g: &dyn Fn(usize) -> f64| {
                let v: Vec<f64> = (0..f.len()).map(g).collect();
                (
                    v.iter().copied().fold(f64::INFINITY, f64::min),
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                )
            };
            let c = range(&|i| f[i].cohesion / 1e6);
            let p = range(&|i| f[i].friction_angle.to_degrees());
            let a = range(&|i| f[i].alpha);
            let eta = &st.inversion.packing_densities;
            let e = (
                eta.iter().copied().fold(f64::INFINITY, f64::min),
                eta.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
            let paper = preset.paper.as_ref();
            println!(
                "| {} | {name} | {} | {:.0}–{:.0} | {:.1}–{:.1} | {:.2}–{:.2} | {:.3} | {:.1} | {:.3} | {:.3}–{:.3} | {} | {} |",
                preset.name,
                f.len(),
                c.0,
                c.1,
                p.0,
                p.1,
                a.0,
                a.1,
                st.inversion.best.alpha,
                st.inversion.best.cohesion / 1e6,
                st.inversion.best.solid_hardness / 1e9,
                e.0,
                e.1,
                paper.map_or("-".into(), |q| format!(
                    "{:.0}–{:.0}",
                    q.cohesion_range[0] / 1e6,
                    q.cohesion_range[1] / 1e6
                )),
                paper.map_or("-".into(), |q| format!(
                    "{:.0}–{:.0}",
                    q.friction_angle_range[0].to_degrees(),
                    q.friction_angle_range[1].to_degrees()
                )),
            );
            let every = |p: &&mesodem_indentation::inversion::ProfilePoint| {
                let k = p.alpha / 0.1;
                (k - k.round()).abs() < 1e-6 || (p.alpha - table.alpha_max).abs() < 1e-9
            };
            let row: Vec<String> = st
                .inversion
                .profile
                .iter()
                .filter(every)
                .map(|p| format!("J({:.2}) = {:.4}", p.alpha, p.objective))
                .collect();
            profiles.push(format!("{} / {name}: {}", preset.name, row.join(", ")));
        }
    }
    println!("\nJ_min(alpha) (relative-residual objective; the best alpha minimises it):");
    for p in profiles {
        println!("- {p}");
    }
    println!(
        "friction convention: {:?}",
        IndentationStageParams::default()
            .inversion
            .friction_convention
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
