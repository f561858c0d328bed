//! The lateral-strain servo's gains, derived at the switch from the axial branch and the time
//! step (module [`crate::servo_control`] for the derivation), and what the servo sees of the
//! specimen and the rig.

use mesodem_core::checks::positive;
use serde::{Deserialize, Serialize};

use crate::ProtocolError;

/// Relaxation factor of one step's correction (Potyondy & Cundall 2004: α < 1).
const STEP_RELAXATION: f64 = 0.5;
/// Growth of the plant gain g/ĝ after the peak that the time constant is sized for.
const GAIN_GROWTH: f64 = 10.0;
/// Phase margin of the loop at that gain (rad; 45°, Åström & Hägglund 1995, §4.2).
const PHASE_MARGIN: f64 = std::f64::consts::FRAC_PI_4;
/// Speed limit of the platens over the axial branch's speed v₀ ([`crate::servo_control`]).
const SPEED_LIMIT: f64 = 1.0;
/// Settle-in after the switch, in time constants (e⁻³ ≈ 5 %).
const SETTLE_TIME_CONSTANTS: f64 = 3.0;

/// The servo's gains, derived at the switch from the axial branch ([`crate::servo_control`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ServoGains {
    /// Curve index of the switch sample.
    pub switch_index: usize,
    /// Stress at the switch sample (Pa).
    pub switch_stress: f64,
    /// Curve index of the first sample at half the switch stress (start of the window).
    pub window_start: usize,
    /// Axial modulus E_a = Δσ/Δε_a over the window (Pa).
    pub axial_modulus: f64,
    /// Lateral modulus E_l = Δσ/Δε_l over the window (Pa).
    pub lateral_modulus: f64,
    /// Plant gain ĝ = Δε_l/Δε_a = E_a/E_l (-).
    pub plant_gain: f64,
    /// Set-point lateral strain rate r* (1/s).
    pub set_point: f64,
    /// First axial mode period T₁ = 2H₀/c, c = √(E_a/ρ) (s).
    pub mode_period: f64,
    /// Samples N of the gauge filter, the fewest that span T₁.
    pub filter_samples: usize,
    /// Dead time of the loop d_e = H₀/(2c) + ½NΔs (s).
    pub dead_time: f64,
    /// Time constant τ of the integral part (s).
    pub time_constant: f64,
    /// Speed limit of each platen, the axial branch's speed v₀ (m/s).
    pub max_velocity: f64,
    /// Settle-in after the switch excluded from the set-point error, 3τ (s).
    pub settle_time: f64,
}

#[cfg(test)]
impl ServoGains {
    /// Gains of a 40 GPa specimen (E_l = 200 GPa, ĝ = 0.2, r* = 0.5 /s, v₀ = 10 mm/s) with the
    /// given first-mode period, filter, dead time and time constant (settle-in 3τ), for the
    /// unit tests.
    pub(crate) fn example(
        mode_period: f64,
        filter_samples: usize,
        dead_time: f64,
        time_constant: f64,
    ) -> Self {
        Self {
            switch_index: 0,
            switch_stress: 30e6,
            window_start: 0,
            axial_modulus: 40e9,
            lateral_modulus: 200e9,
            plant_gain: 0.2,
            set_point: 0.5,
            mode_period,
            filter_samples,
            dead_time,
            time_constant,
            max_velocity: 0.01,
            settle_time: SETTLE_TIME_CONSTANTS * time_constant,
        }
    }
}

/// One sample as the servo sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ServoPoint {
    /// Scene step count of the sample.
    pub step: u64,
    /// Axial strain (-).
    pub strain: f64,
    /// Stress (Pa).
    pub stress: f64,
    /// Lateral strain, the servo's reading (-).
    pub lateral: f64,
    /// Elements broken since the loading started.
    pub broken: u64,
}

/// What the servo needs of the specimen and the rig, fixed at set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ServoRig {
    /// Initial platen separation H₀ (m).
    pub height: f64,
    /// Specimen mass per volume, Σm/(W·H₀·t) (kg/m³).
    pub density: f64,
    /// Time step (s).
    pub dt: f64,
    /// Axial platen speed v₀ (m/s).
    pub velocity: f64,
    /// Interval between samples Δs (s).
    pub sample_interval: f64,
    /// Local damping α of the run (-).
    pub damping: f64,
}

/// The gains from the samples `h` of the axial branch up to the switch sample (its last):
/// the window from the first sample at half the switch stress to the switch (module docs of
/// [`crate::servo_control`]).
pub(crate) fn derive_gains(
    switch_stress: f64,
    set_point: Option<f64>,
    rig: &ServoRig,
    h: &[ServoPoint],
) -> Result<ServoGains, ProtocolError> {
    let b = h.len() - 1;
    let half = 0.5 * switch_stress;
    let a = h.iter().position(|p| p.stress >= half).unwrap_or(b);
    let (pa, pb) = (h[a], h[b]);
    let check = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(ProtocolError::ServoSetup {
                what,
                value,
                from: a,
                to: b,
            })
        }
    };
    let ds = check("stress increase", pb.stress - pa.stress)?;
    let de = check("axial strain increase", pb.strain - pa.strain)?;
    let dl = check("lateral strain increase", pb.lateral - pa.lateral)?;
    let dt = (pb.step - pa.step) as f64 * rig.dt;
    let axial_modulus = check("axial modulus", ds / de)?;
    let lateral_modulus = check("lateral modulus", ds / dl)?;
    let plant_gain = dl / de;
    let set_point = match set_point {
        Some(r) => r,
        None => check("lateral strain rate", dl / dt)?,
    };
    let c = (axial_modulus / rig.density).sqrt();
    let mode_period = check("first-mode period", 2.0 * rig.height / c)?;
    let ds = rig.sample_interval;
    if ds > 0.5 * mode_period {
        return Err(ProtocolError::ServoSampling {
            interval: ds,
            mode_period,
        });
    }
    // the fewest samples spanning T₁: (N − 1)·Δs ≥ T₁
    let filter_samples = (mode_period / ds).ceil() as usize + 1;
    let dead_time = 0.5 * rig.height / c + 0.5 * filter_samples as f64 * ds;
    let time_constant =
        (GAIN_GROWTH * dead_time / PHASE_MARGIN).max(GAIN_GROWTH * rig.dt / STEP_RELAXATION);
    Ok(ServoGains {
        switch_index: b,
        switch_stress: pb.stress,
        window_start: a,
        axial_modulus,
        lateral_modulus,
        plant_gain,
        set_point,
        mode_period,
        filter_samples,
        dead_time,
        time_constant,
        max_velocity: SPEED_LIMIT * rig.velocity,
        settle_time: SETTLE_TIME_CONSTANTS * time_constant,
    })
}

/// Checks the rig values the servo derives its gains from.
pub(crate) fn check_rig(rig: &ServoRig) -> Result<(), ProtocolError> {
    positive("specimen density", rig.density)?;
    positive("platen separation", rig.height)?;
    positive("sampling interval", rig.sample_interval)?;
    Ok(())
}
