//! The specimens, rigs and extra settings of the quick study (`examples/work_precision`):
//! the quick genesis prisms and beam reduced to their largest joint-connected cluster; the
//! beam rests on supports and is loaded by punches with Coulomb friction μ = 0.5 (as the
//! calibration's rig: frictionless circular supports leave a random beam free to drift).

use std::collections::HashMap;
use std::collections::hash_map::Entry;

use mesodem_contact::{FlatJointedMaterial, LinearLaw, LinearParams, MaterialContact};
use mesodem_packing::presets::PASTE_MEDIAN;
use mesodem_packing::{
    Geometry, Paste, Specimen, SpecimenScale, SpecimenShape, generate, paper_mixture,
};

use mesodem_protocols::{FlexureConfig, ProtocolError, SUPPORT_FRICTION};

use crate::{Case, Knob, KnobValues, LabTest, Recommendation, with_flat_joint_elements};

/// A specimen with its flat-jointed law.
pub type QuickSpecimen = (Specimen<MaterialContact>, FlatJointedMaterial);

/// The quick specimen of `shape` (mixture M20L30, seed 7) at particle scale `scale` (paste
/// median = scale × `PASTE_MEDIAN`): the largest joint cluster of its genesis specimen, with
/// the genesis law.
pub fn quick_specimen(shape: SpecimenShape, scale: f64) -> Result<QuickSpecimen, ProtocolError> {
    let mut g = SpecimenScale::Quick.genesis(shape, Paste::M20L30, 7)?;
    g.mixture = paper_mixture(Paste::M20L30, PASTE_MEDIAN * scale)?;
    let made = generate(&g)?;
    let law = made.provenance.law;
    Ok((made.largest_joint_cluster().with_provenance(()), law))
}

/// The quick specimen's shape and the rig of the protocol named `name` (`tension`, `compression`,
/// `flexure`): the default rigs, the flexure rig scaled to the quick beam with seating damping
/// 0.7 (the calibration's). `None` for another name.
#[must_use]
pub fn quick_test(name: &str) -> Option<(SpecimenShape, LabTest)> {
    Some(match name {
        "compression" => (
            SpecimenShape::Prism,
            LabTest::Compression(Default::default()),
        ),
        "tension" => (SpecimenShape::Prism, LabTest::Tension(Default::default())),
        "flexure" => {
            let f = Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width;
            let c = FlexureConfig {
                seat_damping: Some(0.7),
                ..FlexureConfig::default().scaled(f)
            };
            (SpecimenShape::Beam, LabTest::Flexure(c))
        }
        _ => return None,
    })
}

/// The quick specimens of one shape, made once per particle scale ([`quick_specimen`]).
#[derive(Debug, Clone)]
pub struct SpecimenCache {
    shape: SpecimenShape,
    made: HashMap<u64, QuickSpecimen>,
}

impl SpecimenCache {
    /// An empty cache for `shape`.
    #[must_use]
    pub fn new(shape: SpecimenShape) -> Self {
        Self {
            shape,
            made: HashMap::new(),
        }
    }

    /// The case of setting `s`: the specimen at `s.particle_scale` (made on first use, then
    /// `on_made(scale, particles)` is called) re-partitioned into `s.elements` flat-joint
    /// elements ([`with_flat_joint_elements`]), walls with the law's linear part (flexure:
    /// with friction [`SUPPORT_FRICTION`]).
    pub fn case(
        &mut self,
        s: &KnobValues,
        mut on_made: impl FnMut(f64, usize),
    ) -> Result<Case<FlatJointedMaterial, LinearLaw>, ProtocolError> {
        let key = s.particle_scale.to_bits();
        if let Entry::Vacant(e) = self.made.entry(key) {
            let p = e.insert(quick_specimen(self.shape, s.particle_scale)?);
            on_made(s.particle_scale, p.0.particles.len());
        }
        let (sp, law) = &self.made[&key];
        let (specimen, law) = with_flat_joint_elements(sp, law, s.elements)?;
        let wall_law = if self.shape == SpecimenShape::Beam {
            LinearLaw::new(LinearParams {
                friction: SUPPORT_FRICTION,
                ..*law.linear.params()
            })
            .map_err(|e| ProtocolError::InvalidSpecimen {
                message: e.to_string(),
            })?
        } else {
            law.linear
        };
        Ok(Case {
            specimen,
            law,
            wall_law,
        })
    }
}

/// `paper` with the recommended time-step safety factor and loading velocity of `rs` (the
/// knobs not recommended keep `paper`'s value). Damping and N_r are model choices (Table 4;
/// strengths calibrated at N_r = 2) and are kept.
#[must_use]
pub fn with_recommended(paper: KnobValues, rs: &[Recommendation]) -> KnobValues {
    let pick = |k: Knob| {
        rs.iter()
            .find(|r| r.knob == k)
            .map_or(paper.value(k), |r| r.value)
    };
    paper
        .with(Knob::TimeStepSafety, pick(Knob::TimeStepSafety))
        .with(Knob::LoadingVelocity, pick(Knob::LoadingVelocity))
}

/// The extra settings of a study: `paper`, `recommended` (with the recommendations `rec`,
/// [`with_recommended`]) and, where it differs, `recommended_strict` (with `strict`).
#[must_use]
pub fn recommended_extras(
    paper: KnobValues,
    rec: &[Recommendation],
    strict: &[Recommendation],
) -> Vec<(String, KnobValues)> {
    let (chosen, chosen_strict) = (
        with_recommended(paper, rec),
        with_recommended(paper, strict),
    );
    let mut extra = vec![("paper".into(), paper), ("recommended".into(), chosen)];
    if chosen_strict != chosen {
        extra.push(("recommended_strict".into(), chosen_strict));
    }
    extra
}
