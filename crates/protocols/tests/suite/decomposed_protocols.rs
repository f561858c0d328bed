//! Protocols on a decomposed scene (`decomposed_loading`): 1, 2 and 3 in-process ranks, and
//! 2 × 2 and 3 × 2 cells, give bitwise the same compression, tension and flexure results and
//! final states (particles, joint states, walls, ledger, breaks), with bonds breaking across
//! the slab faces and the cells' faces; below the plain scene's reorder threshold the
//! particles, joint states, breaks and strains are the plain run's bits.

use crate::common::quick_prism;
use crate::decomposed_common::*;
use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::*;
use mesodem_scene::decomposition::{CellGrid, Cells, GridComm, Slabs};
use mesodem_scene::{Observer, ObserverError, SceneParts, ThreadComm};

/// Breaks between particles whose centres started in different slabs of `ranks`.
fn across_faces(prism: &GeneratedSpecimen, m: &Measurements, ranks: usize) -> usize {
    let slabs = Slabs::equal_counts(&prism.particles.position, ranks).unwrap();
    let slab = |i: mesodem_core::ParticleId| slabs.owner(prism.particles.position[i.index()].x);
    m.cracks
        .iter()
        .filter(|c| slab(c.particles.0) != slab(c.particles.1))
        .count()
}

/// Breaks between particles whose centres started in different cells of `grid`: `(all,
/// those whose cells differ in both column and row)`.
fn across_cells(prism: &GeneratedSpecimen, m: &Measurements, grid: CellGrid) -> (usize, usize) {
    let p = &prism.particles.position;
    let cells = Cells::equal_counts(p, grid).unwrap();
    let cell = |i: mesodem_core::ParticleId| grid.cell(cells.owner(p[i.index()]));
    let pairs = m
        .cracks
        .iter()
        .map(|c| (cell(c.particles.0), cell(c.particles.1)));
    let across = pairs.clone().filter(|(a, b)| a != b).count();
    let corners = pairs.filter(|(a, b)| a.0 != b.0 && a.1 != b.1).count();
    (across, corners)
}

/// Checks that `run` on the cells of each of `grids` gives bitwise `one` (its 1-rank run,
/// measurements `m`), with breaks across the cells' faces.
fn same_on_cells<R: WithRun, S, WS, WP, DP, F>(
    specimen: &GeneratedSpecimen,
    one: &DecomposedRun<R, State<S, WS, WP, DP>>,
    m: &Measurements,
    grids: &[CellGrid],
    run: F,
) where
    DecomposedRun<R, State<S, WS, WP, DP>>: serde::Serialize + Send,
    State<S, WS, WP, DP>: serde::Serialize + Clone,
    F: Fn(GridComm<ThreadComm>) -> Result<DecomposedRun<R, State<S, WS, WP, DP>>, ProtocolError>
        + Sync
        + Copy,
{
    for &grid in grids {
        let r = on_grid(grid, run);
        assert!(run_bits(&r) == run_bits(one), "{grid:?}");
        let (across, corners) = across_cells(specimen, m, grid);
        eprintln!(
            "{} × {} cells: {across} breaks across cells, {corners} of them across a corner",
            grid.columns, grid.rows
        );
        assert!(across > 0);
    }
}

/// Prints the one-rank run's figures and checks that the prism broke.
fn report_broken(m: &Measurements) {
    eprintln!(
        "stop {:?}, {} steps, {} breaks, peak {:?}",
        m.stop,
        m.steps,
        m.cracks.len(),
        m.peak.map(|p| p.stress)
    );
    assert!(m.cracks.len() > 20, "the prism must break");
}

/// Checks that `run` on 2 and 3 ranks gives bitwise `one` (its 1-rank run, measurements
/// `m`), with breaks across the slab faces.
fn same_on_two_and_three<R: WithRun, S, WS, WP, DP, F>(
    prism: &GeneratedSpecimen,
    one: &DecomposedRun<R, State<S, WS, WP, DP>>,
    m: &Measurements,
    run: F,
) where
    DecomposedRun<R, State<S, WS, WP, DP>>: serde::Serialize + Send,
    State<S, WS, WP, DP>: serde::Serialize + Clone,
    F: Fn(ThreadComm) -> Result<DecomposedRun<R, State<S, WS, WP, DP>>, ProtocolError>
        + Sync
        + Copy,
{
    for ranks in [2, 3] {
        let r = on(ranks, run);
        assert!(run_bits(&r) == run_bits(one), "{ranks} ranks");
        let across = across_faces(prism, m, ranks);
        eprintln!("{ranks} ranks: {across} breaks across faces");
        assert!(across > 0);
    }
}

/// The plain run's particles and stateful contacts `(i, j, state)` when its loading ends.
struct Last<S> {
    particles: Option<mesodem_core::Particles>,
    contacts: Vec<(u32, u32, S)>,
}

impl<S> Last<S> {
    fn new() -> Self {
        Self {
            particles: None,
            contacts: Vec::new(),
        }
    }
}

