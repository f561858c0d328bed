//! Servo control of the compression platens on the lateral strain rate, into the post-peak.
//!
//! Yang et al. (2026, §2.2) load their cylinders under axial-strain control up to 30 MPa and
//! then under radial-strain control (a constant rate of radial expansion) through the peak; their
//! DEM stays under axial control and stops at 70 % of the peak (§4.3.3). Radial (here lateral)
//! control is what lets a test follow a brittle specimen past its peak: the lateral expansion
//! grows monotonically through the peak even where the axial strain has to stop or reverse
//! (class II response, Wawersik & Fairhurst 1970, Int J Rock Mech Min Sci 7:561; Fairhurst &
//! Hudson 1999, ISRM suggested method for the complete stress–strain curve, Int J Rock Mech
//! Min Sci 36:279).
//!
//! ## The control law
//!
//! Under [`PlatenControl::LateralStrainRate`] the platens move at the constant axial speed v₀
//! (`platen_velocity`) until the first sample whose stress reaches `switch_stress`
//! (σ_s, default 30 MPa). From that sample on the servo acts at the samples: at sample n it
//! sets each platen's speed toward the centre, held until the next sample, to
//!
//! ```text
//! v_n = clamp(½ H₀ · u_n, −v₀, v₀),   u_n = (r* + e_n/τ) / ĝ,
//! e_n = ε_l,s + r*·(t̄_n − t_s) − ε̄_l,n,   (ε̄_l,n, t̄_n) = (1/N) Σ_{k=n−N+1..n} (ε_l,k, t_k)
//! ```
//!
//! with H₀ the initial platen separation, ε_l,k and t_k the lateral strain of the side gauges
//! (the reading of [`crate::CompressionSample::lateral_strain_median`]: the medians of the two
//! gauges' displacements, which a particle ejected by a fracture does not move, where the mean
//! ran with it and drove the servo back for hundreds of microseconds) and the time at sample
//! k, r* the set-point lateral strain rate, t_s and ε_l,s the time and lateral strain at the
//! switch. u is the commanded axial strain rate. Since e = ∫(r* − ε̇_l) dt, this is a
//! proportional–integral law on the lateral strain rate in velocity form: the proportional part
//! is the feed-forward r*/ĝ (the axial rate that gives r* at the measured plant gain), the
//! integral part e/(ĝτ) removes whatever the gain has drifted by — before the peak the lateral
//! strain grows faster than ĝ·ε̇_a (microcracking), after it faster still, and e, then u, go
//! negative where the specimen must be unloaded. A steady state has ė = 0, that is ε̇_l = r*:
//! no steady rate error at any plant gain.
//!
//! **The gauge filter.** The servo reads the mean of the last N samples (at their mean time,
//! so that a ramp passes without lag), N the fewest samples spanning one period T₁ of the
//! specimen's first axial mode. Read at every step instead, the loop rang at that mode: the
//! platens drive it, the side gauges see it through the Poisson coupling, and at ω₁ = 2π/T₁ the
//! integral action (−90°) and the mode (−90°) close the loop at −180°, with the gain
//! (g/ĝ)·Q/(ω₁τ). Local damping α removes 4α of a mode's energy per cycle (the work α|F|·|dx|
//! over a cycle of F = −kx, DERIVED), the fraction a viscous damping ratio ζ = α/π removes, so
//! Q = 1/(2ζ) = π/(2α) = 15.7 at α = 0.1. With an earlier τ = 6.8 T₁ the unfiltered loop gain
//! reached 1 at g/ĝ ≈ 3, the plant gain of a hardening quick prism, and the lateral strain
//! oscillated at 1/T₁ with a quarter of r*·τ (docs/validation.md). An N-sample mean spanning T₁ has its first zero below
//! 1/T₁ and passes at most its side lobes above it, up to the Nyquist frequency 1/(2Δs): 1/3
//! of a component's amplitude at N = 3, 0.25 at N = 5, 0.22 for large N (the mean's transfer,
//! a geometric sum, is e^(−iπf(N−1)Δs)·sin(Nπ fΔs)/(N sin(π fΔs)), Δs the sampling interval,
//! DERIVED: a delay of ½(N − 1)Δs). With the τ below (ω₁τ > 60) the mode's loop gain
//! stays below 1 up to g/ĝ = 60·3/15.7 ≈ 11 at α = 0.1. Acting on the samples only, the servo
//! is a function of the samples (a resumed run replays them) and needs them to resolve the
//! mode: Δs ≤ T₁/2, N ≥ 3, else [`ProtocolError::ServoSampling`].
//!
//! ## Gains, from the measured specimen and the time step (nothing to tune)
//!
//! Over the axial branch between σ_s/2 and the switch sample (samples a and b), the run measures
//! the axial modulus E_a = Δσ/Δε_a, the lateral modulus E_l = Δσ/Δε_l and so the plant gain
//! ĝ = E_a/E_l = Δε_l/Δε_a; the default set-point is the lateral strain rate of the same
//! window, r* = Δε_l/Δt (the rate "just before the switch", averaged over many sampling
//! windows so that the specimen's ringing does not set it). At the switch u = r*/ĝ = Δε_a/Δt
//! = 2v₀/H₀: the platen speed is continuous.
//!
//! The time constant τ follows from the loop's dead time. The lateral gauges at mid-height see
//! a platen move after the P wave has crossed half the prism, d = H₀/(2c), c = √(E_a/ρ) with ρ
//! the specimen's mass over W·H₀·t, T₁ = 2H₀/c = 4d; the gauge filter delays by ½(N − 1)Δs and
//! holding the speed between samples by ½Δs, so the dead time is d_e = d + ½NΔs. The loop
//! (g/(ĝτ))·e^(−s·d_e)/s crosses over at ω_c = (g/ĝ)/τ with the phase margin
//! φ_m = π/2 − ω_c·d_e; after the peak g grows several times above ĝ, so τ is sized for a
//! phase margin of 45° at g/ĝ = 10 (Åström & Hägglund 1995, *PID Controllers*, 2nd ed., ISA,
//! §4.2: margins of 30°–60°): τ = 10·d_e/(π/4) (> 9.5 T₁, since NΔs > T₁). It is also
//! bounded below by the time step, as the PFC servo of Potyondy & Cundall (2004, Int J Rock
//! Mech Min Sci 41:1329, §3.1: wall speed = G·(stress error), G chosen so that one step
//! corrects at most a relaxation factor α < 1 of the error): here one step corrects the fraction (g/ĝ)·Δt/τ of e, so τ ≥ 10·Δt/α
//! with α = 0.5. And the speed is clamped to ±v₀, the speed of the axial branch, whose
//! displacement per step the ramp and the quasi-static checks (K/U < 1 %) already validated:
//! the servo never moves a platen farther in one step than the axial control did.
//!
//! **Anti-windup.** The integral state is clamped to the range the clamped speed can realise,
//! e ∈ [(−ĝ·u₀ − r*)·τ, (ĝ·u₀ − r*)·τ] with u₀ = 2v₀/H₀, re-anchoring the reference at each
//! sample where e would leave it (anti-windup by clamping the integrator, Åström & Hägglund
//! 1995, §3.5). With the default set-point ĝ·u₀ = r* and the range is [−2r*τ, 0]: a lateral
//! strain that lags while the platens already move at v₀ is not stored to be paid back later
//! by an overshoot, and a fracture event, which moves the lateral gauges by the specimen's own
//! dynamics within a few microseconds, faster than any platen can act, is not paid back by
//! unloading until the reference ramp has caught up: the platens retract at most at v₀, and
//! the servo resumes the set-point rate within a few τ of an event.
//!
//! ## Crack-arrest kicks
//!
//! The law above is far too slow for a crack running through the specimen at its peak (the
//! lateral strain gains ×2–3 per microsecond). At a sample where elements broke and the
//! unfiltered lateral strain gained more than r*·τ beyond the ramp, the platens retract by the
//! dead-beat travel that takes the gain back elastically, split into two pulses half a first-
//! mode period apart (a zero-vibration shaper), each at most at the quasi-static retraction
//! speed √(3κ)·σ/(ρc), κ = 1 %: module `servo_kicks`. Where a kick asks for a faster
//! retraction than v_n, it replaces v_n for that sample; the slow law's state goes on. Kicks
//! start only in the post-peak, at samples below 70 % of the running maximum of the stress
//! (the paper's DEM stop, §4.3.3): the pop-ins before the peak stop by themselves, and a servo
//! that answered them would change the curve it is to follow. Up to its first kick a run is
//! bitwise the run with `crack_arrest = false`.
//!
//! ## Losing the set-point
//!
//! τ is sized for plant gains up to 10ĝ. A fractured prism's residual load path need not
//! dilate with the platens at all (the quick prism, seed 4: after its collapse nothing breaks
//! for 12 ms and the side gauges move in antiphase with the platens over a 60 µs cycle), and the
//! loop then cycles between ±v₀ without advancing the lateral strain. A watch (module
//! `servo_watch`) measures the rate over windows of τ as its tracking record does; after ten
//! quiet windows in a row off the set-point by more than 10 % the run stops with
//! [`crate::StopReason::LateralControlLost`].

