//! proptest strategies and a two-body rig for property tests of contact laws (feature
//! `proptest-support`). Downstream crates use them to test their own laws the same way.

use mesodem_core::{Phase, Real, Vec2};
use proptest::prelude::*;

pub use crate::rig::{MotionStep, PairRig};
use crate::{ElasticProps, FlatJointParams, PhaseTable};

/// Log-uniform value in [lo, hi].
pub fn log_uniform(lo: Real, hi: Real) -> impl Strategy<Value = Real> {
    (lo.ln()..hi.ln()).prop_map(Real::exp)
}

/// E* from 1e3 to 1e13 Pa and κ* from 1 to 4.
pub fn elastic_props() -> impl Strategy<Value = ElasticProps> {
    (log_uniform(1e3, 1e13), 1.0..4.0).prop_map(|(modulus, stiffness_ratio)| ElasticProps {
        modulus,
        stiffness_ratio,
    })
}

/// Valid flat-joint parameters: any moduli, strengths relative to the paste modulus, friction
/// angle up to 89.9°, N_r from 1 to 8, λ from 0.5 to 1.
pub fn flat_joint_params() -> impl Strategy<Value = FlatJointParams> {
    (
        elastic_props(),
        elastic_props(),
        log_uniform(1e-6, 1e-2),
        log_uniform(1e-6, 1e-1),
        0.0..89.9f64,
        0.0..1.0f64,
        1usize..=8,
        0.5..1.0f64,
    )
        .prop_map(
            |(paste, aggregate, st, c, phi_deg, mu, n, lambda)| FlatJointParams {
                materials: PhaseTable { paste, aggregate },
                tensile_strength: st * paste.modulus,
                cohesion: c * paste.modulus,
                friction_angle: phi_deg.to_radians(),
                friction: mu,
                elements: n,
                radius_multiplier: lambda,
                installation: Default::default(),
                shear_after_break: Default::default(),
                interface_strength_factor: 1.0,
            },
        )
}

/// A pair of disks: radii from 0.1 to 10 mm with ratio up to 100:1, gap within ±1 % of the
/// smaller radius, any phases.
pub fn pair() -> impl Strategy<Value = PairRig> {
    (
        log_uniform(1e-4, 1e-2),
        log_uniform(0.01, 100.0),
        -0.01..0.01f64,
        any::<(bool, bool)>(),
    )
        .prop_map(|(r1, ratio, gap, (a, b))| {
            let r2 = (r1 * ratio).clamp(1e-4, 1e-2);
            let phase = |agg| if agg { Phase::Aggregate } else { Phase::Paste };
            PairRig::new(r1, r2, gap * r1.min(r2), (phase(a), phase(b)))
        })
}

/// A step of relative motion of size up to `scale` (fraction of the smaller radius; radians).
pub fn motion_step(scale: Real) -> impl Strategy<Value = MotionStep> {
    (-scale..scale, -scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, a1, a2)| {
        MotionStep {
            translation: Vec2::new(x, y),
            rotation1: a1,
            rotation2: a2,
        }
    })
}
