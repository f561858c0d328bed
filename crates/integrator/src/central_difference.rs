//! The explicit central-difference (leap-frog) update of translation and rotation
//! (Cundall & Strack 1979; Itasca PFC "Law of Motion"; identical to velocity Verlet;
//! `docs/theory.md §"Central difference"`).
//!
//! `particles.velocity` and `particles.spin` hold the half-step values v(t−½Δt), ω(t−½Δt); the
//! forces F(t), torques M(t) were computed at the positions x(t). One step does
//!
//! ```text
//! F_d = F − α|F|·sign(v*)             v* = v(t−½Δt) + ½Δt·F/m   (Cundall 1987)
//! v(t+½Δt) = v(t−½Δt) + Δt·F_d/m       x(t+Δt) = x(t) + Δt·v(t+½Δt)
//! ```
//!
//! and the same with M, I, ω and θ. F includes the body force m·g. For constant acceleration
//! the scheme is exact: starting from v(−½Δt) = v₀ − ½gΔt it gives x(nΔt) = x₀ + v₀t + ½gt².

use mesodem_core::{ParticleId, Particles, Real, Vec2};
use serde::{Deserialize, Serialize};

use crate::constraints::{Dof, DofSet, Reaction};
use crate::{
    Constraints, IntegratorError, LocalDamping, PartialSums, ParticleChunk, StepSums, WorkSums,
};
use mesodem_core::checks::in_closed;

/// Divergence guard: a step fails when a value becomes non-finite or a particle moves more than
/// `max_step_displacement`·R in one step (contact detection cannot follow such a motion).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuardParams {
    /// Largest admissible |v|·Δt / R (default 0.5).
    pub max_step_displacement: Real,
}

impl Default for GuardParams {
    fn default() -> Self {
        Self {
            max_step_displacement: 0.5,
        }
    }
}

/// Parameters of the [`Integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegratorParams {
    /// Cundall local damping (Cundall 1987).
    pub damping: LocalDamping,
    /// Divergence guard.
    pub guard: GuardParams,
}

impl IntegratorParams {
    /// Undamped parameters with the default guard.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// With local damping coefficient `alpha` ∈ [0, 1).
    pub fn with_damping(mut self, alpha: Real) -> Result<Self, IntegratorError> {
        self.damping = LocalDamping::new(alpha)?;
        Ok(self)
    }

    /// With the largest admissible step displacement |v|Δt/R ∈ (0, 10].
    pub fn with_max_step_displacement(mut self, ratio: Real) -> Result<Self, IntegratorError> {
        let r = in_closed("max step displacement", ratio, Real::MIN_POSITIVE, 10.0)?;
        self.guard.max_step_displacement = r;
        Ok(self)
    }

    /// Checks every field (for values built by hand or deserialised).
    pub fn validate(&self) -> Result<(), IntegratorError> {
        LocalDamping::new(self.damping.alpha())?;
        in_closed(
            "max step displacement",
            self.guard.max_step_displacement,
            Real::MIN_POSITIVE,
            10.0,
        )?;
        Ok(())
    }
}

/// Explicit integrator; holds only validated parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Integrator {
    params: IntegratorParams,
}

type Acc = PartialSums;

impl Integrator {
    /// An integrator with validated parameters.
    pub fn new(params: IntegratorParams) -> Result<Self, IntegratorError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &IntegratorParams {
        &self.params
    }

    /// Advances every particle by one step `dt` from the forces and torques in the store, under
    /// the uniform body acceleration `gravity` (`None`: no body force, not even a `+0.0`), by
    /// the central-difference update of the module doc (Cundall & Strack 1979; Cundall 1987).
    ///
    /// Constrained DOFs follow `constraints`, whose reactions are updated. On
    /// [`IntegratorError::Diverged`] the store has already been advanced and holds the
    /// offending values. O(N), allocation-free.
    pub fn step(
        &self,
        p: &mut Particles,
        dt: Real,
        gravity: Option<Vec2>,
        constraints: &mut Constraints,
    ) -> Result<StepSums, IntegratorError> {
        self.check(p, dt, constraints)?;
        let mut total = PartialSums::default();
        let ids = constraints.ids();
        for mut chunk in ParticleChunk::chunks(p) {
            total.add(&self.step_free_chunk(&mut chunk, ids, dt, gravity));
        }
        total.add(&self.step_constrained(p, constraints, dt, gravity));
        self.finish(p, dt, total)
    }