impl<Sc, S> Observer<Sc> for Last<S>
where
    Sc: SceneParts<L: mesodem_contact::ContactLaw<State = S>>,
    S: Clone,
{
    fn every(&self) -> u64 {
        u64::MAX
    }
    fn observe(&mut self, _: &Sc) -> Result<(), ObserverError> {
        Ok(())
    }
    fn finish(&mut self, scene: &Sc) -> Result<(), ObserverError> {
        self.particles = Some(scene.scene().particles().clone());
        self.contacts = scene.scene().contacts().to_states();
        Ok(())
    }
}

/// Asserts that the final particles and joint states of a decomposed run (`state`) are the
/// plain run's (`last`) bit for bit.
fn same_final_state<S: serde::Serialize, W, X, Y>(
    last: &Last<S>,
    state: &mesodem_scene::decomposition::DecomposedState<S, W, X, Y>,
) {
    let p = last.particles.as_ref().unwrap();
    assert_eq!(bits(p), bits(&state.particles), "final particles");
    assert_eq!(
        bits(&last.contacts),
        bits(&state.contacts),
        "final joint states"
    );
}

#[test]
fn quick_prism_compression_is_bitwise_equal_on_one_two_and_three_ranks() {
    let (prism, law) = quick_prism();
    let cfg = quick_compression();
    let run = |comm: ThreadComm| run_compression_decomposed(prism, law, law.linear, &cfg, comm);
    let one = on(1, run);
    let m = &one.result.measurements;
    report_broken(m);
    same_on_two_and_three(prism, &one, m, run);
}

#[test]
fn quick_prism_compression_is_bitwise_equal_on_one_rank_and_on_cells() {
    let (prism, law) = quick_prism();
    let cfg = quick_compression();
    let run =
        |comm: GridComm<ThreadComm>| run_compression_decomposed(prism, law, law.linear, &cfg, comm);
    let one = on_grid(CellGrid::slabs(1), run);
    let m = &one.result.measurements;
    report_broken(m);
    let grids = [CellGrid::cells(2, 2), CellGrid::cells(3, 2)];
    same_on_cells(prism, &one, m, &grids, run);
}

#[test]
fn quick_prism_tension_is_bitwise_equal_on_one_two_and_three_ranks() {
    let (prism, law) = quick_prism();
    let cfg = TensionConfig {
        grip_velocity: 0.25,
        ramp_time: 2e-6,
        run: quick_run(25),
        ..TensionConfig::default()
    };
    let run = |comm: ThreadComm| run_tension_decomposed(prism, law, &cfg, comm);
    let run_one = on(1, run);
    let (one, m) = (&run_one.result, &run_one.result.measurements);
    report_broken(m);
    assert!(m.peak.is_some_and(|p| p.index > 0), "a rising branch");
    // below the plain scene's reorder threshold the particles, joint states and breaks are
    // the plain run's bits; the stresses differ by the summation order (gathered forces,
    // exact grip sums)
    let mut last = Last::new();
    let plain = run_tension_observed(prism, law, &cfg, &mut [&mut last]).unwrap();
    same_final_state(&last, &run_one.state);
    assert_eq!(bits(&plain.measurements.cracks), bits(&m.cracks));
    let peak = m.peak.unwrap().stress;
    same_strains_close_stresses(&plain.curve, &one.curve, peak);
    for (a, b) in plain.samples.iter().zip(&one.samples) {
        assert!((a.grip_stress - b.grip_stress).abs() <= 1e-9 * peak);
    }
    assert!(one.samples.iter().any(|s| s.grip_stress > 0.5 * peak));
    same_on_two_and_three(prism, &run_one, m, run);
}

/// Asserts that the curves of a plain run and of a decomposed one have the same length and
/// strains, bit for bit, and stresses and stored energies within 10⁻⁹ of the `peak` stress and
/// of the largest stored energy (summation orders).
fn same_strains_close_stresses(plain: &[CurvePoint], one: &[CurvePoint], peak: f64) {
    assert_eq!(plain.len(), one.len());
    let stored = one.iter().fold(0.0, |u: f64, p| u.max(p.stored_energy));
    for (a, b) in plain.iter().zip(one) {
        assert_eq!(a.strain.to_bits(), b.strain.to_bits());
        assert!((a.stress - b.stress).abs() <= 1e-9 * peak);
        assert!((a.stored_energy - b.stored_energy).abs() <= 1e-9 * stored);
    }
}

