//! Deformability calibration (PFC practice, Potyondy 2012 §"deformability method"; checks in
//! docs/validation.md, "Elastic probe and deformability stage"): before any strength is matched, find the contact moduli that give
//! the prism the concrete's elastic constants.
//!
//! The phases keep the ratio of their Table 4 moduli: E*_p = a·E_p for paste and aggregate,
//! with one common stiffness ratio κ* = k_n/k_s. The bonded network at small strain is linear
//! ([`crate::elastic_probe`]), so
//!
//! ν(a, κ*) = ν(κ*),  E(a, κ*) = a·E(1, κ*):
//!
//! κ* is the root of ν(κ*) = ν_target (bracketed false position, Illinois variant of Dowell &
//! Jarratt 1971, on [κ_min, κ_max]; ν rises with κ*, as the affine estimate ν = (κ − 1)/(3κ + 1)
//! does, `docs/theory.md §"Affine elastic estimate"`), and then a = E_target / E(1, κ*) exactly.
//! Each evaluation is one sparse solve: a few milliseconds on a quick prism, about a second on the
//! paper's. Where even κ* = κ_min leaves ν above the target, the stage keeps κ_min, says so, and
//! still matches E.

use std::time::Instant;

use mesodem_contact::{
    ContactKinematics, DiskState, ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial,
    LinearLaw, LinearParams, LinearStiffness, MaterialContact, PhaseTable, stiffness_per_area,
};
use mesodem_core::checks::{at_least, in_open, positive};
use mesodem_core::{Interval, InvalidValue};
use mesodem_packing::GeneratedSpecimen;
use serde::{Deserialize, Serialize};

use crate::elastic_probe::{ElasticProbeParams, ElasticResponse, uniaxial_response};
use crate::error::{CalibrationError, Result};
use crate::mixture_preset::MixturePreset;
use crate::specimens::MixtureSpecimens;

/// Settings of the deformability stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeformabilityParams {
    /// The static probe.
    pub probe: ElasticProbeParams,
    /// Search interval of κ* (-): PFC requires κ* ≥ 1 for the flat joint's shear stiffness
    /// not to exceed its normal one; 8 is far past any concrete's ν.
    pub stiffness_ratio_range: [f64; 2],
    /// Absolute tolerance on ν (-).
    pub poisson_tolerance: f64,
    /// Most probe evaluations.
    pub max_evaluations: usize,
}

impl Default for DeformabilityParams {
    fn default() -> Self {
        Self {
            probe: ElasticProbeParams::default(),
            stiffness_ratio_range: [1.0, 8.0],
            poisson_tolerance: 1e-4,
            max_evaluations: 40,
        }
    }
}

/// One probe of the stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeformabilityProbe {
    /// κ* probed.
    pub stiffness_ratio: f64,
    /// E at a = 1 (Pa).
    pub modulus: f64,
    /// ν.
    pub poisson: f64,
}

/// What the deformability stage found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeformabilityCalibration {
    /// Target E (Pa) and ν.
    pub target: [f64; 2],
    /// Common factor a on the phases' Table 4 moduli (-).
    pub modulus_factor: f64,
    /// κ* (-).
    pub stiffness_ratio: f64,
    /// The contact moduli E*_p = a·E_p and κ*.
    pub materials: PhaseTable<ElasticProps>,
    /// The prism's response with them.
    pub response: ElasticResponse,
    /// Whether ν reached its target (false: κ* stuck at the lower end of its range).
    pub poisson_reached: bool,
    /// Every probe, in order.
    pub probes: Vec<DeformabilityProbe>,
    /// Wall time (s).
    pub seconds: f64,
}

