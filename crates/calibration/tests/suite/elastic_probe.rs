//! The static elastic probe against the thing it stands in for: the DEM compression protocol at
//! small strain on the same genesis prism (intact joints, so both solve the same linear
//! network), and its exact scaling laws.

use crate::common::quick_prism;
use mesodem_calibration::{
    ElasticProbeParams, RigConfigs, SpecimenScale, Strengths, material, uniaxial_response, wall_law,
};
use mesodem_contact::{ElasticProps, PhaseTable};
use mesodem_protocols::run_compression;

/// The DEM compression test, elastic only: strengths far above any stress reached, stopped at
/// 0.2 % strain, platen secant over 50–90 % of the end stress.
fn elastic_dem_compression(
    prism: &mesodem_packing::GeneratedSpecimen,
) -> mesodem_protocols::CompressionResult {
    let s = Strengths {
        tensile_strength: 1e10,
        cohesion: 1e10,
        friction_angle: 0.0,
    };
    let mut settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    settings.compression.max_strain = Some(2e-3);
    settings.compression.modulus_window = [0.5, 0.9];
    let base = &prism.provenance.law;
    run_compression(
        prism,
        material(base, &s, 0.0, 1.0).unwrap(),
        wall_law(base, 0.0).unwrap(),
        &settings.compression,
    )
    .unwrap()
}

/// The DEM test solves the same linear network while every joint is intact, so the probe must
/// give what the test measures in the bulk: the modulus and Poisson ratio of the central
/// measurement region (average stress over displacement-gradient strain, as the paper's strain
/// gauges read a cylinder's middle). The platen reading of a small prism is softer at first
/// while the uneven end faces seat (tangent 28 GPa at ε = 1e-4 rising to 43 GPa at 2e-3 on this
/// prism; 40.3 GPa secant over 50–90 % of the end stress); the probe's engaged layer stands for
/// the seated state, which the platen reading approaches from below.
#[test]
fn static_probe_matches_the_dynamic_compression_test_at_small_strain() {
    let prism = &quick_prism(5).specimen;
    let base = &prism.provenance.law;
    let materials = base.joint.params().materials;
    let probe = uniaxial_response(prism, &materials, &ElasticProbeParams::default()).unwrap();

    // the DEM test, elastic only: strengths far above any stress reached, stopped at 0.2 %
    let r = elastic_dem_compression(prism);
    assert_eq!(
        r.measurements.breaks.tension + r.measurements.breaks.shear,
        0
    );
    let e_region = r.region_modulus.unwrap();
    let nu_region = r.region_poisson_ratio.unwrap();
    let e_platen = r.measurements.modulus.unwrap();
    eprintln!(
        "DEM: region E = {:.2} GPa, ν = {:.3}; platen secant (50–90 % of the end stress) {:.2} GPa; static: E = {:.2} GPa, ν = {:.3} ({} unknowns, {:.3} s)",
        e_region / 1e9,
        nu_region,
        e_platen / 1e9,
        probe.modulus / 1e9,
        probe.poisson,
        probe.dofs,
        probe.seconds
    );
    // the region of a 366-grain prism holds about 150 grains: its strain is a fit to their
    // displacements, good to a few per cent (measured 4.2 % and 0.011 here)
    let de = (probe.modulus - e_region).abs() / e_region;
    assert!(
        de < 0.07,
        "E static {} against DEM region {}: {:.1} %",
        probe.modulus,
        e_region,
        100.0 * de
    );
    assert!(
        (probe.poisson - nu_region).abs() < 0.03,
        "ν static {} against DEM region {}",
        probe.poisson,
        nu_region
    );
    // the platen reading includes the seating of the end faces, so it can only be softer
    assert!(
        e_platen < 1.02 * probe.modulus,
        "platen {e_platen} above the probe"
    );
}

#[test]
fn the_probe_is_linear_in_the_moduli_and_poisson_depends_on_the_stiffness_ratio_only() {
    let prism = &quick_prism(7).specimen;
    let m0 = prism.provenance.law.joint.params().materials;
    let scaled = |a: f64, kappa: f64| PhaseTable {
        paste: ElasticProps::new(a * m0.paste.modulus, kappa).unwrap(),
        aggregate: ElasticProps::new(a * m0.aggregate.modulus, kappa).unwrap(),
    };
    let params = ElasticProbeParams::default();
    let one = uniaxial_response(prism, &scaled(1.0, 2.0), &params).unwrap();
    let three = uniaxial_response(prism, &scaled(3.0, 2.0), &params).unwrap();
    let stiff_shear = uniaxial_response(prism, &scaled(1.0, 1.0), &params).unwrap();
    let soft_shear = uniaxial_response(prism, &scaled(1.0, 4.0), &params).unwrap();
    // a common factor on every stiffness scales the force and leaves the displacements
    let rel = (three.modulus / one.modulus - 3.0).abs() / 3.0;
    assert!(
        rel < 1e-9,
        "E(3E*) / E(E*) = {}",
        three.modulus / one.modulus
    );
    assert!((three.poisson - one.poisson).abs() < 1e-9);
    // softer shear springs (larger κ* = k_n/k_s) widen the prism more
    assert!(
        stiff_shear.poisson < one.poisson && one.poisson < soft_shear.poisson,
        "ν at κ* 1 / 2 / 4: {} / {} / {}",
        stiff_shear.poisson,
        one.poisson,
        soft_shear.poisson
    );
    assert!(stiff_shear.modulus > soft_shear.modulus);
}

