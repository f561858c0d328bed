//! The Brazilian splitting test: the elastic stress on the loaded diameter of a bonded
//! hexagonal-lattice disk against Hondros' solution; a disk carved from a genesis specimen
//! splits; checkpoint and resume are bitwise; 1 and 2 threads agree bitwise; invalid
//! configurations name the field.

use std::time::Instant;

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::{InvalidValue, Phase, Vec2};
use mesodem_packing::{Geometry, Specimen};
use mesodem_protocols::*;
use mesodem_scene::{CompressionScene, Observer, ObserverError};

type Disk = Specimen<MaterialContact>;

/// Lattice disk radius R (m) and particle radius r (m): R = 31.35 r, 891 disks. The highest
/// row within R (y = 18√3 r = 31.18 r) then holds three disks (x = 0, ±2r), so the seated jaws
/// first touch the outer two, at ±2r/R = ±0.064 rad from the axis: a loaded arc of the ISRM
/// size (2α_eq = 2√3·0.064 rad = 12.7°); the next row stays clear of the jaws by 0.87 r.
const DISK_R: f64 = 3.135e-3;
const GRAIN_R: f64 = 1e-4;

/// The bonded lattice disk of diameter 2·`DISK_R` (regular, all paste, unit thickness).
fn lattice_disk(law: &FlatJointedMaterial) -> Disk {
    HexLattice::for_disk(2.0 * DISK_R, GRAIN_R, 2100.0, 1.0)
        .build_disk(law, |_| Phase::Paste, 2.0 * DISK_R)
        .unwrap()
}

/// The average stress tensors of `regions` at the end of loading.
struct RegionProbe {
    regions: Vec<Region>,
    stresses: Vec<Tensor2>,
}

impl Observer<CompressionScene<FlatJointedMaterial, LinearLaw>> for RegionProbe {
    fn every(&self) -> u64 {
        u64::MAX
    }
    fn observe(
        &mut self,
        _: &CompressionScene<FlatJointedMaterial, LinearLaw>,
    ) -> Result<(), ObserverError> {
        Ok(())
    }
    fn finish(
        &mut self,
        s: &CompressionScene<FlatJointedMaterial, LinearLaw>,
    ) -> Result<(), ObserverError> {
        self.stresses = self
            .regions
            .iter()
            .map(|g| average_stress(s.particles(), s.contacts(), g).0.symmetric())
            .collect();
        Ok(())
    }
}

/// Hondros' σ_xx, σ_yy averaged over `region` (midpoint rule on a 24 × 24 grid of the series
/// [`hondros_stress`]; the field is smooth there, the rule's error is below 1e-4 relative).
fn hondros_region_average(region: &Region, half_angle: f64, load: f64) -> (f64, f64) {
    let n = 24;
    let (mut sx, mut sy) = (0.0, 0.0);
    let d = region.max - region.min;
    for i in 0..n {
        for j in 0..n {
            let x = region.min
                + Vec2::new(
                    (i as f64 + 0.5) / n as f64 * d.x,
                    (j as f64 + 0.5) / n as f64 * d.y,
                );
            let s = hondros_stress(x, DISK_R, half_angle, load, 1.0).unwrap();
            sx += s.xx;
            sy += s.yy;
        }
    }
    let k = (n * n) as f64;
    (sx / k, sy / k)
}

/// Tolerance of the Hondros check, relative to the centre stress 2P/(πDt). Its parts:
///
/// * the diameter: the carved rim is ragged by up to half a row spacing, √3r/2, so the disk the
///   load acts on has a radius within R ± √3r/2 and the stress, ∝ 1/R, is uncertain by
///   √3r/(2R) = 2.8 % (the largest part);
/// * the dynamics: a residual vibration of kinetic energy K on stored energy U moves the
///   stress by about √(K/U) (measured at the end of loading);
/// * the discreteness of the region averages: 1 %. The Love–Weber sum over a region counts
///   each bond with the part of its length inside, so it is the exact average of an affine
///   field when the region holds the lattice's bond lines in proportion: here its horizontal
///   edges lie half-way between rows (each row of horizontal bonds counts once; a region
///   centred on a row with a height of 3.6 rows counts 3 rows, −17 % on σ_xx, and one
///   centred between rows 4, +10 %: the first version of this test measured exactly that)
///   and its height is an even number of rows (the chords of the ±60° bond lines then sum
///   to their exact total whatever the region's horizontal position). What remains is the
///   field's curvature across the region, (side/R)²/24 ≈ 0.2 %, and the lattice's departure
///   from a classical continuum under a stress gradient, O(r/R) ≈ 0.5 % at most.
///
/// The load's spread is not a part: the measured equivalent arc gives the interior field to
/// O(α⁴) (α ≈ 0.11 rad here: 2 × 10⁻⁴ relative).
fn hondros_tolerance(kinetic_to_stored: f64) -> f64 {
    3f64.sqrt() * GRAIN_R / (2.0 * DISK_R) + kinetic_to_stored.sqrt() + 0.01
}

