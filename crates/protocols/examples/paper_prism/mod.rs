//! The Paper-scale genesis prism of M20L30 (20 × 40 mm at the paper's resolution, paste median
//! 0.162 mm: about 25,500 disks), shared by the examples that measure one large specimen.

use std::path::PathBuf;
use std::time::Instant;

use mesodem_packing::{GeneratedSpecimen, GenesisParams, Geometry, Paste, paper_mixture, presets};

/// The Paper-scale prism of seed `seed`, read from `file` when it is there, else generated
/// (the genesis time printed, and the prism written to `file` when given).
pub fn prism(
    seed: u64,
    file: Option<&PathBuf>,
) -> Result<GeneratedSpecimen, Box<dyn std::error::Error>> {
    if let Some(f) = file.filter(|f| f.exists()) {
        return Ok(GeneratedSpecimen::load_binary(f)?);
    }
    let t0 = Instant::now();
    let mix = paper_mixture(Paste::M20L30, presets::PASTE_MEDIAN)?;
    let p = mesodem_packing::generate(&GenesisParams::paper(
        Geometry::PRISM,
        mix,
        seed,
        mesodem_packing::DEFAULT_INSTALLATION_GAP,
    )?)?;
    println!("genesis: {:.0} s", t0.elapsed().as_secs_f64());
    if let Some(f) = file {
        p.save_binary(f)?;
    }
    Ok(p)
}
