//! The cell list finds exactly the pairs a brute-force search finds.

use mesodem_core::Vec2;
use mesodem_scene::{NeighbourGrid, brute_force_pairs};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn sets() -> impl Strategy<Value = (Vec<Vec2>, Vec<f64>, f64)> {
    (2usize..160, any::<u64>(), 0.0f64..0.5).prop_map(|(n, seed, margin)| {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::with_capacity(n);
        let mut r = Vec::with_capacity(n);
        for k in 0..n {
            // radius ratio up to 50:1
            let big = rng.gen_bool(0.1);
            r.push(if big {
                1.0
            } else {
                0.02 * rng.gen_range(1.0..2.0)
            });
            let p = if k % 37 == 5 {
                // a particle that has left the packing far behind
                Vec2::new(rng.gen_range(-1e3..1e3), rng.gen_range(-1e3..1e3))
            } else {
                Vec2::new(rng.gen_range(0.0..6.0), rng.gen_range(0.0..4.0))
            };
            x.push(p);
        }
        (x, r, margin)
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..ProptestConfig::with_cases(96)
    })]
    #[test]
    fn grid_equals_brute_force((x, r, margin) in sets()) {
        let mut grid = NeighbourGrid::new();
        let mut out = Vec::new();
        grid.pairs(&x, &r, margin, &mut out);
        prop_assert_eq!(&out, &brute_force_pairs(&x, &r, margin));
        let (nx, ny) = grid.cells();
        prop_assert!(nx * ny <= (4 * x.len()).max(64) * 3);
        // reuse of the buffers gives the same answer
        grid.pairs(&x, &r, margin, &mut out);
        prop_assert_eq!(out, brute_force_pairs(&x, &r, margin));
    }
}

/// Touching disks of a dense hexagonal packing: 3 neighbours per disk in the bulk (6 per disk
/// counted twice), found by the grid.
#[test]
fn dense_packing_pairs() {
    let mut x = Vec::new();
    let (nx, ny, r) = (30, 30, 1.0);
    for j in 0..ny {
        for i in 0..nx {
            x.push(Vec2::new(
                2.0 * r * i as f64 + r * (j % 2) as f64,
                3f64.sqrt() * r * j as f64,
            ));
        }
    }
    let radii = vec![r; x.len()];
    let mut out = Vec::new();
    NeighbourGrid::new().pairs(&x, &radii, 1e-9, &mut out);
    // bonds of a triangular lattice patch: 3·nx·ny − 2·nx − 2·ny + 1 for this row offset
    let expected = 3 * nx * ny - 2 * nx - 2 * ny + 1;
    assert_eq!(out.len(), expected);
    assert_eq!(out, brute_force_pairs(&x, &radii, 1e-9));
}

/// Non-finite positions (a diverged particle) pair with nothing and do not hang the grid.
#[test]
fn non_finite_positions_pair_with_nothing() {
    let x = vec![
        Vec2::ZERO,
        Vec2::new(f64::INFINITY, 0.0),
        Vec2::new(f64::NAN, 1.0),
        Vec2::new(1.5, 0.0),
    ];
    let r = vec![1.0; 4];
    let mut out = Vec::new();
    NeighbourGrid::new().pairs(&x, &r, 0.0, &mut out);
    assert_eq!(out, vec![(0, 3)]);
}
