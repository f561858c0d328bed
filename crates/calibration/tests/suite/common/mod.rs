//! Shared fixtures of the calibration tests: the quick prisms, each generated once per test
//! binary (genesis is deterministic, so every test gets the specimen it would have made).

use std::sync::OnceLock;

use mesodem_calibration::{MixturePreset, SpecimenScale, TestSpecimen, prism_specimen};

/// The quick M20L30 prism of [`prism_specimen`] for `seed` (0–7), generated on first use.
pub fn quick_prism(seed: u64) -> &'static TestSpecimen {
    static PRISMS: [OnceLock<TestSpecimen>; 8] = [const { OnceLock::new() }; 8];
    PRISMS[usize::try_from(seed).unwrap()].get_or_init(|| {
        prism_specimen(&MixturePreset::m20l30(), SpecimenScale::Quick, seed).unwrap()
    })
}