#[test]
fn lattice_disk_stress_on_the_loaded_diameter_matches_hondros() {
    let law = strong();
    let sp = lattice_disk(&law);
    let n = sp.particles.len();
    // six squares four lattice rows (4√3 r) on a side, their horizontal edges half-way
    // between rows, centred on the loaded diameter at ±1.5, ±4.5 and ±7.5 rows (y/R = ±0.08,
    // ±0.25, ±0.41): together they cover |y| ≤ 0.497 R. See `hondros_tolerance` for why the
    // edges must fall between rows.
    let row = 3f64.sqrt() * GRAIN_R;
    let side = 4.0 * row;
    let regions: Vec<Region> = [-7.5, -4.5, -1.5, 1.5, 4.5, 7.5]
        .iter()
        .map(|&k: &f64| {
            let c = Vec2::new(0.0, k * row);
            Region {
                min: c - Vec2::splat(0.5 * side),
                max: c + Vec2::splat(0.5 * side),
            }
        })
        .collect();
    let mut probe = RegionProbe {
        regions: regions.clone(),
        stresses: Vec::new(),
    };
    let cfg = BrazilianConfig {
        jaws: Jaws::Curved,
        platen_velocity: 2e-3,
        ramp_time: 2e-5,
        max_displacement_ratio: 3e-4,
        ..BrazilianConfig::default()
    };
    let t0 = Instant::now();
    let r = run_brazilian_observed(&sp, law, law.linear, &cfg, &mut [&mut probe]).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let m = &r.measurements;
    assert_eq!(m.stop, StopReason::StrainLimit);
    assert_eq!(m.breaks.total(), 0, "the elastic check broke bonds");
    let last = r.curve.last().unwrap();
    let sample = r.samples.last().unwrap();
    let load = sample.load;
    let alpha = 0.5 * (sample.contact_arc[0] + sample.contact_arc[1]);
    let ku = last.kinetic_energy / last.stored_energy;
    let unit = 2.0 * load / (std::f64::consts::PI * 2.0 * DISK_R);
    let tol = hondros_tolerance(ku);
    eprintln!(
        "lattice disk: {n} disks, {} steps, dt {:.3e} s, {wall:.1} s wall; P = {load:.4e} N, \
         arcs α_eq = {:.4} / {:.4} rad, K/U = {ku:.2e}; 2P/(πDt) = {unit:.4e} Pa; tolerance \
         {:.2} %",
        m.steps,
        m.time_step,
        sample.contact_arc[0],
        sample.contact_arc[1],
        100.0 * tol
    );
    assert!(tol < 0.05, "tolerance {tol} too wide to test anything");
    assert!(alpha > 0.0 && alpha < 0.2, "contact arc {alpha}");
    let mut errors = Vec::new();
    for (g, s) in regions.iter().zip(&probe.stresses) {
        let y = 0.5 * (g.min.y + g.max.y);
        let (hx, hy) = hondros_region_average(g, alpha, load);
        let on_axis = hondros_diameter_stress(y, DISK_R, alpha, load, 1.0).unwrap()[0];
        let err_x = (s.xx - hx) / unit;
        eprintln!(
            "  y/R = {:+.3}: σ_xx measured {:.4e}, Hondros region {hx:.4e} (on axis {on_axis:.4e}), \
             error {:+.2} %; σ_yy measured {:.4e}, Hondros {hy:.4e}, error {:+.2} % of itself",
            y / DISK_R,
            s.xx,
            100.0 * err_x,
            s.yy,
            100.0 * (s.yy - hy) / hy.abs()
        );
        errors.push((y / DISK_R, err_x, s.xx, hx, (s.yy - hy) / hy.abs()));
    }
    for &(y, err_x, xx, hx, rel_y) in &errors {
        assert!(err_x.abs() < tol, "σ_xx at y/R {y}: {err_x}");
        // σ_yy, about −3 × 2P/(πDt) here, within the same tolerance relative to itself
        assert!(rel_y.abs() < tol, "σ_yy at y/R {y}: {rel_y}");
        // the check can fail: a factor 2 in the closed form lies far outside it
        assert!(((xx - 2.0 * hx) / unit).abs() > tol);
        assert!(((xx - 0.5 * hx) / unit).abs() > tol);
    }
    // the splitting stress of the curve is 2P/(πDt) of the same load
    assert!((last.stress / unit - 1.0).abs() < 1e-12);
}

