//! The lab tests' sections of a mixture's report, at the calibrated strengths: the confined
//! series and its envelopes, the tension into the softening branch (G_F) and the
//! servo-controlled compression into the post-peak.

use std::fmt::Write as _;

use mesodem_calibration::{MixtureSummary, ServoRun, SofteningRun};

use super::mpa;
use super::runs_table::runs_table;

/// The lab tests' confined series: one row per confining stress, the Mohr–Coulomb envelope
/// with its 95 % intervals and the Hoek–Brown one ([`mesodem_protocols::strength_envelope`]),
/// and the macroscopic φ beside the bond-level φ of this calibration and of the paper.
pub(super) fn confined_section(s: &mut String, m: &MixtureSummary) {
    use mesodem_protocols::{fit_hoek_brown, fit_mohr_coulomb};
    s.push_str("\n### (f) Beyond the paper: confined (biaxial) compression and the strength envelope\n\nThe prism between four frictionless walls at the calibrated strengths, the side walls servo-controlled to hold σ3 (PFC's biaxial test, `mesodem_protocols::biaxial`); the curve is q = σ1 − σ3 against the axial strain. Confinement error: max |σ3,m − σ3|/σ3 up to the peak over every sample / over the steady samples (no element broken in the sampling interval).\n\n| σ3 (MPa) | σ1 at the peak (MPa) | σ3,m at the peak (MPa) | q peak (MPa) | confinement error, all / steady | stop | steps (confinement + loading) |\n|---|---|---|---|---|---|---|\n");
    let pct = |e: Option<f64>| e.map_or_else(|| "–".into(), |e| format!("{:.2} %", 100.0 * e));
    let mut points = Vec::new();
    for r in &m.confined {
        let Some(c) = r.confined else { continue };
        points.extend(c.strength_point);
        let [s3, s1] = c.strength_point.unwrap_or([f64::NAN; 2]);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} / {} | {:?} | {} + {} |",
            mpa(c.confining_stress),
            mpa(s1),
            mpa(s3),
            mpa(r.peak_stress),
            pct(c.confinement_error),
            pct(c.steady_confinement_error),
            r.stop,
            r.seating_cycles,
            r.steps
        );
    }
    let bond = m.calibrated.friction_angle.to_degrees();
    let paper = m
        .preset
        .paper
        .map_or(f64::NAN, |q| q.strengths.friction_angle.to_degrees());
    match fit_mohr_coulomb(&points, 0.95) {
        Ok(f) => {
            let deg = |i: Option<[f64; 2]>| {
                i.map_or_else(
                    || "no interval".into(),
                    |[a, b]| format!("95 % [{:.1}, {:.1}]°", a.to_degrees(), b.to_degrees()),
                )
            };
            let mpas = |i: Option<[f64; 2]>| {
                i.map_or_else(
                    || "no interval".into(),
                    |[a, b]| format!("95 % [{}, {}] MPa", mpa(a), mpa(b)),
                )
            };
            let _ = writeln!(
                s,
                "\nMohr–Coulomb envelope σ1 = q + kσ3 ({} points): q = {} MPa, k = {:.3}; **c = {} MPa** ({}), **φ = {:.1}°** ({}).",
                f.points,
                mpa(f.intercept),
                f.slope,
                mpa(f.cohesion),
                mpas(f.cohesion_interval),
                f.friction_angle.to_degrees(),
                deg(f.friction_angle_interval)
            );
            let _ = writeln!(
                s,
                "The specimen's friction angle against the joints' φ: {:.1}° macroscopic, {:.2}° calibrated (bond level), {:.2}° in the paper's calibration. The bond-level φ of the (c, φ) family is not the specimen's angle of internal friction; this series measures the envelope at the calibrated member of the family only.",
                f.friction_angle.to_degrees(),
                bond,
                paper
            );
        }
        Err(e) => {
            let _ = writeln!(s, "\nMohr–Coulomb envelope not fitted: {e}.");
        }
    }
    match fit_hoek_brown(&points) {
        Ok(h) => {
            let _ = writeln!(
                s,
                "Hoek–Brown envelope (intact, s = 1): σc = {} MPa, m = {:.2}, rms residual {} MPa.\n",
                mpa(h.uniaxial_strength),
                h.m,
                mpa(h.rms_residual)
            );
        }
        Err(e) => {
            let _ = writeln!(s, "Hoek–Brown envelope not fitted: {e}.\n");
        }
    }
    runs_table(s, &m.confined, None);
}

