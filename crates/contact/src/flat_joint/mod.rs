//! The 2-D flat-joint contact model (Potyondy 2012; Itasca PFC flat-joint model), as written
//! out in `docs/theory.md §"Flat joint"`.
//!
//! The interface is a flat segment of half-length R = λ·min(R₁, R₂) through the contact point,
//! normal n̂, depth t, cut into N_r equal elements. Each element is bonded (carries tension and
//! compression, linear elastic until its centroid stress breaks it) or unbonded (compression
//! only, Coulomb friction). Relative rotation makes the gap vary along the interface, so the
//! elements carry different stresses and the joint carries a moment, before and after damage.

mod bond_strength;
mod element;
mod face_motion;
#[cfg(any(test, feature = "proptest-support"))]
mod on_rig;
pub(crate) mod params;
mod state;
mod update;

pub use element::{
    ElementForce, ElementIntegrals, bonded as bonded_integrals, closed_part,
    unbonded as unbonded_integrals,
};
pub use face_motion::{faces_engaged, shear_displacement};
#[cfg(any(test, feature = "proptest-support"))]
pub use on_rig::installed_flat_joint;
pub use params::{FlatJointParams, Installation, MAX_ELEMENTS, ShearAfterBreak};
pub use state::FlatJointState;

use bond_strength::BondStrength;

use mesodem_core::Real;
use serde::{Deserialize, Serialize};

use crate::deformability::stiffness_per_area;
use crate::{
    ContactError, ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, InstallBond,
    JointStrengths, StrengthWitness,
};

/// Whether a newly installed joint starts bonded (the microstructure types of Itasca fistPkg
/// `_mpFJsetMicroStruc`; Potyondy 2015, §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Bonding {
    /// All elements bonded (PFC "bonded" microstructure).
    Bonded,
    /// All elements unbonded with g₀ per the installation rule (PFC "slit" microstructure).
    Unbonded,
}

/// The flat-joint law (Potyondy 2012) with validated parameters, on states of capacity `N`
/// ([`FlatJointState<N>`], [`MAX_ELEMENTS`] by default).
///
/// [`FlatJoint::new`] builds the default capacity (it is defined on `FlatJoint<MAX_ELEMENTS>`
/// only, because a const parameter's default does not steer inference in expression position:
/// so `FlatJoint::new(p)` stays the 8-element law at every call site);
/// [`FlatJoint::with_capacity`] builds any capacity and [`FlatJoint::resized`] converts. The
/// capacity is no part of the serialised law: every capacity writes the same bytes, and
/// reading one refuses parameters of more elements than it holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StoredFlatJoint")]
pub struct FlatJoint<const N: usize = MAX_ELEMENTS> {
    params: FlatJointParams,
    tan_friction_angle: Real,
    /// The bonded strengths of a joint within one phase (index 0: σ_t, c) and across two
    /// (index 1: β·σ_t, β·c), indexed by `phase1 != phase2` (an indexed load, not a branch:
    /// phase pairs come in no predictable order along the contact list); derived from
    /// `params`, not stored.
    #[serde(skip_serializing)]
    bond: [BondStrength; 2],
}

/// The fields of a [`FlatJoint`] as stored (the derived form of the law before it had a
/// capacity), before the capacity check.
#[derive(Deserialize)]
struct StoredFlatJoint {
    params: FlatJointParams,
    tan_friction_angle: Real,
}

impl<const N: usize> TryFrom<StoredFlatJoint> for FlatJoint<N> {
    type Error = ContactError;
    /// Only the capacity is checked here (a law of more elements than N would index past the
    /// states' arrays); the parameters themselves are checked where laws are read from files
    /// (e.g. the genesis record rebuilds the law through [`FlatJoint::new`]), as before.
    fn try_from(f: StoredFlatJoint) -> Result<Self, ContactError> {
        Self::fitted(f.params, f.tan_friction_angle)
    }
}

