//! How the flexure supports hold the beam horizontally ([`SupportKind`]): on a random beam and
//! frictionless walls, the pin-and-roller seating balances where frictional supports let the
//! beam drift; the pin's reaction balances the walls' horizontal forces (ΣF_x = 0) and the
//! frictionless roller passes only normal forces.

use std::sync::OnceLock;

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_core::{Vec2, WallId};
use mesodem_integrator::Dof;
use mesodem_packing::{GeneratedSpecimen, Geometry};
use mesodem_protocols::*;
use mesodem_scene::{BodyForce, Every, FlexureScene, SceneError};

/// The quick random beam (genesis seed 2, as the decomposed flexure tests) and its material,
/// made once per test binary.
fn quick_random_beam() -> &'static (GeneratedSpecimen, FlatJointedMaterial) {
    static BEAM: OnceLock<(GeneratedSpecimen, FlatJointedMaterial)> = OnceLock::new();
    BEAM.get_or_init(|| {
        let beam = genesis(Geometry::QUICK_FLEXURE, 2);
        let law = genesis_material(&beam, 5e6, 100e6, 0.35);
        (beam, law)
    })
}

/// The genesis beam's deformability wall law with Coulomb friction `mu`.
fn walls(beam: &GeneratedSpecimen, mu: f64) -> LinearLaw {
    let m = beam.provenance.law.joint.params().materials;
    LinearLaw::deformability(m, mu).unwrap()
}

/// The quick rig seated at the paper's tolerance (10⁻⁵) with the loading's own damping 0.7
/// (no rebuild: the first loading sample sees the seated scene), stopped after one loading
/// step, seating capped at `seat_max_cycles`.
fn seating_only(supports: SupportKind, seat_max_cycles: u64) -> FlexureConfig {
    FlexureConfig {
        supports,
        seat_max_cycles,
        seat_damping: None,
        run: RunConfig {
            damping: 0.7,
            max_steps: 1,
            ..RunConfig::default()
        },
        ..FlexureConfig::default().scaled(Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width)
    }
}

/// The forces on the beam at one step (N): the pin's horizontal reaction R_x (0 without a
/// pin), the forces of the walls on the beam (supports left, right, punches left, right) and
/// the moments of the walls' reactions about their centres (N·m), the abscissae of those
/// centres (m), and the beam's weight W.
#[derive(Debug, Default, Clone, Copy)]
struct Forces {
    pin: f64,
    walls_x: [f64; 4],
    walls_y: [f64; 4],
    moments: [f64; 4],
    centres: [f64; 4],
    weight: f64,
}

impl Forces {
    fn of(s: &Beam) -> Self {
        let mut f = Self::default();
        let c = s.constraints();
        assert!(c.len() <= 1, "at most the pin is constrained");
        if let Some((_, dofs, r)) = c.iter().next() {
            assert_eq!(dofs.x, Dof::Fixed);
            assert_eq!((dofs.y, dofs.rotation), (Dof::Free, Dof::Free));
            f.pin = r.force.x;
        }
        for k in 0..4 {
            // supports are walls 0 and 1, punches 2 and 3 (the rig's order)
            let (force, moment) = s.walls().reaction(WallId(k as u32)).unwrap();
            f.walls_x[k] = -force.x;
            f.walls_y[k] = -force.y;
            f.moments[k] = moment;
            f.centres[k] = s.walls().walls()[k].shape.reference_point().x;
        }
        let g = s.gravity().acceleration();
        f.weight = -s.particles().mass.iter().map(|m| m * g.y).sum::<f64>();
        f
    }

    /// ΣF_x on the beam: the pin's reaction plus the walls' forces (N).
    fn sum_x(&self) -> f64 {
        self.pin + self.walls_x.iter().sum::<f64>()
    }

    /// The punches' total load P (N).
    fn load(&self) -> f64 {
        -(self.walls_y[2] + self.walls_y[3])
    }
}

type Beam = FlexureScene<FlatJointedMaterial, LinearLaw>;

