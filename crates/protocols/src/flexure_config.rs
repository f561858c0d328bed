//! The four-point flexure rig ([`FlexureConfig`], Yang et al. 2026, §4.3.2; ASTM C1609
//! third-point loading): supports, punches, gauges, seating and stop rule, their defaults
//! (the paper's beam) and their scaling to another beam. What a rig admits and the run are
//! `crate::flexure`'s, the result [`crate::FlexureResult`].

use serde::{Deserialize, Serialize};

use crate::RunConfig;

/// Coulomb friction coefficient of the flexure supports and punches against the beam's disks:
/// frictionless circles let a random beam drift sideways and its seating never balance, unless
/// it is pinned ([`SupportKind::PinAndRoller`]). The value of the calibration and of the
/// work–precision studies (no value in the paper).
pub const SUPPORT_FRICTION: f64 = 0.5;

/// How the supports restrain the beam horizontally.
///
/// Beam theory's simply supported beam sits on a pin and a roller: the statically
/// determinate seating, one support holding the beam horizontally, the other letting it
/// slide, so that the bottom fibre elongates freely under the load. The test standards
/// (ASTM C1609, EN 14651) support the beam on rollers for the same reason. Two rigid circles
/// with Coulomb friction instead hold the beam horizontally at both ends, up to the friction
/// limit: the bottom fibre's elongation is restrained, an arch action that stiffens the beam
/// and raises its flexural strength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SupportKind {
    /// Both supports and both punches hold the beam only through the Coulomb friction of the
    /// wall law (the calibration's [`SUPPORT_FRICTION`]); frictionless walls leave a random
    /// beam free to drift and its seating unbalanced.
    #[default]
    Frictional,
    /// Pin and roller: the disk the left support rests on has its horizontal velocity held at
    /// zero (a fixed x degree of freedom, `mesodem_integrator::Dof::Fixed`; its vertical motion
    /// and rotation stay free), a pin at the bottom fibre above the left support. Each
    /// support and punch is moved horizontally (by less than a grain, typically) onto the
    /// centre of the disk it touches, so that its contact normal is vertical: on the bumpy
    /// boundary of a disk beam a fixed circle touching a disk off its centre line pushes
    /// sideways along the tilted normal, which no roller does. The span and the load span
    /// are then those of the moved circles. With frictionless walls the right support is a
    /// roller and the punches push vertically; the walls may have any friction, 0 included.
    PinAndRoller,
}

impl SupportKind {
    /// `true` for [`SupportKind::Frictional`] (the default, left out when serialized).
    #[must_use]
    pub fn is_frictional(&self) -> bool {
        matches!(self, SupportKind::Frictional)
    }
}

/// Which deflection enters the flexural strain and the stop rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum DeflectionReference {
    /// The mid-span gauge's own downward displacement (the paper's gauge).
    #[default]
    Absolute,
    /// Mid-span gauge minus the mean of the gauges above the supports (removes the local
    /// indentation at the supports).
    Supports,
}

/// Configuration of the four-point flexure test; defaults are the paper's beam (45 × 10 mm)
/// where the paper gives values. Use [`FlexureConfig::scaled`] for a scaled beam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlexureConfig {
    /// Downward speed of each punch (m/s; paper 5 mm/s).
    pub punch_velocity: f64,
    /// Duration of the smooth start of the punches (s, ≥ 0; a half-cosine ramp from rest to
    /// full speed). Default 2e-4 s, about two periods of the first bending mode of the paper's
    /// beam (T₁ ≈ 2.2(L/d)L/c ≈ 90 µs for span 40 mm, depth 10 mm, c ≈ 4 km/s); scaled with
    /// the beam by [`FlexureConfig::scaled`].
    pub ramp_time: f64,
    /// Distance of each support centre from its end of the beam (m; paper 2.5 mm).
    pub support_inset: f64,
    /// Support radius (m; default 1 mm, not given by the paper).
    pub support_radius: f64,
    /// Punch radius (m; default 1 mm, not given by the paper).
    pub punch_radius: f64,
    /// How the supports restrain the beam horizontally (default
    /// [`SupportKind::Frictional`], every run before the option). Left out when frictional,
    /// so that the configuration's JSON and TOML, the checkpoint and trajectory-store
    /// fingerprints (postcard) and the results of those runs keep their bytes; postcard
    /// bytes are only ever hashed, never read back, so the skipped field costs no reader.
    #[serde(skip_serializing_if = "SupportKind::is_frictional")]
    pub supports: SupportKind,
    /// Punch spacing s as a fraction of the span L (1/3: third points, ASTM C1609).
    pub load_span_fraction: f64,
    /// Width of the deflection gauges along the beam (m; default 2 mm).
    pub gauge_width: f64,
    /// Depth of the gauges in mean particle radii: particles in the gauge's window whose
    /// lowest point lies within this distance of the lowest point in that window (default 1).
    pub gauge_depth_radii: f64,
    /// Deflection used for the strain and the limit.
    pub deflection_reference: DeflectionReference,
    /// Stop when P falls below this fraction of the peak after the peak (default 0.5).
    pub post_peak_fraction: f64,
    /// Stop when the deflection reaches this fraction of the span (default 1/150, the last
    /// residual-strength point of ASTM C1609).
    pub max_deflection_over_span: f64,
    /// Gravity for seating and loading (m/s², default 9.80665).
    pub gravity: f64,
    /// Balanced-ratio tolerance of the seating stage (paper 1e-5).
    pub seat_tolerance: f64,
    /// Cycle cap of the seating stage; reaching it is an error (`SceneError::NotBalanced`).
    pub seat_max_cycles: u64,
    /// Local damping during seating; `None` uses `run.damping`. A different value rebuilds
    /// the scene after seating (linear wall-contact shear history is then restarted).
    pub seat_damping: Option<f64>,
    /// Secant window of the flexural modulus, fractions of the peak (default 10 %, 40 %).
    pub modulus_window: [f64; 2],
    /// Integration and bookkeeping of the loading stage.
    pub run: RunConfig,
}

impl Default for FlexureConfig {
    fn default() -> Self {
        Self {
            punch_velocity: 5e-3,
            ramp_time: 2e-4,
            support_inset: 2.5e-3,
            support_radius: 1e-3,
            punch_radius: 1e-3,
            supports: SupportKind::Frictional,
            load_span_fraction: 1.0 / 3.0,
            gauge_width: 2e-3,
            gauge_depth_radii: 1.0,
            deflection_reference: DeflectionReference::Absolute,
            post_peak_fraction: 0.5,
            max_deflection_over_span: 1.0 / 150.0,
            gravity: 9.80665,
            seat_tolerance: 1e-5,
            seat_max_cycles: 2_000_000,
            seat_damping: None,
            modulus_window: [0.1, 0.4],
            run: RunConfig::default(),
        }
    }
}

impl FlexureConfig {
    /// The same configuration for a beam `factor` times the size: every length (inset,
    /// radii, gauge width) multiplied by `factor`; velocities unchanged.
    #[must_use]
    pub fn scaled(mut self, factor: f64) -> Self {
        self.support_inset *= factor;
        self.support_radius *= factor;
        self.punch_radius *= factor;
        self.gauge_width *= factor;
        self.ramp_time *= factor;
        self
    }
}
