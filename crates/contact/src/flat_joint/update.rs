//! One update of a flat joint (steps 2–5 of [`ContactLaw::respond`](crate::ContactLaw::respond)): the element sums in
//! closed form while every element is bonded and stays bonded, the element loop otherwise
//! (each element's centroid stresses, its break in tension or shear, Coulomb sliding of the
//! unbonded ones), with the strength-dependent decisions noted in a [`Tally`] for exact
//! trajectory reuse (`docs/theory.md §"Flat joint: element normal force"`).

use mesodem_core::Real;

use super::params::{SCREEN_MARGIN, ShearAfterBreak};
use super::state::STORED_ELEMENTS;
use super::{BondStrength, FlatJoint, FlatJointState, element, shear_displacement};
use crate::strength_witness::Tally;
use crate::{ContactKinematics, ContactResponse};

/// |ξ| of the end elements' centroids in units of R, 1 − 1/N_r, indexed by N_r (up to the
/// largest capacity, 16: a state of any capacity indexes it in bounds).
const END_CENTROID: [Real; STORED_ELEMENTS + 1] = {
    let mut table = [0.0; STORED_ELEMENTS + 1];
    let mut n = 1;
    while n <= STORED_ELEMENTS {
        table[n] = 1.0 - 1.0 / n as Real;
        n += 1;
    }
    table
};

impl<const N: usize> FlatJoint<N> {
    /// `true` when a bonded element with centroid stress `sigma` and shear stress `tau` breaks
    /// (in tension if σ > σ_t, else in shear if τ > c − σ tan φ), σ_t and c those of the
    /// joint's phase pair (`bond`).
    #[inline(always)]
    pub(super) fn breaks(&self, bond: BondStrength, sigma: Real, tau: Real) -> bool {
        sigma > bond.tensile || tau > bond.cohesion - sigma * self.tan_friction_angle
    }

    /// Steps 2–5 of [`ContactLaw::respond`] for a joint whose elements are all bonded and all
    /// stay bonded: the element sums in closed form, or `None` when the joint is not intact or
    /// an element may break on this update (then [`Self::respond_elements`] decides, element
    /// by element, with the same operations as [`FlatJoint::element`]).
    ///
    /// Bonded elements share δ_s, so τ = k_s|δ_s| in every element, and σ_e = k_n(g_s − θ_b ξ_e)
    /// is linear in ξ_e: the most loaded element is an end one, ξ = ±(R − h/2), where σ is at
    /// most σ_end = k_n(g_s + |θ_b|(R − h/2)). The joint is taken as intact when σ_end and τ lie
    /// inside the envelope by a margin [`SCREEN_MARGIN`] of the stress scales, far above the
    /// round-off that separates these values from the element loop's own (a few ulps), so the
    /// screen never keeps an element that the element loop would break. Summed over the N_r
    /// elements (A = 2Rt, Σξ_e = 0, ΣA_e ξ_e² + N_r I_e = I = ⅔R³t; DERIVED,
    /// `docs/theory.md §"Flat joint: element normal force"`, the parallel bond of radius R,
    /// Potyondy & Cundall 2004): F_n = k_n A g_s, M = −k_n I θ_b, F_s = −k_s A δ_s and
    /// U = ½k_n(A g_s² + I θ_b²) + ½k_s A δ_s², independent of N_r.
    ///
    /// The strengths compared are those of the joint's phase pair, `bond`.
    ///
    /// With a recording `tally` each evaluation of the screen notes its two arguments and
    /// outcome ([`StrengthWitness`]; with the interface's decisions when `interface`); the
    /// comparisons themselves are the same.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // scalars kept in registers, as in respond_elements
    pub(super) fn intact<W: Tally>(
        &self,
        kin: &ContactKinematics,
        st: &mut FlatJointState<N>,
        gs: Real,
        shear_total: Real,
        bond: BondStrength,
        interface: bool,
        tally: &mut W,
    ) -> Option<ContactResponse> {
        let n = usize::from(st.elements);
        // n ≤ N ≤ 16 < 32 was validated
        if st.bonded != (1u32 << n) - 1 {
            return None;
        }
        let (kn, ks, r) = (st.kn, st.ks, st.radius);
        let theta = st.bend();
        let bending = kn * theta.abs() * r;
        let sigma = kn * gs + bending * END_CENTROID[n];
        let tau = ks * shear_total.abs();
        let tan_phi = self.tan_friction_angle;
        let scale = kn * gs.abs() + bending;
        let (tensile, cohesion) = (bond.tensile, bond.cohesion);
        let holds = sigma + SCREEN_MARGIN * scale < tensile
            && tau + tan_phi * sigma + SCREEN_MARGIN * (tau + tan_phi * scale + cohesion)
                < cohesion;
        if W::ON {
            // the very expressions compared above
            let x = sigma + SCREEN_MARGIN * scale;
            let y = tau + tan_phi * sigma + SCREEN_MARGIN * (tau + tan_phi * scale + cohesion);
            tally.screen(interface, x, y, x < tensile, holds);
        }
        if !holds {
            return None;
        }
        let t = kin.thickness;
        let full_area = 2.0 * r * t;
        let full_inertia = full_area * r * r * (1.0 / 3.0);
        // F_s of each element, −k_s A_e δ_s, as the element loop writes it (entries past N_r
        // stay zero). The loop runs over the whole capacity N, which the compiler unrolls into
        // N tests and stores, rather than over the first N_r entries, which it turns into a
        // masked vector loop of 40–55 instructions for N_r = 2
        let element_area = st.element_length() * t;
        let fs = -(ks * element_area) * shear_total;
        for (e, s) in st.shear.iter_mut().enumerate() {
            if e < n {
                *s = fs;
            }
        }
        st.slipping = 0;
        Some(ContactResponse {
            normal_force: kn * full_area * gs,
            moment: -kn * full_inertia * theta,
            shear_force: -ks * full_area * shear_total,
            stored_energy: 0.5
                * (kn * (full_area * gs * gs + full_inertia * theta * theta)
                    + ks * full_area * shear_total * shear_total),
            ..ContactResponse::default()
        })
    }