/// Runs `cfg` on the quick random beam in `law` with walls of friction `mu`; the result and
/// the forces on the beam at every loading sample, the seated beam's first.
fn run(
    law: &FlatJointedMaterial,
    mu: f64,
    cfg: &FlexureConfig,
) -> Result<(FlexureResult, Vec<Forces>), ProtocolError> {
    let (beam, _) = quick_random_beam();
    let mut seen = Vec::new();
    let mut look = Every::new(cfg.run.sample_every, |s: &Beam| seen.push(Forces::of(s)));
    let r = run_flexure_observed(beam, *law, walls(beam, mu), cfg, &mut [&mut look])?;
    Ok((r, seen))
}

/// Seats the quick random beam with `supports` on walls of friction `mu`, the seating
/// capped at `cap` cycles; the result and the forces on the seated beam.
fn seat(
    supports: SupportKind,
    mu: f64,
    cap: u64,
) -> Result<(FlexureResult, Forces), ProtocolError> {
    let (_, law) = quick_random_beam();
    let (r, seen) = run(law, mu, &seating_only(supports, cap))?;
    Ok((r, seen[0]))
}

/// A cap of the seating stage well above what the balanced seatings below need.
const SEAT_CAP: u64 = 300_000;

#[test]
fn a_random_beam_on_frictionless_walls_seats_on_a_pin_and_roller_not_on_frictional_supports() {
    let (pinned, f) = seat(SupportKind::PinAndRoller, 0.0, SEAT_CAP).unwrap();
    let (held, g) = seat(SupportKind::Frictional, 0.5, SEAT_CAP).unwrap();
    let drifting = seat(SupportKind::Frictional, 0.0, SEAT_CAP);
    eprintln!(
        "seating cycles: pin and roller, μ 0: {} (ratio {:.1e}); frictional, μ 0.5: {}; \
         frictional, μ 0: {:?}",
        pinned.seating.cycles,
        pinned.seating.ratio,
        held.seating.cycles,
        drifting.as_ref().err()
    );
    eprintln!("seated, pin and roller, μ 0: {f:?}\nseated, frictional, μ 0.5: {g:?}");
    // nothing holds a random beam horizontally on frictionless circles: its seating does not
    // balance (the Standard probes' refusal at 2·10⁶ cycles, docs/results/standard-probes)
    assert!(
        matches!(
            drifting,
            Err(ProtocolError::Scene(SceneError::NotBalanced {
                cycles: SEAT_CAP,
                ..
            }))
        ),
        "{drifting:?}"
    );
    assert!(pinned.seating.cycles < SEAT_CAP / 10);
    // both supports carry the beam, the walls its weight (the genesis beam's locked-in
    // stresses curl it against the right punch in either seating)
    let [left, right] = pinned.seating.support_reactions;
    assert!(left > 0.0 && right > 0.0);
    let up: f64 = f.walls_y.iter().sum();
    assert!((up / f.weight - 1.0).abs() < 1e-3, "{up} vs {}", f.weight);
    // each circle moved onto its disk by less than a mean grain diameter
    let radii = &quick_random_beam().0.particles.radius;
    let mean_diameter = 2.0 * radii.iter().sum::<f64>() / radii.len() as f64;
    for k in 0..4 {
        let shift = (f.centres[k] - g.centres[k]).abs();
        assert!(shift < mean_diameter, "wall {k} moved by {shift} m");
    }
    assert!((pinned.span - held.span).abs() < 2.0 * mean_diameter);
}

/// The quick rig loaded to a deflection of 10⁻⁴ of the span, seated with damping 0.7.
fn elastic_loading(supports: SupportKind) -> FlexureConfig {
    FlexureConfig {
        supports,
        seat_damping: Some(0.7),
        max_deflection_over_span: 1e-4,
        run: RunConfig {
            sample_every: 50,
            ..RunConfig::default()
        },
        ..FlexureConfig::default().scaled(Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width)
    }
}

