//! The 2-D flat-joint contact model (Potyondy 2012; Itasca PFC flat-joint model), as written
//! out in the flat-joint note Part A.
//!
//! The interface is a flat segment of half-length R = λ·min(R₁, R₂) through the contact point,
//! normal n̂, depth t, cut into N_r equal elements. Each element is bonded (carries tension and
//! compression, linear elastic until its centroid stress breaks it) or unbonded (compression
//! only, Coulomb friction). Relative rotation makes the gap vary along the interface, so the
//! elements carry different stresses and the joint carries a moment, before and after damage.

mod element;
mod params;
mod state;

pub use element::{
    ElementIntegrals, bonded as bonded_integrals, closed_part, unbonded as unbonded_integrals,
};
pub use params::{FlatJointParams, Installation, MAX_ELEMENTS, ShearAfterBreak};
pub use state::FlatJointState;

use mesodem_core::{Real, cross};
use serde::{Deserialize, Serialize};

use crate::deformability::stiffness_per_area;
use crate::{
    ContactError, ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, InstallBond,
    SecondBody,
};

/// Whether a newly installed joint starts bonded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Bonding {
    /// All elements bonded (PFC "bonded" microstructure).
    Bonded,
    /// All elements unbonded with g₀ per the installation rule (PFC "slit" microstructure).
    Unbonded,
}

/// The flat-joint law with validated parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatJoint {
    params: FlatJointParams,
    tan_friction_angle: Real,
}

impl FlatJoint {
    /// A flat joint with validated parameters.
    pub fn new(params: FlatJointParams) -> Result<Self, ContactError> {
        params.validate()?;
        Ok(Self {
            tan_friction_angle: params.friction_angle.tan(),
            params,
        })
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &FlatJointParams {
        &self.params
    }

    /// Installs a joint on the contact `kin`: R = λ·min(R₁, R₂) (λ·R₁ on a wall), (k_n, k_s)
    /// by the deformability method, g₀ per [`Installation`], no accumulated motion.
    #[must_use]
    pub fn install_with(&self, kin: &ContactKinematics, bonding: Bonding) -> FlatJointState {
        let (kn, ks) = stiffness_per_area(kin, &self.params.materials);
        let n = self.params.elements;
        let all = (1u32 << n) - 1;
        FlatJointState {
            kn,
            ks,
            radius: self.params.radius_multiplier * kin.min_radius(),
            installed_gap: kin.gap,
            initial_gap: match self.params.installation {
                Installation::Touching => 0.0,
                Installation::CurrentGap => kin.gap,
            },
            installed_normal: kin.normal,
            rotation1: 0.0,
            rotation2: 0.0,
            shear_displacement: 0.0,
            // n ≤ MAX_ELEMENTS = 16 was validated
            elements: n as u8,
            bonded: if bonding == Bonding::Bonded { all } else { 0 },
            broken_tension: 0,
            broken_shear: 0,
            slipping: 0,
            shear: [0.0; MAX_ELEMENTS],
        }
    }

    /// Resultants of element `e` in the current state, without advancing it (a read-out for
    /// crack maps, plots and tests).
    #[must_use]
    pub fn element(&self, kin: &ContactKinematics, st: &FlatJointState, e: usize) -> ElementForce {
        let xi = st.centroid(e);
        let h = st.element_length();
        let theta = st.bend();
        let ge = st.surface_gap(kin.gap) - theta * xi;
        let bonded = st.is_bonded(e);
        let i = if bonded {
            element::bonded(ge, theta, xi, h, kin.thickness)
        } else {
            element::unbonded(ge, theta, xi, h, kin.thickness)
        };
        ElementForce {
            centroid: xi,
            gap: ge,
            normal_force: st.kn * i.force,
            first_moment: st.kn * i.first_moment,
            shear_force: st.shear[e],
            area: h * kin.thickness,
            bonded,
        }
    }

    /// Normal resultants and stored normal energy of the interface in its current state,
    /// without advancing it: `(F_n, M, U_n)` (tension positive, N, N·m, J).
    #[must_use]
    pub fn normal_resultants(
        &self,
        kin: &ContactKinematics,
        st: &FlatJointState,
    ) -> (Real, Real, Real) {
        let gs = st.surface_gap(kin.gap);
        let h = st.element_length();
        let theta = st.bend();
        let (mut f, mut m, mut u) = (0.0, 0.0, 0.0);
        for e in 0..usize::from(st.elements) {
            let xi = st.centroid(e);
            let ge = gs - theta * xi;
            let i = if st.is_bonded(e) {
                element::bonded(ge, theta, xi, h, kin.thickness)
            } else {
                element::unbonded(ge, theta, xi, h, kin.thickness)
            };
            f += st.kn * i.force;
            m += st.kn * i.first_moment;
            u += st.kn * i.energy;
        }
        (f, m, u)
    }
}

/// Resultants of one interface element (tension positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElementForce {
    /// Centroid coordinate ξ_e along t̂ from the interface centre (m).
    pub centroid: Real,
    /// Gap at the centroid g_e (m).
    pub gap: Real,
    /// Normal force, tension positive (N).
    pub normal_force: Real,
    /// First moment of the normal stress about the interface centre (N·m).
    pub first_moment: Real,
    /// Shear force on body 2 along t̂ (N).
    pub shear_force: Real,
    /// Element area A_e = 2Rt/N_r (m²).
    pub area: Real,
    /// Whether the element is bonded.
    pub bonded: bool,
}

