//! Validated flat-joint parameters (Potyondy 2012; the properties of Itasca's PFC flat-joint
//! model; `docs/theory.md §"Flat joint: interface geometry"`).

use mesodem_core::Real;
use mesodem_core::checks::{in_range, non_negative, positive};
use mesodem_core::unit_factor::{is_one, one};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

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
///
/// Stored form: the fields below in order, [`Self::interface_strength_factor`] only when it is
/// not 1, so that every file, checkpoint fingerprint and hash of a law without an interface
/// factor keeps its bytes. In a text format (JSON, TOML) it is an optional key; in the binary
/// form (postcard, which cannot skip a field) it rides on the breakage rule, whose variant
/// index 0 or 1 is written as before and 2 or 3 (the same rules) is followed by the factor.
#[derive(Debug, Clone, Copy, PartialEq)]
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
    /// Interface (ITZ) strength factor β > 0 (-): the bonded strengths of a joint between
    /// particles of different phases (paste–aggregate) are β·σ_t and β·c; those of a joint
    /// between particles of one phase (paste–paste, aggregate–aggregate) are σ_t and c. The
    /// friction angle φ and the residual friction μ are the same for every joint: β scales
    /// the strengths, not the slope of the envelope.
    ///
    /// Default 1, Yang et al. 2026 (§ contact law): all phase pairs share (σ_t, c, φ, μ), only
    /// the stiffnesses differ by phase pair. β < 1 is the weaker interfacial transition zone
    /// of many concrete meso-models, where the paste–aggregate bonds are given a fraction of
    /// the mortar's strengths (a DEM example: Zhao, Wu, Liu & Zhang 2022, Theor. Appl. Fract.
    /// Mech. 120, 103415; Sinaie, Ngo & Nguyen 2018, Comput. Struct. 196, 173–185). Finite
    /// and > 0: β = 0 would leave a bond that breaks at the first tension or shear, which is
    /// the unbonded ("slit") joint of [`crate::Bonding::Unbonded`], not a strength.
    pub interface_strength_factor: Real,
}

impl FlatJointParams {
    /// Validated parameters with PFC2D defaults for the rest: N_r = 2, λ = 1, faces touching
    /// at installation, shear dropping to zero at breakage, the paper's equal strengths at
    /// every phase pair (interface factor 1).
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
            interface_strength_factor: 1.0,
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

    /// The same parameters with interface (ITZ) strength factor `factor`
    /// ([`Self::interface_strength_factor`]), validated.
    pub fn with_interface_strength_factor(mut self, factor: Real) -> Result<Self, ContactError> {
        self.interface_strength_factor = factor;
        self.validate()?;
        Ok(self)
    }

    /// The bonded strengths (σ_t, c) of a joint between particles of different phases:
    /// β·σ_t and β·c (bit for bit σ_t and c when β = 1).
    #[must_use]
    pub fn interface_strengths(&self) -> (Real, Real) {
        let beta = self.interface_strength_factor;
        (self.tensile_strength * beta, self.cohesion * beta)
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
        positive("interface_strength_factor", self.interface_strength_factor)?;
        Ok(())
    }
}

/// The fields of [`FlatJointParams`] that both stored forms write as they are, in order;
/// the last two are each form's own (read back as the defaults, then set by the form).
#[derive(Serialize, Deserialize)]
#[serde(remote = "FlatJointParams")]
struct StoredFields {
    materials: PhaseTable<ElasticProps>,
    tensile_strength: Real,
    cohesion: Real,
    friction_angle: Real,
    friction: Real,
    elements: usize,
    radius_multiplier: Real,
    installation: Installation,
    #[serde(skip)]
    shear_after_break: ShearAfterBreak,
    #[serde(skip, default = "one")]
    interface_strength_factor: Real,
}

/// [`FlatJointParams`] in a text format: the interface factor an optional key.
#[derive(Serialize, Deserialize)]
#[serde(rename = "FlatJointParams")]
struct TextParams {
    #[serde(flatten, with = "StoredFields")]
    fields: FlatJointParams,
    shear_after_break: ShearAfterBreak,
    #[serde(default = "one", skip_serializing_if = "is_one")]
    interface_strength_factor: Real,
}

/// [`FlatJointParams`] in the binary form: the interface factor carried by the breakage rule
/// (postcard writes the nested fields inline: the bytes of one flat field list).
#[derive(Serialize, Deserialize)]
#[serde(rename = "FlatJointParams")]
struct BinaryParams {
    #[serde(with = "StoredFields")]
    fields: FlatJointParams,
    shear_after_break: StoredBreakRule,
}

/// The breakage rule of the binary form: [`ShearAfterBreak`]'s two variants (indices 0 and
/// 1, the bytes written before the interface factor existed) and the same two with an
/// interface factor ≠ 1.
#[derive(Serialize, Deserialize)]
#[serde(rename = "ShearAfterBreak")]
enum StoredBreakRule {
    Zero,
    CoulombLimit,
    ZeroWithInterfaceFactor(Real),
    CoulombLimitWithInterfaceFactor(Real),
}

impl Serialize for FlatJointParams {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let p = *self;
        if s.is_human_readable() {
            TextParams {
                fields: p,
                shear_after_break: p.shear_after_break,
                interface_strength_factor: p.interface_strength_factor,
            }
            .serialize(s)
        } else {
            let beta = p.interface_strength_factor;
            let rule = match (p.shear_after_break, is_one(&beta)) {
                (ShearAfterBreak::Zero, true) => StoredBreakRule::Zero,
                (ShearAfterBreak::CoulombLimit, true) => StoredBreakRule::CoulombLimit,
                (ShearAfterBreak::Zero, false) => StoredBreakRule::ZeroWithInterfaceFactor(beta),
                (ShearAfterBreak::CoulombLimit, false) => {
                    StoredBreakRule::CoulombLimitWithInterfaceFactor(beta)
                }
            };
            BinaryParams {
                fields: p,
                shear_after_break: rule,
            }
            .serialize(s)
        }
    }
}

impl<'de> Deserialize<'de> for FlatJointParams {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        if d.is_human_readable() {
            let t = TextParams::deserialize(d)?;
            Ok(Self {
                shear_after_break: t.shear_after_break,
                interface_strength_factor: t.interface_strength_factor,
                ..t.fields
            })
        } else {
            let b = BinaryParams::deserialize(d)?;
            let (shear_after_break, interface_strength_factor) = match b.shear_after_break {
                StoredBreakRule::Zero => (ShearAfterBreak::Zero, 1.0),
                StoredBreakRule::CoulombLimit => (ShearAfterBreak::CoulombLimit, 1.0),
                StoredBreakRule::ZeroWithInterfaceFactor(f) => (ShearAfterBreak::Zero, f),
                StoredBreakRule::CoulombLimitWithInterfaceFactor(f) => {
                    (ShearAfterBreak::CoulombLimit, f)
                }
            };
            Ok(Self {
                shear_after_break,
                interface_strength_factor,
                ..b.fields
            })
        }
    }
}