/// Finds (a, κ*) such that `prism` has Young's modulus `modulus` (Pa, 2-D) and Poisson ratio
/// `poisson`, with E*_p = a·`phase_moduli`_p (module doc).
pub fn calibrate_deformability(
    prism: &GeneratedSpecimen,
    phase_moduli: PhaseTable<f64>,
    modulus: f64,
    poisson: f64,
    params: &DeformabilityParams,
) -> Result<DeformabilityCalibration> {
    let start = Instant::now();
    let [k_lo, k_hi] = params.stiffness_ratio_range;
    // 1 ≤ low < high, finite
    at_least("deformability.stiffness_ratio_range[0]", k_lo, 1.0)?;
    InvalidValue::check(
        "deformability.stiffness_ratio_range[1]",
        k_hi,
        Interval::open(k_lo, f64::INFINITY),
    )?;
    positive("deformability target modulus", modulus)?;
    in_open("deformability target poisson", poisson, -1.0, 0.5)?;
    let table = |a: f64, kappa: f64| -> Result<PhaseTable<ElasticProps>> {
        Ok(PhaseTable {
            paste: ElasticProps::new(a * phase_moduli.paste, kappa)?,
            aggregate: ElasticProps::new(a * phase_moduli.aggregate, kappa)?,
        })
    };
    let mut probes = Vec::new();
    let mut probe = |kappa: f64| -> Result<ElasticResponse> {
        let r = uniaxial_response(prism, &table(1.0, kappa)?, &params.probe)?;
        probes.push(DeformabilityProbe {
            stiffness_ratio: kappa,
            modulus: r.modulus,
            poisson: r.poisson,
        });
        Ok(r)
    };

    // bracketed false position (Illinois) on f(κ) = ν(κ) − ν_target
    let (mut a, mut fa, ra) = {
        let r = probe(k_lo)?;
        (k_lo, r.poisson - poisson, r)
    };
    let mut reached = true;
    let (kappa, response) = if fa >= -params.poisson_tolerance {
        reached = fa.abs() <= params.poisson_tolerance;
        (k_lo, ra)
    } else {
        let (mut b, mut fb, rb) = {
            let r = probe(k_hi)?;
            (k_hi, r.poisson - poisson, r)
        };
        if fb < 0.0 {
            return Err(CalibrationError::NotBracketed {
                lower: k_lo,
                upper: k_hi,
                target: poisson,
                response_lower: fa + poisson,
                response_upper: fb + poisson,
            });
        }
        let mut side = 0i8;
        let mut best = if fa.abs() < fb.abs() {
            (a, ra)
        } else {
            (b, rb)
        };
        for _ in 2..params.max_evaluations {
            let c = (a * fb - b * fa) / (fb - fa);
            let rc = probe(c)?;
            let fc = rc.poisson - poisson;
            if fc.abs() <= params.poisson_tolerance {
                best = (c, rc);
                break;
            }
            if fc.abs() < (best.1.poisson - poisson).abs() {
                best = (c, rc);
            }
            if (fc < 0.0) == (fa < 0.0) {
                (a, fa) = (c, fc);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (b, fb) = (c, fc);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        if (best.1.poisson - poisson).abs() > params.poisson_tolerance {
            return Err(CalibrationError::NotConverged {
                iterations: params.max_evaluations as u64,
            });
        }
        best
    };
    let factor = modulus / response.modulus;
    let materials = table(factor, kappa)?;
    let response = uniaxial_response(prism, &materials, &params.probe)?;
    Ok(DeformabilityCalibration {
        target: [modulus, poisson],
        modulus_factor: factor,
        stiffness_ratio: kappa,
        materials,
        response,
        poisson_reached: reached,
        probes,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Gives `specimen` the contact moduli `materials`: every joint's (k_n, k_s) and every linear
/// contact's springs recomputed by the deformability method, and the specimen's law (new
/// joints, new contacts, the rig walls built from it) switched to them. Bond state, geometry
/// and accumulated motion are untouched.
pub fn apply_deformability(
    specimen: &mut GeneratedSpecimen,
    materials: PhaseTable<ElasticProps>,
) -> Result<()> {
    materials.validate()?;
    let old = specimen.provenance.law;
    let joint = FlatJoint::new(FlatJointParams {
        materials,
        ..*old.joint.params()
    })?;
    let linear = LinearLaw::new(LinearParams {
        stiffness: LinearStiffness::Deformability(materials),
        ..*old.linear.params()
    })?;
    let p = &specimen.particles;
    let t = p.thickness;
    for c in &mut specimen.contacts {
        let kin = ContactKinematics::disk_disk(
            &DiskState::of_particle(p, c.i as usize),
            &DiskState::of_particle(p, c.j as usize),
            t,
            1.0,
        );
        match &mut c.state {
            MaterialContact::Joint(st) => {
                let (kn, ks) = stiffness_per_area(&kin, &materials);
                st.kn = kn;
                st.ks = ks;
            }
            MaterialContact::Linear(st) => {
                let (kn, ks) = linear.springs(&kin);
                st.normal_stiffness = kn;
                st.shear_stiffness = ks;
            }
        }
    }
    specimen.provenance.law = FlatJointedMaterial { joint, linear };
    specimen.provenance.params.joint.materials = materials;
    Ok(())
}

/// The stage for a mixture: calibrates on the prism against the preset's E and ν with the
/// phases' Table 4 moduli, and applies the result to the beam and the prism.
pub fn calibrate_mixture_specimens(
    preset: &MixturePreset,
    specimens: &mut MixtureSpecimens,
    params: &DeformabilityParams,
) -> Result<DeformabilityCalibration> {
    let moduli = PhaseTable {
        paste: preset.dem.paste_modulus,
        aggregate: preset.dem.aggregate_modulus,
    };
    let d = calibrate_deformability(
        &specimens.prism.specimen,
        moduli,
        preset.targets.elastic_modulus,
        preset.targets.poisson_ratio,
        params,
    )?;
    apply_deformability(&mut specimens.prism.specimen, d.materials)?;
    apply_deformability(&mut specimens.beam.specimen, d.materials)?;
    Ok(d)
}
