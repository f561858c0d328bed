//! Homogenisation: paper pastes, Hashin–Shtrikman bounds, exact limits, porous closed form.

use mesodem_indentation::elastic::{Isotropic, Plane};
use mesodem_indentation::elastic_scaling::{PorousScheme, porous_moduli};
use mesodem_indentation::homogenisation::{
    Phase, Scheme, hashin_shtrikman_2d, hashin_shtrikman_3d, homogenise_2d, homogenise_3d,
    paste_aggregate_3d,
};

fn iso(e: f64, nu: f64) -> Isotropic {
    Isotropic::from_young_poisson(e, nu).unwrap()
}

/// Phases from (moduli, volume fraction) pairs.
fn phases<M, const N: usize>(parts: [(M, f64); N]) -> [Phase<M>; N] {
    parts.map(|(moduli, fraction)| Phase { moduli, fraction })
}

/// Paper pastes 32/35 GPa (ν 0.2) with 35 % aggregate (70 GPa, ν 0.17): the numbers of
/// `docs/indentation.md §"Homogenisation"`, MT 41.60 / 44.25 GPa, SC 41.98 / 44.54 GPa.
#[test]
fn paper_pastes_with_aggregate() {
    let agg = iso(70e9, 0.17);
    for (e_paste, mt_ref, sc_ref) in [(32e9, 41.60, 41.98), (35e9, 44.25, 44.54)] {
        let mt = paste_aggregate_3d(
            iso(e_paste, 0.2),
            agg,
            0.35,
            Scheme::MoriTanaka { matrix: 0 },
        )
        .unwrap();
        let sc = paste_aggregate_3d(iso(e_paste, 0.2), agg, 0.35, Scheme::SelfConsistent).unwrap();
        println!(
            "paste {:.0} GPa: MT E {:.3} GPa nu {:.4}; SC E {:.3} GPa nu {:.4}",
            e_paste / 1e9,
            mt.young() / 1e9,
            mt.poisson(),
            sc.young() / 1e9,
            sc.poisson()
        );
        assert!((mt.young() / 1e9 - mt_ref).abs() < 0.006);
        assert!((sc.young() / 1e9 - sc_ref).abs() < 0.006);
    }
    let mt =
        paste_aggregate_3d(iso(32e9, 0.2), agg, 0.35, Scheme::MoriTanaka { matrix: 0 }).unwrap();
    assert!((mt.poisson() - 0.191).abs() < 5e-4);
}

/// Bulk and shear modulus of 3-D and 2-D constants.
trait BulkShear: Copy {
    fn bulk_shear(self) -> [f64; 2];
}

impl BulkShear for Isotropic {
    fn bulk_shear(self) -> [f64; 2] {
        [self.bulk, self.shear]
    }
}

impl BulkShear for Plane {
    fn bulk_shear(self) -> [f64; 2] {
        [self.bulk, self.shear]
    }
}

/// Every estimate's bulk and shear modulus lies in [`lower`, `upper`] to a relative 1e-12.
fn assert_inside<M: BulkShear>(estimates: [M; 2], lower: M, upper: M) {
    let (lo, hi) = (lower.bulk_shear(), upper.bulk_shear());
    for e in estimates {
        for (k, v) in e.bulk_shear().into_iter().enumerate() {
            assert!(v >= lo[k] * (1.0 - 1e-12) && v <= hi[k] * (1.0 + 1e-12));
        }
    }
}