/// A disk of diameter 7.6 mm carved from an 8 mm genesis square of the paper's mixture (M20L30
/// at the calibration's quick scale, as `trends.rs`), its largest bonded cluster, at the default
/// platen speed.
#[test]
fn genesis_disk_splits_with_a_finite_splitting_strength() {
    let t0 = Instant::now();
    let square = genesis(Geometry::new(8e-3, 8e-3), 5);
    let law = genesis_material(&square, 15e6, 150e6, 0.35);
    let platens = genesis_support_law(&square);
    let c = 0.5 * (square.min + square.max);
    let sp = square
        .with_provenance(())
        .carve_disk(c, 7.6e-3)
        .unwrap()
        .largest_joint_cluster();
    let genesis_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    // frictional steel platens (μ = 0.5, the flexure rig's): between frictionless ones an
    // irregular disk, touched off its axis, turns and slides out instead of loading
    let cfg = BrazilianConfig {
        max_displacement_ratio: 5e-3,
        ..BrazilianConfig::default()
    };
    let r = run_brazilian(&sp, law, platens, &cfg).unwrap();
    let m = &r.measurements;
    let peak = m.peak.unwrap();
    let sigma = r.splitting_strength.unwrap();
    // the quasi-static branch, as trends.rs: from 20 % of the peak to the first softening
    let start = r
        .curve
        .iter()
        .position(|p| p.stress >= 0.2 * peak.stress)
        .unwrap();
    let (mut running, mut quiet, mut samples) = (f64::NEG_INFINITY, 0.0f64, 0usize);
    for p in &r.curve[start..peak.index] {
        running = running.max(p.stress);
        if p.stress < 0.98 * running {
            break;
        }
        quiet = quiet.max(p.kinetic_energy / p.stored_energy.max(f64::MIN_POSITIVE));
        samples += 1;
    }
    eprintln!(
        "genesis disk: {} particles ({genesis_s:.1} s genesis), σ_sp = {:.3} MPa (P_max {:.1} N) \
         at δ/D {:.3e}, stop {:?}, {} steps {:.1} s, breaks {:?}, K/U before peak {quiet:.2e} \
         over {samples} samples",
        sp.particles.len(),
        sigma / 1e6,
        r.peak_load.unwrap(),
        peak.strain,
        m.stop,
        m.steps,
        t1.elapsed().as_secs_f64(),
        m.breaks
    );
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    assert!(sigma.is_finite() && sigma > 0.0);
    let p_max = r.peak_load.unwrap();
    let pi_dt = std::f64::consts::PI * r.diameter * r.thickness;
    assert!((sigma - 2.0 * p_max / pi_dt).abs() <= 1e-12 * sigma);
    let lc = r.load_curve();
    assert_eq!(lc.len(), r.curve.len());
    assert!((lc[peak.index][1] / p_max - 1.0).abs() <= 1e-12);
    assert!((lc[peak.index][0] / r.diameter - peak.strain).abs() <= 1e-12 * peak.strain);
    assert!(samples >= 20, "{samples} quasi-static samples");
    assert!(quiet < 0.01, "K/U before peak {quiet}");
    // the curve falls after the peak below the stop fraction
    assert!(r.curve.last().unwrap().stress < 0.7 * sigma);
}

fn brittle() -> FlatJointedMaterial {
    material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35)
}

/// Frictional platens (μ = 0.5) of the test material's deformability.
fn platens() -> LinearLaw {
    LinearLaw::deformability(table(E_STAR, KAPPA), 0.5).unwrap()
}

/// A jittered lattice disk of about 500 particles (more than one 512-pair contact chunk).
fn jittered_disk(law: &FlatJointedMaterial) -> Disk {
    let sq = jittered(law, 26, 30, 1e-4, false, 21);
    let c = 0.5 * (sq.min + sq.max);
    sq.carve_disk(c, 4.8e-3).unwrap()
}

/// Ten times the default platen speed and the ISRM jaws: the small brittle disk splits within
/// a few 10⁴ steps. (Between flat platens this lattice disk crushes under them instead: its
/// load rose to 78 MPa at δ/D = 1.4 % with the contact arc at ±0.21 rad.)
fn fast_config() -> BrazilianConfig {
    BrazilianConfig {
        jaws: Jaws::Curved,
        platen_velocity: 0.1,
        run: RunConfig {
            sample_every: 50,
            max_steps: 200_000,
            ..RunConfig::default()
        },
        ..BrazilianConfig::default()
    }
}