/// Checks the decomposed flexure run `d` of `cfg` against the plain one: below the plain
/// scene's reorder threshold the seating, particles, joint states and breaks are the plain
/// run's bits, so are the deflections; the loads and reactions differ by the summation order
/// of the wall reactions (exact sums against chunked sums).
fn flexure_is_the_plain_run<WS, WP, DP>(
    (beam, law, supports): &(
        GeneratedSpecimen,
        mesodem_contact::FlatJointedMaterial,
        mesodem_contact::LinearLaw,
    ),
    cfg: &FlexureConfig,
    d: &DecomposedRun<FlexureResult, State<mesodem_contact::MaterialContact, WS, WP, DP>>,
) {
    let (one, m) = (&d.result, &d.result.measurements);
    let mut last = Last::new();
    let plain = run_flexure_observed(beam, *law, *supports, cfg, &mut [&mut last]).unwrap();
    same_final_state(&last, &d.state);
    assert_eq!(plain.seating.cycles, one.seating.cycles);
    assert_eq!(plain.gauge_sizes, one.gauge_sizes);
    assert_eq!(bits(&plain.measurements.cracks), bits(&m.cracks));
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-9 * scale.abs();
    // the ledger starts at the loading in both runs
    let (e, f) = (&plain.measurements.energy, &m.energy);
    let work = e.boundary_work.abs() + e.body_work.abs();
    for (a, b) in [
        (e.boundary_work, f.boundary_work),
        (e.body_work, f.body_work),
        (e.damping, f.damping),
        (e.breakage, f.breakage),
    ] {
        assert!(close(a, b, work), "energy {a} against {b}");
    }
    same_strains_close_stresses(&plain.curve, &one.curve, m.peak.unwrap().stress);
    let peak_load = one.samples.iter().fold(0.0, |a: f64, s| a.max(s.load));
    for (a, b) in plain.samples.iter().zip(&one.samples) {
        assert_eq!(a.deflection.to_bits(), b.deflection.to_bits());
        let (ra, rb) = (a.relative_deflection, b.relative_deflection);
        assert_eq!(ra.to_bits(), rb.to_bits());
        assert!(close(a.load, b.load, peak_load));
        for k in 0..2 {
            let (ra, rb) = (a.support_reactions[k], b.support_reactions[k]);
            assert!(close(ra, rb, peak_load));
        }
    }
}

#[test]
fn quick_beam_flexure_is_bitwise_equal_on_one_two_and_three_ranks() {
    let quick = quick_beam();
    let (beam, law, supports) = &quick;
    let cfg = quick_flexure(3000);
    let run = |comm: ThreadComm| run_flexure_decomposed(beam, *law, *supports, &cfg, comm);
    let one = on(1, run);
    let m = &one.result.measurements;
    report_broken(m);
    assert!(m.peak.is_some_and(|p| p.index > 0), "a rising branch");
    flexure_is_the_plain_run(&quick, &cfg, &one);
    same_on_two_and_three(beam, &one, m, run);
}

#[test]
fn quick_beam_flexure_is_bitwise_equal_on_one_rank_and_on_two_by_two_cells() {
    let (beam, law, supports) = &quick_beam();
    let cfg = quick_flexure(3000);
    let run =
        |comm: GridComm<ThreadComm>| run_flexure_decomposed(beam, *law, *supports, &cfg, comm);
    let one = on_grid(CellGrid::slabs(1), run);
    let m = &one.result.measurements;
    report_broken(m);
    same_on_cells(beam, &one, m, &[CellGrid::cells(2, 2)], run);
}

/// The lab's rig on a decomposed scene: the beam on a pin and a roller with frictionless
/// supports and punches. The pin's v_x = 0 is a replicated DOF constraint in global ids, so
/// the run is the plain run (as the frictional rig's above) and the same bits on 2 and 3
/// ranks.
#[test]
fn a_pinned_beam_on_frictionless_supports_is_the_plain_run_and_the_same_on_two_and_three_ranks() {
    let (beam, law, _) = quick_beam();
    let frictionless = mesodem_contact::LinearLaw::deformability(
        beam.provenance.law.joint.params().materials,
        0.0,
    )
    .unwrap();
    let quick = (beam, law, frictionless);
    let (beam, law, supports) = &quick;
    let cfg = FlexureConfig {
        supports: SupportKind::PinAndRoller,
        ..quick_flexure(3000)
    };
    let run = |comm: ThreadComm| run_flexure_decomposed(beam, *law, *supports, &cfg, comm);
    let one = on(1, run);
    let m = &one.result.measurements;
    report_broken(m);
    assert!(m.peak.is_some_and(|p| p.index > 0), "a rising branch");
    assert_eq!(one.result.config.supports, SupportKind::PinAndRoller);
    flexure_is_the_plain_run(&quick, &cfg, &one);
    // the pinned beam's crack crosses the 2-rank slab face, not the 3-rank ones
    let mut across = 0;
    for ranks in [2, 3] {
        assert!(run_bits(&on(ranks, run)) == run_bits(&one), "{ranks} ranks");
        across += across_faces(beam, m, ranks);
    }
    assert!(across > 0, "no break across a slab face");
}

/// Seated with the loading's own damping, the beam is not rebuilt after seating: the ledger
/// and the break count start again at the loading, as in the plain run.
#[test]
fn a_beam_seated_without_a_rebuild_is_the_plain_run_and_the_same_on_two_ranks() {
    let quick = quick_beam();
    let (beam, law, supports) = &quick;
    let mut cfg = quick_flexure(1000);
    cfg.seat_damping = None;
    cfg.run.damping = 0.7;
    let run = |comm: ThreadComm| run_flexure_decomposed(beam, *law, *supports, &cfg, comm);
    let one = on(1, run);
    flexure_is_the_plain_run(&quick, &cfg, &one);
    assert!(run_bits(&on(2, run)) == run_bits(&one));
}