/// The lab tests' tension into the softening branch: G_F = ∫σ dw (Hillerborg, Modéer &
/// Petersson 1976; `mesodem_protocols::fracture_energy`), the opening and the stress at the
/// end, the gauge; µm and mm here, SI in `summary.json`.
pub(super) fn softening_section(s: &mut String, m: &MixtureSummary, r: &SofteningRun) {
    let g = r.reading.fracture_energy;
    let opt = |x: Option<f64>, k: f64, digits: usize| {
        x.map_or_else(|| "–".into(), |v| format!("{:.*}", digits, k * v))
    };
    let _ = writeln!(
        s,
        "
### (g) Beyond the paper: direct tension into the softening branch, fracture energy

The tension rig of (d) at the calibrated strengths, continued after the peak until the stress falls below {:.0} % of it (the prediction stops at {:.0} %). G_F = ∫σ dw from the peak to the last sample, w the crack opening across the most damaged section (the relative displacement of two gauge lines L_g apart, less its elastic part σL_g/E_g; `mesodem_protocols::crack_opening`; the fictitious crack model of Hillerborg, Modéer & Petersson 1976). σ end/peak: the stress at the last sample over the peak, the truncation of the tail (G_F is a lower bound missing at most that fraction of σt times the rest of the opening). w at the peak should be ≈ 0 (the gauge's elastic part removed).

| G_F (J/m²) | σ end/peak | w end (µm) | w at the peak (µm) | L_g (mm) | peak (MPa) | stop | steps |
|---|---|---|---|---|---|---|---|
| {} | {} | {} | {} | {} | {} | {:?} | {} |
",
        100.0 * r.reading.post_peak_fraction,
        100.0 * m.protocols.tension.post_peak_fraction,
        opt(g.map(|g| g.value), 1.0, 1),
        opt(g.map(|g| g.final_stress_fraction), 1.0, 3),
        opt(g.map(|g| g.final_opening), 1e6, 2),
        opt(g.map(|g| g.opening_at_peak), 1e6, 3),
        opt(r.reading.gauge_length, 1e3, 2),
        mpa(r.record.peak_stress),
        r.record.stop,
        r.record.steps
    );
    runs_table(s, std::slice::from_ref(&r.record), None);
}

/// The lab tests' servo-controlled compression into the post-peak: how far past the peak it
/// went, the energy dissipated there, the set-point error and K/U after the peak.
pub(super) fn servo_section(s: &mut String, m: &MixtureSummary, r: &ServoRun) {
    let reading = &r.reading;
    let frac = |x: Option<f64>| x.map_or_else(|| "–".into(), |v| format!("{v:.3}"));
    let dissipated = reading
        .post_peak_energy
        .map_or_else(|| "–".into(), |e| format!("{:.3e}", e.dissipated));
    let error = reading.tracking.as_ref().map_or_else(
        || "– (switch stress not reached)".into(),
        |t| {
            format!(
                "{:.1} % / {:.1} % ({} windows); quiet {:.1} % / {:.1} % ({}){}",
                100.0 * t.all.rms,
                100.0 * t.all.max,
                t.all.windows,
                100.0 * t.quiet.rms,
                100.0 * t.quiet.max,
                t.quiet.windows,
                reading
                    .tracking_around_peak
                    .map_or_else(String::new, |a| format!(
                        "; quiet before / after the peak {:.1} % ({}) / {:.1} % ({})",
                        100.0 * a.quiet_before.max,
                        a.quiet_before.windows,
                        100.0 * a.quiet_after.max,
                        a.quiet_after.windows
                    ))
            )
        },
    );
    let ku = &reading.kinetic_ratio;
    let _ = writeln!(
        s,
        "
### (h) Beyond the paper: servo-controlled compression into the post-peak

The compression rig of (c) at the calibrated strengths, the platens under axial control up to 30 MPa and then under the lateral-strain-rate servo (`mesodem_protocols::servo_control`: gains from the specimen, crack-arrest kicks), stopped when the stress falls below 30 % of the peak after it. Post-peak reached: the run ended on that stop. Lowest σ/peak: the lowest stress after the peak over the peak. D: the energy dissipated after the peak, W − ΔU − ΔK (platen work less the changes of stored and kinetic energy, J, over the specimen's thickness t; Hudson, Crouch & Fairhurst 1972). Set-point error: the lateral strain rate's relative error over windows of one time constant after the settle-in, rms / max, over every window and over the quiet ones (no element broken), and the quiet windows' max before and after the peak. K/U: kinetic over stored energy, the quasi-static indicator (axial control's prediction, (c): {} MPa).

| post-peak reached | lowest σ/peak | peak (MPa) | D after the peak (J) | set-point error, rms / max | K/U at the peak | K/U max after the peak (all / quiet) | stop | steps |
|---|---|---|---|---|---|---|---|---|
| {} | {} | {} | {} | {} | {:.2e} | {} / {} | {:?} | {} |
",
        mpa(m.compression.peak_stress),
        if r.post_peak.reached { "yes" } else { "no" },
        frac(r.post_peak.lowest_stress_fraction),
        mpa(r.record.peak_stress),
        dissipated,
        error,
        ku.at_peak,
        ku.max_after_peak
            .map_or_else(|| "–".into(), |k| format!("{:.2e}", k.ratio)),
        ku.max_quiet_after_peak
            .map_or_else(|| "–".into(), |k| format!("{k:.2e}")),
        r.record.stop,
        r.record.steps
    );
    runs_table(s, std::slice::from_ref(&r.record), None);
}
