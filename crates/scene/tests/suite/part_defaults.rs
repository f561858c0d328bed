//! The part traits' provided methods are the absent part's: parts written by a user with
//! nothing but `PRESENT = false` (and the walls' placeholder law) give bitwise the result of
//! the built-in `()`.

use crate::common::{assert_bitwise_equal, hex_lattice, material, shake};
use mesodem_scene::{BodyForce, Loading, NoWallLaw, Scene, Walls};

const R: f64 = 1e-3;

/// No walls, in three lines.
struct NoWalls;
impl Walls for NoWalls {
    const PRESENT: bool = false;
    type Law = NoWallLaw;
    fn law(&self) -> &NoWallLaw {
        &NoWallLaw
    }
}

/// No body force.
struct Weightless;
impl BodyForce for Weightless {
    const PRESENT: bool = false;
}

/// No loading.
struct Unloaded;
impl Loading for Unloaded {
    const PRESENT: bool = false;
}

#[test]
fn parts_made_of_the_provided_methods_are_absent() {
    let assembly = || {
        let mut p = hex_lattice(30, 20, R, 2500.0);
        shake(&mut p, 1.0, 3);
        p
    };
    let base = |p| Scene::builder(p, material()).skin(0.05 * R).time_step(5e-8);
    let mut plain = base(assembly()).build().unwrap();
    let mut own = base(assembly())
        .walls(NoWalls)
        .gravity(Weightless)
        .loading(Unloaded)
        .build()
        .unwrap();
    let joints = plain.install_bonds_within(1e-6 * R).unwrap();
    assert!(joints > 1000);
    assert_eq!(own.install_bonds_within(1e-6 * R).unwrap(), joints);
    plain.run(300, &mut []).unwrap();
    own.run(300, &mut []).unwrap();
    assert!(!plain.cracks().is_empty(), "the run should break joints");
    assert_bitwise_equal(plain.particles(), own.particles());
    assert_eq!(plain.cracks(), own.cracks());
    assert_eq!(
        plain.ledger().balance_error().to_bits(),
        own.ledger().balance_error().to_bits()
    );
    assert_eq!(own.walls().count(), 0);
    assert_eq!(own.gravity().acceleration(), mesodem_core::Vec2::ZERO);
}
