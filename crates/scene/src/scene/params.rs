//! The run-time parameters of a scene and of its balanced-state solve, validated on use, and
//! the worker pool its thread count builds.

use mesodem_integrator::IntegratorParams;
use serde::{Deserialize, Serialize};

use mesodem_core::checks::in_closed;
use mesodem_core::{Interval, InvalidValue, Real};

use crate::SceneError;

/// The worker pool of `threads` threads (in 1..=1024); `None` for one thread, which runs
/// without rayon.
pub(crate) fn worker_pool(
    threads: usize,
) -> Result<Option<std::sync::Arc<rayon::ThreadPool>>, SceneError> {
    in_closed("threads", threads as f64, 1.0, 1024.0)?;
    Ok(if threads > 1 {
        Some(std::sync::Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| SceneError::ThreadPool {
                    threads,
                    message: e.to_string(),
                })?,
        ))
    } else {
        None
    })
}

/// Run-time parameters of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneParams {
    /// Verlet skin (m), ≥ 0: candidate pairs are those within R_i + R_j + range + skin; the
    /// list is rebuilt when a particle (or wall) has moved more than skin/2.
    pub skin: Real,
    /// Detection range (m), ≥ 0: a contact forms when its gap ≤ range and is deleted when its
    /// gap > range and the law says it no longer persists.
    pub contact_range: Real,
    /// Worker threads (1 runs on the calling thread, without rayon).
    pub threads: usize,
    /// Integrator parameters (local damping, guard).
    pub integrator: IntegratorParams,
    /// Runaway guard: the run fails when the kinetic energy exceeds this factor times the
    /// energy put in (|K + U|_ref + |W_boundary| + |W_body|). `f64::INFINITY` disables it.
    pub kinetic_runaway: Real,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            skin: 0.0,
            contact_range: 0.0,
            threads: 1,
            integrator: IntegratorParams::default(),
            kinetic_runaway: 100.0,
        }
    }
}

/// Balanced-state solve parameters (Itasca PFC `model solve`; `docs/theory.md §"Balanced state"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BalanceParams {
    /// Tolerance on the balanced ratio (default 1e-5, Yang et al. 2026).
    pub tol: Real,
    /// Cycle cap (default 1,000,000); reaching it is [`SceneError::NotBalanced`].
    pub max_cycles: u64,
}

impl Default for BalanceParams {
    fn default() -> Self {
        Self {
            tol: 1e-5,
            max_cycles: 1_000_000,
        }
    }
}

impl BalanceParams {
    /// Validated parameters.
    pub fn new(tol: Real, max_cycles: u64) -> Result<Self, SceneError> {
        in_closed("balance tolerance", tol, f64::MIN_POSITIVE, 1.0)?;
        if max_cycles == 0 {
            return Err(InvalidValue {
                name: "max cycles",
                value: 0.0,
                range: Interval::closed(1.0, u64::MAX as f64),
            }
            .into());
        }
        Ok(Self { tol, max_cycles })
    }
}
