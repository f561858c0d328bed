//! The output folder's file writers shared by its parts: an atomic write that records the
//! file, the charts, the long-format curves CSV, a run's final-configuration VTK set, and a
//! mixture's files named after it ([`MixtureFiles`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mesodem_calibration::{RunOutcome, RunRecord};

use crate::error::{OutputError, Result};
use crate::plots::{Reference, Series, chart};
use crate::vtk::{crack_damage, cracks_vtk, network_vtk, particles_vtk_with};

/// Writes `text` to `path` atomically and records it.
pub(crate) fn write(path: &Path, text: &str, written: &mut Vec<PathBuf>) -> Result<()> {
    mesodem_core::write_atomic(path, text.as_bytes()).map_err(|e| OutputError::write(path, e))?;
    written.push(path.to_path_buf());
    Ok(())
}

/// Runs `draw` on `path` (an SVG writer that writes atomically itself: [`chart`],
/// `plot_c_alpha`) and records it.
pub(crate) fn plot<F: FnOnce(&Path) -> Result<()>>(
    path: &Path,
    draw: F,
    written: &mut Vec<PathBuf>,
) -> Result<()> {
    draw(path)?;
    written.push(path.to_path_buf());
    Ok(())
}

/// Writes the chart `title` of `series` and `refs` (axis labels `[x, y]`) to `path`
/// ([`chart`]) and records it.
pub(crate) fn figure(
    path: &Path,
    title: &str,
    labels: [&str; 2],
    series: &[Series],
    refs: &[Reference],
    written: &mut Vec<PathBuf>,
) -> Result<()> {
    plot(
        path,
        |p| chart(p, title, labels[0], labels[1], series, refs),
        written,
    )
}

/// Long-format CSV of runs: one row per curve point.
#[must_use]
pub fn curves_csv(runs: &[RunRecord]) -> String {
    let mut s = String::from(
        "run,protocol,tensile_strength_Pa,cohesion_Pa,friction_angle_rad,strain,stress_Pa\n",
    );
    for (k, r) in runs.iter().enumerate() {
        for p in &r.curve {
            let _ = writeln!(
                s,
                "{k},{},{:.6e},{:.6e},{:.6e},{:.9e},{:.9e}",
                r.protocol.name(),
                r.strengths.tensile_strength,
                r.strengths.cohesion,
                r.strengths.friction_angle,
                p[0],
                p[1]
            );
        }
    }
    s
}

/// Writes `vtk/<stem>_particles.vtk`, `_network.vtk` and `_cracks.vtk`: the final
/// configuration of `o`.
pub(crate) fn vtk_set(
    dir: &Path,
    stem: &str,
    o: &RunOutcome,
    written: &mut Vec<PathBuf>,
) -> Result<()> {
    let p = &o.particles_final;
    let damage = crack_damage(p.len(), &o.cracks);
    let title = format!(
        "{stem}: particles at the end, damage = broken elements per particle (normalised), displacement since the start of loading"
    );
    write(
        &dir.join(format!("{stem}_particles.vtk")),
        &particles_vtk_with(&title, p, &damage, Some(&o.reference_positions)),
        written,
    )?;
    write(
        &dir.join(format!("{stem}_network.vtk")),
        &network_vtk(
            &format!("{stem}: contact forces at the end"),
            &o.network_final,
        ),
        written,
    )?;
    write(
        &dir.join(format!("{stem}_cracks.vtk")),
        &cracks_vtk(&format!("{stem}: broken elements"), &o.cracks),
        written,
    )
}

/// One mixture's files, each named `<slug>_<kind>`: CSV into `curves`, figures into `dir`,
/// VTK sets into `vtk`; every path written is pushed to `written`.
pub(crate) struct MixtureFiles<'a> {
    /// The output folder (figures).
    pub dir: &'a Path,
    /// Its `curves/` folder.
    pub curves: &'a Path,
    /// Its `vtk/` folder.
    pub vtk: &'a Path,
    /// The mixture's file-name stem.
    pub slug: String,
    /// Every file written so far.
    pub written: &'a mut Vec<PathBuf>,
}

impl MixtureFiles<'_> {
    /// Writes `text` to `curves/<slug>_<kind>.csv`.
    pub fn csv(&mut self, kind: &str, text: &str) -> Result<()> {
        let path = self.curves.join(format!("{}_{kind}.csv", self.slug));
        write(&path, text, self.written)
    }

    /// Draws the figure `<slug>_<kind>.svg` (as [`figure`]).
    pub fn figure(
        &mut self,
        kind: &str,
        title: &str,
        axes: [&str; 2],
        series: &[Series],
        refs: &[Reference],
    ) -> Result<()> {
        let path = self.dir.join(format!("{}_{kind}.svg", self.slug));
        figure(&path, title, axes, series, refs, self.written)
    }

    /// Writes the final-configuration VTK set `vtk/<slug>_<kind>_…` of `o` (as [`vtk_set`]).
    pub fn vtk(&mut self, kind: &str, o: &RunOutcome) -> Result<()> {
        vtk_set(self.vtk, &format!("{}_{kind}", self.slug), o, self.written)
    }
}
