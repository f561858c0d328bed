//! Walls, gravity, loading, observers and the divergence guard, each against statics or the
//! energy ledger.

use crate::common::{BondSpring, assert_balanced};
use mesodem_contact::{LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::{ParticleId, Particles, Phase, Vec2};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::*;

const R: f64 = 0.01;
const KW: f64 = 1e6;

fn wall_law(friction: f64) -> LinearLaw {
    LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Constant {
                normal: KW,
                shear: KW,
            },
            friction,
            0.0,
        )
        .unwrap(),
    )
    .unwrap()
}

/// `p` among `walls` under standard gravity, with local damping 0.7 (Δt = 10 µs, skin 0.2 R):
/// a scene that settles.
fn damped_under_gravity(p: Particles, walls: WallSet<LinearLaw>) -> FlexureScene<BondSpring> {
    Scene::builder(
        p,
        BondSpring {
            kn: 1.0,
            ks: 1.0,
            strength: 0.0,
        },
    )
    .walls(walls)
    .gravity(Gravity::STANDARD)
    .time_step(1e-5)
    .skin(0.2 * R)
    .integrator(IntegratorParams::new().with_damping(0.7).unwrap())
    .build()
    .unwrap()
}

fn one_disk(at: Vec2) -> Particles {
    let mut p = Particles::new(1.0);
    p.push_disk(at, R, 2500.0, Phase::Paste).unwrap();
    p
}

/// A disk settles on a segment under gravity: balanced to 1e-5, the wall carries m·g, its
/// moment about the segment midpoint is −d·m·|g| for a disk at offset d, the overlap is mg/K.
#[test]
fn disk_rests_on_a_segment() {
    let d = 0.03;
    let mut walls = WallSet::new(wall_law(0.5));
    let floor = walls
        .add_segment(Vec2::new(-0.1, 0.0), Vec2::new(0.1, 0.0))
        .unwrap();
    let p = one_disk(Vec2::new(d, R + 1e-4));
    let m = p.mass[0];
    let mut s = damped_under_gravity(p, walls);
    let report = s
        .solve_balanced(&BalanceParams::default(), &mut [])
        .unwrap();
    let g = 9.80665;
    let (f, moment) = s.walls().reaction(floor).unwrap();
    println!(
        "balanced after {} cycles, ratio {:.2e}; reaction {f:?}, moment {moment:e}",
        report.cycles, report.ratio
    );
    let tol = 2.0 * report.ratio * m * g; // unbalanced force is the only error
    assert!((f - Vec2::new(0.0, -m * g)).length() <= tol);
    assert!((moment + d * m * g).abs() <= 2.0 * tol * (d + R));
    // overlap at the force evaluation, before the last position update
    let overlap = R - (s.particles().position[0].y - s.dt() * s.particles().velocity[0].y);
    println!("overlap {overlap:e} vs mg/K {:e}", m * g / KW);
    assert!((overlap - m * g / KW).abs() <= tol / KW + 1e-12 * R);
    assert_eq!(s.stats().wall_contacts, 1);
}

/// A disk released on the side of a circular bowl (lower half arc) ends at its bottom.
#[test]
fn disk_settles_in_an_arc_bowl() {
    let rb = 0.1;
    let mut walls = WallSet::new(wall_law(0.0));
    let bowl = walls
        .add_arc(Vec2::ZERO, rb, std::f64::consts::PI, std::f64::consts::PI)
        .unwrap();
    let start = 0.4f64;
    let p = one_disk(Vec2::new((rb - R) * start.sin(), -(rb - R) * start.cos()));
    let m = p.mass[0];
    let mut s = damped_under_gravity(p, walls);
    let report = s
        .solve_balanced(&BalanceParams::new(1e-6, 2_000_000).unwrap(), &mut [])
        .unwrap();
    let x = s.particles().position[0];
    let (f, _) = s.walls().reaction(bowl).unwrap();
    println!("bowl: {} cycles, x = {x:?}, reaction {f:?}", report.cycles);
    assert!(x.x.abs() < 1e-4 * R, "{x:?}");
    assert!((f.y + m * 9.80665).abs() < 1e-4 * m * 9.80665);
}