#[test]
fn the_pin_balances_the_horizontal_forces_and_the_frictionless_roller_pushes_vertically() {
    let (beam, _) = quick_random_beam();
    let law = genesis_material(beam, 1e9, 5e9, 0.35);
    let (pinned, fp) = run(&law, 0.0, &elastic_loading(SupportKind::PinAndRoller)).unwrap();
    let (held, fh) = run(&law, 0.5, &elastic_loading(SupportKind::Frictional)).unwrap();
    let (p, h) = (fp.last().unwrap(), fh.last().unwrap());
    let (pl, hl) = (p.load(), h.load());
    eprintln!(
        "loaded to δ/L = 1e-4 ({} / {} steps): pin and roller, μ 0: P {pl:.3e} N, pin R_x \
         {:.3e} N, walls F_x {:?}, F_y {:?}, ΣF_x {:.2e} N, moments {:?}; frictional, μ 0.5: P \
         {hl:.3e} N, walls F_x {:?}, F_y {:?}, ΣF_x {:.2e} N",
        pinned.measurements.steps,
        held.measurements.steps,
        p.pin,
        p.walls_x,
        p.walls_y,
        p.sum_x(),
        p.moments,
        h.walls_x,
        h.walls_y,
        h.sum_x()
    );
    // past the start of the ramp (a tenth of the final load) the loading is quasi-static
    for f in fp.iter().filter(|f| f.load() > 0.1 * pl) {
        // ΣF_x = M·a_x: the pin's reaction balances the walls' horizontal forces, to 1 % of
        // P while the beam still rings from the smooth start
        assert!(f.sum_x().abs() <= 1e-2 * f.load(), "{f:?}");
        // frictionless circles push along their normals, through their centres: no moment
        // about them, no tangential force at the roller, the left support or the punches
        for k in 0..4 {
            let force = Vec2::new(f.walls_x[k], f.walls_y[k]).length();
            assert!(f.moments[k].abs() <= 1e-9 * 0.2e-3 * force, "{f:?}");
        }
        // centred on their disks, their normals stay nearly vertical: the roller's sideways
        // push stays below 1 % of its vertical one and the pin's reaction below 1 % of P
        assert!(f.walls_x[1].abs() <= 1e-2 * f.walls_y[1], "{f:?}");
        assert!(f.pin.abs() <= 1e-2 * f.load(), "{f:?}");
    }
    // and to 10⁻⁴ of P at the end
    assert!(p.sum_x().abs() <= 1e-4 * pl, "{p:?}");
    // frictional supports hold the beam's fibres: sideways forces of a tenth of P and more
    let restraint = h.walls_x.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    assert!(restraint > 0.1 * hl, "{h:?}");
}

#[test]
fn frictional_supports_stay_the_default_and_leave_the_serialized_forms_unchanged() {
    let f = FlexureConfig::default();
    assert_eq!(f.supports, SupportKind::Frictional);
    // postcard (the fingerprints): a struct is its fields in order, so the bytes of the
    // configuration before the option are those of its seventeen other fields
    let old = (
        (
            f.punch_velocity,
            f.ramp_time,
            f.support_inset,
            f.support_radius,
            f.punch_radius,
            f.load_span_fraction,
            f.gauge_width,
            f.gauge_depth_radii,
        ),
        (
            f.deflection_reference,
            f.post_peak_fraction,
            f.max_deflection_over_span,
            f.gravity,
            f.seat_tolerance,
            f.seat_max_cycles,
            f.seat_damping,
            f.modulus_window,
            &f.run,
        ),
    );
    assert_eq!(
        postcard::to_stdvec(&f).unwrap(),
        postcard::to_stdvec(&old).unwrap()
    );
    let json = serde_json::to_string(&f).unwrap();
    assert!(!json.contains("supports"), "{json}");
    let toml = f.to_toml_string().unwrap();
    assert!(!toml.contains("supports"), "{toml}");
    // the option is written when set and read back; files without it read as frictional
    let pin = FlexureConfig {
        supports: SupportKind::PinAndRoller,
        ..f.clone()
    };
    let text = pin.to_toml_string().unwrap();
    assert!(text.contains("supports = \"PinAndRoller\""), "{text}");
    assert_eq!(FlexureConfig::from_toml_str(&text).unwrap(), pin);
    assert_eq!(FlexureConfig::from_toml_str("").unwrap(), f);
    assert_ne!(
        postcard::to_stdvec(&pin).unwrap(),
        postcard::to_stdvec(&f).unwrap()
    );
}