impl FlatJoint {
    /// A flat joint with validated parameters, on states of the default capacity
    /// [`MAX_ELEMENTS`] ([`FlatJoint::with_capacity`] for another).
    pub fn new(params: FlatJointParams) -> Result<Self, ContactError> {
        Self::with_capacity(params)
    }
}

impl<const N: usize> FlatJoint<N> {
    /// A flat joint with validated parameters on states of capacity `N`: refused, besides
    /// the checks of [`FlatJointParams::validate`], when `params.elements` > `N`
    /// ([`ContactError::ElementCount`]).
    pub fn with_capacity(params: FlatJointParams) -> Result<Self, ContactError> {
        params.validate()?;
        Self::fitted(params, params.friction_angle.tan())
    }

    /// The law of `params` and its friction tangent on states of capacity `N`, refused when
    /// `params.elements` > `N` ([`ContactError::ElementCount`]); the parameters are not
    /// validated here.
    fn fitted(params: FlatJointParams, tan_friction_angle: Real) -> Result<Self, ContactError> {
        let () = FlatJointState::<N>::CAPACITY_FITS;
        if params.elements > N {
            return Err(ContactError::ElementCount {
                value: params.elements,
                max: N,
            });
        }
        Ok(Self {
            params,
            tan_friction_angle,
            bond: BondStrength::of(&params),
        })
    }

    /// The same law on states of capacity `M` (the parameters and the friction tangent copied
    /// bit for bit): refused when `params.elements` > `M` ([`ContactError::ElementCount`]).
    pub fn resized<const M: usize>(&self) -> Result<FlatJoint<M>, ContactError> {
        FlatJoint::<M>::fitted(self.params, self.tan_friction_angle)
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &FlatJointParams {
        &self.params
    }

    /// The strengths as the update compares them (σ_t, c, the stored tan φ and the interface
    /// factor β).
    #[must_use]
    pub fn strengths(&self) -> JointStrengths {
        JointStrengths {
            tensile: self.params.tensile_strength,
            cohesion: self.params.cohesion,
            tan_friction: self.tan_friction_angle,
            interface_factor: self.params.interface_strength_factor,
        }
    }

    /// The same law with σ_t = c = φ = 0: what every member of its family of strengths
    /// shares (a key for comparing laws that differ only in their strengths). The interface
    /// factor β is kept: laws of different β are different families.
    #[must_use]
    pub fn without_strengths(&self) -> Self {
        let mut params = self.params;
        params.tensile_strength = 0.0;
        params.cohesion = 0.0;
        params.friction_angle = 0.0;
        Self {
            params,
            tan_friction_angle: 0.0,
            bond: BondStrength::of(&params),
        }
    }

    /// Installs a joint on the contact `kin`: R = λ·min(R₁, R₂) (λ·R₁ on a wall; the rule of
    /// the parallel bond, Potyondy & Cundall 2004, UNCONFIRMED for the flat joint), (k_n, k_s)
    /// by the deformability method, g₀ per [`Installation`], no accumulated motion.
    #[must_use]
    pub fn install_with(&self, kin: &ContactKinematics, bonding: Bonding) -> FlatJointState<N> {
        let () = FlatJointState::<N>::CAPACITY_FITS;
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
            // n ≤ N ≤ 16 was validated (constructors, deserialisation)
            elements: n as u8,
            bonded: if bonding == Bonding::Bonded { all } else { 0 },
            broken_tension: 0,
            broken_shear: 0,
            slipping: 0,
            shear: [0.0; N],
        }
    }

