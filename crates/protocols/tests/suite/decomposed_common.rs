//! Helpers of the decomposed-run tests: runs on in-process ranks, the bytes compared across
//! rank counts, and the quick genesis specimens and rigs they load (apart from `common`,
//! which the study crate's tests share and which knows nothing of ranks).

use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_packing::{GeneratedSpecimen, Geometry};
use mesodem_protocols::{
    CompressionConfig, CompressionResult, DecomposedRun, FlexureConfig, FlexureResult,
    ProtocolError, RunConfig, TensionResult,
};
use mesodem_scene::ThreadComm;
use mesodem_scene::decomposition::{CellGrid, DecomposedState, GridComm};

use crate::common::{genesis, genesis_material, genesis_support_law};

/// Every f64 as its bits: postcard writes them verbatim.
pub fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

/// The run of `run` on `ranks` in-process ranks, after checking every rank got the same bits.
pub fn on<R, F>(ranks: usize, run: F) -> R
where
    R: serde::Serialize + Send,
    F: Fn(ThreadComm) -> Result<R, ProtocolError> + Sync,
{
    let t0 = std::time::Instant::now();
    let mut all = ThreadComm::run(ranks, run)
        .unwrap()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    for r in &all[1..] {
        assert!(bits(r) == bits(&all[0]), "every rank gets the same run");
    }
    eprintln!("{ranks} rank(s): {:.1} s", t0.elapsed().as_secs_f64());
    all.remove(0)
}

/// The run of `run` on the in-process ranks of `grid`'s cells (slabs for one row), after
/// checking every rank got the same bits.
pub fn on_grid<R, F>(grid: CellGrid, run: F) -> R
where
    R: serde::Serialize + Send,
    F: Fn(GridComm<ThreadComm>) -> Result<R, ProtocolError> + Sync,
{
    eprint!("{} × {} cells, ", grid.columns, grid.rows);
    on(grid.ranks().unwrap(), |comm| {
        run(GridComm::new(comm, grid)?)
    })
}

/// A decomposed run's state.
pub type State<S, WS, WP, DP> = DecomposedState<S, WS, WP, DP>;

/// A protocol result with its run settings.
pub trait WithRun: serde::Serialize + Clone {
    /// The run settings.
    fn run_mut(&mut self) -> &mut RunConfig;
}

impl WithRun for CompressionResult {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.config.run
    }
}

impl WithRun for TensionResult {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.config.run
    }
}

impl WithRun for FlexureResult {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.config.run
    }
}

/// The bytes of a run that must not depend on the rank count or on a restore: the result
/// without its checkpoint settings, and the final state without the partition's bookkeeping.
pub fn run_bits<R: WithRun, S, WS, WP, DP>(r: &DecomposedRun<R, State<S, WS, WP, DP>>) -> Vec<u8>
where
    State<S, WS, WP, DP>: serde::Serialize + Clone,
{
    let mut result = r.result.clone();
    result.run_mut().checkpoint = None;
    bits(&(&result, &r.state.clone().partition_free()))
}

/// At most 3000 steps, sampled every `sample_every`.
pub fn quick_run(sample_every: u64) -> RunConfig {
    RunConfig {
        max_steps: 3000,
        sample_every,
        ..RunConfig::default()
    }
}

/// Platens at 0.5 m/s after a 2 µs ramp, 3000 steps sampled every 50: the quick prism breaks.
pub fn quick_compression() -> CompressionConfig {
    CompressionConfig {
        platen_velocity: 0.5,
        ramp_time: 2e-6,
        run: quick_run(50),
        ..CompressionConfig::default()
    }
}

/// The quick genesis beam (seed 2: it cracks at two places, one across the 2-rank face and
/// one across a 3-rank face), its material with σt = 5 MPa, c = 100 MPa, φ = 0.35 rad, and
/// its supports' law.
pub fn quick_beam() -> (GeneratedSpecimen, FlatJointedMaterial, LinearLaw) {
    let beam = genesis(Geometry::QUICK_FLEXURE, 2);
    let law = genesis_material(&beam, 5e6, 100e6, 0.35);
    let supports = genesis_support_law(&beam);
    (beam, law, supports)
}

/// The quick rig on the quick beam: punches at 0.5 m/s, seated to a balanced ratio of
/// 10⁻³ with damping 0.7, stopped below 10 % of the peak load or after `max_steps`.
pub fn quick_flexure(max_steps: u64) -> FlexureConfig {
    FlexureConfig {
        punch_velocity: 0.5,
        seat_damping: Some(0.7),
        seat_tolerance: 1e-3,
        post_peak_fraction: 0.1,
        run: RunConfig {
            max_steps,
            sample_every: 50,
            ..RunConfig::default()
        },
        ..FlexureConfig::default().scaled(Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width)
    }
}
