//! The lateral-strain servo's crack-arrest kicks: a fast, shaped retraction of the platens when
//! a crack runs (module [`crate::servo_control`] for the slow law they complement).
//!
//! At the peak of a brittle specimen a crack runs through it within a few first-mode periods:
//! on the quick prism the lateral strain gains ×2–3 per sample interval (1 µs), far faster than
//! the servo's slow law corrects (its time constant τ is tens of microseconds, set by the phase
//! margin at the first axial mode). An oracle that retracted the platens by 1–2 µm within the
//! first microsecond arrested the collapse (docs/validation.md). The kick does that from the
//! samples, with four rules.
//!
//! **Gate: the post-peak only.** A kick starts only at a sample whose stress lies below
//! [`POST_PEAK_STRESS`] = 70 % of the running maximum since the switch, the paper's own
//! post-peak criterion for its DEM (Yang et al. 2026, §4.3.3: the compression stops at 70 % of
//! the peak). Before the peak, crack runs stop by themselves (pop-ins) and the specimen carries
//! more load after them; the servo must not answer them, or it changes the curve it is to
//! follow: ungated, the kicks unloaded the pop-ins and lowered the quick prism's peak from the
//! slow law's 112.7 to 96.2 MPa (seed 5) and from 125.3 to 96.5 MPa (seed 4). Pop-ins drop the
//! stress by up to 24.1 % below its running maximum on the eight quick prisms under axial
//! control (seed 3) and by 14.7 % under the servo (seed 5), less than the gate's 30 %; a crack
//! run through the peak falls past it within 3–10 samples. A sample above the gate leaves the
//! slow law's speed as it is, so the run is bitwise the servo without kicks up to its first
//! kick, which comes after the peak (docs/validation.md).
//!
//! **Trigger.** At sample n, elements broke since sample n − 1 and the lateral strain gained
//! beyond the reference ramp more than the ramp adds in one time constant:
//!
//! ```text
//! B_n > B_{n−1}   and   Δx_n = x_n − x_{n−1} > r*·τ,   x = ε_l − ε_ref   (unfiltered)
//! ```
//!
//! Bond breaks are the bonded-particle model's acoustic emission (Hazzard & Young 2000, Int J
//! Rock Mech Min Sci 37:867); a granite specimen's violent post-failure was followed
//! quasi-statically by feeding back the acoustic-emission rate (Lockner et al. 1991, Nature
//! 350:39). Gating on breaks keeps the kicks off the specimen's own ringing, which moves the
//! unfiltered gauges by as much but breaks nothing.
//!
//! **Size: dead-beat.** The axial unloading that takes the gained lateral strain back
//! elastically at the plant gain ĝ = Δε_l/Δε_a within the next sample: each platen travels
//! D = ½H₀·Δx_n/ĝ (the slow law's error e/τ taken at the sample interval instead of τ).
//!
//! **Shape: zero vibration for the first mode.** A displacement step excites the first axial
//! mode, whose ringing then moves the gauges and triggers the next kick. D is split into two
//! one-sample pulses, A₁·D from sample n and A₂·D from sample n + m, half a damped period
//! apart (the ZV input shaper of Singer & Seering 1990, ASME J Dyn Syst Meas Control 112:76):
//!
//! ```text
//! A₁ = 1/(1 + K),  A₂ = K/(1 + K),  K = exp(−ζπ/√(1 − ζ²)),  m = round(T₁/(2√(1 − ζ²)·Δs)) ≥ 1
//! ```
//!
//! with ζ = α/π the viscous damping ratio equivalent to the local damping α (the energy 4α a
//! mode loses per cycle, module [`crate::servo_control`]). No new kick starts before the second
//! pulse.
//!
//! **Limit: quasi-static retraction.** Each pulse's speed is at most the speed at which the
//! platens' own motion keeps the specimen quasi-static: a prism straining uniformly with its
//! ends at ±v has K = ρv²·WH₀t/6 against U = σ²·WH₀t/(2E), so K/U = (ρcv/σ)²/3 with c = √(E/ρ),
//! DERIVED, and K/U ≤ κ = 1 % (the bound of the protocols' quasi-static checks) gives
//!
//! ```text
//! v ≤ v_qs = √(3κ)·σ_n/(ρc)
//! ```
//!
//! (ρc = 8.6e6 Pa·s/m on the quick prism: 2.6 m/s at 130 MPa, 0.6 m/s at 30 MPa), never
//! below the axial speed v₀.

use crate::servo_gains::{ServoGains, ServoPoint, ServoRig};

/// K/U of a quasi-static run (the protocols' tests, `trends.rs`: 1 %).
const QUASI_STATIC_KU: f64 = 0.01;

/// The post-peak gate: a kick starts only at a sample whose stress lies below this fraction
/// of the running maximum since the switch (module docs; Yang et al. 2026, §4.3.3).
pub(crate) const POST_PEAK_STRESS: f64 = 0.7;