//! ## Stop and tracking record
//!
//! A servo run stops when the stress falls below `post_peak_fraction` (default 30 %) of the
//! peak after the peak, when the axial strain reaches `max_strain`, or when the lateral strain
//! reaches `max_lateral_strain` ([`crate::StopReason::LateralStrainLimit`]), or when the
//! lateral strain no longer follows the set-point ([`crate::StopReason::LateralControlLost`]). [`ServoTracking`](crate::ServoTracking)
//! gives the gains and how closely the set-point was held: the lateral strain rate over
//! windows of at least one τ (consecutive samples joined until they span τ), from the switch
//! plus a settle-in of 3τ (a first-order error decays to e⁻³ = 5 % of its initial value, half
//! the 10 % the tests accept), relative to r*.

use std::collections::VecDeque;

use mesodem_core::checks::{in_closed, in_open};
use serde::{Deserialize, Serialize};

use crate::ProtocolError;
pub use crate::servo_gains::ServoGains;
use crate::servo_gains::derive_gains;
pub(crate) use crate::servo_gains::{ServoPoint, ServoRig, check_rig};
use crate::servo_kicks::Kicks;
use crate::servo_watch::ControlWatch;

/// How the compression platens are driven (the `control` field of
/// [`crate::CompressionConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum PlatenControl {
    /// Constant platen speed throughout (axial strain control; the paper's DEM, the default).
    #[default]
    Axial,
    /// Axial control up to a stress, then servo control on the lateral strain rate into the
    /// post-peak (the paper's experiments, §2.2).
    LateralStrainRate(LateralControl),
}