    /// Steps 2–5 of [`ContactLaw::respond`] element by element (any bonded/unbonded mix,
    /// breakage) for disks of thickness `t`; `out.force` is left for the caller. It takes the
    /// thickness rather than the kinematics so that the caller's `ContactKinematics` can stay
    /// in registers (a reference passed to an out-of-line function makes the compiler build
    /// the whole struct in memory on every update).
    ///
    /// Each bonded element is tested against the strengths of the joint's phase pair, `bond`.
    /// With a recording `tally` each break test notes σ, τ + σ tan φ and its outcome (with the
    /// interface's decisions when `interface`).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)] // scalars in registers (see above)
    pub(super) fn respond_elements<W: Tally>(
        &self,
        t: Real,
        st: &mut FlatJointState<N>,
        gs: Real,
        shear_total: Real,
        d_shear: Real,
        bond: BondStrength,
        interface: bool,
        tally: &mut W,
    ) -> ContactResponse {
        let p = &self.params;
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
                let broke = self.breaks(bond, sigma, tau);
                if W::ON {
                    let tension = sigma > bond.tensile;
                    let y = tau + sigma * self.tan_friction_angle;
                    tally.element(interface, sigma, y, broke, tension);
                }
                if broke {
                    if sigma > bond.tensile {
                        out.events.tension |= bit;
                    } else {
                        out.events.shear |= bit;
                    }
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
        out
    }
}

impl<const N: usize> FlatJoint<N> {
    /// The update of [`ContactLaw::respond`], its strength-dependent decisions noted in
    /// `tally` (nothing for `()`: the plain update, the same code).
    #[inline(always)]
    pub(super) fn respond_noting<W: Tally>(
        &self,
        kin: &ContactKinematics,
        st: &mut FlatJointState<N>,
        tally: &mut W,
    ) -> ContactResponse {
        let gs = st.surface_gap(kin.gap);
        st.rotation1 += kin.spin1 * kin.dt;
        st.rotation2 += kin.spin2 * kin.dt;
        let shear_total = shear_displacement(kin, st);
        let d_shear = shear_total - st.shear_displacement;
        st.shear_displacement = shear_total;
        let across = kin.phase1 != kin.phase2;
        let bond = self.bond[usize::from(across)];
        // decisions at strengths other than the bulk's are noted apart (β ≠ 1 only)
        let interface = W::ON
            && across
            && !mesodem_core::unit_factor::is_one(&self.params.interface_strength_factor);
        let mut out = match self.intact(kin, st, gs, shear_total, bond, interface, tally) {
            Some(out) => out,
            None => self.respond_elements(
                kin.thickness,
                st,
                gs,
                shear_total,
                d_shear,
                bond,
                interface,
                tally,
            ),
        };
        out.force = -out.normal_force * kin.normal + out.shear_force * kin.tangent();
        out
    }
}
