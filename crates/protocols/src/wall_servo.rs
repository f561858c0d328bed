//! The stress servo of a rigid wall: the wall moves so that the stress it reads approaches a
//! target (Itasca PFC2D, the biaxial test's servo-controlled walls; Potyondy & Cundall 2004,
//! Int J Rock Mech Min Sci 41:1329, §3.1).
//!
//! A wall of loaded area A (its contact length times the disk thickness t) reads the stress
//! σ = F/A from the force F the particles exert on it. Moved toward the specimen by u·Δt in
//! one step, its contacts (normal stiffnesses K_n, N_c of them, sum k_n·N_c) push back by
//! ΔF = Σ K_n·u·Δt more, so its stress changes by Δσ = Σ K_n·u·Δt / A. Asking each step to
//! remove the fraction α of the stress error σ* − σ gives the servo law
//!
//! ```text
//! u = G·(σ* − σ),   G = α·A / (Σ K_n · Δt),   α = 0.5
//! ```
//!
//! (PFC's `G = α A / (k_n N_c Δt)`, α < 1 for stability). Σ K_n is the wall's own contact
//! stiffness of the current step ([`mesodem_scene::Scene::wall_normal_stiffness`], its
//! touching contacts), so the gain follows the contacts as they form and break: nothing is
//! fitted to a specimen. The quasi-static argument asks only α < 1. The particles behind the
//! contacts respond within the step the wall reads, and where the wall contacts are much
//! stiffer than the specimen's average, at the time-step limit, α = 0.5 rings: on the 100×
//! aggregate/paste contrast prism of the stability tests the walls were still 1.7 σ₃ off
//! after 60,000 steps (balanced ratio 0.46) and the biaxial test ends with its typed
//! confinement error. Smaller gains confined that prism (α = 0.1: 21,500 steps; α = 0.25
//! with the open contacts within the detection range counted in Σ K_n: 40,750 steps), but the
//! following error (below) grows as 1/α, and with the latter setting the quick genesis prism
//! read 6.8 % off σ₃ between fracture events instead of 0.7 %: α stays at 0.5. The speed is capped at `max_speed` (the biaxial test lets no wall
//! travel more than 10⁻³ of a mean particle radius per step); a wall without contacts
//! (Σ K_n = 0) moves at the cap toward its target.
//!
//! A proportional servo lags a moving specimen: to move at u the wall needs the stress error
//! u·Σ K_n·Δt/(α·A). Steady lateral expansion needs a fraction of a per cent; in a fracture
//! burst the specimen dilates faster and the wall reads a transient excess of σ₃.

/// Relaxation factor α of one step's correction (Potyondy & Cundall 2004, §3.1: α < 1).
pub const SERVO_RELAXATION: f64 = 0.5;

/// The wall's speed toward the specimen (m/s; negative: away from it) that moves its stress
/// `measured` toward `target` (Pa, compression positive), for a loaded `area` (m²), contact
/// stiffness sum `stiffness` Σ K_n (N/m) and time step `dt` (s); at most `max_speed` (m/s)
/// either way (module docs). Zero when the stress is on target.
#[must_use]
pub fn servo_speed(
    target: f64,
    measured: f64,
    area: f64,
    stiffness: f64,
    dt: f64,
    max_speed: f64,
) -> f64 {
    let error = target - measured;
    if error == 0.0 {
        return 0.0;
    }
    let u = if stiffness > 0.0 {
        SERVO_RELAXATION * area * error / (stiffness * dt)
    } else {
        error.signum() * max_speed
    };
    u.clamp(-max_speed, max_speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_removes_the_relaxation_fraction_of_the_error() {
        // a wall on springs of total stiffness k over area a: Δσ = k·u·Δt/a
        let (a, k, dt) = (2e-3, 4e9, 1e-8);
        let (target, measured) = (10e6, 6e6);
        let u = servo_speed(target, measured, a, k, dt, 1e3);
        let change = k * u * dt / a;
        assert!((change / (target - measured) - SERVO_RELAXATION).abs() < 1e-12);
        // a stress above the target moves the wall away
        assert!(servo_speed(target, 12e6, a, k, dt, 1e3) < 0.0);
    }

    #[test]
    fn the_speed_is_capped_and_zero_on_target() {
        let speed = |t, m, k, cap| servo_speed(t, m, 1.0, k, 1e-8, cap).to_bits();
        assert_eq!(speed(1e6, 0.0, 0.0, 0.01), 0.01f64.to_bits());
        assert_eq!(speed(0.0, 1e6, 0.0, 0.01), (-0.01f64).to_bits());
        assert_eq!(speed(1e6, 1e6, 1e9, 0.01), 0.0f64.to_bits());
        assert_eq!(speed(0.0, 0.0, 0.0, 0.01), 0.0f64.to_bits());
        assert_eq!(speed(1e9, 0.0, 1.0, 0.01), 0.01f64.to_bits());
    }
}
