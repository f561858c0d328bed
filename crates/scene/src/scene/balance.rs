//! Running a scene: a fixed number of steps, or the balanced-state solve (cycling until the
//! balanced ratio falls below a tolerance; Itasca PFC `model solve` ratio, Yang et al. 2026,
//! §4.3.2; `docs/theory.md §"Balanced state"`), with observers.

use mesodem_contact::ContactLaw;
use mesodem_core::Real;
use serde::{Deserialize, Serialize};

use super::{BalanceParams, Scene};
use crate::{BodyForce, Loading, Observer, SceneError, Walls};

/// Outcome of a balanced-state solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BalanceOutcome {
    /// Cycles run.
    pub cycles: u64,
    /// Final balanced ratio.
    pub ratio: Real,
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    /// Runs `steps` steps, calling each observer after every step whose count is a multiple of
    /// its period.
    pub fn run(
        &mut self,
        steps: u64,
        observers: &mut [&mut dyn Observer<Self>],
    ) -> Result<(), SceneError> {
        for _ in 0..steps {
            self.step()?;
            self.notify(observers)?;
        }
        Ok(())
    }

    fn notify(&self, observers: &mut [&mut dyn Observer<Self>]) -> Result<(), SceneError> {
        for o in observers.iter_mut() {
            if self.step.is_multiple_of(o.every().max(1)) {
                o.observe(self).map_err(|e| SceneError::Observer {
                    step: self.step,
                    message: e.to_string(),
                })?;
            }
        }
        Ok(())
    }

    /// Cycles until the balanced ratio (see [`StepStats::ratio`](super::StepStats::ratio))
    /// is below `params.tol`, or fails with [`SceneError::NotBalanced`] at the cycle cap.
    pub fn solve_balanced(
        &mut self,
        params: &BalanceParams,
        observers: &mut [&mut dyn Observer<Self>],
    ) -> Result<BalanceOutcome, SceneError> {
        let params = BalanceParams::new(params.tol, params.max_cycles)?;
        for cycles in 1..=params.max_cycles {
            self.step()?;
            self.notify(observers)?;
            if self.stats.ratio < params.tol {
                return Ok(BalanceOutcome {
                    cycles,
                    ratio: self.stats.ratio,
                });
            }
        }
        Err(SceneError::NotBalanced {
            cycles: params.max_cycles,
            ratio: self.stats.ratio,
            tol: params.tol,
        })
    }
}
