//! Specimen edits of a study: flat joints re-partitioned into another N_r; a seeded
//! disordered lattice.

use mesodem_contact::{FlatJoint, FlatJointedMaterial, InstallBond, MAX_ELEMENTS, MaterialContact};
use mesodem_core::Phase;
use mesodem_packing::Specimen;

use mesodem_protocols::{HexLattice, ProtocolError};

/// A flat-jointed specimen and law with every joint re-partitioned into `elements` elements.
///
/// Exact for intact joints: an intact joint's normal force, moment and shear force are those
/// of the whole interface (`F_n = k_n A g_s`, `M = −k_n I θ_b`, `F_s = −k_s A δ_s`; Potyondy
/// 2012; DERIVED, `docs/theory.md §"Flat joint: element normal force"`), independent of N_r, and
/// its element shear forces are equal; they are re-split into `elements` equal parts. A joint with
/// a broken element cannot be re-partitioned (which part of the interface broke is lost):
/// [`ProtocolError::InvalidSpecimen`].
pub fn with_flat_joint_elements<P: Clone>(
    specimen: &Specimen<MaterialContact, P>,
    law: &FlatJointedMaterial,
    elements: usize,
) -> Result<(Specimen<MaterialContact, P>, FlatJointedMaterial), ProtocolError> {
    let invalid = |message: String| ProtocolError::InvalidSpecimen { message };
    let params = law
        .joint
        .params()
        .with_elements(elements)
        .map_err(|e| invalid(e.to_string()))?;
    let joint = FlatJoint::new(params).map_err(|e| invalid(e.to_string()))?;
    let mut out = specimen.clone();
    let all = (1u32 << elements) - 1;
    for (k, c) in out.contacts.iter_mut().enumerate() {
        let MaterialContact::Joint(st) = &mut c.state else {
            continue;
        };
        let n = usize::from(st.elements);
        if n == 0 || n > MAX_ELEMENTS || st.bonded != (1u32 << n) - 1 {
            return Err(invalid(format!(
                "contact {k} is a flat joint with broken elements; only intact joints can be \
                 re-partitioned into {elements} elements"
            )));
        }
        let total: f64 = st.shear[..n].iter().sum();
        st.shear = [0.0; MAX_ELEMENTS];
        st.shear[..elements].fill(total / elements as f64);
        // elements ≤ MAX_ELEMENTS = 8 was validated by `with_elements`
        st.elements = elements as u8;
        st.bonded = all;
        st.broken_tension = 0;
        st.broken_shear = 0;
        st.slipping = 0;
    }
    Ok((
        out,
        FlatJointedMaterial {
            joint,
            linear: law.linear,
        },
    ))
}

/// A disordered version of `lattice` (the trend tests' specimen): radii drawn in [0.8, 1]·R and
/// centres jittered by up to 0.05·R (xorshift, `seed`), except in the first and last rows, which
/// stay flat for platens, supports and punches; bonded with `law` on the lattice neighbours;
/// every seventh particle aggregate.
pub fn disordered_lattice<L: InstallBond>(
    lattice: &HexLattice,
    law: &L,
    seed: u64,
) -> Result<Specimen<L::State>, ProtocolError> {
    let r = lattice.radius;
    let rows = lattice.rows;
    let mut state = seed | 1;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let phase = |k: usize| {
        if k % 7 == 3 {
            Phase::Aggregate
        } else {
            Phase::Paste
        }
    };
    lattice.build(law, phase, |_, x, rk| {
        let (a, b, c) = (
            0.8 + 0.2 * uniform(),
            0.1 * uniform() - 0.05,
            0.1 * uniform() - 0.05,
        );
        let row = (x.y / (3f64.sqrt() * r)).round() as usize;
        if row > 0 && row + 1 < rows {
            (*rk, x.x, x.y) = (r * a, x.x + r * b, x.y + r * c);
        }
    })
}
