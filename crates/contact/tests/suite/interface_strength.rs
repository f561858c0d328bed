#![allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
//! The interface (ITZ) strength factor β of the flat joint
//! (`FlatJointParams::interface_strength_factor`): a joint between particles of different
//! phases breaks at β·σ_t and β·c, one within a phase at σ_t and c, φ is the same for both;
//! β = 1 (the paper's equal strengths) changes no bit of any evolution or stored form; an
//! invalid β is a typed error; the strength witness keeps the interface's decisions apart.

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Interval, InvalidValue, Phase, Vec2};

const R: f64 = 1e-3;
const SIGMA_T: f64 = 10e6;
const COHESION: f64 = 40e6;
const PHI: f64 = 0.4;
const BETA: f64 = 0.55;
const PP: (Phase, Phase) = (Phase::Paste, Phase::Paste);
const PA: (Phase, Phase) = (Phase::Paste, Phase::Aggregate);
const AP: (Phase, Phase) = (Phase::Aggregate, Phase::Paste);
const AA: (Phase, Phase) = (Phase::Aggregate, Phase::Aggregate);

/// One element, so that its centroid stress is the joint's uniform stress; one elastic table
/// for both phases, so that every phase pair of the same geometry has the same k_n, k_s.
fn law(beta: f64) -> FlatJoint {
    let props = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
    let p = FlatJointParams::new(props, SIGMA_T, COHESION, PHI, 0.0)
        .unwrap()
        .with_elements(1)
        .unwrap()
        .with_interface_strength_factor(beta)
        .unwrap();
    FlatJoint::new(p).unwrap()
}

/// Two disks of radius R touching (gap exactly 0) with the given phases, and the kinematics
/// of the same pair at contact gap `gap` with both disks turned by `turn` in one step (equal
/// rotations: no bending, shear displacement −(2R + gap)·turn), the normal unchanged.
fn pair(phases: (Phase, Phase), gap: f64, turn: f64) -> (ContactKinematics, ContactKinematics) {
    let mut at_rest = PairRig::new(R, R, 0.0, phases).kinematics();
    at_rest.gap = 0.0;
    let mut moved = at_rest;
    moved.gap = gap;
    moved.spin1 = turn / moved.dt;
    moved.spin2 = turn / moved.dt;
    (at_rest, moved)
}

/// The response of a freshly installed joint to one update at `gap`, `turn` (the joint's
/// stiffness per area k_n, k_s with it).
fn one_update(
    joint: &FlatJoint,
    phases: (Phase, Phase),
    gap: f64,
    turn: f64,
) -> (ContactResponse, f64, f64) {
    let (at_rest, moved) = pair(phases, gap, turn);
    let mut st = joint.install(&at_rest);
    let r = joint.respond(&moved, &mut st);
    (r, st.kn, st.ks)
}

/// Element area A = 2Rt (λ = 1, N_r = 1, t = 1 m).
fn area() -> f64 {
    2.0 * R * PairRig::new(R, R, 0.0, PP).thickness
}

/// The strength a phase pair's joint is compared with: β·s across phases, s within one.
fn at_pair(phases: (Phase, Phase), beta: f64, s: f64) -> f64 {
    if phases.0 == phases.1 { s } else { s * beta }
}

/// Pulled apart, a paste–aggregate joint breaks in tension at β·σ_t·A and a paste–paste (or
/// aggregate–aggregate) joint of the same geometry at σ_t·A: just below the analytic opening
/// g* = strength/k_n it holds and carries strength·A to round-off, just above it breaks.
#[test]
fn tension_breaks_at_beta_sigma_t_across_phases_and_at_sigma_t_within_one() {
    let joint = law(BETA);
    for phases in [PP, PA, AP, AA] {
        let strength = at_pair(phases, BETA, SIGMA_T);
        let (_, kn, _) = one_update(&joint, phases, 0.0, 0.0);
        let g = strength / kn;
        let (below, _, _) = one_update(&joint, phases, g * (1.0 - 1e-12), 0.0);
        assert!(below.events.is_empty(), "{phases:?}");
        let force = strength * area();
        assert!(
            (below.normal_force - force).abs() <= 4e-12 * force,
            "{phases:?}: {} vs {force}",
            below.normal_force
        );
        let (above, _, _) = one_update(&joint, phases, g * (1.0 + 1e-12), 0.0);
        assert_eq!(
            (above.events.tension, above.events.shear),
            (1, 0),
            "{phases:?}"
        );
        assert_eq!(above.normal_force, 0.0);
    }
    // the paste–paste joint holds at an opening that breaks the paste–aggregate one
    let (_, kn, _) = one_update(&joint, PP, 0.0, 0.0);
    let g = 0.9 * SIGMA_T / kn;
    assert!(one_update(&joint, PP, g, 0.0).0.events.is_empty());
    assert_eq!(one_update(&joint, PA, g, 0.0).0.events.tension, 1);
}