/// Closest points on segments and arcs.
#[test]
fn wall_geometry() {
    let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
    assert_eq!(disk_segment(Vec2::new(1.0, 3.0), a, b), Vec2::new(1.0, 0.0));
    assert_eq!(disk_segment(Vec2::new(-1.0, 3.0), a, b), a);
    assert_eq!(disk_segment(Vec2::new(5.0, -3.0), a, b), b);
    let c = Vec2::new(1.0, 1.0);
    let q = disk_arc(Vec2::new(1.0, 3.0), c, 1.0, 0.0, std::f64::consts::PI);
    assert!((q - Vec2::new(1.0, 2.0)).length() < 1e-15);
    // below the centre, off the upper half arc: the nearer end point
    let q = disk_arc(Vec2::new(1.5, 0.0), c, 1.0, 0.0, std::f64::consts::PI);
    assert!((q - Vec2::new(2.0, 1.0)).length() < 1e-15);
    let q = disk_arc(Vec2::new(1.2, 1.0), c, 1.0, 0.0, std::f64::consts::TAU);
    assert!((q - Vec2::new(2.0, 1.0)).length() < 1e-15);
    let mut w = WallSet::new(wall_law(0.0));
    assert!(w.add_segment(a, a).is_err());
    assert!(w.add_arc(c, -1.0, 0.0, 1.0).is_err());
    assert!(w.add_arc(c, 1.0, 0.0, 7.0).is_err());
    assert!(matches!(
        w.set_velocity(mesodem_core::WallId(3), Vec2::X),
        Err(SceneError::UnknownWall { .. })
    ));
}

/// A frictionless piston wall moving at constant speed compresses a disk against a fixed wall,
/// undamped: the ledger closes (wall work = kinetic + stored) to round-off.
#[test]
fn moving_wall_work_enters_the_ledger() {
    let mut walls = WallSet::new(wall_law(0.0));
    walls
        .add_segment(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0))
        .unwrap();
    let piston = walls
        .add_segment(
            Vec2::new(2.0 * R + 1e-4, -1.0),
            Vec2::new(2.0 * R + 1e-4, 1.0),
        )
        .unwrap();
    walls.set_velocity(piston, Vec2::new(-0.05, 0.0)).unwrap();
    let p = one_disk(Vec2::new(R, 0.0));
    let mut s: CompressionScene<BondSpring> = Scene::builder(
        p,
        BondSpring {
            kn: 1.0,
            ks: 1.0,
            strength: 0.0,
        },
    )
    .walls(walls)
    .time_step(1e-6)
    .skin(0.1 * R)
    .build()
    .unwrap();
    let n = 30_000u64;
    s.run(n, &mut []).unwrap();
    let l = s.ledger();
    println!(
        "wall work {:.4e} J, K {:.4e}, U {:.4e}, relative balance error {:.2e}",
        l.boundary_work(),
        l.kinetic(),
        l.stored(),
        l.relative_balance_error()
    );
    assert!(l.boundary_work() > 0.0 && l.stored() > 0.0);
    // round-off: n steps × ε, times the conditioning |x|/δ ≈ 20 of gap = |x₂ − x₁| − R
    assert!(l.relative_balance_error() < 20.0 * n as f64 * f64::EPSILON);
    assert!(s.walls().wall(piston).unwrap().reaction_force.x > 0.0);
    assert!(s.rebuilds() > 1);
}

