//! A reference specimen for verification: the regular hexagonal (triangular) lattice of equal
//! touching disks, fully bonded. It is centrosymmetric, deforms affinely and has closed-form
//! plane elastic constants (DERIVED in `docs/theory.md §"Affine elastic estimate"`, ρ = 2√3;
//! the affine estimate is exact for this lattice):
//!
//! E_2D = 2√3·K_n(K_n + K_s)/((3K_n + K_s)·t),  ν_2D = (K_n − K_s)/(3K_n + K_s),
//!
//! with K_n, K_s the contact spring stiffnesses (N/m) and t the thickness. For a flat joint
//! with λ = 1 between equal disks, K_n = k_n·2R·t = E*·t and K_s = K_n/κ*.
//!
//! [`HexLattice::build_disk`] carves a disk out of the lattice about a node (the Brazilian
//! test's elastic check against Hondros' solution): the disk is then mirror-symmetric about
//! both axes through its centre.

use mesodem_contact::{ContactKinematics, DiskState, InstallBond};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_packing::{SPECIMEN_FORMAT, Specimen, SpecimenContact, carve_disk};

use crate::ProtocolError;

/// Plane elastic constants (E_2D in Pa, ν_2D) of the bonded hexagonal lattice with contact
/// stiffnesses `kn`, `ks` (N/m) and thickness `t` (m).
#[must_use]
pub fn hex_lattice_moduli(kn: f64, ks: f64, thickness: f64) -> (f64, f64) {
    let e = 2.0 * 3f64.sqrt() * kn * (kn + ks) / ((3.0 * kn + ks) * thickness);
    let nu = (kn - ks) / (3.0 * kn + ks);
    (e, nu)
}

/// Layout of a hexagonal lattice specimen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexLattice {
    /// Disks in the even rows (x direction).
    pub columns: usize,
    /// Rows (y direction), spacing √3·R.
    pub rows: usize,
    /// Disk radius R (m).
    pub radius: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Thickness t (m).
    pub thickness: f64,
    /// `true`: odd rows hold `columns − 1` disks, so the specimen is mirror-symmetric about
    /// its vertical mid-line (flexure); `false`: every row holds `columns` disks and every row
    /// is 2·R·columns wide in Voronoi cells (compression, tension).
    pub symmetric: bool,
}

impl HexLattice {
    /// The non-symmetric layout just large enough for a disk of `diameter` (m) of disks of
    /// `radius` (m): `columns` = ⌈D/2R⌉ + 3 and `rows` = ⌈D/(√3R)⌉ + 3, so that a node lies
    /// within one spacing of the middle with the disk inside the outline.
    #[must_use]
    pub fn for_disk(diameter: f64, radius: f64, density: f64, thickness: f64) -> Self {
        let cells = |spacing: f64| {
            let n = (diameter / spacing).ceil();
            // a non-finite or huge ratio gives 0 columns, which `build` refuses
            if (0.0..1e7).contains(&n) {
                n as usize + 3
            } else {
                0
            }
        };
        Self {
            columns: cells(2.0 * radius),
            rows: cells(3f64.sqrt() * radius),
            radius,
            density,
            thickness,
            symmetric: false,
        }
    }

    /// [`HexLattice::build`] on the regular positions, then the disk of `diameter` (m) about the
    /// node nearest the middle of the outline carved out ([`carve_disk`]: the disks whose
    /// centres lie within D/2 and their bonds, re-centred on the origin, outline [−D/2, D/2]²).
    /// Size the lattice with [`HexLattice::for_disk`].
    ///
    /// # Errors
    /// As [`HexLattice::build`]; [`ProtocolError::Packing`] when the disk does not fit the
    /// lattice (naming `diameter`) or keeps fewer than 3 disks.
    pub fn build_disk<L: InstallBond>(
        &self,
        law: &L,
        phase: impl Fn(usize) -> Phase,
        diameter: f64,
    ) -> Result<Specimen<L::State>, ProtocolError>
    where
        L::State: Clone,
    {
        let lattice = self.build(law, phase, |_, _, _| {})?;
        let middle = 0.5 * (lattice.min + lattice.max);
        let mut centre = Vec2::ZERO;
        let mut best = f64::INFINITY;
        for &x in &lattice.particles.position {
            let d = (x - middle).length_squared();
            if d < best {
                (best, centre) = (d, x);
            }
        }
        // every lattice contact is a bond
        Ok(carve_disk(&lattice, centre, diameter, |_| true)?)
    }

    /// Builds the particles and bonds every touching pair with `law.install` (pairs closer
    /// than 1.01 × 2R). The outline is the union of the disks' Voronoi cells (its width is
    /// 2R·columns, its height √3R·rows), so that stress = force/(width·t) is exact for the
    /// lattice. `mutate(k, position, radius)` may change each particle before bonding
    /// (jitter); bonds are still the lattice neighbours.
    pub fn build<L: InstallBond>(
        &self,
        law: &L,
        phase: impl Fn(usize) -> Phase,
        mut mutate: impl FnMut(usize, &mut Vec2, &mut f64),
    ) -> Result<Specimen<L::State>, ProtocolError> {
        let r = self.radius;
        if !(r > 0.0 && r.is_finite()) || self.columns < 2 || self.rows < 2 {
            return Err(ProtocolError::InvalidSpecimen {
                message: format!(
                    "hex lattice needs radius > 0, ≥ 2 columns and rows (got {r}, {}, {})",
                    self.columns, self.rows
                ),
            });
        }
        let h = 3f64.sqrt() * r;
        let mut p = Particles::new(self.thickness);
        let mut lattice_pos = Vec::new();
        for row in 0..self.rows {
            let odd = row % 2 == 1;
            let n = if odd && self.symmetric {
                self.columns - 1
            } else {
                self.columns
            };
            for c in 0..n {
                let x0 = Vec2::new(
                    2.0 * r * c as f64 + if odd { r } else { 0.0 },
                    h * row as f64,
                );
                let k = p.len();
                let (mut x, mut rk) = (x0, r);
                mutate(k, &mut x, &mut rk);
                p.push_disk(x, rk, self.density, phase(k)).map_err(|e| {
                    ProtocolError::InvalidSpecimen {
                        message: e.to_string(),
                    }
                })?;
                lattice_pos.push(x0);
            }
        }
        let disk = |k: usize| DiskState::of_particle(&p, k);
        let mut contacts = Vec::new();
        let n = p.len();
        for i in 0..n {
            for j in i + 1..n {
                if (lattice_pos[j] - lattice_pos[i]).length() < 2.02 * r {
                    let kin = ContactKinematics::disk_disk(&disk(i), &disk(j), self.thickness, 1.0);
                    contacts.push(SpecimenContact {
                        i: i as u32,
                        j: j as u32,
                        state: law.install(&kin),
                    });
                }
            }
        }
        let right = if self.symmetric {
            2.0 * r * (self.columns as f64 - 1.0) + r
        } else {
            2.0 * r * self.columns as f64 - 0.5 * r
        };
        let left = if self.symmetric { -r } else { -0.5 * r };
        Ok(Specimen {
            format: SPECIMEN_FORMAT,
            particles: p,
            contacts,
            min: Vec2::new(left, -0.5 * h),
            max: Vec2::new(right, h * (self.rows as f64 - 0.5)),
            provenance: (),
        })
    }
}