/// Settings of the lateral-strain-rate servo (module docs); defaults after Yang et al. 2026.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LateralControl {
    /// Stress at which the control switches from axial to lateral (Pa; paper 30 MPa).
    pub switch_stress: f64,
    /// Set-point lateral strain rate (1/s, widening positive); `None` (default): the rate
    /// measured over the axial branch from half the switch stress to the switch.
    pub set_point: Option<f64>,
    /// Stop when the stress falls below this fraction of the peak after the peak (default
    /// 0.3); replaces the configuration's `post_peak_fraction` under this control.
    pub post_peak_fraction: f64,
    /// Optional lateral-strain limit (-) that also ends the test (the paper's 1.5 %), on the
    /// servo's reading ([`crate::CompressionSample::lateral_strain_median`]).
    pub max_lateral_strain: Option<f64>,
    /// Crack-arrest kicks in the post-peak (default `true`; "Crack-arrest kicks" below and
    /// module `servo_kicks`); `false`: the slow law alone.
    pub crack_arrest: bool,
}

impl Default for LateralControl {
    fn default() -> Self {
        Self {
            switch_stress: 30e6,
            set_point: None,
            post_peak_fraction: 0.3,
            max_lateral_strain: None,
            crack_arrest: true,
        }
    }
}

impl LateralControl {
    /// Checks every field; the error names the field (`control.<name>`) and its range.
    pub fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("control.switch_stress", self.switch_stress, 1.0, 1e11)?;
        if let Some(r) = self.set_point {
            in_closed("control.set_point", r, 1e-9, 1e6)?;
        }
        in_open(
            "control.post_peak_fraction",
            self.post_peak_fraction,
            0.0,
            1.0,
        )?;
        if let Some(e) = self.max_lateral_strain {
            in_closed("control.max_lateral_strain", e, 1e-12, 0.5)?;
        }
        Ok(())
    }
}