impl ElementForce {
    /// Centroid normal stress σ = F_n/A_e (Pa, tension positive).
    #[must_use]
    pub fn normal_stress(&self) -> Real {
        self.normal_force / self.area
    }

    /// Centroid shear stress τ = |F_s|/A_e (Pa).
    #[must_use]
    pub fn shear_stress(&self) -> Real {
        self.shear_force.abs() / self.area
    }
}

impl ContactLaw for FlatJoint {
    type State = FlatJointState;

    /// A contact met for the first time is installed bonded.
    fn new_state(&self, kin: &ContactKinematics) -> FlatJointState {
        self.install_with(kin, Bonding::Bonded)
    }

    /// One update, in the order of the flat-joint note §A.12:
    ///
    /// 1. g_s = g₀ + g_c − g_c,inst; rotations φ_b += ω_b Δt, θ_b = φ₂ − φ₁; shear
    ///    displacement δ_s from [`shear_displacement`].
    /// 2. Per element e (centroid ξ_e, area A_e = 2Rt/N_r): gap g_e = g_s − θ_b ξ_e; normal
    ///    force and first moment integrated exactly ([`bonded_integrals`] or
    ///    [`unbonded_integrals`]). Shear: bonded F_s = −k_s A_e δ_s (total form), unbonded
    ///    F_s ← F_s − k_s A_e Δδ_s (incremental).
    /// 3. Bonded: σ = F_n/A_e, τ = |F_s|/A_e. If σ > σ_t the element breaks in tension;
    ///    otherwise if τ > c − σ tan φ it breaks in shear. A broken element is recomputed with
    ///    the unbonded law and its shear force follows [`ShearAfterBreak`]; the elastic energy
    ///    this releases is `dissipated_breakage`.
    /// 4. Unbonded: |F_s| ≤ μ·max(−F_n, 0) (Coulomb slip); the sliding force times the slip,
    ///    μ|F_n|·(|F_s*| − μ|F_n|)/(k_s A_e), is `dissipated_friction` (zero when μ = 0).
    /// 5. F = −(ΣF_n)n̂ + (ΣF_s)t̂ on body 2 at x_c, couple M = ΣS_e.
    fn respond(&self, kin: &ContactKinematics, st: &mut FlatJointState) -> ContactResponse {
        let p = &self.params;
        let t = kin.thickness;
        let gs = st.surface_gap(kin.gap);
        st.rotation1 += kin.spin1 * kin.dt;
        st.rotation2 += kin.spin2 * kin.dt;
        let shear_total = shear_displacement(kin, st);
        let d_shear = shear_total - st.shear_displacement;
        st.shear_displacement = shear_total;
        let theta = st.bend();
        let h = st.element_length();
        let area = h * t;
        let (kn, ks_area) = (st.kn, st.ks * area);
        let mut out = ContactResponse::default();
        let mut slipping = 0u32;
        for e in 0..usize::from(st.elements) {
            let bit = 1u32 << e;
            let xi = st.centroid(e);
            let ge = gs - theta * xi;
            let mut shear;
            let mut normal;
            if st.bonded & bit != 0 {
                shear = -ks_area * shear_total;
                normal = element::bonded(ge, theta, xi, h, t);
                let sigma = kn * normal.force / area;
                let tau = shear.abs() / area;
                let broke = if sigma > p.tensile_strength {
                    out.events.tension |= bit;
                    true
                } else if tau > p.cohesion - sigma * self.tan_friction_angle {
                    out.events.shear |= bit;
                    true
                } else {
                    false
                };
                if broke {
                    st.bonded &= !bit;
                    let bonded_energy = normal.energy;
                    normal = element::unbonded(ge, theta, xi, h, t);
                    let shear_before = shear;
                    if p.shear_after_break == ShearAfterBreak::Zero {
                        shear = 0.0;
                    }
                    let limit = p.friction * (-kn * normal.force).max(0.0);
                    shear = shear.clamp(-limit, limit);
                    // both parts are ≥ 0: ∫g² over the closed part ≤ over the element (max()
                    // absorbs round-off), and |F_s| only shrinks
                    out.dissipated_breakage += (kn * (bonded_energy - normal.energy)).max(0.0)
                        + (shear_before * shear_before - shear * shear) / (2.0 * ks_area);
                }
            } else {
                shear = st.shear[e] - ks_area * d_shear;
                normal = element::unbonded(ge, theta, xi, h, t);
                let limit = p.friction * (-kn * normal.force).max(0.0);
                if shear.abs() > limit {
                    // slip (|F*| − μ|F_n|)/(k_s A_e) at the sliding force μ|F_n|
                    out.dissipated_friction += limit * (shear.abs() - limit) / ks_area;
                    shear = limit.copysign(shear);
                    slipping |= bit;
                }
            }
            st.shear[e] = shear;
            out.normal_force += kn * normal.force;
            out.moment += kn * normal.first_moment;
            out.stored_energy += kn * normal.energy + shear * shear / (2.0 * ks_area);
            out.shear_force += shear;
        }
        st.broken_tension |= out.events.tension;
        st.broken_shear |= out.events.shear;
        st.slipping = slipping;
        out.force = -out.normal_force * kin.normal + out.shear_force * kin.tangent();
        out
    }