    /// Checks the step inputs: Δt finite and > 0, array lengths, constrained ids in range.
    pub fn check(
        &self,
        p: &Particles,
        dt: Real,
        constraints: &Constraints,
    ) -> Result<(), IntegratorError> {
        in_closed("time step", dt, Real::MIN_POSITIVE, Real::MAX)?;
        check_lengths(p)?;
        if let Some(&last) = constraints.ids().last()
            && last as usize >= p.len()
        {
            return Err(IntegratorError::UnknownParticle {
                particle: ParticleId(last),
                count: p.len(),
            });
        }
        Ok(())
    }

    /// Advances the particles of `chunk` that are not in `constrained` (sorted ids, e.g.
    /// [`Constraints::ids`]). Independent chunks may run in parallel.
    pub fn step_free_chunk(
        &self,
        chunk: &mut ParticleChunk<'_>,
        constrained: &[u32],
        dt: Real,
        gravity: Option<Vec2>,
    ) -> PartialSums {
        match (self.params.damping.is_active(), gravity) {
            (false, None) => self.free_chunk::<false, false>(chunk, constrained, dt, Vec2::ZERO),
            (true, None) => self.free_chunk::<true, false>(chunk, constrained, dt, Vec2::ZERO),
            (false, Some(g)) => self.free_chunk::<false, true>(chunk, constrained, dt, g),
            (true, Some(g)) => self.free_chunk::<true, true>(chunk, constrained, dt, g),
        }
    }

    fn free_chunk<const DAMP: bool, const GRAV: bool>(
        &self,
        c: &mut ParticleChunk<'_>,
        constrained: &[u32],
        dt: Real,
        g: Vec2,
    ) -> PartialSums {
        let (a, n) = (c.offset, c.position.len());
        let mut acc = Acc::default();
        let mut start = 0usize;
        let first = constrained.partition_point(|&i| (i as usize) < a);
        for &id in &constrained[first..] {
            let local = id as usize - a;
            if local >= n {
                break;
            }
            self.free_range::<DAMP, GRAV>(c, start, local, dt, g, &mut acc);
            start = local + 1;
        }
        self.free_range::<DAMP, GRAV>(c, start, n, dt, g, &mut acc);
        acc
    }

    /// Advances the constrained particles, in id order, and records their reactions.
    pub fn step_constrained(
        &self,
        p: &mut Particles,
        constraints: &mut Constraints,
        dt: Real,
        gravity: Option<Vec2>,
    ) -> PartialSums {
        let mut acc = Acc::default();
        let (ids, dofs, reactions) = constraints.parts_mut();
        let mut c = ParticleChunk::whole(p);
        let g = gravity.unwrap_or(Vec2::ZERO);
        for (k, &id) in ids.iter().enumerate() {
            reactions[k] = if gravity.is_some() {
                self.constrained::<true>(&mut c, id as usize, dofs[k], dt, g, &mut acc)
            } else {
                self.constrained::<false>(&mut c, id as usize, dofs[k], dt, g, &mut acc)
            };
        }
        acc
    }

    /// Advances one constrained particle, index `i` of `chunk`, under `dofs` and returns its
    /// sums and reaction: what [`Integrator::step_constrained`] does for that particle, bit
    /// for bit, for a caller that holds only part of the store (a rank of a decomposed scene).
    pub fn step_constrained_one(
        &self,
        chunk: &mut ParticleChunk<'_>,
        i: usize,
        dofs: DofSet,
        dt: Real,
        gravity: Option<Vec2>,
    ) -> (PartialSums, Reaction) {
        let mut acc = Acc::default();
        let g = gravity.unwrap_or(Vec2::ZERO);
        let r = if gravity.is_some() {
            self.constrained::<true>(chunk, i, dofs, dt, g, &mut acc)
        } else {
            self.constrained::<false>(chunk, i, dofs, dt, g, &mut acc)
        };
        (acc, r)
    }

    /// Turns folded sums into the step result, locating a divergence if one was flagged.
    pub fn finish(
        &self,
        p: &Particles,
        dt: Real,
        total: PartialSums,
    ) -> Result<StepSums, IntegratorError> {
        if total.diverged {
            return Err(self.locate_divergence(p, dt));
        }
        Ok(total.sums)
    }