impl PlatenControl {
    /// Checks the settings (nothing for [`PlatenControl::Axial`]).
    pub fn validate(&self) -> Result<(), ProtocolError> {
        match self {
            Self::Axial => Ok(()),
            Self::LateralStrainRate(c) => c.validate(),
        }
    }
}

/// The servo's state: the axial-branch samples until the switch, then the gains, the switch
/// sample, the gauge filter's last N samples, the kicks' state and the speed held until the
/// next sample. A pure function of the samples, so a resumed run rebuilds it from its
/// checkpoint's curve ([`Servo::observe`] over the saved samples).
#[derive(Debug, Clone)]
pub(crate) struct Servo {
    settings: LateralControl,
    rig: ServoRig,
    history: Vec<ServoPoint>,
    switched: Option<(ServoGains, ServoPoint)>,
    /// Shift of the lateral strain reference by the anti-windup clamp (-).
    offset: f64,
    /// The samples of the gauge filter since the switch, the last N.
    recent: VecDeque<ServoPoint>,
    /// Platen speed toward the centre until the next sample (m/s).
    speed: f64,
    /// Samples observed (the next sample's curve index).
    samples: usize,
    /// The crack-arrest kicks (module `servo_kicks`).
    kicks: Kicks,
    /// Whether the set-point is still held (module `servo_watch`).
    watch: ControlWatch,
    /// Whether the watch has called the set-point lost.
    lost: bool,
}

impl Servo {
    pub fn new(settings: LateralControl, rig: ServoRig) -> Self {
        Self {
            settings,
            rig,
            history: Vec::new(),
            switched: None,
            offset: 0.0,
            recent: VecDeque::new(),
            speed: rig.velocity,
            samples: 0,
            kicks: Kicks::default(),
            watch: ControlWatch::default(),
            lost: false,
        }
    }

    /// The gains once switched.
    pub fn gains(&self) -> Option<ServoGains> {
        self.switched.map(|(g, _)| g)
    }

    /// Records sample `p` (curve index = samples seen so far); switches at the first sample
    /// whose stress reaches the switch stress; from the switch on, sets the platen speed
    /// until the next sample (module docs).
    pub fn observe(&mut self, p: ServoPoint) -> Result<(), ProtocolError> {
        let index = self.samples;
        self.samples += 1;
        if self.switched.is_none() {
            self.history.push(p);
            if p.stress < self.settings.switch_stress {
                return Ok(());
            }
            let g = derive_gains(
                self.settings.switch_stress,
                self.settings.set_point,
                &self.rig,
                &self.history,
            )?;
            self.switched = Some((g, p));
            self.history = Vec::new();
        }
        let Some((g, at)) = self.switched else {
            return Ok(());
        };
        if self.recent.len() == g.filter_samples {
            self.recent.pop_front();
        }
        self.recent.push_back(p);
        // the mean of the last N samples at their mean time; steps counted from the switch
        let n = self.recent.len() as f64;
        let mut steps = 0.0;
        let mut lateral = 0.0;
        for q in &self.recent {
            steps += (q.step - at.step) as f64;
            lateral += q.lateral;
        }
        let t = steps / n * self.rig.dt;
        let mut e = at.lateral + self.offset + g.set_point * t - lateral / n;
        // the set-point lost on a branch without breaks: the run stops (module servo_watch)
        let now = (p.step - at.step) as f64 * self.rig.dt;
        self.lost |= self
            .watch
            .observe(g.time_constant, g.set_point, now, p.lateral, p.broken);
        let tau = g.time_constant;
        // anti-windup: e within the range the clamped speed realises (module docs)
        let u_max = 2.0 * g.max_velocity / self.rig.height;
        let hi = (g.plant_gain * u_max - g.set_point) * tau;
        let lo = (-g.plant_gain * u_max - g.set_point) * tau;
        if e > hi {
            self.offset -= e - hi;
            e = hi;
        } else if e < lo {
            self.offset += lo - e;
            e = lo;
        }
        let u = (g.set_point + e / tau) / g.plant_gain;
        self.speed = (0.5 * self.rig.height * u).clamp(-g.max_velocity, g.max_velocity);
        // a running crack: the kick's retraction where it is faster (module servo_kicks)
        let t = now;
        let excess = p.lateral - (at.lateral + self.offset + g.set_point * t);
        if !self.settings.crack_arrest {
            return Ok(());
        }
        if let Some(v) = self.kicks.observe(&g, &self.rig, &p, excess, index) {
            self.speed = self.speed.min(-v);
        }
        Ok(())
    }

