//! One mixture's section of the report: specimens, calibrated parameters, strengths against
//! the experiment and the paper, and the run tables of stages (a)–(d) with why each run was
//! made.

use std::fmt::Write as _;

use mesodem_calibration::{FlexuralReading, MixtureSummary, RootResult, RunRecord};

use super::lab_tests_section::{confined_section, servo_section, softening_section};
use super::runs_table::runs_table;
use super::{mpa, rel};

/// Why each flexure run of a root-finding stage was made: a bracket end, a bracket search
/// (the target outside the bracket, which was widened), a Brent step, or the re-run at the
/// answer (a grid value, run again for its crack pattern). Matched on σ_t bit for bit.
pub(super) fn flexure_reasons(runs: &[RunRecord], root: &RootResult) -> Vec<String> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| {
            let x = r.strengths.tensile_strength;
            match root
                .evaluations
                .iter()
                .position(|e| e.parameter.to_bits() == x.to_bits())
            {
                Some(0) => "bracket end (lower)".to_owned(),
                Some(1) => "bracket end (upper)".to_owned(),
                Some(k) => format!("Brent step {}", k - 1),
                None if i + 1 == runs.len() && x.to_bits() == root.parameter.to_bits() => {
                    "re-run at the answer (a grid value, for its network)".to_owned()
                }
                None => "bracket search (target outside the bracket)".to_owned(),
            }
        })
        .collect()
}

/// Why each compression run was made: the family's highest-cohesion end, the lowest when the
/// first does not settle the stage ([`crate::compression_stage`]), then Brent steps along the
/// family.
fn compression_reasons(runs: &[RunRecord]) -> Vec<String> {
    (0..runs.len())
        .map(|i| match i {
            0 => "family end (highest c)".to_owned(),
            1 => "family end (lowest c)".to_owned(),
            k => format!("Brent step {}", k - 1),
        })
        .collect()
}

