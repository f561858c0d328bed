//! Validated flat-joint parameters (Potyondy 2012; the properties of Itasca's PFC flat-joint
//! model; `docs/theory.md §"Flat joint: interface geometry"`).

use mesodem_core::Real;
use mesodem_core::checks::{in_range, non_negative, positive};
use serde::{Deserialize, Serialize};

use crate::deformability::{ElasticProps, PhaseTable};
use crate::error::ContactError;

/// Largest supported number of elements per interface, and the default capacity N of
/// [`FlatJointState<N>`](crate::FlatJointState) (the length of its `shear` array; a scene of
/// smaller N_r may run on a smaller capacity,
/// [`FlatJointState::resized`](crate::FlatJointState::resized)).
///
/// Eight covers every N_r the project uses (PFC2D's default 2, the work–precision study's
/// reference 8); a larger N_r is refused with [`ContactError::ElementCount`] when the
/// parameters are built. The capacity sets the size of every joint's state, which the contact
/// pass streams through memory once per step: 16 elements made the state 240 bytes and the
/// 25,000-disk benchmark about 15 % slower than 8 do (docs/performance.md).
pub const MAX_ELEMENTS: usize = 8;

/// Relative margin by which the intact-joint screen of `FlatJoint::respond` keeps clear of
/// the strength envelope (the screen's stresses differ from the element loop's by a few ulps).
pub(crate) const SCREEN_MARGIN: Real = 1e-10;

/// How the interface faces are created at installation (Potyondy 2015; Itasca fistPkg;
/// `docs/theory.md §"Flat joint: installation"`, UNCONFIRMED which
/// one PFC 6 uses; the default follows Itasca's own flat-jointed material example).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Installation {
    /// Faces created touching, g₀ = 0: a joint starts force-free even if the grains overlap.
    #[default]
    Touching,
    /// Faces created at the current contact gap, g₀ = g_c: overlapped grains start with
    /// compressive element forces (locked-in packing stress).
    CurrentGap,
}

/// What happens to an element's shear force on the update in which its bond breaks
/// (Itasca PFC 7 `fj_resmode`; `docs/theory.md §"Flat joint: breakage"`, UNCONFIRMED in PFC 6;
/// moot when μ = 0 as in Yang et al. 2026).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ShearAfterBreak {
    /// The shear force drops to zero and rebuilds frictionally (PFC 7 residual mode 0).
    #[default]
    Zero,
    /// The shear force is kept and limited to the Coulomb value μ·max(−F_n, 0).
    CoulombLimit,
}

/// Parameters of the 2-D flat joint (Potyondy 2012; Itasca PFC flat-joint model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatJointParams {
    /// Effective modulus E* (Pa) and stiffness ratio κ* of each phase (deformability method).
    pub materials: PhaseTable<ElasticProps>,
    /// Tensile strength σ_t (Pa), ≥ 0.
    pub tensile_strength: Real,
    /// Cohesion c (Pa), ≥ 0.
    pub cohesion: Real,
    /// Friction angle φ of the bonded shear envelope (rad), in [0, π/2).
    pub friction_angle: Real,
    /// Residual friction coefficient μ of unbonded elements (-), ≥ 0.
    pub friction: Real,
    /// Number of elements N_r along the interface, in 1..=[`MAX_ELEMENTS`] (PFC2D default 2).
    pub elements: usize,
    /// Radius multiplier λ > 0: interface half-length R = λ·min(R₁, R₂).
    pub radius_multiplier: Real,
    /// How faces are created at installation.
    pub installation: Installation,
    /// Shear force of an element on the update it breaks.
    pub shear_after_break: ShearAfterBreak,
}

impl FlatJointParams {
    /// Validated parameters with PFC2D defaults for the rest: N_r = 2, λ = 1, faces touching
    /// at installation, shear dropping to zero at breakage.
    pub fn new(
        materials: PhaseTable<ElasticProps>,
        tensile_strength: Real,
        cohesion: Real,
        friction_angle: Real,
        friction: Real,
    ) -> Result<Self, ContactError> {
        let p = Self {
            materials,
            tensile_strength,
            cohesion,
            friction_angle,
            friction,
            elements: 2,
            radius_multiplier: 1.0,
            installation: Installation::default(),
            shear_after_break: ShearAfterBreak::default(),
        };
        p.validate()?;
        Ok(p)
    }

    /// The same parameters with `elements` elements, validated.
    pub fn with_elements(mut self, elements: usize) -> Result<Self, ContactError> {
        self.elements = elements;
        self.validate()?;
        Ok(self)
    }

    /// The same parameters with radius multiplier `lambda`, validated.
    pub fn with_radius_multiplier(mut self, lambda: Real) -> Result<Self, ContactError> {
        self.radius_multiplier = lambda;
        self.validate()?;
        Ok(self)
    }

    /// The same parameters with another installation rule.
    #[must_use]
    pub fn with_installation(mut self, installation: Installation) -> Self {
        self.installation = installation;
        self
    }

    /// The same parameters with another breakage rule for the shear force.
    #[must_use]
    pub fn with_shear_after_break(mut self, rule: ShearAfterBreak) -> Self {
        self.shear_after_break = rule;
        self
    }

    /// The same parameters with other strengths (σ_t, c in Pa), validated.
    pub fn with_strengths(
        mut self,
        tensile_strength: Real,
        cohesion: Real,
    ) -> Result<Self, ContactError> {
        self.tensile_strength = tensile_strength;
        self.cohesion = cohesion;
        self.validate()?;
        Ok(self)
    }

    /// The same parameters with a whole bond strength set: tensile strength σ_t and cohesion c
    /// (Pa), friction angle φ (rad) of the shear envelope and residual friction μ of unbonded
    /// elements, validated once.
    pub fn with_bond(
        mut self,
        tensile_strength: Real,
        cohesion: Real,
        friction_angle: Real,
        friction: Real,
    ) -> Result<Self, ContactError> {
        self.tensile_strength = tensile_strength;
        self.cohesion = cohesion;
        self.friction_angle = friction_angle;
        self.friction = friction;
        self.validate()?;
        Ok(self)
    }

    /// Checks every field; the error names the field, the value and the admissible range.
    pub fn validate(&self) -> Result<(), ContactError> {
        self.materials.validate()?;
        non_negative("tensile_strength", self.tensile_strength)?;
        non_negative("cohesion", self.cohesion)?;
        in_range(
            "friction_angle",
            self.friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )?;
        non_negative("friction", self.friction)?;
        if self.elements == 0 || self.elements > MAX_ELEMENTS {
            return Err(ContactError::ElementCount {
                value: self.elements,
                max: MAX_ELEMENTS,
            });
        }
        positive("radius_multiplier", self.radius_multiplier)?;
        Ok(())
    }
}