/// Slid without normal stress, a paste–aggregate joint breaks in shear at β·c·A and a
/// paste–paste one at c·A; under a compressive stress σ < 0 the thresholds are β·c − σ tan φ
/// and c − σ tan φ: β scales the strengths, not the slope of the envelope.
#[test]
fn shear_breaks_at_beta_c_across_phases_and_phi_is_unchanged() {
    let joint = law(BETA);
    let tan_phi = PHI.tan();
    for phases in [PP, PA, AP, AA] {
        let (_, kn, ks) = one_update(&joint, phases, 0.0, 0.0);
        for sigma in [0.0, -30e6] {
            let gap = sigma / kn;
            let threshold = at_pair(phases, BETA, COHESION) - sigma * tan_phi;
            // δ_s = −(2R + g_c)·turn, τ = k_s|δ_s|
            let turn = threshold / ks / (2.0 * R + gap);
            let (below, _, _) = one_update(&joint, phases, gap, turn * (1.0 - 1e-11));
            assert!(below.events.is_empty(), "{phases:?} σ = {sigma}");
            let force = threshold * area();
            assert!(
                (below.shear_force.abs() - force).abs() <= 4e-11 * force,
                "{phases:?}: {} vs {force}",
                below.shear_force
            );
            let (above, _, _) = one_update(&joint, phases, gap, turn * (1.0 + 1e-11));
            assert_eq!(
                (above.events.tension, above.events.shear),
                (0, 1),
                "{phases:?}"
            );
        }
    }
}

/// FNV-1a 64 of `bytes`, continued from `h`.
fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// Hashes of a worked evolution (every response and state in `Debug` form, which prints each
/// float's shortest round-trip digits, so bit for bit) of joints within and across phases, of
/// 1 to 8 elements, under both breakage rules and both installation rules, through opening,
/// sliding, bending, breakage and re-closing; and of the parameters' and the law's stored
/// bytes (JSON and postcard). With the break counts, to show that the path breaks bonds.
fn golden_hashes(beta: Option<f64>) -> (u64, u64, u32) {
    let paste = ElasticProps::new(30e9, 2.5).unwrap();
    let aggregate = ElasticProps::new(70e9, 1.8).unwrap();
    let props = PhaseTable { paste, aggregate };
    let (mut evolution, mut stored, mut breaks) = (FNV_START, FNV_START, 0);
    for (case, n) in [1usize, 2, 3, 8].into_iter().enumerate() {
        let rule = if case % 2 == 0 {
            ShearAfterBreak::Zero
        } else {
            ShearAfterBreak::CoulombLimit
        };
        let install = if case < 2 {
            Installation::Touching
        } else {
            Installation::CurrentGap
        };
        let mut params = FlatJointParams::new(props, 8e6, 2e7, 0.5, 0.3)
            .unwrap()
            .with_elements(n)
            .unwrap()
            .with_shear_after_break(rule)
            .with_installation(install);
        if let Some(b) = beta {
            params = params.with_interface_strength_factor(b).unwrap();
        }
        let joint = FlatJoint::new(params).unwrap();
        stored = fnv(stored, serde_json::to_string(&params).unwrap().as_bytes());
        stored = fnv(stored, &postcard::to_stdvec(&params).unwrap());
        stored = fnv(stored, serde_json::to_string(&joint).unwrap().as_bytes());
        stored = fnv(stored, &postcard::to_stdvec(&joint).unwrap());
        for (k, &phases) in [PP, PA, AP, AA].iter().enumerate() {
            let mut rig = PairRig::new(1e-3, 1.4e-3, -2e-7, phases);
            let mut st = joint.install(&rig.kinematics());
            let turn = 0.7 + k as f64;
            for step in 0..300 {
                let s = f64::from(step);
                // open and slide, bend, then close again
                let (d, a2) = if step < 200 {
                    (
                        Vec2::new(6e-9 * (0.6 + 0.4 * turn.cos()), 4e-9 * turn.sin()),
                        2e-6 * (0.05 * s).sin(),
                    )
                } else {
                    (Vec2::new(-2e-8, 1e-9), -1e-6)
                };
                let kin = rig.step(Vec2::ZERO, -1e-7, d, a2);
                let r = joint.respond(&kin, &mut st);
                breaks += r.events.count();
                evolution = fnv(evolution, format!("{r:?}{st:?}").as_bytes());
            }
        }
    }
    (evolution, stored, breaks)
}

/// The hashes of [`golden_hashes`] as the law before the interface factor (commit 47958fb)
/// printed them.
const GOLDEN_EVOLUTION: u64 = 0xf85c_a58e_d0be_8529;
const GOLDEN_STORED: u64 = 0x17fd_f9c4_caff_8245;

