//! Per-contact history of a flat joint (Potyondy 2012; the state of Itasca's PFC flat-joint
//! model; `docs/theory.md §"Flat joint: interface geometry"`).

use mesodem_core::checks::{finite, positive};
use mesodem_core::{Interval, InvalidValue, Real, Vec2};
use serde::{Deserialize, Serialize};

use super::params::MAX_ELEMENTS;
use crate::{BreakMode, ContactError};

/// History of one flat-jointed interface: fixed geometry and stiffness from installation, the
/// accumulated relative motion, and per-element bond flags and shear forces (bit e of each mask
/// is element e; elements are numbered along +t̂ from ξ = −R).
///
/// Deserializing checks the state ([`FlatJointState::validate`]): a state read from a specimen
/// or checkpoint file that the law could not use is a decoding error, not a panic later.
///
/// Memory layout (`repr(C)`, declaration order, which is also the stored order): the fields an
/// update reads or writes first, the element shear forces last, so that an update of a joint
/// with N_r elements touches only its first 104 + 8·N_r bytes (the default layout put the bit
/// masks behind the array). On the 25,000-disk benchmark this order alone made no measurable
/// difference, the hardware prefetcher fetching whole states anyway; what counts there is the
/// size of the state, set by its capacity `N` (docs/performance.md).
///
/// Capacity: `shear` has room for `N` elements, [`MAX_ELEMENTS`] by default. A scene whose
/// joints all have N_r ≤ 2 (the paper's, PFC2D's default) can run on `FlatJointState<2>`, 120
/// bytes instead of 168 (the contact pass streams every state once per step, so its size sets
/// the pass's memory traffic); [`FlatJointState::resized`] converts, refusing a state that does
/// not fit. `N` is a const parameter with a default rather than a runtime length so that the
/// update stays allocation-free and its loops keep their compile-time bound, and so that every
/// `FlatJointState` written without `<N>` stays the 8-element type. The stored (serde) form
/// does not depend on `N`: every capacity writes the same 16-entry form, byte for byte, so
/// files, checkpoints and their fingerprints are the same whichever capacity ran. Capacities
/// 1 ≤ N ≤ 16 (the stored form's entries; the u32 masks would allow 32) are accepted; a larger
/// one fails to compile where a state is installed, converted or (de)serialised.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StoredFlatJointState", into = "StoredFlatJointState")]
#[repr(C)]
pub struct FlatJointState<const N: usize = MAX_ELEMENTS> {
    /// Normal stiffness per unit area k_n (Pa/m).
    pub kn: Real,
    /// Shear stiffness per unit area k_s (Pa/m).
    pub ks: Real,
    /// Interface half-length R = λ·min(R₁, R₂) (m).
    pub radius: Real,
    /// Contact gap g_c at installation (m).
    pub installed_gap: Real,
    /// Initial surface gap g₀ (m).
    pub initial_gap: Real,
    /// Contact normal n̂ at installation.
    pub installed_normal: Vec2,
    /// Rotation of body 1 since installation, ∫ω₁dt (rad).
    pub rotation1: Real,
    /// Rotation of body 2 since installation, ∫ω₂dt (rad).
    pub rotation2: Real,
    /// Relative shear displacement δ_s since installation at the last update (m).
    pub shear_displacement: Real,
    /// Number of elements N_r.
    pub elements: u8,
    /// Bonded elements.
    pub bonded: u32,
    /// Elements that broke in tension.
    pub broken_tension: u32,
    /// Elements that broke in shear.
    pub broken_shear: u32,
    /// Unbonded elements whose shear force sat on the Coulomb limit at the last update.
    pub slipping: u32,
    /// Element shear forces on body 2 along t̂ (N); entries past `elements` stay zero.
    pub shear: [Real; N],
}

/// Element shear forces in the stored form: the file format of the 16-element capacity that
/// [`MAX_ELEMENTS`] had before, kept so that specimen and snapshot files stay readable both
/// ways and the same for every capacity `N` (entries past `N` are written as zeros and must be
/// zero when read).
pub(crate) const STORED_ELEMENTS: usize = 16;