/// The kick state: the last sample's excess and break count, the running maximum of the
/// stress, the pending second pulse and the curve indices of the samples that started a kick.
/// A function of the samples.
#[derive(Debug, Clone, Default)]
pub(crate) struct Kicks {
    last: Option<(f64, u64)>,
    /// Largest stress seen since the switch (Pa).
    peak: f64,
    /// Samples until the second pulse, and its speed (m/s).
    pending: Option<(usize, f64)>,
    started: Vec<usize>,
}

impl Kicks {
    /// Observes sample `p` (curve `index`) with the lateral strain's unfiltered `excess` x_n
    /// over the reference ramp; the speed of retraction (m/s, positive) this sample asks for
    /// until the next one, if any: the pending second pulse A₂·D/Δs, or a new kick's first
    /// pulse A₁·D/Δs where σ_n < 0.7 max σ, B_n > B_{n−1} and x_n − x_{n−1} > r*τ,
    /// D = ½H₀(x_n − x_{n−1})/ĝ, each at most v_qs (module docs: Yang et al. 2026; Lockner et
    /// al. 1991; Singer & Seering 1990).
    pub fn observe(
        &mut self,
        g: &ServoGains,
        rig: &ServoRig,
        p: &ServoPoint,
        excess: f64,
        index: usize,
    ) -> Option<f64> {
        let last = self.last.replace((excess, p.broken));
        self.peak = self.peak.max(p.stress);
        let cap = quasi_static_speed(g, rig, p.stress);
        if let Some((k, v)) = self.pending {
            if k > 1 {
                self.pending = Some((k - 1, v));
                return None;
            }
            self.pending = None;
            return Some(v.min(cap));
        }
        let (x0, b0) = last?;
        let gained = excess - x0;
        if p.stress >= POST_PEAK_STRESS * self.peak
            || p.broken <= b0
            || gained <= g.set_point * g.time_constant
        {
            return None;
        }
        let travel = 0.5 * rig.height * gained / g.plant_gain;
        let [a1, a2] = zv_amplitudes(rig.damping);
        self.pending = Some((
            second_pulse_delay(g.mode_period, rig),
            a2 * travel / rig.sample_interval,
        ));
        self.started.push(index);
        Some((a1 * travel / rig.sample_interval).min(cap))
    }

    /// Curve indices of the samples that started a kick.
    pub fn started(&self) -> &[usize] {
        &self.started
    }
}

/// ζ = α/π: the viscous damping ratio that removes the 4α of a mode's energy per cycle that
/// local damping α removes (4πζ per cycle, small ζ; module [`crate::servo_control`]).
fn damping_ratio(alpha: f64) -> f64 {
    alpha / std::f64::consts::PI
}

/// The ZV shaper's amplitudes [1/(1 + K), K/(1 + K)], K = exp(−ζπ/√(1 − ζ²)) (Singer &
/// Seering 1990): the second impulse's free vibration cancels the first's, decayed over half a
/// damped period.
fn zv_amplitudes(alpha: f64) -> [f64; 2] {
    let z = damping_ratio(alpha);
    let k = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
    [1.0 / (1.0 + k), k / (1.0 + k)]
}

/// Samples from the first pulse to the second: half the damped period T₁/√(1 − ζ²), rounded,
/// at least one.
fn second_pulse_delay(mode_period: f64, rig: &ServoRig) -> usize {
    let z = damping_ratio(rig.damping);
    let half = 0.5 * mode_period / (1.0 - z * z).sqrt();
    ((half / rig.sample_interval).round() as usize).max(1)
}

