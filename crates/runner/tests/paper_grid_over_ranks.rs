//! The paper grid spread over ranks (`mpirun -np N paper --paper-grid` with more ranks than
//! pipelines): two members of one mixture with a 2-pair × 2-σ_t grid, run on 3 simulated
//! ranks (threads exchanging bytes as MPI processes would) in the three phases of
//! `grid_over_ranks`, give the one-process ensemble's summaries record for record, wall times
//! aside.

use mesodem_calibration::testing::without_timings;
use mesodem_calibration::*;
use mesodem_calibration::{NoProgress, PipelineConfig, RigConfigs, SpecimenScale};
use mesodem_runner::{SingleProcess, ThreadRanks, run_ensemble};

/// The quick pipeline cut to a few DEM runs, with a 2 × 2 grid; compression stops at 0.1 %
/// strain, before its peak (the grid is what this test spreads; the compression runs only
/// have to be the same, and a full quick one costs as much as the whole grid).
fn small_grid_config(seed: u64) -> PipelineConfig {
    let mut c = PipelineConfig::paper(SpecimenScale::Quick, seed);
    let preset = MixturePreset::m20l30();
    let mut rig = RigConfigs::paper(
        SpecimenScale::Quick,
        preset.dem.damping,
        preset.dem.friction,
    );
    rig.compression.max_strain = Some(1e-3);
    c.protocols = Some(rig);
    c.deformability = None;
    c.indentation_params.pairs = 2;
    c.indentation_params.inversion.alpha_step = 0.05;
    c.flexure.grid_tensile_strengths = vec![10e6, 20e6];
    c.flexure.max_iterations = 3;
    c.compression.max_iterations = 2;
    c
}

#[test]
fn grid_runs_over_ranks_give_the_one_process_records() {
    let preset = MixturePreset::m20l30();
    let config = small_grid_config(11);
    let presets = std::slice::from_ref(&preset);
    let t = std::time::Instant::now();
    let one = run_ensemble(presets, &config, 2, &[], &SingleProcess, &NoProgress)
        .unwrap()
        .expect("one process is rank 0");
    eprintln!("one process: {:.1} s", t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    let mut many = ThreadRanks::run(3, |exec| {
        run_ensemble(presets, &config, 2, &[], exec, &NoProgress).unwrap()
    });
    eprintln!("three ranks: {:.1} s", t.elapsed().as_secs_f64());
    assert!(many[1..].iter().all(Option::is_none), "only rank 0 gathers");
    let many = many.remove(0).expect("rank 0 gathers");

    let (a, b) = (one.summary.unwrap(), many.summary.unwrap());
    assert_eq!(a.mixtures[0].members.len(), 2);
    for (x, y) in a.mixtures[0].members.iter().zip(&b.mixtures[0].members) {
        // the grid ran: 2 pairs × 2 σt, pair-major
        assert_eq!(x.flexure_grid.len(), 4);
        let s: Vec<f64> = y
            .flexure_grid
            .iter()
            .map(|r| r.strengths.tensile_strength)
            .collect();
        assert_eq!(s, [10e6, 20e6, 10e6, 20e6]);
        assert_eq!(
            without_timings(x),
            without_timings(y),
            "member seed {}",
            x.seed
        );
    }
    assert_eq!(without_timings(&a), without_timings(&b));
    assert_eq!(
        without_timings(&one.calibrations),
        without_timings(&many.calibrations)
    );
}
