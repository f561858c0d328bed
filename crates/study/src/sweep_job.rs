//! The description of one run of a study: which knob it moves, to what value, and the whole
//! setting ([`crate::Sweep::jobs`] plans them, [`crate::run_job`] runs one).

use serde::{Deserialize, Serialize};

use crate::{Knob, KnobValues};

/// One run of a study: the knob moved away from the reference (`None` for the reference and
/// the extra runs), the row's label and value, and the setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepJob {
    /// The knob moved; `None` for the reference and the extra runs.
    pub knob: Option<Knob>,
    /// `reference`, the knob's name, or the extra run's label.
    pub label: String,
    /// The knob's value (the reference and extra runs: 0).
    pub value: f64,
    /// Every knob of the run.
    pub setting: KnobValues,
}

impl SweepJob {
    /// A name for the run in messages: `reference`, `damping = 0.3`, `noise_floor`.
    #[must_use]
    pub fn name(&self) -> String {
        match self.knob {
            Some(_) => format!("{} = {}", self.label, self.value),
            None => self.label.clone(),
        }
    }
}