    /// Resultants of element `e` in the current state, without advancing it (a read-out for
    /// crack maps, plots and tests).
    #[must_use]
    pub fn element(
        &self,
        kin: &ContactKinematics,
        st: &FlatJointState<N>,
        e: usize,
    ) -> ElementForce {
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
        st: &FlatJointState<N>,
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

impl<const N: usize> ContactLaw for FlatJoint<N> {
    type State = FlatJointState<N>;

    /// A contact met for the first time is installed bonded.
    fn new_state(&self, kin: &ContactKinematics) -> FlatJointState<N> {
        self.install_with(kin, Bonding::Bonded)
    }

    /// One update of the flat-joint model (Potyondy 2012; `docs/theory.md §"Flat joint"`):
    ///
    /// 1. g_s = g₀ + g_c − g_c,inst; rotations φ_b += ω_b Δt, θ_b = φ₂ − φ₁; shear
    ///    displacement δ_s from [`shear_displacement`].
    /// 2. Per element e (centroid ξ_e, area A_e = 2Rt/N_r): gap g_e = g_s − θ_b ξ_e; normal
    ///    force and first moment integrated exactly ([`bonded_integrals`] or
    ///    [`unbonded_integrals`]). Shear: bonded F_s = −k_s A_e δ_s (total form), unbonded
    ///    F_s ← F_s − k_s A_e Δδ_s (incremental).
    /// 3. Bonded: σ = F_n/A_e, τ = |F_s|/A_e. If σ > σ_t the element breaks in tension;
    ///    otherwise if τ > c − σ tan φ it breaks in shear (order and envelope of the parallel
    ///    bond, Potyondy & Cundall 2004; UNCONFIRMED for the flat joint,
    ///    `docs/theory.md §"Flat joint: breakage"`). A broken element is recomputed with
    ///    the unbonded law and its shear force follows [`ShearAfterBreak`]; the elastic energy
    ///    this releases is `dissipated_breakage`.
    /// 4. Unbonded: |F_s| ≤ μ·max(−F_n, 0) (Coulomb slip, Cundall & Strack 1979; Potyondy
    ///    2015); the sliding force times the slip,
    ///    μ|F_n|·(|F_s*| − μ|F_n|)/(k_s A_e), is `dissipated_friction` (zero when μ = 0).
    /// 5. F = −(ΣF_n)n̂ + (ΣF_s)t̂ on body 2 at x_c, couple M = ΣS_e.
    ///
    /// A joint that is fully bonded and stays so (the common case before failure) skips the
    /// element loop: its sums have a closed form, independent of N_r, and a division-free
    /// screen of the most loaded element keeps it clear of the envelope (`FlatJoint::intact`).
    /// Cost: a few tens of flops, one division and no libm call per update (`angle_between`
    /// evaluates the small rotation Δψ by its series).
    #[inline]
    fn respond(&self, kin: &ContactKinematics, st: &mut FlatJointState<N>) -> ContactResponse {
        self.respond_noting(kin, st, &mut ())
    }

    /// [`ContactLaw::respond`] noting every screen and break test in `witness`.
    #[inline]
    fn respond_witnessed(
        &self,
        kin: &ContactKinematics,
        st: &mut FlatJointState<N>,
        witness: &mut StrengthWitness,
    ) -> ContactResponse {
        self.respond_noting(kin, st, witness)
    }

    /// Translational k_n·A and k_s·A (A = 2Rt), rotational k_n·I (I = ⅔R³t), the interface
    /// fully bonded (an upper bound once elements break; Itasca PFC "Timestep Determination",
    /// `docs/theory.md §"Flat joint: time-step stiffness"`, UNCONFIRMED exact form).
    fn stiffness(&self, kin: &ContactKinematics, st: &FlatJointState<N>) -> ContactStiffness {
        let area = 2.0 * st.radius * kin.thickness;
        ContactStiffness {
            normal: st.kn * area,
            shear: st.ks * area,
            rotational: st.kn * 2.0 / 3.0 * st.radius.powi(3) * kin.thickness,
        }
    }

    /// A joint with a bonded element always persists (its faces are glued).
    #[inline]
    fn persists(&self, st: &FlatJointState<N>) -> bool {
        st.bonded != 0
    }

    /// A fully broken joint persists while its faces touch and have not slid past each other
    /// ([`faces_engaged`]): PFC keeps a flat joint's faces until the relative shear
    /// displacement exceeds the joint's length, after which the contact may be deleted and a
    /// re-contact is a point contact under the linear law (Potyondy 2015, §"faced grains").
    /// Without this, a joint installed across a centre gap
    /// g_c > 0 would be deleted the moment its last element broke, even with its faces in
    /// compression, and lose the face moment that makes the flat joint interlock.
    #[inline]
    fn persists_at(&self, kin: &ContactKinematics, st: &FlatJointState<N>) -> bool {
        st.bonded != 0 || faces_engaged(kin, st)
    }
}

impl<const N: usize> InstallBond for FlatJoint<N> {
    fn install(&self, kin: &ContactKinematics) -> FlatJointState<N> {
        self.install_with(kin, Bonding::Bonded)
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
mod tests {
    use super::*;
    use crate::{ElasticProps, PairRig, PhaseTable};
    use mesodem_core::{Phase, Vec2};

    /// The intact-joint closed form gives the element loop's resultants, and it hands over to
    /// the element loop whenever an element breaks: a sweep of openings, slides and bends
    /// across the strength envelope for N_r = 1 … [`MAX_ELEMENTS`] gives the same events, bond
    /// masks and resultants (to round-off) either way.
    #[test]
    fn closed_form_matches_element_loop_across_the_envelope() {
        let mut fast_taken = 0;
        for n in [1usize, 2, 3, 4, 5, 7, MAX_ELEMENTS] {
            for k in 0..400 {
                let f = f64::from(k) / 400.0;
                let (joint, mut rig, mut fast) =
                    installed_flat_joint(5e6 + 2e7 * f, 3e7 * (1.0 - f), n).unwrap();
                let mut slow = fast;
                let phase = 7.0 * f;
                for step in 0..60 {
                    let a = 1e-7 * f64::from(step);
                    let d = Vec2::new(a * phase.cos(), 0.7 * a * phase.sin());
                    let kin = rig.step(Vec2::ZERO, -0.3 * a, d, 0.5 * a * (2.0 - f));
                    let was_intact = fast.bonded == (1u32 << n) - 1;
                    let r = joint.respond(&kin, &mut fast);
                    // the reference: the same update done element by element
                    let gs = slow.surface_gap(kin.gap);
                    slow.rotation1 += kin.spin1 * kin.dt;
                    slow.rotation2 += kin.spin2 * kin.dt;
                    let total = shear_displacement(&kin, &slow);
                    let d_shear = total - slow.shear_displacement;
                    slow.shear_displacement = total;
                    let e = joint.respond_elements(
                        kin.thickness,
                        &mut slow,
                        gs,
                        total,
                        d_shear,
                        joint.bond[1],
                        false,
                        &mut (),
                    );
                    if was_intact && r.events.is_empty() {
                        fast_taken += 1;
                    }
                    assert_eq!(r.events, e.events, "n = {n}, k = {k}, step {step}");
                    assert_eq!(fast.bonded, slow.bonded);
                    let scale = slow.kn * 2.0 * slow.radius * kin.thickness * 1e-9
                        + e.normal_force.abs()
                        + e.shear_force.abs();
                    let close = |a: f64, b: f64, s: f64| (a - b).abs() <= 1e-12 * s;
                    assert!(
                        close(r.normal_force, e.normal_force, scale),
                        "n = {n}, k = {k}"
                    );
                    assert!(close(r.shear_force, e.shear_force, scale));
                    assert!(close(r.moment, e.moment, scale * slow.radius));
                    assert!(close(
                        r.stored_energy,
                        e.stored_energy,
                        e.stored_energy + scale * 1e-9
                    ));
                    for el in 0..n {
                        assert!(close(fast.shear[el], slow.shear[el], scale));
                    }
                    fast = slow;
                }
            }
        }
        // both paths ran
        assert!(fast_taken > 1000, "closed form taken {fast_taken} times");
    }

    /// Checks the witness on joints of `phases` under strengths A along a family of `steps`
    /// members (moduli `props`, interface factor `beta`), each driven through 60 updates:
    /// whenever the decisions of an update admit a neighbour B, B's update from the same state
    /// is bitwise A's (response and state). Returns (admitted, tried).
    fn admitted_neighbours_update_alike(
        props: PhaseTable<ElasticProps>,
        beta: Real,
        phases: (Phase, Phase),
        steps: u32,
    ) -> (usize, usize) {
        let (mut admitted, mut total) = (0, 0);
        for n in [1usize, 2, 5, MAX_ELEMENTS] {
            for k in 0..steps {
                let f = f64::from(k) / f64::from(steps);
                let p = FlatJointParams::new(props, 5e6 + 2e7 * f, 3e7 * (1.0 - f) + 1e6, 0.6, 0.4)
                    .unwrap()
                    .with_elements(n)
                    .unwrap()
                    .with_interface_strength_factor(beta)
                    .unwrap();
                let a = FlatJoint::new(p).unwrap();
                let neighbours = [
                    (1.0, 1.0, 1.0),
                    (0.999, 1.0, 1.0),
                    (1.001, 1.0, 1.0),
                    (1.0, 0.98, 0.95),
                    (1.0, 1.02, 1.05),
                    (1.0, 1.0 + 1e-13, 1.0),
                ];
                let mut rig = PairRig::new(1e-3, 1.5e-3, 0.0, phases);
                let mut st = a.install(&rig.kinematics());
                let phase = 7.0 * f;
                for step in 0..60 {
                    let s = 1e-7 * f64::from(step);
                    let d = Vec2::new(s * phase.cos(), 0.7 * s * phase.sin());
                    let kin = rig.step(Vec2::ZERO, -0.3 * s, d, 0.5 * s * (2.0 - f));
                    let mut wa = StrengthWitness::default();
                    let mut sa = st;
                    let ra = a.respond_witnessed(&kin, &mut sa, &mut wa);
                    assert_eq!(
                        ra,
                        a.respond(&kin, &mut st.clone()),
                        "witnessing changes nothing"
                    );
                    for &(ft, fc, fphi) in &neighbours {
                        let mut q = p;
                        q.tensile_strength *= ft;
                        q.cohesion *= fc;
                        q.friction_angle *= fphi;
                        let b = FlatJoint::new(q).unwrap();
                        total += 1;
                        if wa.admits(&a.strengths(), &b.strengths()) {
                            admitted += 1;
                            let mut sb = st;
                            let rb = b.respond(&kin, &mut sb);
                            assert_eq!(format!("{ra:?}"), format!("{rb:?}"), "n = {n}, k = {k}");
                            assert_eq!(format!("{sa:?}"), format!("{sb:?}"));
                        }
                    }
                    st = sa;
                }
            }
        }
        (admitted, total)
    }

    /// The witness is sound across the envelope, for neighbours in σ_t and along (c, φ), and
    /// it admits often enough to serve: at the paper's equal strengths, and with β ≠ 1 for
    /// joints within a phase and across two (the interface part of the witness).
    #[test]
    fn an_admitted_neighbour_updates_bitwise_alike() {
        let uniform = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
        let two = PhaseTable {
            paste: ElasticProps::new(30e9, 2.5).unwrap(),
            aggregate: ElasticProps::new(70e9, 1.8).unwrap(),
        };
        let (pp, pa) = (
            (Phase::Paste, Phase::Paste),
            (Phase::Paste, Phase::Aggregate),
        );
        for (props, beta, phases, steps) in [
            (uniform, 1.0, pa, 120),
            (two, 0.6, pp, 40),
            (two, 0.6, pa, 40),
        ] {
            let (admitted, total) = admitted_neighbours_update_alike(props, beta, phases, steps);
            // most are admitted, and not all: the far side of the envelope is refused
            assert!(
                admitted > total / 2 && admitted < total,
                "β {beta}, {phases:?}: {admitted} of {total} admitted"
            );
        }
    }
}