pub(super) fn mixture_section(s: &mut String, m: &MixtureSummary) {
    let p = &m.preset;
    let t = &p.targets;
    let _ = writeln!(s, "## {}\n", p.name);
    let ind = &m.indentation;
    let _ = writeln!(
        s,
        "Specimens ({:?} scale): beam {} particles, prism {} particles after removing {} / {} floaters and islands (bonded skeleton); genesis seeds {} / {} ({} / {} attempts), {:.1} / {:.1} s.\n",
        m.scale,
        m.specimen_particles[0],
        m.specimen_particles[1],
        m.specimen_removed[0],
        m.specimen_removed[1],
        m.specimen_seeds[0].0,
        m.specimen_seeds[1].0,
        m.specimen_seeds[0].1,
        m.specimen_seeds[1].1,
        m.genesis_seconds[0],
        m.genesis_seconds[1]
    );
    let _ = writeln!(
        s,
        "Bonded network: {:.3} / {:.3} flat joints per particle (beam / prism), installed faces touching on every pair within the installation gap g_i = {:.2} µm / {:.2} µm ({} × {:?}).\n",
        m.joints_per_particle[0],
        m.joints_per_particle[1],
        1e6 * m.installation_gap[0],
        1e6 * m.installation_gap[1],
        p.dem.installation_gap.ratio,
        p.dem.installation_gap.reference
    );
    match &m.deformability {
        Some(d) => {
            let _ = writeln!(
                s,
                "Deformability (static probe of the prism's bonded network, {} solves, {:.2} s): E* = {:.4} × Table 4 moduli (paste {:.2} GPa, aggregate {:.2} GPa), κ* = {:.3}; the prism then has E = {:.2} GPa and ν = {:.3} against {:.2} GPa and {:.2}{}.\n",
                d.probes.len() + 1,
                d.seconds,
                d.modulus_factor,
                d.materials.paste.modulus / 1e9,
                d.materials.aggregate.modulus / 1e9,
                d.stiffness_ratio,
                d.response.modulus / 1e9,
                d.response.poisson,
                d.target[0] / 1e9,
                d.target[1],
                if d.poisson_reached {
                    ""
                } else {
                    " (**ν not reached**: κ* at the lower end of its range)"
                }
            );
        }
        None => s.push_str("Deformability: not calibrated (affine estimate of E*, κ*).\n\n"),
    }
    s.push_str("### Calibrated parameters\n\n| parameter | this run | paper | difference |\n|---|---|---|---|\n");
    let c = &m.calibrated;
    let (ps, pc, pf) = p.paper.map_or((f64::NAN, f64::NAN, f64::NAN), |q| {
        let s = q.strengths;
        (s.tensile_strength, s.cohesion, s.friction_angle)
    });
    for (label, this, paper) in [
        ("σt (MPa)", c.tensile_strength, ps),
        ("c (MPa)", c.cohesion, pc),
    ] {
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {} |",
            mpa(this),
            mpa(paper),
            rel(this, paper)
        );
    }
    let _ = writeln!(
        s,
        "| φ (°) | {:.2} | {:.2} | {} |\n",
        c.friction_angle.to_degrees(),
        pf.to_degrees(),
        rel(c.friction_angle, pf)
    );
    s.push_str("### Strengths: simulated, measured, and the paper's simulations\n\n| quantity | this run | experiment | error vs experiment | paper (PFC2D) | difference vs paper |\n|---|---|---|---|---|---|\n");
    let read = m.flexural_reading.read(m.flexural_strength);
    let _ = writeln!(
        s,
        "| flexural strength (MPa; {}) | {} | {} | {} | ≈ {} (matched) | {} |",
        m.flexural_reading.label(),
        mpa(read),
        mpa(t.flexural_strength),
        rel(read, t.flexural_strength),
        mpa(t.flexural_strength),
        rel(read, t.flexural_strength)
    );
    if m.flexural_reading != FlexuralReading::TotalLoad {
        let _ = writeln!(
            s,
            "| flexural strength (MPa; {}) | {} | – | – | – | – |",
            FlexuralReading::TotalLoad.label(),
            mpa(m.flexural_strength)
        );
    }
    let cr = &m.compression;
    let _ = writeln!(
        s,
        "| compressive strength (MPa) | {} | {} | {} | – | – |",
        mpa(cr.peak_stress),
        mpa(t.compressive_strength),
        rel(cr.peak_stress, t.compressive_strength)
    );
    for (gauge, modulus) in [
        ("central region", cr.region_modulus),
        ("platens", cr.modulus),
    ] {
        let e = modulus.unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "| elastic modulus (GPa, 2-D, {gauge}, secant 10–40 %) | {:.2} | {:.2} | {} | – | – |",
            e / 1e9,
            t.elastic_modulus / 1e9,
            rel(e, t.elastic_modulus)
        );
    }
    let _ = writeln!(
        s,
        "| Poisson ratio (side gauges) | {:.3} | {:.2} | – | – | – |",
        cr.poisson_ratio.unwrap_or(f64::NAN),
        t.poisson_ratio
    );
    let _ = writeln!(
        s,
        "| strain at compressive peak (%) | {:.3} | {:.2}–{:.2} | {} | – | – |",
        100.0 * cr.peak_strain,
        100.0 * t.failure_strain[0],
        100.0 * t.failure_strain[1],
        rel(cr.peak_strain, t.failure_strain_mid())
    );
    let tr = &m.tension;
    let (pt, pe) = p.paper.map_or((f64::NAN, f64::NAN), |q| {
        (q.tensile_prediction, q.tensile_prediction_strain)
    });
    let _ = writeln!(
        s,
        "| tensile strength (MPa, predicted) | {} | not measured | – | {} | {} |",
        mpa(tr.peak_stress),
        mpa(pt),
        rel(tr.peak_stress, pt)
    );
    let _ = writeln!(
        s,
        "| strain at tensile peak (%) | {:.4} | not measured | – | {:.4} | {} |\n",
        100.0 * tr.peak_strain,
        100.0 * pe,
        rel(tr.peak_strain, pe)
    );
    s.push_str(
        "Strain errors against the experiment use the middle of the failure-strain interval.\n\n",
    );
    if m.flexural_reading == FlexuralReading::OnePunch {
        s.push_str("The flexural target is read with one punch's force, σ = (P/2)L/(bd²): the paper's own numbers (a flexural strength below its direct tension at the same σt, and mesodem's ASTM strength at the paper's σt being twice the paper's flexure while its tension matches) imply that reading (`flexural_reading` module; `--flexural-reading total-load` for the ASTM one).\n\n");
    }
    if !m.compression_bracketed {
        s.push_str("**The admissible (c, φ) family does not reach the compressive target in this model**: the compression stage kept the family end closest to it (table of compression runs below).\n\n");
    }

    s.push_str("### (a) Indentation → (c, φ) family\n\n");
    if m.family == mesodem_calibration::FamilySource::Paper {
        s.push_str("**Family walked: the paper's published ranges** (`--family paper`), the line from (c_min, φ_max) to (c_max, φ_min); the inversion below is reported but not used.");
        if let Some([c, f]) = m.inversion_family_range {
            let _ = write!(
                s,
                " The inversion's own family: c {}–{} MPa, φ {:.2}–{:.2}°.",
                mpa(c[0]),
                mpa(c[1]),
                f[0].to_degrees(),
                f[1].to_degrees()
            );
        }
        s.push_str("\n\n");
    }
    let _ = writeln!(
        s,
        "Source: **{}**. {} indents inverted ({} discarded).\n",
        ind.source,
        ind.values.len(),
        ind.discarded
    );
    if let (Some(mm), Some(hh)) = (ind.modulus, ind.hardness) {
        let _ = writeln!(
            s,
            "| | this run | paper Table 3 |\n|---|---|---|\n| M (GPa) | {:.2} ± {:.3} | {:.2} ± {:.3} |\n| H (GPa) | {:.3} ± {:.3} | {:.3} ± {:.3} |\n",
            mm.mean / 1e9,
            mm.std / 1e9,
            p.indentation.modulus_mean / 1e9,
            p.indentation.modulus_std / 1e9,
            hh.mean / 1e9,
            hh.std / 1e9,
            p.indentation.hardness_mean / 1e9,
            p.indentation.hardness_std / 1e9
        );
    }
    let _ = writeln!(
        s,
        "Hardness-scaling coefficients: {}. Friction convention: {:?}.\n",
        ind.inversion.coefficients_source, ind.friction_convention
    );
    if let (Some(a), Some(b)) = (ind.family.first(), ind.family.last()) {
        let _ = write!(
            s,
            "Admissible family: {} members, c {}–{} MPa, φ {:.2}–{:.2}°",
            ind.family.len(),
            mpa(a.cohesion),
            mpa(b.cohesion),
            a.friction_angle.to_degrees(),
            b.friction_angle.to_degrees()
        );
        if let Some(q) = p.paper {
            let _ = write!(
                s,
                " (paper: c {}–{} MPa, φ {:.0}–{:.0}°)",
                mpa(q.cohesion_range[0]),
                mpa(q.cohesion_range[1]),
                q.friction_angle_range[0].to_degrees(),
                q.friction_angle_range[1].to_degrees()
            );
        }
        s.push_str(".\n\n");
    }
    s.push_str("Pairs chosen for the flexure sweep: ");
    let pairs: Vec<String> = ind
        .selected
        .iter()
        .map(|q| {
            format!(
                "({} MPa, {:.2}°)",
                mpa(q.cohesion),
                q.friction_angle.to_degrees()
            )
        })
        .collect();
    s.push_str(&pairs.join(", "));
    s.push_str(".\n\n");

    s.push_str("### (b) Flexure → σt\n\nGrid (pairs × σt, run in parallel):\n\n");
    runs_table(s, &m.flexure_grid, None);
    let r = &m.flexure_root;
    let _ = writeln!(
        s,
        "\nBrent root finder on flexural strength(σt) = {} MPa, read with the total punch load (the target {} MPa read with {}; tolerance {} MPa): stopped by {:?} after {} evaluations; σt = {} MPa gives {} MPa. Runs made by the root finder (grid runs reused are not repeated):\n",
        mpa(r.target),
        mpa(t.flexural_strength),
        m.flexural_reading.label(),
        mpa(r.params.response_tolerance),
        r.stop,
        r.evaluations.len(),
        mpa(r.parameter),
        mpa(r.response)
    );
    if let Some([b, a]) = r.jump_across_target() {
        let _ = writeln!(
            s,
            "**The flexural response jumps across the target**: σt {} MPa gives {} MPa and σt {} MPa gives {} MPa, so no σt meets the tolerance on this beam (its peak is discontinuous in σt); the nearer run is kept.\n",
            mpa(b.parameter),
            mpa(b.response),
            mpa(a.parameter),
            mpa(a.response)
        );
    }
    runs_table(
        s,
        &m.flexure_runs,
        Some(&flexure_reasons(&m.flexure_runs, &m.flexure_root)),
    );
    s.push_str("\n### (c) Compression → c\n\n");
    match &m.compression_root {
        Some(r) => {
            let _ = writeln!(
                s,
                "Brent along the family: {:?} after {} evaluations.\n",
                r.stop,
                r.evaluations.len()
            );
            if let Some(b) = r.noise_band {
                let _ = writeln!(
                    s,
                    "Measured noise band of the compressive strength around the last bracket (residual sd about its linear trend over the noise window, {} evaluations in all): **{} MPa** (tolerance {} MPa); the search stops within the larger of the two.\n",
                    r.evaluations.len(),
                    mpa(b),
                    mpa(r.params.response_tolerance)
                );
            }
        }
        None => {
            s.push_str("Family ends did not bracket the target (or the family has one member).\n\n")
        }
    }
    runs_table(
        s,
        &m.compression_runs,
        Some(&compression_reasons(&m.compression_runs)),
    );
    s.push_str("\n### (d) Tension prediction\n\n");
    runs_table(s, std::slice::from_ref(&m.tension), None);
    if let Some(b) = &m.splitting {
        let _ = writeln!(
            s,
            "\n### (e) Beyond the paper: Brazilian splitting\n\nThe largest disk of the prism (diameter its width), between flat platens, at the calibrated strengths: splitting strength 2P/(πDt) = **{} MPa**, {:.2} × the direct-tension prediction ({} MPa).\n",
            mpa(b.peak_stress),
            b.peak_stress / m.tension.peak_stress,
            mpa(m.tension.peak_stress)
        );
        runs_table(s, std::slice::from_ref(b), None);
    }
    if !m.confined.is_empty() {
        confined_section(s, m);
    }
    if let Some(r) = &m.softening {
        softening_section(s, m, r);
    }
    if let Some(r) = &m.servo_compression {
        servo_section(s, m, r);
    }
    if let Some(c) = &m.coarse {
        multi_fidelity_rows(s, m, c);
    }
    stage_table(s, m);
    let r = &m.trajectory_reuse;
    s.push_str(
        "### Trajectory reuse\n\nLoading steps a stage's runs took, bit for bit, from its earlier runs instead of recomputing them (exact trajectory reuse; no number above depends on it).",
    );
    if m.from_ledger.is_some() {
        s.push_str(" Only the runs made in this stretch are counted: the runs read back from the ledger are not, and a run made after a resume starts with empty trajectory stores.");
    }
    s.push_str("\n\n| stage | runs | loading steps | reused | saved |\n|---|---|---|---|---|\n");
    for (stage, t) in [
        ("flexure", &r.flexure),
        ("compression", &r.compression),
        ("tension", &r.tension),
    ] {
        let _ = writeln!(
            s,
            "| {stage} | {} | {} | {} | {:.1} % |",
            t.runs,
            t.loading_steps,
            t.reused_steps,
            100.0 * t.fraction_saved()
        );
    }
    s.push('\n');
}

