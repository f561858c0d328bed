//! Linear contact law with Coulomb slip and an optional normal dashpot (Cundall & Strack 1979;
//! PFC linear model; `docs/theory.md §"Linear law"`). Used for packing, for grain–wall contacts and
//! for contacts that form after the joints were installed.

use mesodem_core::Real;
use mesodem_core::checks::{in_closed, non_negative, positive};
use serde::{Deserialize, Serialize};

use crate::deformability::{ElasticProps, PhaseTable, stiffness_per_area};
use crate::error::ContactError;
use crate::{ContactKinematics, ContactLaw, ContactResponse, ContactStiffness};

/// Where the linear law takes its spring stiffnesses from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LinearStiffness {
    /// The same K_n and K_s (N/m) for every contact.
    Constant {
        /// Normal stiffness K_n (N/m).
        normal: Real,
        /// Shear stiffness K_s (N/m).
        shear: Real,
    },
    /// Deformability method (Potyondy & Cundall 2004): K_n = A·k_n, K_s = A·k_s with A = 2·r·t,
    /// r = min(R₁, R₂) (R₁ against a wall; Itasca fistPkg `ck.fis`) and (k_n, k_s) from
    /// [`stiffness_per_area`].
    Deformability(PhaseTable<ElasticProps>),
}

/// Parameters of the [`LinearLaw`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearParams {
    /// Spring stiffnesses.
    pub stiffness: LinearStiffness,
    /// Friction coefficient μ (-), ≥ 0.
    pub friction: Real,
    /// Critical-damping ratio β_n of the normal dashpot (-), in [0, 1]; 0 switches it off.
    pub normal_damping: Real,
}

impl LinearParams {
    /// Validated parameters.
    pub fn new(
        stiffness: LinearStiffness,
        friction: Real,
        normal_damping: Real,
    ) -> Result<Self, ContactError> {
        let p = Self {
            stiffness,
            friction,
            normal_damping,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ContactError> {
        match self.stiffness {
            LinearStiffness::Constant { normal, shear } => {
                positive("normal_stiffness", normal)?;
                positive("shear_stiffness", shear)?;
            }
            LinearStiffness::Deformability(table) => table.validate()?,
        }
        non_negative("friction", self.friction)?;
        in_closed("normal_damping", self.normal_damping, 0.0, 1.0)?;
        Ok(())
    }
}

/// History of one linear contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearState {
    /// Normal stiffness K_n (N/m), fixed when the contact formed.
    pub normal_stiffness: Real,
    /// Shear stiffness K_s (N/m).
    pub shear_stiffness: Real,
    /// Shear force on body 2 along t̂ (N).
    pub shear_force: Real,
    /// `true` when the last update slipped.
    pub slipping: bool,
}

/// The linear law (Cundall & Strack 1979): no tension, Coulomb slip, optional normal dashpot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearLaw {
    params: LinearParams,
}

impl LinearLaw {
    /// A law with validated parameters.
    pub fn new(params: LinearParams) -> Result<Self, ContactError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// An undamped law with deformability-method springs from `materials`
    /// ([`LinearStiffness::Deformability`]) and friction coefficient `friction` (μ ≥ 0): the law
    /// of the unbonded contacts beside flat joints of the same materials.
    pub fn deformability(
        materials: PhaseTable<ElasticProps>,
        friction: Real,
    ) -> Result<Self, ContactError> {
        Self::new(LinearParams::new(
            LinearStiffness::Deformability(materials),
            friction,
            0.0,
        )?)
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &LinearParams {
        &self.params
    }

    /// Spring stiffnesses (K_n, K_s) in N/m for the contact `kin`.
    #[must_use]
    pub fn springs(&self, kin: &ContactKinematics) -> (Real, Real) {
        match self.params.stiffness {
            LinearStiffness::Constant { normal, shear } => (normal, shear),
            LinearStiffness::Deformability(table) => {
                let (kn, ks) = stiffness_per_area(kin, &table);
                let area = 2.0 * kin.min_radius() * kin.thickness;
                (area * kn, area * ks)
            }
        }
    }
}

impl ContactLaw for LinearLaw {
    type State = LinearState;

    fn new_state(&self, kin: &ContactKinematics) -> LinearState {
        let (normal_stiffness, shear_stiffness) = self.springs(kin);
        LinearState {
            normal_stiffness,
            shear_stiffness,
            shear_force: 0.0,
            slipping: false,
        }
    }

    /// Normal (tension positive): F_n = K_n·min(g_c, 0) + 2β√(m_c K_n)·v_n, capped at 0 (no
    /// tension), and zero while the surfaces are apart. Shear, incremental:
    /// F_s* = F_s − K_s·Δδ_s, limited to μ·max(−F_n^el, 0) (Coulomb slip). Cundall & Strack
    /// 1979; Itasca PFC linear model, dashpot mode "no tension" (`docs/theory.md §"Linear law"`).
    #[inline]
    fn respond(&self, kin: &ContactKinematics, st: &mut LinearState) -> ContactResponse {
        let (kn, ks) = (st.normal_stiffness, st.shear_stiffness);
        let vn = kin.rel_velocity.dot(kin.normal);
        let d_shear = kin.rel_velocity.dot(kin.tangent()) * kin.dt;
        let elastic = kn * kin.gap.min(0.0);
        let mut normal = elastic;
        let mut dissipated_friction = 0.0;
        if kin.gap < 0.0 && self.params.normal_damping > 0.0 {
            let dashpot = 2.0 * self.params.normal_damping * (kin.contact_mass() * kn).sqrt() * vn;
            normal = (elastic + dashpot).min(0.0);
            dissipated_friction += (normal - elastic) * vn * kin.dt;
        }
        let trial = st.shear_force - ks * d_shear;
        let limit = self.params.friction * (-elastic).max(0.0);
        st.slipping = trial.abs() > limit;
        st.shear_force = trial;
        if st.slipping {
            // sliding force times slip (|F*| − μ|F_n|)/K_s
            dissipated_friction += limit * (trial.abs() - limit) / ks;
            st.shear_force = limit.copysign(trial);
        }
        let force = -normal * kin.normal + st.shear_force * kin.tangent();
        let overlap = (-kin.gap).max(0.0);
        ContactResponse {
            force,
            moment: 0.0,
            normal_force: normal,
            shear_force: st.shear_force,
            stored_energy: 0.5 * kn * overlap * overlap
                + st.shear_force * st.shear_force / (2.0 * ks),
            dissipated_friction,
            dissipated_breakage: 0.0,
            events: Default::default(),
        }
    }

    fn stiffness(&self, _kin: &ContactKinematics, st: &LinearState) -> ContactStiffness {
        ContactStiffness {
            normal: st.normal_stiffness,
            shear: st.shear_stiffness,
            rotational: 0.0,
        }
    }

    #[inline]
    fn persists(&self, _state: &LinearState) -> bool {
        false
    }
}