    #[inline]
    fn free_range<const DAMP: bool, const GRAV: bool>(
        &self,
        p: &mut ParticleChunk<'_>,
        a: usize,
        b: usize,
        dt: Real,
        g: Vec2,
        acc: &mut Acc,
    ) {
        let alpha = self.params.damping.alpha();
        let ratio = self.params.guard.max_step_displacement;
        let half = 0.5 * dt;
        let s = &mut acc.sums;
        let mut bad = false;
        // the range cut out of every array: all of one length, so the loop's index needs no
        // bounds checks
        let p = &mut p.range(a, b);
        for i in 0..b - a {
            let (m, inertia, f, tq, v0, w0) = start_of_step::<GRAV>(p, i, g);
            // two divisions instead of four: half = ½Δt exactly, so ½Δt/m = ½·(Δt/m) bit for
            // bit (halving a double is exact unless it lands below 2⁻¹⁰²², which Δt/m, of
            // order 1e-5 s/kg for a millimetre disk, is far from)
            let (dt_m, dt_i) = (dt / m, dt / inertia);
            let (fd, td) = if DAMP {
                let vs = v0 + (0.5 * dt_m) * f;
                let ws = w0 + (0.5 * dt_i) * tq;
                (
                    crate::local_damping::damp_vector(f, vs, alpha),
                    crate::local_damping::damp_component(tq, ws, alpha),
                )
            } else {
                (f, tq)
            };
            let v1 = v0 + dt_m * fd;
            let w1 = w0 + dt_i * td;
            let x1 = advance(p, i, dt, (m, inertia), (v0, w0), (v1, w1), s);
            if DAMP {
                add_work(&mut s.damping, half, (fd - f, td - tq), (v0, w0), (v1, w1));
            }
            if GRAV {
                let fg = m * g;
                s.body.q += half * fg.dot(v0);
                s.body.p += half * fg.dot(v1);
            }
            s.unbalanced += f.length();
            let lim = ratio * p.radius[i];
            bad |= !within(v1.length_squared() * dt * dt, lim * lim)
                | !finite(w1)
                | !finite(x1.x)
                | !finite(x1.y);
        }
        s.free += b - a;
        acc.diverged |= bad;
    }

    #[inline(never)]
    fn constrained<const GRAV: bool>(
        &self,
        p: &mut ParticleChunk<'_>,
        i: usize,
        dofs: DofSet,
        dt: Real,
        g: Vec2,
        acc: &mut Acc,
    ) -> Reaction {
        let alpha = self.params.damping.alpha();
        let half = 0.5 * dt;
        let (m, inertia, f, tq, v0, w0) = start_of_step::<GRAV>(p, i, g);
        // one DOF: (new velocity, damping force change, reaction)
        let dof = |d: Dof, f: Real, v0: Real, mass: Real| -> (Real, Real, Real) {
            match d {
                Dof::Free => {
                    let vs = v0 + (half / mass) * f;
                    let fd = crate::local_damping::damp_component(f, vs, alpha);
                    (v0 + (dt / mass) * fd, fd - f, 0.0)
                }
                Dof::Fixed => (0.0, 0.0, mass * (0.0 - v0) / dt - f),
                Dof::Velocity(u) => (u, 0.0, mass * (u - v0) / dt - f),
            }
        };
        let (vx, dfx, rx) = dof(dofs.x, f.x, v0.x, m);
        let (vy, dfy, ry) = dof(dofs.y, f.y, v0.y, m);
        let (w1, dtq, rt) = dof(dofs.rotation, tq, w0, inertia);
        let v1 = Vec2::new(vx, vy);
        let s = &mut acc.sums;
        let x1 = advance(p, i, dt, (m, inertia), (v0, w0), (v1, w1), s);
        add_work(
            &mut s.damping,
            half,
            (Vec2::new(dfx, dfy), dtq),
            (v0, w0),
            (v1, w1),
        );
        let r = Vec2::new(rx, ry);
        add_work(&mut s.reaction, half, (r, rt), (v0, w0), (v1, w1));
        if GRAV {
            let fg = m * g;
            s.body.q += half * fg.dot(v0);
            s.body.p += half * fg.dot(v1);
        }
        let lim = self.params.guard.max_step_displacement * p.radius[i];
        acc.diverged |=
            !within(v1.length_squared() * dt * dt, lim * lim) | !w1.is_finite() | !x1.is_finite();
        Reaction {
            force: r,
            torque: rt,
        }
    }