/// With β = 1, left out or given, every response, state and stored byte of the worked
/// evolution is the one the law wrote before β existed (hashes recorded from commit 47958fb),
/// and the path does break bonds; β ≠ 1 changes the evolution (the hashes see it).
#[test]
fn unit_factor_evolves_and_stores_bitwise_as_before_the_factor() {
    let (e, s, breaks) = golden_hashes(None);
    assert_eq!((e, s), (GOLDEN_EVOLUTION, GOLDEN_STORED));
    assert!(breaks >= 20, "{breaks} breaks");
    assert_eq!(golden_hashes(Some(1.0)), (e, s, breaks));
    let (e2, s2, b2) = golden_hashes(Some(0.5));
    assert!(e2 != e && s2 != s, "{e2:#x} {s2:#x} {b2}");
}

/// The stored form: β = 1 writes no key (JSON) and the old bytes (postcard, above); β ≠ 1 is
/// a key in JSON and rides on the breakage rule in postcard, and both read back bit for bit,
/// for either rule; a file without the key reads as β = 1.
#[test]
fn interface_factor_round_trips_in_text_and_binary_and_is_absent_at_one() {
    let p = *law(1.0).params();
    let json = serde_json::to_string(&p).unwrap();
    assert!(!json.contains("interface"), "{json}");
    assert_eq!(serde_json::from_str::<FlatJointParams>(&json).unwrap(), p);
    for rule in [ShearAfterBreak::Zero, ShearAfterBreak::CoulombLimit] {
        let q = p
            .with_shear_after_break(rule)
            .with_interface_strength_factor(0.3)
            .unwrap();
        let json = serde_json::to_string(&q).unwrap();
        assert!(json.contains("\"interface_strength_factor\":0.3"), "{json}");
        let back: FlatJointParams = serde_json::from_str(&json).unwrap();
        assert_eq!(back, q);
        let bytes = postcard::to_stdvec(&q).unwrap();
        let back: FlatJointParams = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back.interface_strength_factor.to_bits(), 0.3f64.to_bits());
        assert_eq!(back, q);
        // the law rebuilds its interface strengths from the stored parameters
        let joint = FlatJoint::new(q).unwrap();
        let again: FlatJoint = postcard::from_bytes(&postcard::to_stdvec(&joint).unwrap()).unwrap();
        assert_eq!(again, joint);
        let again: FlatJoint =
            serde_json::from_str(&serde_json::to_string(&joint).unwrap()).unwrap();
        assert_eq!(again, joint);
    }
}

/// β outside (0, ∞) (zero, negative, NaN, ±∞) is refused with the typed error naming the
/// field, the value and the admissible set, by the builder and by the law's constructor.
#[test]
fn invalid_interface_factor_is_a_typed_error() {
    let p = *law(1.0).params();
    for bad in [0.0, -0.5, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let check = |e: ContactError| match e {
            ContactError::Invalid(InvalidValue { name, value, range }) => {
                assert_eq!(name, "interface_strength_factor");
                assert_eq!(value.to_bits(), bad.to_bits());
                assert_eq!(range, Interval::POSITIVE);
            }
            other => panic!("{other:?}"),
        };
        check(p.with_interface_strength_factor(bad).unwrap_err());
        check(
            FlatJoint::new(FlatJointParams {
                interface_strength_factor: bad,
                ..p
            })
            .unwrap_err(),
        );
    }
    assert!(p.with_interface_strength_factor(2.0).is_ok());
}

/// The witness keeps the interface's decisions apart when β ≠ 1: a paste–aggregate element
/// held just below β·σ_t under A is refused by a B whose β·σ_t is below it (the bulk check
/// alone, σ < σ_t_B, would admit it), and admitted by a B still above it; with β = 1 every
/// decision is the bulk's, as before; laws of different β are not compared.
#[test]
fn the_witness_checks_interface_decisions_against_the_interface_strengths() {
    let a = law(BETA);
    let (_, kn, _) = one_update(&a, PA, 0.0, 0.0);
    let (at_rest, _) = pair(PA, 0.0, 0.0);
    let (_, moved) = pair(PA, 0.98 * BETA * SIGMA_T / kn, 0.0);
    let mut st = a.install(&at_rest);
    let mut w = StrengthWitness::default();
    let r = a.respond_witnessed(&moved, &mut st, &mut w);
    assert!(r.events.is_empty());
    assert!(w.bulk.is_empty() && !w.interface.is_empty());
    let with_tensile = |t: f64| {
        let p = a.params().with_strengths(t, COHESION).unwrap();
        FlatJoint::new(p).unwrap().strengths()
    };
    assert!(!w.admits(&a.strengths(), &with_tensile(0.97 * SIGMA_T)));
    assert!(w.admits(&a.strengths(), &with_tensile(0.99 * SIGMA_T)));
    assert!(!w.admits(&a.strengths(), &law(1.0).strengths()));
    // β = 1: the same decision is noted with the bulk's
    let one = law(1.0);
    let mut st = one.install(&at_rest);
    let mut w = StrengthWitness::default();
    one.respond_witnessed(&moved, &mut st, &mut w);
    assert!(!w.bulk.is_empty() && w.interface.is_empty());
}