/// MT and SC lie inside the HS bounds (3-D and 2-D), MT equals the lower bound for a stiffer
/// inclusion, and all coincide at f = 0, f = 1 and for equal phases.
#[test]
fn estimates_inside_bounds_and_exact_limits() {
    let (a, b) = (iso(30e9, 0.2), iso(90e9, 0.3));
    for k in 0..=20 {
        let f = f64::from(k) / 20.0;
        let ph = phases([(a, 1.0 - f), (b, f)]);
        let (lo, hi) = hashin_shtrikman_3d(&ph).unwrap();
        let mt = homogenise_3d(&ph, Scheme::MoriTanaka { matrix: 0 }).unwrap();
        let sc = homogenise_3d(&ph, Scheme::SelfConsistent).unwrap();
        assert_inside([mt, sc], lo, hi);
        assert!(
            (mt.bulk / lo.bulk - 1.0).abs() < 1e-12 && (mt.shear / lo.shear - 1.0).abs() < 1e-12
        );
        let p2 = phases([(a.plane_strain(), 1.0 - f), (b.plane_strain(), f)]);
        let (lo2, hi2) = hashin_shtrikman_2d(&p2).unwrap();
        let mt2 = homogenise_2d(&p2, Scheme::MoriTanaka { matrix: 0 }).unwrap();
        let sc2 = homogenise_2d(&p2, Scheme::SelfConsistent).unwrap();
        assert_inside([mt2, sc2], lo2, hi2);
        assert!((mt2.bulk / lo2.bulk - 1.0).abs() < 1e-12);
        // Hashin's (1965) 2-D form (`docs/indentation.md §"Homogenisation"`) for κ:
        let (k1, m1, k2) = (
            a.plane_strain().bulk,
            a.plane_strain().shear,
            b.plane_strain().bulk,
        );
        if f > 0.0 {
            let hashin = k1 + f / (1.0 / (k2 - k1) + (1.0 - f) / (k1 + m1));
            assert!((mt2.bulk / hashin - 1.0).abs() < 1e-12);
        }
    }
    let close = |x: Isotropic, y: Isotropic| {
        (x.bulk / y.bulk - 1.0).abs() < 1e-12 && (x.shear / y.shear - 1.0).abs() < 1e-12
    };
    for scheme in [Scheme::MoriTanaka { matrix: 0 }, Scheme::SelfConsistent] {
        assert!(close(paste_aggregate_3d(a, b, 0.0, scheme).unwrap(), a));
        assert!(close(paste_aggregate_3d(a, b, 1.0, scheme).unwrap(), b));
        assert!(close(paste_aggregate_3d(a, a, 0.4, scheme).unwrap(), a));
        let e = homogenise_2d(
            &phases([(a.plane_strain(), 0.6), (a.plane_strain(), 0.4)]),
            scheme,
        )
        .unwrap();
        assert!((e.bulk / a.plane_strain().bulk - 1.0).abs() < 1e-12);
    }
}

/// The general SC fixed point with a void phase reproduces the porous closed form of
/// `docs/indentation.md §"Elastic scaling Π_M"` (an independent derivation), and collapses below
/// η_0 = 1/2; the 2-D porous SC percolates at 2/3.
#[test]
fn self_consistent_with_voids_matches_closed_form() {
    let solid = iso(1.0e9 * 2.0 * 1.3, 0.3); // G_s = 1 GPa
    for eta in [0.55, 0.7, 0.9] {
        let ph = phases([(solid, eta), (Isotropic::VOID, 1.0 - eta)]);
        let sc = homogenise_3d(&ph, Scheme::SelfConsistent).unwrap();
        let (k, g) = porous_moduli(PorousScheme::SelfConsistent, 0.3, eta);
        assert!(
            (sc.shear / (g * solid.shear) - 1.0).abs() < 1e-6,
            "eta {eta}"
        );
        assert!((sc.bulk / (k * solid.shear) - 1.0).abs() < 1e-6);
    }
    let ph = phases([(solid, 0.45), (Isotropic::VOID, 0.55)]);
    assert!(homogenise_3d(&ph, Scheme::SelfConsistent).unwrap().shear < 1e-6 * solid.shear);
    let p2 = |eta: f64| {
        let v = Plane {
            bulk: 0.0,
            shear: 0.0,
        };
        homogenise_2d(
            &phases([(solid.plane_strain(), eta), (v, 1.0 - eta)]),
            Scheme::SelfConsistent,
        )
        .unwrap()
    };
    assert!(p2(0.64).shear < 1e-6 * solid.shear && p2(0.70).shear > 1e-3 * solid.shear);
}

#[test]
fn bad_fractions_are_typed_errors() {
    let a = iso(30e9, 0.2);
    assert!(homogenise_3d(&phases([(a, 0.7)]), Scheme::SelfConsistent).is_err());
    assert!(paste_aggregate_3d(a, a, 1.5, Scheme::SelfConsistent).is_err());
    assert!(Isotropic::from_young_poisson(30e9, 0.5).is_err());
}
