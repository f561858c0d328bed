//! Helpers for tests (feature `test-support`): the quick pipeline trimmed to a test's budget,
//! and a summary's JSON without what a run's timing changes.

use crate::pipeline_config::PipelineConfig;
use crate::specimens::SpecimenScale;

/// The JSON text of `value` without the fields that a run's timing changes, and the
/// trajectory-reuse and ledger counts (which depend on which runs a process made, not on any
/// result; as `.ci/compare_summaries.py` strips them): equal text is equal bits.
///
/// # Panics
/// If `value` has no JSON form (a map with non-string keys): a test's own type, never user
/// input (this module exists only under the `test-support` feature).
pub fn without_timings<T: serde::Serialize>(value: &T) -> String {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                for k in [
                    "wall_seconds",
                    "seconds",
                    "genesis_seconds",
                    "particle_steps_per_second",
                    "trajectory_reuse",
                    // which runs a resumed process read back from its ledger
                    "from_ledger",
                ] {
                    m.remove(k);
                }
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v =
        serde_json::to_value(value).expect("a summary record has a JSON form (string keys only)");
    strip(&mut v);
    v.to_string()
}

/// The quick pipeline at `seed`, trimmed so that a test fits its budget: three pairs, a coarse
/// inversion step, at most `flexure` / `compression` root-finder iterations. Every stage and
/// every kind of run is still there.
pub fn trimmed_quick(seed: u64, flexure: u64, compression: u64) -> PipelineConfig {
    let mut c = PipelineConfig::paper(SpecimenScale::Quick, seed);
    c.indentation_params.pairs = 3;
    c.indentation_params.inversion.alpha_step = 0.05;
    c.flexure.max_iterations = flexure;
    c.compression.max_iterations = compression;
    c
}