/// v_qs = √(3κ)·σ/(ρc), c = √(E_a/ρ), at least the axial speed v₀ (module docs).
fn quasi_static_speed(g: &ServoGains, rig: &ServoRig, stress: f64) -> f64 {
    let impedance = (g.axial_modulus * rig.density).sqrt();
    ((3.0 * QUASI_STATIC_KU).sqrt() * stress / impedance).max(g.max_velocity)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig() -> ServoRig {
        ServoRig {
            height: 0.008,
            density: 2000.0,
            dt: 1e-8,
            velocity: 0.01,
            sample_interval: 1e-6,
            damping: 0.1,
        }
    }

    fn gains() -> ServoGains {
        ServoGains::example(3.6e-6, 5, 3.4e-6, 4e-5)
    }

    fn point(broken: u64, stress: f64) -> ServoPoint {
        ServoPoint {
            step: 0,
            strain: 0.0,
            stress,
            lateral: 0.0,
            broken,
        }
    }

    /// Kicks that have seen the samples `points` (broken elements, stress) at index 0, none
    /// with an excess rate.
    fn having_seen(g: &ServoGains, r: &ServoRig, points: &[(u64, f64)]) -> Kicks {
        let mut k = Kicks::default();
        for &(broken, stress) in points {
            k.observe(g, r, &point(broken, stress), 0.0, 0);
        }
        k
    }

    #[test]
    fn shaper_cancels_a_damped_mode() {
        // two impulses half a damped period apart leave no free vibration: the second's
        // response cancels the first's, decayed by exp(−ζπ/√(1 − ζ²)) over that half period
        let [a1, a2] = zv_amplitudes(0.1);
        assert!((a1 + a2 - 1.0).abs() < 1e-15);
        let z = 0.1 / std::f64::consts::PI;
        let decay = (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp();
        assert!((a1 * decay - a2).abs() < 1e-15);
        // undamped: equal halves
        let [b1, b2] = zv_amplitudes(0.0);
        assert!((b1 - 0.5).abs() < 1e-15 && (b2 - 0.5).abs() < 1e-15);
        // T₁ = 3.6 µs sampled every 1 µs: the second pulse two samples later
        assert_eq!(second_pulse_delay(3.6e-6, &rig()), 2);
    }

    #[test]
    fn a_running_crack_gets_a_shaped_dead_beat_kick() {
        let (g, r) = (gains(), rig());
        let mut k = Kicks::default();
        // past a peak of 150 MPa, r*τ = 2e-5: a gain of 5e-5 with new breaks starts a kick
        assert_eq!(k.observe(&g, &r, &point(0, 150e6), 0.0, 6), None);
        assert_eq!(k.observe(&g, &r, &point(10, 100e6), 0.0, 7), None);
        let v1 = k.observe(&g, &r, &point(12, 100e6), 5e-5, 8).unwrap();
        let travel = 0.5 * 0.008 * 5e-5 / 0.2;
        let [a1, a2] = zv_amplitudes(0.1);
        assert!((v1 - a1 * travel / 1e-6).abs() < 1e-12, "{v1}");
        // the next sample holds the slow law, the one after gives the second pulse, whatever
        // the gauges do meanwhile
        assert_eq!(k.observe(&g, &r, &point(20, 90e6), 1e-3, 9), None);
        let v2 = k.observe(&g, &r, &point(30, 90e6), 2e-3, 10).unwrap();
        assert!((v2 - a2 * travel / 1e-6).abs() < 1e-12, "{v2}");
        assert_eq!(k.started(), &[8]);
    }

    #[test]
    fn no_kick_without_breaks_or_below_the_ramp_of_one_time_constant() {
        let (g, r) = (gains(), rig());
        let mut k = having_seen(&g, &r, &[(0, 150e6), (10, 100e6)]);
        // ringing: a large gain, nothing broke
        assert_eq!(k.observe(&g, &r, &point(10, 100e6), 1e-4, 1), None);
        // breaks, but a gain under r*τ
        assert_eq!(k.observe(&g, &r, &point(11, 100e6), 1.15e-4, 2), None);
        assert!(k.started().is_empty());
    }

    /// A crack run that the kick would answer, at 70 % of the running maximum and above it:
    /// the pop-ins before the peak; just below it: the post-peak.
    #[test]
    fn no_kick_above_70_percent_of_the_running_maximum() {
        let (g, r) = (gains(), rig());
        for (stress, kicked) in [(100e6, false), (71e6, false), (70e6, false), (69.9e6, true)] {
            let mut k = having_seen(&g, &r, &[(0, 100e6)]);
            let v = k.observe(&g, &r, &point(10, stress), 1e-3, 1);
            assert_eq!(v.is_some(), kicked, "{stress}");
            assert_eq!(k.started().len(), usize::from(kicked));
        }
        // the maximum is the running one: a pop-in at 100 MPa after a peak of 150 MPa
        let mut k = Kicks::default();
        k.observe(&g, &r, &point(0, 150e6), 0.0, 0);
        k.observe(&g, &r, &point(1, 90e6), 0.0, 1);
        assert!(k.observe(&g, &r, &point(10, 100e6), 1e-3, 2).is_some());
    }

    #[test]
    fn kicks_are_capped_at_the_quasi_static_speed() {
        let (g, r) = (gains(), rig());
        let mut k = having_seen(&g, &r, &[(0, 50e6), (0, 30e6)]);
        let v = k.observe(&g, &r, &point(5, 30e6), 1.0, 1).unwrap();
        // √(3 %)·σ/√(Eρ) = 0.1732 × 30 MPa / 8.94e6 Pa·s/m = 0.581 m/s
        let vqs = 0.03f64.sqrt() * 30e6 / (40e9f64 * 2000.0).sqrt();
        assert!((v - vqs).abs() < 1e-12, "{v} vs {vqs}");
        // never below the axial speed
        let mut k = having_seen(&g, &r, &[(0, 2e3), (0, 1e3)]);
        assert_eq!(k.observe(&g, &r, &point(5, 1e3), 1.0, 1), Some(0.01));
    }
}
