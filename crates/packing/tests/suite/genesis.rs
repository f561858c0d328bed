//! Specimen genesis on a small prism: phase fractions, size distributions, containment,
//! balance, determinism, file round trips and bad input.

use mesodem_core::Phase;
use mesodem_packing::*;

const SMALL: Geometry = Geometry {
    width: 2.5e-3,
    height: 5e-3,
};

fn params(seed: u64) -> GenesisParams {
    params_with_gap(seed, DEFAULT_INSTALLATION_GAP)
}

fn params_with_gap(seed: u64, gap: InstallationGap) -> GenesisParams {
    let mix = paper_mixture(Paste::M20L30, presets::PASTE_MEDIAN).unwrap();
    GenesisParams::paper(SMALL, mix, seed, gap).unwrap()
}

fn sizes(s: &GeneratedSpecimen, phase: Phase) -> Vec<f64> {
    let p = &s.particles;
    (0..p.len())
        .filter(|&k| p.phase[k] == phase)
        .map(|k| 2.0 * p.radius[k])
        .collect()
}

#[test]
fn small_prism_meets_the_genesis_targets() {
    let mut p = params(11);
    p.release = false; // keep the walls to check containment
    let s = generate(&p).unwrap();
    let r = &s.provenance.outcome;
    eprintln!("{}", serde_json::to_string(r).unwrap());
    // phase area fractions within 1 % of 65 / 35
    assert!(
        (r.phase_fractions.0 - 0.65).abs() < 0.01,
        "paste {}",
        r.phase_fractions.0
    );
    assert!(
        (r.phase_fractions.1 - 0.35).abs() < 0.01,
        "aggregate {}",
        r.phase_fractions.1
    );
    // sizes follow the (capped) targets: paste by volume, aggregate by number
    let (capped, _) = p.mixture.capped(SMALL.particle_cap()).unwrap();
    let paste = &capped.phase(Phase::Paste).unwrap().sizes;
    let agg = &capped.phase(Phase::Aggregate).unwrap().sizes;
    let ks_p = ks_distance_by_volume(&sizes(&s, Phase::Paste), paste);
    assert!(ks_p < 0.05, "KS paste {ks_p}");
    // a few dozen aggregates: below the 1 % critical value 1.63/√n of the KS test (the 0.05
    // bound on a full specimen's grading is checked by `aggregate_grading_of_the_prism`)
    let agg_sizes = sizes(&s, Phase::Aggregate);
    let ks_a = ks_distance_by_number(&agg_sizes, agg).unwrap();
    assert!(
        ks_a < 1.63 / (agg_sizes.len() as f64).sqrt(),
        "KS aggregate {ks_a} for {} particles",
        agg_sizes.len()
    );
    // every particle inside the walls up to its wall overlap: a wall contact of stiffness
    // 2E*t carrying the mean force P_m·2R·t overlaps by P_m·R/E* (0.7 % of R at 300 MPa on
    // the paste's E* = 41 GPa); force chains carry a few times the mean, and no disk may
    // poke out by more than 5 % of its radius
    let target = p.packing_pressure.unwrap();
    let m = s.provenance.law.joint.params().materials;
    let softest = m.paste.modulus.min(m.aggregate.modulus);
    let q = &s.particles;
    let mut worst: f64 = 0.0;
    for k in 0..q.len() {
        let (x, r) = (q.position[k], q.radius[k]);
        let out = [
            -(x.x - r),
            x.x + r - SMALL.width,
            -(x.y - r),
            x.y + r - SMALL.height,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        worst = worst.max(out / r);
    }
    eprintln!(
        "largest wall overlap {:.2} % of R = {:.2} P_m·R/E*",
        100.0 * worst,
        worst / (target / softest)
    );
    assert!(
        worst < 0.05,
        "a particle pokes out by {worst} of its radius"
    );
    // every stage balanced to the paper's 1e-5 (the pressure stage reports its pressure, the
    // separation its largest overlap ratio)
    for st in r.stages.iter().filter(|st| {
        !["calm", "grain scaling", "geometric separation"].contains(&st.stage.as_str())
    }) {
        let tol = if st.stage == "relax" { 1e-3 } else { 1e-5 };
        assert!(st.ratio < tol, "{} ended at ratio {}", st.stage, st.ratio);
    }
    assert!(
        (r.pressure - target).abs() <= p.pressure_tolerance * target,
        "pressure {} for {target}",
        r.pressure
    );
    // a connected, jointed packing: few particles outside the largest bonded cluster
    assert!(
        r.removed_particles * 20 < r.particles,
        "{} removed of {}",
        r.removed_particles,
        r.particles
    );
    assert!(
        r.coordination > 3.0 && r.joints > q.len(),
        "{} joints, coordination {}",
        r.joints,
        r.coordination
    );
    assert!(r.area_fraction > 0.8 && r.area_fraction <= r.solid_fraction);
}

#[test]
fn same_seed_same_specimen_bitwise_other_seed_differs_threads_do_not_matter() {
    let a = generate(&params(3)).unwrap();
    let b = generate(&GenesisParams {
        threads: 2,
        ..params(3)
    })
    .unwrap();
    let c = generate(&params(4)).unwrap();
    let bits = |s: &GeneratedSpecimen| -> Vec<u64> {
        let p = &s.particles;
        p.position
            .iter()
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .chain(p.radius.iter().map(|r| r.to_bits()))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.contacts, b.contacts);
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn json_and_binary_round_trips_are_exact() {
    let s = generate(&params(5)).unwrap();
    let dir = std::env::temp_dir().join(format!("mesodem-genesis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, bin) = (dir.join("s.json"), dir.join("s.bin"));
    s.save_json(&json).unwrap();
    s.save_binary(&bin).unwrap();
    let from_json = GeneratedSpecimen::load_json(&json).unwrap();
    let from_bin = GeneratedSpecimen::load_binary(&bin).unwrap();
    assert!(from_json == s, "JSON round trip changed the specimen");
    assert!(from_bin == s, "binary round trip changed the specimen");
    assert!(std::fs::metadata(&bin).unwrap().len() < std::fs::metadata(&json).unwrap().len() / 2);
    // corrupted or truncated files are typed errors
    let bytes = std::fs::read(&bin).unwrap();
    std::fs::write(&bin, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(
        GeneratedSpecimen::load_binary(&bin),
        Err(PackingError::InvalidSpecimen(_))
    ));
    std::fs::write(&json, br#"{"format": 1}"#).unwrap();
    assert!(matches!(
        GeneratedSpecimen::load_json(&json),
        Err(PackingError::InvalidSpecimen(_))
    ));
    assert!(matches!(
        GeneratedSpecimen::load_json(&dir.join("missing.json")),
        Err(PackingError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn loading_rejects_inconsistent_specimens() {
    let mut s = generate(&params(6)).unwrap();
    s.validate().unwrap();
    let c = s.contacts[0].clone();
    s.contacts.push(c); // repeated and out of order
    assert!(
        matches!(s.validate(), Err(PackingError::InvalidSpecimen(m)) if m.contains("out of order"))
    );
    s.contacts.pop();
    s.contacts[0].j = s.particles.len() as u32 + 5;
    assert!(s.validate().is_err());
}

#[test]
fn bad_input_gives_typed_errors() {
    let base = params(1);
    // fractions not summing to 1
    let mut phases = base.mixture.phases().to_vec();
    phases[0].volume_fraction = 0.7;
    assert!(
        matches!(Mixture::new(phases), Err(PackingError::FractionsDoNotSumToOne { sum }) if (sum - 1.05).abs() < 1e-12)
    );
    // zero or negative sizes
    let bad = SizeDistribution::Uniform {
        min: 0.0,
        max: 1e-3,
    };
    assert!(matches!(
        bad.validate(),
        Err(PackingError::Invalid(mesodem_core::InvalidValue {
            name: "min diameter",
            ..
        }))
    ));
    let bad = SizeDistribution::LogNormal {
        median: -1e-3,
        sigma: 0.3,
        min: 1e-4,
        max: 1e-3,
    };
    assert!(bad.validate().is_err());
    // empty and non-monotone sieve curves
    assert!(matches!(
        SieveCurve::new(vec![], vec![]),
        Err(PackingError::EmptySieveCurve)
    ));
    assert!(matches!(
        SieveCurve::new(vec![2e-3, 1e-3], vec![0.0, 1.0]),
        Err(PackingError::NonMonotoneSieveCurve { .. })
    ));
    // largest particle does not fit: even the finest aggregate exceeds a third of 0.3 mm
    let tiny = GenesisParams {
        geometry: Geometry {
            width: 0.3e-3,
            height: 0.6e-3,
        },
        ..params(1)
    };
    assert!(
        matches!(generate(&tiny), Err(PackingError::ParticleTooLarge { limit, .. }) if (limit - 1e-4).abs() < 1e-12)
    );
    // unreachable solid fraction, with the largest reachable value in the message
    let dense = GenesisParams {
        solid_fraction: 0.95,
        ..params(1)
    };
    let err = generate(&dense).unwrap_err();
    assert!(
        matches!(err, PackingError::UnreachableSolidFraction { max, .. } if (max - genesis::MAX_SOLID_FRACTION).abs() < 1e-15)
    );
    assert!(err.to_string().contains("0.9"));
}

#[test]
fn aggregate_grading_of_the_prism() {
    use rand::SeedableRng;
    // the aggregate sampled for the paper's 20 × 40 mm prism (35 % of 0.86 of the area)
    let agg = presets::aggregate_distribution(Paste::M20L30).unwrap();
    let (agg, moved) = agg.capped(Geometry::PRISM.particle_cap()).unwrap();
    assert!(moved.abs() < 1e-15);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let d = sample_diameters(
        &agg,
        0.35 * 0.86 * Geometry::PRISM.area(),
        SamplingBasis::Volume,
        &mut rng,
    )
    .unwrap();
    let ks = ks_distance_by_number(&d, &agg).unwrap();
    assert!(ks < 0.05, "KS by number {ks} over {} aggregates", d.len());
}

/// The installation gap g_i is PFC's connectivity knob: on the same packing (same seed, same
/// balanced state before installation) a wider gap can only add joints, every joint across a
/// gap is installed with its faces touching (g₀ = 0), and the outcome states g_i in metres as
/// the ratio times the paste's number-median diameter.
#[test]
fn joints_per_particle_rise_with_the_installation_gap_and_faces_start_touching() {
    use mesodem_contact::MaterialContact;
    let run = |ratio: f64| {
        let p = params_with_gap(5, InstallationGap::of_paste_median(ratio));
        (generate(&p).unwrap(), p)
    };
    let (narrow, p_narrow) = run(0.0);
    let (wide, p_wide) = run(0.25);
    let (rn, rw) = (&narrow.provenance.outcome, &wide.provenance.outcome);
    eprintln!(
        "joints per particle: g_i 0 → {:.3}, g_i 0.25 d50 → {:.3}",
        rn.joints_per_particle, rw.joints_per_particle
    );
    let d50 = paste_median_diameter(&p_wide.mixture).unwrap();
    assert_eq!(rw.installation_gap.to_bits(), (0.25 * d50).to_bits());
    assert_eq!(rn.installation_gap.to_bits(), 0f64.to_bits());
    assert_eq!(
        p_narrow
            .installation_gap
            .length(&p_narrow.mixture)
            .unwrap()
            .to_bits(),
        0f64.to_bits()
    );
    assert!(
        rw.joints > rn.joints,
        "{} joints at g_i = 0.25 d50 against {} at 0",
        rw.joints,
        rn.joints
    );
    // the paper-regime connectivity: well above the isostatic 3 and above the touching-only
    // network by at least half a joint per particle
    assert!(rw.joints_per_particle > rn.joints_per_particle + 0.5);
    let mut across_gap = 0;
    for c in &wide.contacts {
        if let MaterialContact::Joint(st) = c.state {
            assert_eq!(
                st.initial_gap.to_bits(),
                0f64.to_bits(),
                "faces touching at installation"
            );
            assert!(st.installed_gap <= rw.installation_gap);
            across_gap += usize::from(st.installed_gap > 0.0);
        }
    }
    assert!(across_gap > 0, "some joints were installed across a gap");
}

/// The joint strengths of a genesis (`GenesisParams::paper`: M20L30's σ_t, c, φ, written into
/// every mixture's genesis law) act on the quick specimens of the paper pipeline, but barely:
/// the joints are installed force-free (faces touching) with the wall overlaps removed, and the
/// two balances after installation damage at most one joint in two hundred (MEASURED, printed:
/// one element of one of M20L30's 510 beam joints, none of F17.5M7.5L5's). The calibration replaces the strengths whole before any run
/// (`mesodem_calibration::material`); a joint broken in the genesis stays broken.
#[test]
fn quick_specimens_leave_the_genesis_with_few_joints_damaged() {
    use mesodem_contact::MaterialContact;
    for paste in [Paste::M20L30, Paste::F17_5M7_5L5] {
        for (shape, seed) in [(SpecimenShape::Beam, 2026), (SpecimenShape::Prism, 2027)] {
            let p = SpecimenScale::Quick.genesis(shape, paste, seed).unwrap();
            let s = generate(&p).unwrap();
            let n_r = p.joint.elements as u32;
            let (mut joints, mut damaged) = (0usize, 0usize);
            for c in &s.contacts {
                if let MaterialContact::Joint(st) = c.state {
                    joints += 1;
                    damaged += usize::from(st.bonded_count() < n_r);
                }
            }
            eprintln!("{paste:?} {shape:?}: {joints} joints, {damaged} with a broken element");
            assert!(joints > 0);
            assert!(
                200 * damaged <= joints,
                "{paste:?} {shape:?}: {damaged} of {joints} joints damaged in the genesis"
            );
        }
    }
}
