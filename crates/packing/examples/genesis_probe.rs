//! Times the specimen genesis and prints its `GenesisOutcome` as JSON (the figure of
//! `docs/performance.md`, "Specimen genesis").
//!
//! `genesis_probe [quick|half|prism|beam|qbeam] [threads] [solid fraction] [installation gap]`:
//! the quick 4 × 8 mm prism (default), a 10 × 20 mm prism, the paper's 20 × 40 mm prism
//! (about 25,000 particles), the 45 × 10 mm beam or the quick beam; mixture M20L30 at the preset
//! paste median, seed 7, 1 thread by default. `MESO_P` overrides the packing pressure (Pa).
use mesodem_packing::*;
fn main() -> Result<(), PackingError> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("quick");
    let g = match which {
        "prism" => Geometry::PRISM,
        "beam" => Geometry::FLEXURE,
        "qbeam" => Geometry::QUICK_FLEXURE,
        "half" => Geometry {
            width: 10e-3,
            height: 20e-3,
        },
        _ => Geometry::QUICK_PRISM,
    };
    let threads = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mix = paper_mixture(Paste::M20L30, presets::PASTE_MEDIAN)?;
    let gap = args
        .get(4)
        .and_then(|s| s.parse::<f64>().ok())
        .map_or(DEFAULT_INSTALLATION_GAP, InstallationGap::of_paste_median);
    let mut p = GenesisParams::paper(g, mix, 7, gap)?;
    p.threads = threads;
    if let Some(phi) = args.get(3).and_then(|s| s.parse().ok()) {
        p.solid_fraction = phi;
    }
    if let Some(pm) = std::env::var("MESO_P").ok().and_then(|s| s.parse().ok()) {
        p.packing_pressure = Some(pm);
    }
    let s0 = std::time::Instant::now();
    let s = generate(&p)?;
    let r = &s.provenance.outcome;
    println!("{}", serde_json::to_string_pretty(r).unwrap());
    eprintln!("total {:.2} s", s0.elapsed().as_secs_f64());
    Ok(())
}