    /// First particle (lowest index) whose state is non-finite or moved too far, and why.
    fn locate_divergence(&self, p: &Particles, dt: Real) -> IntegratorError {
        let ratio = self.params.guard.max_step_displacement;
        for i in 0..p.len() {
            let id = ParticleId(i as u32);
            let checks: [(&'static str, Real); 9] = [
                ("force.x", p.force[i].x),
                ("force.y", p.force[i].y),
                ("torque", p.torque[i]),
                ("velocity.x", p.velocity[i].x),
                ("velocity.y", p.velocity[i].y),
                ("spin", p.spin[i]),
                ("position.x", p.position[i].x),
                ("position.y", p.position[i].y),
                ("rotation", p.rotation[i]),
            ];
            if let Some(&(quantity, value)) = checks.iter().find(|(_, v)| !v.is_finite()) {
                return IntegratorError::Diverged {
                    particle: id,
                    quantity,
                    value,
                };
            }
            let lim = ratio * p.radius[i];
            if !within(p.velocity[i].length_squared() * dt * dt, lim * lim) {
                let value = p.velocity[i].length() * dt / p.radius[i];
                return IntegratorError::Diverged {
                    particle: id,
                    quantity: "step displacement",
                    value,
                };
            }
        }
        // unreachable in practice: the flag was raised by one of the checks above
        IntegratorError::Diverged {
            particle: ParticleId(0),
            quantity: "unknown",
            value: f64::NAN,
        }
    }
}

/// What one particle's update starts from: mass, moment of inertia, resultant force (with the
/// body force m·g when `GRAV`), torque, half-step velocity and spin.
#[inline(always)]
fn start_of_step<const GRAV: bool>(
    p: &ParticleChunk<'_>,
    i: usize,
    g: Vec2,
) -> (Real, Real, Vec2, Real, Vec2, Real) {
    let m = p.mass[i];
    let mut f = p.force[i];
    if GRAV {
        f += m * g;
    }
    (m, p.inertia[i], f, p.torque[i], p.velocity[i], p.spin[i])
}

/// Stores particle `i`'s new half-step velocity `v1` and spin `w1`, advances its position and
/// rotation by Δt, and adds its kinetic energies to `s`: synchronous ½(m·v0·v1 + I·w0·w1) and
/// half-step ½(m·|v1|² + I·w1²). Returns the new position.
#[inline(always)]
fn advance(
    p: &mut ParticleChunk<'_>,
    i: usize,
    dt: Real,
    (m, inertia): (Real, Real),
    (v0, w0): (Vec2, Real),
    (v1, w1): (Vec2, Real),
    s: &mut StepSums,
) -> Vec2 {
    p.velocity[i] = v1;
    p.spin[i] = w1;
    let x1 = p.position[i] + dt * v1;
    p.position[i] = x1;
    p.rotation[i] += dt * w1;
    s.kinetic_sync += 0.5 * (m * v0.dot(v1) + inertia * w0 * w1);
    s.kinetic_half += 0.5 * (m * v1.length_squared() + inertia * w1 * w1);
    x1
}

/// Adds the half-step power terms of a force and torque `(f, t)` on a body going from
/// velocity and spin `(v0, w0)` to `(v1, w1)`: Q += ½Δt·(f·v0 + t·w0), P += ½Δt·(f·v1 + t·w1)
/// (`half` = ½Δt; [`WorkSums`]).
#[inline(always)]
fn add_work(
    w: &mut WorkSums,
    half: Real,
    (f, t): (Vec2, Real),
    (v0, w0): (Vec2, Real),
    (v1, w1): (Vec2, Real),
) {
    w.q += half * (f.dot(v0) + t * w0);
    w.p += half * (f.dot(v1) + t * w1);
}

/// `a <= b`, false when either is NaN.
#[inline(always)]
fn within(a: Real, b: Real) -> bool {
    a <= b
}

/// `x.is_finite()` as one comparison, |x| ≤ the largest finite value (false for ±∞ and NaN),
/// which the compiler keeps in the vector registers instead of moving `x` out to test its
/// exponent bits.
#[inline(always)]
fn finite(x: Real) -> bool {
    x.abs() <= Real::MAX
}

fn check_lengths(p: &Particles) -> Result<(), IntegratorError> {
    let n = p.len();
    let lens: [(&'static str, usize); 8] = [
        ("velocity", p.velocity.len()),
        ("rotation", p.rotation.len()),
        ("spin", p.spin.len()),
        ("radius", p.radius.len()),
        ("mass", p.mass.len()),
        ("inertia", p.inertia.len()),
        ("force", p.force.len()),
        ("torque", p.torque.len()),
    ];
    for (name, len) in lens {
        if len != n {
            return Err(IntegratorError::LengthMismatch {
                name,
                len,
                expected: n,
            });
        }
    }
    Ok(())
}

/// Leap-frog start: the half-step velocity v(−½Δt) = v(0) − ½Δt·a(0) that makes the scheme
/// reproduce a motion with on-step velocity v(0) and acceleration a(0).
#[inline]
#[must_use]
pub fn half_step_back(v0: Vec2, a0: Vec2, dt: Real) -> Vec2 {
    v0 - 0.5 * dt * a0
}