/// The fields of a [`FlatJointState`] as stored, before [`FlatJointState::validate`].
#[derive(Serialize, Deserialize)]
struct StoredFlatJointState {
    /// Normal stiffness per unit area k_n (Pa/m).
    kn: Real,
    /// Shear stiffness per unit area k_s (Pa/m).
    ks: Real,
    /// Interface half-length R = λ·min(R₁, R₂) (m).
    radius: Real,
    /// Contact gap g_c at installation (m).
    installed_gap: Real,
    /// Initial surface gap g₀ (m).
    initial_gap: Real,
    /// Contact normal n̂ at installation.
    installed_normal: Vec2,
    /// Rotation of body 1 since installation, ∫ω₁dt (rad).
    rotation1: Real,
    /// Rotation of body 2 since installation, ∫ω₂dt (rad).
    rotation2: Real,
    /// Relative shear displacement δ_s since installation at the last update (m).
    shear_displacement: Real,
    /// Number of elements N_r.
    elements: u8,
    /// Bonded elements.
    bonded: u32,
    /// Elements that broke in tension.
    broken_tension: u32,
    /// Elements that broke in shear.
    broken_shear: u32,
    /// Unbonded elements whose shear force sat on the Coulomb limit at the last update.
    slipping: u32,
    /// Element shear forces on body 2 along t̂ (N); entries past `elements` stay zero.
    shear: [Real; STORED_ELEMENTS],
}

impl<const N: usize> From<FlatJointState<N>> for StoredFlatJointState {
    fn from(s: FlatJointState<N>) -> Self {
        let () = FlatJointState::<N>::CAPACITY_FITS;
        let mut shear = [0.0; STORED_ELEMENTS];
        shear[..N].copy_from_slice(&s.shear);
        Self {
            kn: s.kn,
            ks: s.ks,
            radius: s.radius,
            installed_gap: s.installed_gap,
            initial_gap: s.initial_gap,
            installed_normal: s.installed_normal,
            rotation1: s.rotation1,
            rotation2: s.rotation2,
            shear_displacement: s.shear_displacement,
            elements: s.elements,
            bonded: s.bonded,
            broken_tension: s.broken_tension,
            broken_shear: s.broken_shear,
            slipping: s.slipping,
            shear,
        }
    }
}

impl<const N: usize> TryFrom<StoredFlatJointState> for FlatJointState<N> {
    type Error = ContactError;
    fn try_from(f: StoredFlatJointState) -> Result<Self, ContactError> {
        let () = Self::CAPACITY_FITS;
        // the element count first: a joint of more elements than the capacity is refused by
        // name (`elements`), whatever its shear forces
        check_capacity(f.elements, N)?;
        let mut shear = [0.0; N];
        shear.copy_from_slice(fitting(&f.shear, N)?);
        let s = Self {
            kn: f.kn,
            ks: f.ks,
            radius: f.radius,
            installed_gap: f.installed_gap,
            initial_gap: f.initial_gap,
            installed_normal: f.installed_normal,
            rotation1: f.rotation1,
            rotation2: f.rotation2,
            shear_displacement: f.shear_displacement,
            elements: f.elements,
            bonded: f.bonded,
            broken_tension: f.broken_tension,
            broken_shear: f.broken_shear,
            slipping: f.slipping,
            shear,
        };
        s.validate()?;
        Ok(s)
    }
}

/// `elements` in 1..=`capacity`, else [`ContactError::ElementCount`].
fn check_capacity(elements: u8, capacity: usize) -> Result<(), ContactError> {
    let n = usize::from(elements);
    if n == 0 || n > capacity {
        return Err(ContactError::ElementCount {
            value: n,
            max: capacity,
        });
    }
    Ok(())
}

/// The first `capacity` entries of `shear`, when every entry past them is +0 (the only value
/// an unused entry may hold), else the first other one as an [`InvalidValue`].
fn fitting(shear: &[Real], capacity: usize) -> Result<&[Real], ContactError> {
    let (kept, beyond) = shear.split_at(capacity.min(shear.len()));
    if let Some(&v) = beyond.iter().find(|v| v.to_bits() != 0) {
        return Err(InvalidValue {
            name: if capacity == MAX_ELEMENTS {
                "shear (an element past MAX_ELEMENTS)"
            } else {
                "shear (an element past the state's capacity N)"
            },
            value: v,
            range: Interval::closed(0.0, 0.0),
        }
        .into());
    }
    Ok(kept)
}

impl<const N: usize> FlatJointState<N> {
    /// Compile-time guard on the capacity, evaluated (at monomorphisation) wherever a state
    /// is installed, converted or (de)serialised: 1 ≤ N ≤ 16, the entries of the stored form
    /// (which also keeps every element's bit inside the u32 masks, 32 bits).
    pub(crate) const CAPACITY_FITS: () = assert!(
        N >= 1 && N <= STORED_ELEMENTS && N <= u32::BITS as usize,
        "FlatJointState<N>: the capacity N must lie in 1..=16 (the stored form's entries)"
    );

    /// The capacity N, the most elements this state type holds.
    pub const CAPACITY: usize = N;

