//! The report's seed-ensemble section: per mixture, every quantity's mean ± sd, range and
//! member count next to the experiment and the paper.

use std::fmt::Write as _;

use mesodem_calibration::{EnsembleSummary, MixturePreset, QUANTITIES};

/// A value in the report's unit of its SI unit: MPa, GPa for moduli, degrees, percent.
fn shown(name: &str, unit: &str, x: f64) -> f64 {
    match (unit, name) {
        ("Pa", n) if n.starts_with("elastic_modulus") => x / 1e9,
        ("Pa", _) => x / 1e6,
        ("rad", _) => x.to_degrees(),
        (_, n) if n.ends_with("strain") => 100.0 * x,
        _ => x,
    }
}

/// The report's ensemble section: per mixture, every quantity's mean ± sd, range and member
/// count next to the experiment and the paper.
#[must_use]
pub fn ensemble_markdown(e: &EnsembleSummary) -> String {
    let mut s = String::from("## Seed ensemble\n\n");
    let seeds: Vec<String> = e.seeds.iter().map(u64::to_string).collect();
    let _ = writeln!(
        s,
        "The whole pipeline repeated on {} genesis seeds ({}; same indentation data): mean ± sample standard deviation over the seeds, the range, and the member count n (members without a value, e.g. a modulus window not crossed, are left out). The mixture sections below are the base seed's run.\n",
        e.seeds.len(),
        seeds.join(", ")
    );
    for m in &e.mixtures {
        let _ = writeln!(
            s,
            "### {}\n\n| quantity | mean ± sd | range | n | experiment | paper |\n|---|---|---|---|---|---|",
            m.name
        );
        let preset = m.members.first().map(|x| &x.preset);
        for q in &QUANTITIES {
            let Some(st) = m.statistic(q.name) else {
                continue;
            };
            let f = |x: f64| shown(q.name, q.unit, x);
            let reference = |r: fn(&MixturePreset) -> Option<f64>| {
                preset
                    .and_then(r)
                    .map_or_else(|| "–".into(), |x| format!("{:.3}", f(x)))
            };
            let _ = writeln!(
                s,
                "| {} | {:.3} ± {} | {:.3} – {:.3} | {} | {} | {} |",
                q.label,
                f(st.mean),
                st.sd
                    .map_or_else(|| "–".into(), |d| format!("{:.3}", f(d).abs())),
                f(st.range[0]),
                f(st.range[1]),
                st.n,
                reference(q.experiment),
                reference(q.paper)
            );
        }
        s.push('\n');
    }
    s
}
