#![allow(clippy::float_cmp)] // exact zeros and exact arithmetic are asserted on purpose
//! Invalid parameters give a typed error naming the field, the value and the range.

use mesodem_contact::*;
use mesodem_core::{Interval, InvalidValue};

fn props() -> PhaseTable<ElasticProps> {
    PhaseTable::uniform(ElasticProps {
        modulus: 35e9,
        stiffness_ratio: 2.5,
    })
}

fn base() -> FlatJointParams {
    FlatJointParams::new(props(), 15e6, 180e6, 0.2, 0.0).unwrap()
}

/// Elastic properties as given, unchecked.
fn elastic(modulus: f64, stiffness_ratio: f64) -> ElasticProps {
    ElasticProps {
        modulus,
        stiffness_ratio,
    }
}

/// [`base`] with its elastic table changed by `change`.
fn with_materials(change: impl FnOnce(&mut PhaseTable<ElasticProps>)) -> FlatJointParams {
    let mut materials = props();
    change(&mut materials);
    FlatJointParams {
        materials,
        ..base()
    }
}

fn field_of(err: ContactError) -> &'static str {
    match err {
        ContactError::Invalid(InvalidValue { name, .. }) => name,
        ContactError::ElementCount { .. } => "elements",
        _ => "?",
    }
}

#[test]
fn each_invalid_field_is_named() {
    let cases: Vec<(FlatJointParams, &str)> = vec![
        (
            FlatJointParams {
                tensile_strength: -1.0,
                ..base()
            },
            "tensile_strength",
        ),
        (
            FlatJointParams {
                cohesion: -1e-9,
                ..base()
            },
            "cohesion",
        ),
        (
            FlatJointParams {
                friction_angle: -0.1,
                ..base()
            },
            "friction_angle",
        ),
        (
            FlatJointParams {
                friction_angle: std::f64::consts::FRAC_PI_2,
                ..base()
            },
            "friction_angle",
        ),
        (
            FlatJointParams {
                friction: -0.5,
                ..base()
            },
            "friction",
        ),
        (
            FlatJointParams {
                elements: 0,
                ..base()
            },
            "elements",
        ),
        (
            FlatJointParams {
                elements: MAX_ELEMENTS + 1,
                ..base()
            },
            "elements",
        ),
        (
            FlatJointParams {
                radius_multiplier: 0.0,
                ..base()
            },
            "radius_multiplier",
        ),
        (
            FlatJointParams {
                radius_multiplier: -1.0,
                ..base()
            },
            "radius_multiplier",
        ),
        (
            FlatJointParams {
                tensile_strength: f64::NAN,
                ..base()
            },
            "tensile_strength",
        ),
        (
            FlatJointParams {
                cohesion: f64::INFINITY,
                ..base()
            },
            "cohesion",
        ),
        (
            FlatJointParams {
                friction: f64::NAN,
                ..base()
            },
            "friction",
        ),
        (with_materials(|m| m.paste = elastic(0.0, 2.0)), "modulus"),
        (
            with_materials(|m| m.aggregate = elastic(-7e10, 2.0)),
            "modulus",
        ),
        (
            with_materials(|m| m.paste = elastic(1e9, f64::NAN)),
            "stiffness_ratio",
        ),
    ];
    for (p, field) in cases {
        let err = FlatJoint::new(p).unwrap_err();
        assert_eq!(field_of(err.clone()), field, "{err}");
        assert!(!err.to_string().is_empty());
    }
}

#[test]
fn messages_give_value_and_range() {
    let err = FlatJoint::new(FlatJointParams {
        friction_angle: 2.0,
        ..base()
    })
    .unwrap_err();
    assert_eq!(
        err,
        ContactError::Invalid(InvalidValue {
            name: "friction_angle",
            value: 2.0,
            range: Interval::closed_open(0.0, std::f64::consts::FRAC_PI_2),
        })
    );
    assert_eq!(
        err.to_string(),
        "friction_angle = 2 is outside the admissible range [0, 1.5707963267948966)"
    );
    let err = base().with_elements(40).unwrap_err();
    assert_eq!(
        err,
        ContactError::ElementCount {
            value: 40,
            max: MAX_ELEMENTS
        }
    );
    assert_eq!(
        err.to_string(),
        "elements = 40 is outside the admissible range [1, 8]"
    );
    let err = FlatJoint::new(FlatJointParams {
        cohesion: f64::NAN,
        ..base()
    })
    .unwrap_err();
    assert!(matches!(
        err,
        ContactError::Invalid(InvalidValue { name: "cohesion", value, range })
            if value.is_nan() && range == Interval::NON_NEGATIVE
    ));
    assert_eq!(
        err.to_string(),
        "cohesion = NaN is outside the admissible range [0, ∞)"
    );
}

#[test]
fn edge_values_are_accepted() {
    for p in [
        FlatJointParams {
            tensile_strength: 0.0,
            cohesion: 0.0,
            ..base()
        },
        FlatJointParams {
            friction_angle: 89.9f64.to_radians(),
            ..base()
        },
        FlatJointParams {
            elements: 1,
            ..base()
        },
        FlatJointParams {
            elements: MAX_ELEMENTS,
            ..base()
        },
    ] {
        assert!(FlatJoint::new(p).is_ok());
    }
}

#[test]
fn linear_parameters_are_validated() {
    let ok = LinearStiffness::Constant {
        normal: 1e8,
        shear: 4e7,
    };
    assert!(LinearParams::new(ok, 0.5, 0.5).is_ok());
    let bad = [
        (
            LinearParams::new(
                LinearStiffness::Constant {
                    normal: 0.0,
                    shear: 1.0,
                },
                0.5,
                0.0,
            ),
            "normal_stiffness",
        ),
        (
            LinearParams::new(
                LinearStiffness::Constant {
                    normal: 1.0,
                    shear: f64::NAN,
                },
                0.5,
                0.0,
            ),
            "shear_stiffness",
        ),
        (LinearParams::new(ok, -0.1, 0.0), "friction"),
        (LinearParams::new(ok, 0.1, 1.5), "normal_damping"),
        (LinearParams::new(ok, 0.1, -0.5), "normal_damping"),
        (
            LinearParams::new(
                LinearStiffness::Deformability(PhaseTable::uniform(ElasticProps {
                    modulus: -1.0,
                    stiffness_ratio: 1.0,
                })),
                0.1,
                0.0,
            ),
            "modulus",
        ),
    ];
    for (r, field) in bad {
        assert_eq!(field_of(r.unwrap_err()), field);
    }
}