    /// The same state in the capacity `M`: the shear forces copied, entries past `M` dropped.
    /// Refused when it does not fit: `elements` > `M` ([`ContactError::ElementCount`], naming
    /// `elements` and `M`), or a non-zero shear force past `M` (an [`InvalidValue`] naming
    /// `shear`). Every other field is copied bit for bit, so the law's updates of the two
    /// give bitwise the same forces and the same stored bytes.
    pub fn resized<const M: usize>(&self) -> Result<FlatJointState<M>, ContactError> {
        let () = FlatJointState::<M>::CAPACITY_FITS;
        check_capacity(self.elements, M)?;
        let mut shear = [0.0; M];
        let kept = fitting(&self.shear, M)?;
        shear[..kept.len()].copy_from_slice(kept);
        Ok(FlatJointState {
            kn: self.kn,
            ks: self.ks,
            radius: self.radius,
            installed_gap: self.installed_gap,
            initial_gap: self.initial_gap,
            installed_normal: self.installed_normal,
            rotation1: self.rotation1,
            rotation2: self.rotation2,
            shear_displacement: self.shear_displacement,
            elements: self.elements,
            bonded: self.bonded,
            broken_tension: self.broken_tension,
            broken_shear: self.broken_shear,
            slipping: self.slipping,
            shear,
        })
    }

    /// Checks what the law relies on: 1 ≤ `elements` ≤ N (the capacity, [`MAX_ELEMENTS`] by
    /// default), every mask within the element bits, finite values, `kn`, `ks` and `radius`
    /// > 0. Installed states always pass; the check guards states read from files.
    pub fn validate(&self) -> Result<(), ContactError> {
        check_capacity(self.elements, N)?;
        let n = usize::from(self.elements);
        let all = (1u32 << n) - 1;
        for (name, mask) in [
            ("bonded", self.bonded),
            ("broken_tension", self.broken_tension),
            ("broken_shear", self.broken_shear),
            ("slipping", self.slipping),
        ] {
            // a bit mask of the elements: no bit at or above `elements`, i.e. mask ≤ 2^n − 1
            if mask & !all != 0 {
                return Err(InvalidValue {
                    name,
                    value: f64::from(mask),
                    range: Interval::closed(0.0, f64::from(all)),
                }
                .into());
            }
        }
        for (name, v) in [("kn", self.kn), ("ks", self.ks), ("radius", self.radius)] {
            positive(name, v)?;
        }
        let rest = [
            ("installed_gap", self.installed_gap),
            ("initial_gap", self.initial_gap),
            ("installed_normal.x", self.installed_normal.x),
            ("installed_normal.y", self.installed_normal.y),
            ("rotation1", self.rotation1),
            ("rotation2", self.rotation2),
            ("shear_displacement", self.shear_displacement),
        ];
        for (name, v) in rest {
            finite(name, v)?;
        }
        for &v in &self.shear {
            finite("shear", v)?;
        }
        Ok(())
    }

    /// Surface gap at the interface centre, g_s = g₀ + g_c − g_c(installation) (m).
    #[inline]
    #[must_use]
    pub fn surface_gap(&self, contact_gap: Real) -> Real {
        self.initial_gap + contact_gap - self.installed_gap
    }

    /// Relative bend rotation θ_b = ∫(ω₂ − ω₁)dt since installation (rad).
    #[inline]
    #[must_use]
    pub fn bend(&self) -> Real {
        self.rotation2 - self.rotation1
    }

    /// Number of bonded elements.
    #[must_use]
    pub fn bonded_count(&self) -> u32 {
        self.bonded.count_ones()
    }

    /// `true` when element `e` is bonded.
    #[must_use]
    pub fn is_bonded(&self, e: usize) -> bool {
        self.bonded >> e & 1 == 1
    }

    /// How element `e` broke, if it did.
    #[must_use]
    pub fn break_mode(&self, e: usize) -> Option<BreakMode> {
        if self.broken_tension >> e & 1 == 1 {
            Some(BreakMode::Tension)
        } else if self.broken_shear >> e & 1 == 1 {
            Some(BreakMode::Shear)
        } else {
            None
        }
    }

    /// Fraction of elements that are no longer bonded (0 intact … 1 fully broken).
    #[must_use]
    pub fn damage(&self) -> Real {
        1.0 - Real::from(self.bonded_count()) / Real::from(self.elements)
    }

    /// Element length h = 2R/N_r (m; Itasca fistPkg `ck.fis`).
    #[inline]
    #[must_use]
    pub fn element_length(&self) -> Real {
        2.0 * self.radius / Real::from(self.elements)
    }

    /// Centroid coordinate ξ_e = −R + (e + ½)h of element `e` along t̂ (m).
    #[inline]
    #[must_use]
    pub fn centroid(&self, e: usize) -> Real {
        -self.radius + (e as Real + 0.5) * self.element_length()
    }
}
