//! Strain measurements from particle displacements: a least-squares displacement gradient over
//! a region, and the mean displacement of a particle group (edge and deflection gauges).

use mesodem_core::math::median;
use mesodem_core::{ParticleId, Particles, Vec2};

use crate::{ProtocolError, Region, Tensor2};

/// A group of particles with their reference positions (the loading start).
#[derive(Debug, Clone, PartialEq)]
pub struct Gauge {
    /// Name (for errors).
    pub name: &'static str,
    /// Members, by increasing id.
    pub members: Vec<ParticleId>,
    /// Reference positions of the members.
    pub reference: Vec<Vec2>,
}

impl Gauge {
    /// The particles for which `select(position, radius)` holds, with their current positions
    /// as reference; an empty selection is [`ProtocolError::EmptyGauge`].
    pub fn select(
        name: &'static str,
        particles: &Particles,
        mut select: impl FnMut(Vec2, f64) -> bool,
    ) -> Result<Self, ProtocolError> {
        let mut members = Vec::new();
        let mut reference = Vec::new();
        for (k, (&x, &r)) in particles.position.iter().zip(&particles.radius).enumerate() {
            if select(x, r) {
                // particle counts are below u32::MAX (checked by the scene)
                members.push(ParticleId(k as u32));
                reference.push(x);
            }
        }
        if members.is_empty() {
            return Err(ProtocolError::EmptyGauge { gauge: name });
        }
        Ok(Self {
            name,
            members,
            reference,
        })
    }

    /// Mean reference position.
    #[must_use]
    pub fn reference_centroid(&self) -> Vec2 {
        let mut c = Vec2::ZERO;
        for &x in &self.reference {
            c += x;
        }
        c / self.reference.len() as f64
    }

    /// Mean displacement of the members from their reference positions (m).
    #[must_use]
    pub fn mean_displacement(&self, particles: &Particles) -> Vec2 {
        let mut u = Vec2::ZERO;
        for (id, &x0) in self.members.iter().zip(&self.reference) {
            u += particles.position[id.index()] - x0;
        }
        u / self.members.len() as f64
    }

    /// Component-wise median of the members' displacements from their reference positions (m;
    /// of an even count, the mean of the middle two). Unlike the mean it ignores a minority of
    /// members that left the specimen: a particle ejected by a fracture moves the mean by its
    /// own displacement over the member count, the median not at all while fewer than half
    /// the members have left.
    #[must_use]
    pub fn median_displacement(&self, particles: &Particles) -> Vec2 {
        let mut ux = Vec::with_capacity(self.members.len());
        let mut uy = Vec::with_capacity(self.members.len());
        for (id, &x0) in self.members.iter().zip(&self.reference) {
            let u = particles.position[id.index()] - x0;
            ux.push(u.x);
            uy.push(u.y);
        }
        Vec2::new(median(&mut ux), median(&mut uy))
    }

    /// Least-squares displacement gradient H (u ≈ a + H·(X − X̄)) over the members:
    /// H = (Σ u′ ⊗ X′)(Σ X′ ⊗ X′)⁻¹ with primes the deviations from the means. Its symmetric
    /// part is the small-strain tensor (tension positive). Needs members spread in x and y; a
    /// degenerate set gives zeros.
    #[must_use]
    pub fn displacement_gradient(&self, particles: &Particles) -> Tensor2 {
        let n = self.members.len() as f64;
        let x_mean = self.reference_centroid();
        let u_mean = self.mean_displacement(particles);
        let (mut axx, mut axy, mut ayy) = (0.0, 0.0, 0.0);
        let (mut bxx, mut bxy, mut byx, mut byy) = (0.0, 0.0, 0.0, 0.0);
        for (id, &x0) in self.members.iter().zip(&self.reference) {
            let xp = x0 - x_mean;
            let up = particles.position[id.index()] - x0 - u_mean;
            axx += xp.x * xp.x;
            axy += xp.x * xp.y;
            ayy += xp.y * xp.y;
            bxx += up.x * xp.x;
            bxy += up.x * xp.y;
            byx += up.y * xp.x;
            byy += up.y * xp.y;
        }
        let det = axx * ayy - axy * axy;
        let scale = (axx * ayy).max(f64::MIN_POSITIVE);
        if n < 3.0 || det <= 1e-12 * scale {
            return Tensor2::default();
        }
        // inverse of [[axx, axy], [axy, ayy]]
        let (ixx, ixy, iyy) = (ayy / det, -axy / det, axx / det);
        Tensor2 {
            xx: bxx * ixx + bxy * ixy,
            xy: bxx * ixy + bxy * iyy,
            yx: byx * ixx + byy * ixy,
            yy: byx * ixy + byy * iyy,
        }
    }
}

/// The particles whose centres lie in `region`, as a strain gauge.
pub fn region_gauge(
    name: &'static str,
    particles: &Particles,
    region: &Region,
) -> Result<Gauge, ProtocolError> {
    Gauge::select(name, particles, |x, _| region.contains(x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_core::Phase;

    #[test]
    fn affine_field_is_recovered_exactly() {
        let mut p = Particles::new(1.0);
        for i in 0..5 {
            for j in 0..4 {
                p.push_disk(
                    Vec2::new(i as f64, 0.5 * j as f64 + 0.1 * i as f64),
                    0.1,
                    1.0,
                    Phase::Paste,
                )
                .unwrap();
            }
        }
        let g = Gauge::select("all", &p, |_, _| true).unwrap();
        let h = [[1e-3, -2e-4], [3e-4, -5e-4]];
        for x in &mut p.position {
            let x0 = *x;
            *x += Vec2::new(
                7.0 + h[0][0] * x0.x + h[0][1] * x0.y,
                -1.0 + h[1][0] * x0.x + h[1][1] * x0.y,
            );
        }
        let f = g.displacement_gradient(&p);
        for (a, b) in [
            (f.xx, h[0][0]),
            (f.xy, h[0][1]),
            (f.yx, h[1][0]),
            (f.yy, h[1][1]),
        ] {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        assert!((g.mean_displacement(&p).x - (7.0 + 1e-3 * 2.0 - 2e-4 * 0.95)).abs() < 1e-9);
        assert!(Gauge::select("none", &p, |_, _| false).is_err());
    }

    #[test]
    fn median_ignores_a_minority_of_ejected_members() {
        let mut p = Particles::new(1.0);
        for i in 0..5 {
            p.push_disk(Vec2::new(i as f64, 0.0), 0.1, 1.0, Phase::Paste)
                .unwrap();
        }
        let g = Gauge::select("row", &p, |_, _| true).unwrap();
        for (k, x) in p.position.iter_mut().enumerate() {
            *x += Vec2::new(1e-3 * k as f64, -2e-3);
        }
        let expected = Vec2::new(2e-3, -2e-3);
        assert!((g.median_displacement(&p) - expected).length() < 1e-15);
        // two of five members fly off: the mean follows them by 10/5, the median does not
        // move (an outlier on the other side would shift it by one rank, 1e-3 here)
        p.position[0].x -= 10.0;
        p.position[4].y -= 10.0;
        assert!((g.median_displacement(&p) - expected).length() < 1e-15);
        assert!((g.mean_displacement(&p).x + 1.998).abs() < 1e-12);
        // an even count takes the mean of the middle two
        let g4 = Gauge::select("four", &p, |x, _| x.x > -5.0).unwrap();
        assert_eq!(g4.members.len(), 4);
        for (k, x) in p.position.iter_mut().enumerate() {
            x.x += 1e-3 * k as f64;
        }
        assert!((g4.median_displacement(&p).x - 2.5e-3).abs() < 1e-15);
    }
}