/// The stage table: this stretch's wall time of each stage beside what its pieces recorded
/// when they were made ([`MixtureSummary::stage_costs`]), and, for a resumed pipeline, how
/// many of its runs were read back from the ledger.
pub(super) fn stage_table(s: &mut String, m: &MixtureSummary) {
    let rows = m.stage_costs();
    let seconds = |x: Option<f64>| x.map_or_else(|| "–".into(), |x| format!("{x:.1}"));
    let count = |x: Option<usize>| x.map_or_else(|| "–".into(), |x| x.to_string());
    s.push_str("\n### Stage wall times\n\n| stage | this stretch (s) | recorded (s) | DEM runs | from the ledger |\n|---|---|---|---|---|\n");
    for r in &rows {
        let _ = writeln!(
            s,
            "| {} | {:.1} | {} | {} | {} |",
            r.stage,
            r.seconds,
            seconds(r.recorded_seconds),
            count(r.runs),
            if r.runs.is_some() {
                r.from_ledger.to_string()
            } else {
                "–".into()
            }
        );
    }
    let recorded: f64 = rows.iter().filter_map(|r| r.recorded_seconds).sum();
    let runs: usize = rows.iter().filter_map(|r| r.runs).sum();
    let taken: usize = rows.iter().map(|r| r.from_ledger).sum();
    let _ = writeln!(
        s,
        "| total | {:.1} | {recorded:.1} | {runs} | {taken} |\n",
        m.wall_seconds
    );
    s.push_str("*This stretch*: the wall time this process spent on the stage. *Recorded*: the wall seconds the stage's pieces recorded when they were made, summed (the two specimens' genesis, the deformability solves, each distinct DEM run; a DEM run is one thread, so its seconds are core-seconds, and runs made in parallel overlap), the same whichever process made them.\n\n");
    if taken > 0 {
        let _ = writeln!(
            s,
            "**Resumed pipeline**: {taken} of its {runs} DEM runs were read back from the ledger, made by an earlier stretch (`--resume`), so the stage times of this stretch hold only their reading; the recorded column ({recorded:.1} s, {:.2} h) is what the calibration cost. A run continued from a checkpoint records only its last stretch.\n",
            recorded / 3600.0
        );
    }
}

/// The multi-fidelity block: the coarse calibration beside this one, and the DEM runs each
/// stage made at each scale.
fn multi_fidelity_rows(s: &mut String, m: &MixtureSummary, c: &MixtureSummary) {
    let _ = writeln!(
        s,
        "\n### Multi-fidelity: {:?} scale first, then {:?}\n\nEach {:?}-scale stage started from the {:?}-scale solution (its first run measures the scale correction; docs/guide.md §\"The workflow\").\n\n| | scale | σt (MPa) | c (MPa) | φ (°) | flexure runs | compression runs | tension runs |\n|---|---|---|---|---|---|---|---|",
        c.scale, m.scale, m.scale, c.scale
    );
    for (label, x) in [("coarse", c), ("fine", m)] {
        let [f, k, t] = x.runs_per_stage();
        let _ = writeln!(
            s,
            "| {label} | {:?} | {} | {} | {:.2} | {f} | {k} | {t} |",
            x.scale,
            mpa(x.calibrated.tensile_strength),
            mpa(x.calibrated.cohesion),
            x.calibrated.friction_angle.to_degrees()
        );
    }
}
