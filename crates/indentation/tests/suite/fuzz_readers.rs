//! Fuzz targets for the hardness-scaling coefficient tables (TOML and JSON): random bytes and
//! mutated valid tables give coefficients that validate, or `IndentationError::CoefficientTable` /
//! a validation error, never a panic; a table that loads can be evaluated. Cases:
//! `MESODEM_FUZZ_CASES` (default 512). The curve reader's targets are in `readers.rs`.

use std::sync::LazyLock;

use mesodem_core::fuzz;
use mesodem_indentation::elastic_scaling::PorousScheme;
use mesodem_indentation::hardness_scaling::{HardnessCoefficients, HardnessScaling};
use proptest::prelude::*;

fn coefficients() -> HardnessCoefficients {
    HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent)
}

static TOML: LazyLock<Vec<u8>> =
    LazyLock::new(|| toml::to_string(&coefficients()).unwrap().into_bytes());
static JSON: LazyLock<Vec<u8>> =
    LazyLock::new(|| serde_json::to_vec_pretty(&coefficients()).unwrap());

#[test]
fn the_valid_tables_read_back() {
    let t = HardnessCoefficients::from_toml_str(std::str::from_utf8(&TOML).unwrap()).unwrap();
    let j = HardnessCoefficients::from_json_str(std::str::from_utf8(&JSON).unwrap()).unwrap();
    assert_eq!(t, coefficients());
    assert_eq!(j, coefficients());
}

/// A table that loaded must evaluate without panicking over the admissible range.
fn evaluate(c: &HardnessCoefficients) {
    for alpha in [0.0, 0.1, 0.3, 0.5] {
        let _ = c.h_s_over_c_s(alpha);
        for eta in [0.5, 0.7, 0.9, 1.0] {
            let _ = c.pi_h(alpha, eta);
        }
    }
}

proptest! {
    #![proptest_config(fuzz::config())]

    /// Coefficient table, TOML.
    #[test]
    fn fuzz_coefficients_toml(bytes in fuzz::input(TOML.clone(), 1024)) {
        if let Ok(c) = HardnessCoefficients::from_toml_str(&String::from_utf8_lossy(&bytes)) {
            evaluate(&c);
        }
    }

    /// Coefficient table, JSON.
    #[test]
    fn fuzz_coefficients_json(bytes in fuzz::input(JSON.clone(), 1024)) {
        if let Ok(c) = HardnessCoefficients::from_json_str(&String::from_utf8_lossy(&bytes)) {
            evaluate(&c);
        }
    }
}