/// Tension through grips on a bonded pair: the grip reaction equals the spring force k·δ
/// (quasi-static pulling of a light pair) and the reaction work closes the ledger.
#[test]
fn grips_pull_a_bonded_pair() {
    let mut p = Particles::new(1.0);
    for k in 0..3 {
        p.push_disk(Vec2::new(2.0 * R * k as f64, 0.0), R, 2500.0, Phase::Paste)
            .unwrap();
    }
    let mut grips = Grips::new();
    grips.add(vec![ParticleId(0)], Vec2::ZERO, 0.0, 3).unwrap();
    // a ramp over ~3 periods of the middle particle (2π/√(2k/m) ≈ 3.9 ms): Cundall damping
    // cannot remove oscillations of a particle whose velocity never changes sign, so the load
    // must be applied smoothly
    let pull = grips
        .add(vec![ParticleId(2)], Vec2::new(1e-3, 0.0), 1e-2, 3)
        .unwrap();
    let k = 1e6;
    let mut s: TensionScene<BondSpring> = Scene::builder(
        p,
        BondSpring {
            kn: k,
            ks: k,
            strength: f64::INFINITY,
        },
    )
    .loading(grips)
    .time_step(1e-6)
    .skin(0.1 * R)
    .integrator(IntegratorParams::new().with_damping(0.7).unwrap())
    .build()
    .unwrap();
    assert_eq!(s.install_bonds_within(1e-9).unwrap(), 2);
    let mut calls = 0u64;
    {
        let mut every = Every::new(1000, |_: &TensionScene<BondSpring>| calls += 1);
        s.run(50_000, &mut [&mut every]).unwrap();
    }
    assert_eq!(calls, 50);
    let stretch = s.particles().position[2].x - 4.0 * R;
    let r = s.loading().reaction(pull, s.constraints());
    let r0 = s.loading().reaction(0, s.constraints());
    // exact statics of the gripped particles at the force evaluation (positions at t, before
    // the last update): R = −F_unbalanced = ∓k·gap for a grip at constant velocity
    let p = s.particles();
    let x_t = |i: usize| p.position[i].x - s.dt() * p.velocity[i].x;
    let (g01, g12) = (x_t(1) - x_t(0) - 2.0 * R, x_t(2) - x_t(1) - 2.0 * R);
    println!(
        "grip reactions {:e} {:e}; k·gaps {:e} {:e}",
        r0.force.x,
        r.force.x,
        k * g01,
        k * g12
    );
    assert!((r.force.x - k * g12).abs() < 1e-9 * r.force.x);
    assert!((r0.force.x + k * g01).abs() < 1e-9 * r.force.x);
    // load cell ≈ k·δ/2 of two springs in series; the middle particle never reverses, so Cundall
    // damping leaves its ramp-induced oscillation (≈ m·a_ramp/(1 − α)) undamped: 1 %
    assert!((r.force.x - 0.5 * k * stretch).abs() < 1e-2 * 0.5 * k * stretch);
    assert!(s.ledger().boundary_work() > 0.0);
    assert_balanced(s.ledger(), 1e-9);
}

/// A NaN velocity is reported with the step, the particle and the quantity.
#[test]
fn nan_is_a_typed_divergence() {
    let mut p = one_disk(Vec2::ZERO);
    p.push_disk(Vec2::new(1.0, 0.0), R, 2500.0, Phase::Paste)
        .unwrap();
    let mut s = Scene::builder(
        p,
        BondSpring {
            kn: 1.0,
            ks: 1.0,
            strength: 0.0,
        },
    )
    .time_step(1e-6)
    .build()
    .unwrap();
    s.run(5, &mut []).unwrap();
    s.particles_mut().velocity[1].y = f64::NAN;
    match s.step() {
        Err(SceneError::Diverged {
            step,
            particle,
            quantity,
            ..
        }) => {
            assert_eq!((step, particle, quantity), (5, ParticleId(1), "velocity.y"));
        }
        other => panic!("{other:?}"),
    }
    // and a scene with no contact needs an explicit time step
    assert!(
        Scene::builder(
            one_disk(Vec2::ZERO),
            BondSpring {
                kn: 1.0,
                ks: 1.0,
                strength: 0.0
            }
        )
        .build()
        .is_err()
    );
}