fn bits(r: &BrazilianResult) -> Vec<u8> {
    let mut r = r.clone();
    r.config.run.checkpoint = None;
    r.config.run.threads = 1;
    postcard::to_stdvec(&r).unwrap()
}

#[test]
fn resumed_from_its_last_checkpoint_and_on_two_threads_is_bitwise_the_plain_run() {
    let law = brittle();
    let sp = jittered_disk(&law);
    let cfg = fast_config();
    let t0 = Instant::now();
    let plain = run_brazilian(&sp, law, platens(), &cfg).unwrap();
    let m = &plain.measurements;
    eprintln!(
        "jittered disk: {} particles, {} steps, stop {:?}, σ_sp {:.3} MPa, {} cracks, {:.2} s",
        sp.particles.len(),
        m.steps,
        m.stop,
        plain.splitting_strength.unwrap() / 1e6,
        m.cracks.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(m.finished() && !m.cracks.is_empty());

    let run = |c: &BrazilianConfig| run_brazilian(&sp, law, platens(), c).unwrap();
    let rerun = Rerun::new(|c| &mut c.run, run, bits);
    let mut mid = rerun.checkpoint_at_mid_run("brazilian", &cfg, &plain, m.steps);
    let ck = BrazilianCheckpoint::<FlatJointedMaterial, LinearLaw>::read(&mid.path).unwrap();
    let progress = ck.progress.as_ref().unwrap();
    assert_eq!(ck.protocol, "brazilian");
    assert_eq!(
        progress.steps, mid.every,
        "the only checkpoint is at mid-run"
    );
    assert!(
        progress.counted_cracks > 0,
        "checkpoint taken after breakage"
    );

    let resumed = rerun.resumed_on_two_threads(&mut mid, &plain);
    assert!(
        postcard::to_stdvec(&resumed.curve[..progress.curve.len()]).unwrap()
            == postcard::to_stdvec(&progress.curve).unwrap(),
        "the resumed run did not start from the checkpoint"
    );
    // another configuration's checkpoint is refused
    let mut other = mid.with.clone();
    other.post_peak_fraction = 0.6;
    let e = run_brazilian(&sp, law, platens(), &other).unwrap_err();
    assert!(is_other_run(&e), "{e}");
    std::fs::remove_dir_all(&mid.dir).unwrap();
}

#[test]
fn invalid_configurations_and_specimens_are_typed_errors() {
    let named = |text: &str| invalid_field(BrazilianConfig::from_toml_str, text);
    assert_eq!(named("platen_velocity = 0.0\n"), "platen_velocity");
    assert_eq!(named("post_peak_fraction = 1.0\n"), "post_peak_fraction");
    assert_eq!(
        named("max_displacement_ratio = nan\n"),
        "max_displacement_ratio"
    );
    assert_eq!(named("jaw_radius_ratio = 1.0\n"), "jaw_radius_ratio");
    assert_eq!(named("jaw_half_angle = 2.0\n"), "jaw_half_angle");
    assert_eq!(named("region = 0.0\n"), "region");
    assert_eq!(named("platen_half_width = 0.1\n"), "platen_half_width");
    assert_eq!(named("[run]\nsample_every = 0\n"), "run.sample_every");
    assert!(matches!(
        BrazilianConfig::from_toml_str("diameter = 1.0\n"),
        Err(ProtocolError::Toml { .. })
    ));
    let c = BrazilianConfig::from_toml_str("jaws = \"Curved\"\n").unwrap();
    assert_eq!(c.jaws, Jaws::Curved);
    assert_eq!(
        BrazilianConfig::from_toml_str(&c.to_toml_string().unwrap()).unwrap(),
        c
    );
    // a specimen whose outline is not a square is not a disk
    let law = strong();
    let prism = prism(&law, 6, 12, 1e-4);
    assert!(matches!(
        run_brazilian(&prism, law, law.linear, &BrazilianConfig::default()),
        Err(ProtocolError::InvalidSpecimen { .. })
    ));
    // a disk that does not fit the lattice names the diameter
    let e = HexLattice::for_disk(1e-3, 1e-4, 2100.0, 1.0)
        .build_disk(&law, |_| Phase::Paste, 3e-3)
        .unwrap_err();
    assert!(
        matches!(
            e,
            ProtocolError::Packing(mesodem_packing::PackingError::Invalid(InvalidValue {
                name: "diameter",
                ..
            }))
        ),
        "{e}"
    );
}