    /// Translational k_n·A and k_s·A (A = 2Rt), rotational k_n·I (I = ⅔R³t), the interface
    /// fully bonded (an upper bound once elements break; note §A.8).
    fn stiffness(&self, kin: &ContactKinematics, st: &FlatJointState) -> ContactStiffness {
        let area = 2.0 * st.radius * kin.thickness;
        ContactStiffness {
            normal: st.kn * area,
            shear: st.ks * area,
            rotational: st.kn * 2.0 / 3.0 * st.radius.powi(3) * kin.thickness,
        }
    }

    fn persists(&self, st: &FlatJointState) -> bool {
        st.bonded != 0
    }
}

impl InstallBond for FlatJoint {
    fn install(&self, kin: &ContactKinematics) -> FlatJointState {
        self.install_with(kin, Bonding::Bonded)
    }
}

/// Relative shear displacement of the two faces since installation (m).
///
/// Disk–disk, total form (DERIVED): with ψ the angle of the centre line, Δψ its change since
/// installation and Δφ_b the rotations of the bodies,
/// δ_s = (R₁ + g_c/2)(Δψ − Δφ₁) + (R₂ + g_c/2)(Δψ − Δφ₂).
/// Its rate is v_rel·t̂ (the incremental PFC update) up to a term of order ġ_c·Δψ, and being
/// a function of the configuration it makes the bonded response path-independent and
/// objective. Disk–wall: the incremental sum of v_rel·t̂ Δt.
#[inline]
#[must_use]
pub fn shear_displacement(kin: &ContactKinematics, st: &FlatJointState) -> Real {
    match kin.second {
        SecondBody::Disk => {
            let n0 = st.installed_normal;
            let dpsi = cross(n0, kin.normal).atan2(n0.dot(kin.normal));
            let half_gap = 0.5 * kin.gap;
            (kin.radius1 + half_gap) * (dpsi - st.rotation1)
                + (kin.radius2 + half_gap) * (dpsi - st.rotation2)
        }
        SecondBody::Wall => st.shear_displacement + kin.rel_velocity.dot(kin.tangent()) * kin.dt,
    }
}