    /// Whether the servo lost the lateral strain ([`crate::StopReason::LateralControlLost`]).
    pub fn lost(&self) -> bool {
        self.lost
    }

    /// Curve indices of the samples that started a crack-arrest kick.
    pub fn kicks(&self) -> &[usize] {
        self.kicks.started()
    }

    /// The speed of each platen toward the centre until the next sample; `None` before the
    /// switch (the axial control goes on).
    pub fn platen_speed(&self) -> Option<f64> {
        self.switched.map(|_| self.speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig(sample_interval: f64) -> ServoRig {
        ServoRig {
            height: 0.04,
            density: 2400.0,
            dt: 1e-8,
            velocity: 0.01,
            sample_interval,
            damping: 0.1,
        }
    }

    fn servo() -> Servo {
        Servo::new(LateralControl::default(), rig(1e-6))
    }

    /// A linear-elastic axial branch: σ = E ε, ε_l = ν ε, ε̇ = 2v/H₀, a sample every 100
    /// steps, up to the switch (ε = 7.5e-4 at 30 MPa: step 150,000, sample 1,500).
    fn feed(s: &mut Servo) -> Result<(), ProtocolError> {
        let (e, nu, rate) = (40e9, 0.2, 2.0 * 0.01 / 0.04);
        for k in 0..=1500 {
            let step = 100 * k;
            let strain = rate * step as f64 * 1e-8;
            s.observe(ServoPoint {
                step,
                strain,
                stress: e * strain,
                lateral: nu * strain,
                broken: 0,
            })?;
        }
        Ok(())
    }

    /// The sample `k` samples after the switch with lateral strain `lateral` at the
    /// set-point ramp plus `ahead`.
    fn after(s: &mut Servo, k: u64, ahead: f64) -> f64 {
        let (g, at) = s.switched.unwrap();
        let step = at.step + 100 * k;
        let t = (step - at.step) as f64 * 1e-8;
        s.observe(ServoPoint {
            step,
            strain: at.strain,
            stress: at.stress,
            lateral: at.lateral + g.set_point * t + ahead,
            broken: 0,
        })
        .unwrap();
        s.platen_speed().unwrap()
    }

    #[test]
    fn gains_of_a_linear_branch_give_the_axial_speed_at_the_switch() {
        let mut s = servo();
        feed(&mut s).unwrap();
        let g = s.gains().unwrap();
        assert_eq!(g.switch_index, 1500);
        assert!((g.axial_modulus / 40e9 - 1.0).abs() < 1e-9);
        assert!((g.plant_gain / 0.2 - 1.0).abs() < 1e-9);
        assert!((g.set_point / (0.2 * 0.5) - 1.0).abs() < 1e-9);
        // c = √(E/ρ), T₁ = 2H₀/c = 19.6 µs: N = ⌈T₁/Δs⌉ + 1 = 21 samples of 1 µs,
        // d_e = H₀/(2c) + ½NΔs, τ = 10·d_e/(π/4)
        let c = (40e9f64 / 2400.0).sqrt();
        assert!((g.mode_period / (0.08 / c) - 1.0).abs() < 1e-12);
        assert_eq!(g.filter_samples, 21);
        let d = 0.02 / c + 0.5 * 21.0 * 1e-6;
        assert!((g.dead_time / d - 1.0).abs() < 1e-12);
        assert!((g.time_constant / (40.0 * d / std::f64::consts::PI) - 1.0).abs() < 1e-12);
        // e = 0 at the switch: the platen speed is the axial speed
        let v = s.platen_speed().unwrap();
        assert!((v / 0.01 - 1.0).abs() < 1e-9, "{v}");
    }

    #[test]
    fn the_speed_follows_the_filtered_error_within_its_clamp() {
        let mut s = servo();
        feed(&mut s).unwrap();
        // on the set-point ramp the platens keep the axial speed
        for k in 1..40 {
            let v = after(&mut s, k, 0.0);
            assert!((v / 0.01 - 1.0).abs() < 1e-9, "{k}: {v}");
        }
        // ahead of the ramp they slow down; far ahead they retract at −v₀, and no more
        assert!(after(&mut s, 40, 1e-7) < 0.01);
        assert!((after(&mut s, 41, 1.0) + 0.01).abs() < 1e-15);
        // falling behind the ramp, they stay at v₀ ...
        let mut s = servo();
        feed(&mut s).unwrap();
        for k in 1..30 {
            assert!((after(&mut s, k, -1e-3 * k as f64) / 0.01 - 1.0).abs() < 1e-9);
        }
        // ... and the lag is not stored (the integral state was clamped, not wound up): once
        // the lateral strain runs faster than the set-point (here 11 r*), the platens slow
        // down as soon as the filter has seen it, although the strain is still far behind
        let n = s.gains().unwrap().filter_samples as u64;
        let mut v = 0.0;
        for k in 30..30 + n + 5 {
            v = after(&mut s, k, -29e-3 + 1e-6 * (k - 29) as f64);
        }
        assert!(v < 0.9 * 0.01, "{v}");
    }

    #[test]
    fn ringing_at_the_filter_zero_leaves_the_speed_unchanged() {
        // the ramp plus an oscillation of period NΔs (the N-sample mean's first zero) and
        // amplitude r*τ: the mean of N samples cancels it, the speed stays v₀
        let mut s = servo();
        feed(&mut s).unwrap();
        let g = s.gains().unwrap();
        let n = g.filter_samples as u64;
        let a = g.set_point * g.time_constant;
        for k in n..n + 200 {
            let phase = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let v = after(&mut s, k, a * phase.sin());
            if k >= 2 * n {
                assert!((v / 0.01 - 1.0).abs() < 1e-6, "{k}: {v}");
            }
        }
    }

    #[test]
    fn samples_too_sparse_for_the_first_mode_are_a_typed_error() {
        // T₁ = 19.6 µs: samples every 10 µs are over T₁/2
        let mut s = Servo::new(LateralControl::default(), rig(1e-5));
        assert!(matches!(
            feed(&mut s),
            Err(ProtocolError::ServoSampling { interval, mode_period })
                if interval > 0.5 * mode_period
        ));
    }

    #[test]
    fn no_lateral_expansion_is_a_typed_error() {
        let mut s = servo();
        let mut r = Ok(());
        for k in 0..2000u64 {
            r = s.observe(ServoPoint {
                step: 100 * k,
                strain: 1e-6 * k as f64,
                stress: 4e4 * k as f64,
                lateral: 0.0,
                broken: 0,
            });
            if r.is_err() {
                break;
            }
        }
        assert!(matches!(
            r,
            Err(ProtocolError::ServoSetup {
                what: "lateral strain increase",
                ..
            })
        ));
    }
}
