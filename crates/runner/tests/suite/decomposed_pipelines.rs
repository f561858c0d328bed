//! Pipelines on run groups (issue 30, point 5, `--ranks-per-run` of `examples/paper`): jobs
//! whose DEM runs step decomposed over run groups of thread ranks, served on each member's
//! calling thread and made in turn, give rank 0 bitwise the results of one process with one
//! in-process rank a run.

use mesodem_calibration::{
    MixturePreset, NoProgress, RigConfigs, RunContext, RunOutcome, SpecimenScale, Strengths,
    prism_specimen,
};
use mesodem_protocols::Protocol;
use mesodem_runner::{SingleProcess, ThreadRanks, distribute_pipelines};

/// The outcomes without their wall times, as bytes.
fn bits(outcomes: &[RunOutcome]) -> Vec<u8> {
    let mut v = outcomes.to_vec();
    for o in &mut v {
        o.record.wall_seconds = 0.0;
        o.record.particle_steps_per_second = 0.0;
    }
    postcard::to_stdvec(&v).unwrap()
}

#[test]
fn runs_on_groups_of_two_thread_ranks_are_those_of_one_in_process_rank() {
    let prism = prism_specimen(&MixturePreset::m20l30(), SpecimenScale::Quick, 3)
        .unwrap()
        .specimen;
    let settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    let at = |t: f64| Strengths {
        tensile_strength: t,
        cohesion: 80e6,
        friction_angle: 0.47,
    };
    // two jobs of two tension runs each, the runs made as a stage makes its parallel runs
    let strengths = [[at(8e6), at(7e6)], [at(6e6), at(9e6)]];
    let labels: Vec<String> = (0..2).map(|j| format!("job {j}")).collect();
    let job =
        |j: usize, ranks: &dyn mesodem_calibration::RunRanks| -> mesodem_runner::Result<Vec<u8>> {
            let ctx = RunContext {
                ranks: Some(ranks),
                ..RunContext::new(&settings, &NoProgress)
            };
            let runs = ctx.map_runs(&strengths[j], |_, s| ctx.run(Protocol::Tension, &prism, s));
            Ok(bits(&runs.into_iter().collect::<Result<Vec<_>, _>>()?))
        };
    let t = std::time::Instant::now();
    let one = distribute_pipelines(&SingleProcess, 1, &labels, job)
        .unwrap()
        .unwrap();
    eprintln!(
        "one process, 1 rank a run: {:.1} s",
        t.elapsed().as_secs_f64()
    );
    let t = std::time::Instant::now();
    let ranks = ThreadRanks::run(4, |exec| distribute_pipelines(exec, 2, &labels, job));
    eprintln!(
        "4 thread ranks, 2 a run: {:.1} s",
        t.elapsed().as_secs_f64()
    );
    let mut ranks = ranks.into_iter();
    let first: Vec<Vec<u8>> = ranks.next().unwrap().unwrap().unwrap();
    assert!(first == one);
    assert!(ranks.all(|r| r.unwrap().is_none()));
}
