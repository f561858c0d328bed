//! Particle numbering along a space-filling curve.
//!
//! The contact and sum passes read both members of every pair; when particles that touch
//! carry nearby indices those reads stay in cache. Particles given in an arbitrary order
//! (placement draws them largest first at random spots; a packing read from a file may be in
//! any order), or particles that have moved far, have indices that say little about where
//! they are. Numbering them along a Morton (Z-order) curve over cells of about one mean
//! diameter (Morton 1966; the usual DEM practice, e.g. LIGGGHTS `atom_modify sort`) makes
//! neighbours in space neighbours in memory. The order is a pure function of the positions,
//! so a seed still gives one specimen. The scene keeps its particles in this order
//! ([`crate::particle_order`]); genesis numbers its specimens with the same function.

use mesodem_core::Vec2;

/// Interleaves the low 32 bits of `x` and `y` into a 64-bit Morton key (x in the even bits).
fn interleave(x: u32, y: u32) -> u64 {
    fn spread(v: u32) -> u64 {
        let mut v = u64::from(v);
        v = (v | (v << 16)) & 0x0000_ffff_0000_ffff;
        v = (v | (v << 8)) & 0x00ff_00ff_00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333_3333_3333;
        v = (v | (v << 1)) & 0x5555_5555_5555_5555;
        v
    }
    spread(x) | (spread(y) << 1)
}

/// The permutation that lists the points in Morton order over square cells of side `cell`
/// (m) anchored at the points' lower-left corner; ties keep the input order.
pub fn morton_order(points: &[Vec2], cell: f64) -> Vec<usize> {
    let lo = points
        .iter()
        .fold(Vec2::splat(f64::INFINITY), |m, p| m.min(*p));
    let cell = if cell.is_finite() && cell > 0.0 {
        cell
    } else {
        1.0
    };
    let key = |p: &Vec2| {
        let c = ((*p - lo) / cell)
            .max(Vec2::ZERO)
            .min(Vec2::splat(f64::from(u32::MAX)));
        interleave(c.x as u32, c.y as u32)
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by_key(|&k| key(&points[k]));
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaving_puts_x_in_the_even_bits() {
        assert_eq!(interleave(0b11, 0), 0b0101);
        assert_eq!(interleave(0, 0b11), 0b1010);
        assert_eq!(interleave(u32::MAX, u32::MAX), u64::MAX);
    }

    #[test]
    fn a_two_by_two_block_is_visited_in_z_order() {
        let p = [
            Vec2::new(1.5, 1.5),
            Vec2::new(0.5, 1.5),
            Vec2::new(1.5, 0.5),
            Vec2::new(0.5, 0.5),
        ];
        // (0,0), (1,0), (0,1), (1,1)
        assert_eq!(morton_order(&p, 1.0), vec![3, 2, 1, 0]);
    }

    #[test]
    fn the_order_is_a_permutation() {
        let p: Vec<Vec2> = (0..500)
            .map(|k| Vec2::new((k * 37 % 101) as f64, (k * 53 % 89) as f64))
            .collect();
        let mut o = morton_order(&p, 3.0);
        o.sort_unstable();
        assert_eq!(o, (0..500).collect::<Vec<_>>());
    }
}