/// The deformability stage hits a prescribed E and ν on a small prism: exactly in the probe
/// (E by the linear scaling, ν to the root finder's tolerance), and in the DEM test that the
/// probe stands for once the moduli are applied to the specimen.
#[test]
fn the_deformability_stage_gives_the_prism_a_prescribed_modulus_and_poisson_ratio() {
    use mesodem_calibration::{DeformabilityParams, apply_deformability, calibrate_deformability};
    let mut prism = quick_prism(5).specimen.clone();
    let moduli = PhaseTable {
        paste: 35e9,
        aggregate: 70e9,
    };
    let (e_target, nu_target) = (30e9, 0.18);
    let params = DeformabilityParams::default();
    let d = calibrate_deformability(&prism, moduli, e_target, nu_target, &params).unwrap();
    eprintln!(
        "a = {:.4}, κ* = {:.4} after {} probes ({:.3} s): E {:.3} GPa, ν {:.4}",
        d.modulus_factor,
        d.stiffness_ratio,
        d.probes.len(),
        d.seconds,
        d.response.modulus / 1e9,
        d.response.poisson
    );
    assert!(d.poisson_reached);
    assert!((d.response.modulus - e_target).abs() <= 1e-9 * e_target);
    assert!((d.response.poisson - nu_target).abs() <= params.poisson_tolerance);
    assert!(
        (d.materials.aggregate.modulus / d.materials.paste.modulus - 2.0).abs() < 1e-12,
        "one common factor on the Table 4 moduli"
    );

    apply_deformability(&mut prism, d.materials).unwrap();
    let prism = &prism;
    // applying the moduli to the specimen and probing it again gives the same response
    let again = uniaxial_response(
        prism,
        &prism.provenance.law.joint.params().materials,
        &params.probe,
    )
    .unwrap();
    assert!((again.modulus - d.response.modulus).abs() <= 1e-12 * e_target);
    let r = elastic_dem_compression(prism);
    let (e, nu) = (r.region_modulus.unwrap(), r.region_poisson_ratio.unwrap());
    eprintln!(
        "DEM region after calibration: E {:.2} GPa, ν {:.3}",
        e / 1e9,
        nu
    );
    // the same region-sampling allowance as the probe-against-DEM check above
    assert!((e - e_target).abs() / e_target < 0.07, "DEM region E {e}");
    assert!((nu - nu_target).abs() < 0.03, "DEM region ν {nu}");
}

/// Against a closed form: the bonded hexagonal lattice deforms affinely, E_2D =
/// 2√3K_n(K_n + K_s)/((3K_n + K_s)t), ν_2D = (K_n − K_s)/(3K_n + K_s)
/// (`docs/theory.md §"Affine elastic estimate"`).
/// The probe's platen reading adds the two platen springs 2E*t of each of the c bottom and top
/// disks in series with the lattice, a relative compliance 2E/(√3E*·rows) that is exact for
/// the affine field, so E_platen = E/(1 + 2E/(√3E*·rows)).
#[test]
fn the_probe_reproduces_the_hexagonal_lattice_moduli() {
    use mesodem_contact::{FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw};
    use mesodem_core::Phase;
    use mesodem_protocols::{HexLattice, hex_lattice_moduli};
    let (e_star, kappa) = (30e9, 2.5);
    let materials = PhaseTable::uniform(ElasticProps::new(e_star, kappa).unwrap());
    let law = FlatJointedMaterial {
        joint: FlatJoint::new(FlatJointParams::new(materials, 1e7, 1e7, 0.0, 0.0).unwrap())
            .unwrap(),
        linear: LinearLaw::deformability(materials, 0.0).unwrap(),
    };
    let rows = 46;
    let lattice = HexLattice {
        columns: 20,
        rows,
        radius: 1e-4,
        density: 2500.0,
        thickness: 1.0,
        symmetric: false,
    };
    let s = lattice.build(&law, |_| Phase::Paste, |_, _, _| {}).unwrap();
    let r = uniaxial_response(&s, &materials, &ElasticProbeParams::default()).unwrap();
    let kn = e_star * 1.0;
    let (e, nu) = hex_lattice_moduli(kn, kn / kappa, 1.0);
    let e_platen = e / (1.0 + 2.0 * e / (3f64.sqrt() * e_star * rows as f64));
    eprintln!(
        "lattice: probe E {:.3} GPa, ν {:.4}; closed form E {:.3} GPa (platen reading {:.3}), ν {:.4}; {} grains on the platens",
        r.modulus / 1e9,
        r.poisson,
        e / 1e9,
        e_platen / 1e9,
        nu,
        r.platen_grains[0] + r.platen_grains[1]
    );
    assert_eq!(r.platen_grains, [20, 20]);
    // the platen separation is √3R(rows − 1) + 2R, not the Voronoi height √3R·rows: 0.3 %
    assert!(
        (r.modulus - e_platen).abs() / e_platen < 0.01,
        "E {}",
        r.modulus
    );
    // free vertical sides: the edge columns are not affine (the DEM side gauges read 0.1789)
    assert!((r.poisson - nu).abs() < 0.005, "ν {}", r.poisson);
}
