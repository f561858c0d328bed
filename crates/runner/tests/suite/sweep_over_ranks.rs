//! A work–precision study spread over ranks (`mpirun -np N work_precision`): the jobs of two
//! studies (compression and tension of a small disordered bonded prism) run on 1, 2 and 3
//! simulated ranks (threads exchanging bytes as MPI processes would) give, on every rank, the
//! results of the plain one-process sweep (`run_sweep`, then `extend_sweep`) bit for bit,
//! wall times and the speeds derived from them aside.

use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, PhaseTable,
};
use mesodem_protocols::{CompressionConfig, HexLattice, ProtocolError, TensionConfig};
use mesodem_runner::{SingleProcess, ThreadRanks, run_sweep_jobs};
use mesodem_study::*;

fn law() -> FlatJointedMaterial {
    let paste = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
    let joint =
        FlatJoint::new(FlatJointParams::new(paste, 20e6, 150e6, 0.35, 0.0).unwrap()).unwrap();
    let linear = LinearLaw::deformability(paste, 0.0).unwrap();
    FlatJointedMaterial { joint, linear }
}

fn sweeps() -> Vec<Sweep> {
    let reference = KnobValues {
        time_step_safety: 0.3,
        velocity_factor: 2.0,
        damping: 0.1,
        elements: 2,
        particle_scale: 1.0,
    };
    let knobs = vec![
        KnobSweep {
            knob: Knob::TimeStepSafety,
            values: vec![0.6],
        },
        KnobSweep {
            knob: Knob::LoadingVelocity,
            values: vec![4.0],
        },
        KnobSweep {
            knob: Knob::FlatJointElements,
            values: vec![4.0],
        },
    ];
    let compression = CompressionConfig {
        max_strain: Some(4e-4),
        ..CompressionConfig::default()
    };
    [
        LabTest::Compression(compression),
        LabTest::Tension(TensionConfig::default()),
    ]
    .into_iter()
    .map(|test| Sweep {
        test,
        reference,
        knobs: knobs.clone(),
        sample_every: 10,
        extra: vec![(
            NOISE_FLOOR_LABEL.to_owned(),
            reference.with(Knob::TimeStepSafety, 0.3003),
        )],
    })
    .collect()
}

/// Two labelled settings run after the sweep (as the recommended ones are).
fn extras() -> Vec<(String, KnobValues)> {
    vec![("paper".to_owned(), KnobValues::PAPER)]
}

/// The rows without their wall time and speed (JSON text: equal text is equal bits).
fn timeless(r: &SweepResults) -> String {
    let rows: Vec<SweepRow> = r
        .rows
        .iter()
        .map(|row| SweepRow {
            wall_time: 0.0,
            particle_steps_per_s: 0.0,
            ..row.clone()
        })
        .collect();
    serde_json::to_string(&(&rows, &r.skipped, r.protocol)).unwrap()
}

#[test]
fn a_study_over_ranks_gives_the_one_process_results_on_every_rank() {
    let law = law();
    let lattice = HexLattice {
        columns: 6,
        rows: 12,
        radius: 1e-4,
        density: 2100.0,
        thickness: 1.0,
        symmetric: false,
    };
    let base = disordered_lattice(&lattice, &law, 3).unwrap();
    let case = |_: usize, s: &KnobValues| -> Result<_, ProtocolError> {
        let (specimen, law) = with_flat_joint_elements(&base, &law, s.elements)?;
        Ok(Case {
            specimen,
            law,
            wall_law: law.linear,
        })
    };
    let sweeps = sweeps();
    // one process, the plain way
    let plain: Vec<SweepResults> = sweeps
        .iter()
        .map(|sw| {
            let mut r = run_sweep(sw, |s: &KnobValues| case(0, s), |_| {}).unwrap();
            extend_sweep(sw, &mut r, &extras(), |s: &KnobValues| case(0, s), |_| {}).unwrap();
            r
        })
        .collect();
    assert_eq!(plain[0].rows.len(), 6);
    assert!(
        plain
            .iter()
            .all(|r| r.rows[1..].iter().all(|x| x.headline_error().is_some()))
    );

    // the same two phases as job lists over R ranks
    let over = |exec: &dyn mesodem_runner::Executor| {
        let refs: Vec<&Sweep> = sweeps.iter().collect();
        let mut results: Vec<SweepResults> = sweeps
            .iter()
            .map(|s| SweepResults::new(s.test.protocol()))
            .collect();
        let jobs = |each: &dyn Fn(&Sweep) -> Vec<SweepJob>| -> Vec<(usize, SweepJob)> {
            let per = sweeps.iter().enumerate().map(|(i, s)| (i, each(s)));
            per.flat_map(|(i, js)| js.into_iter().map(move |j| (i, j)))
                .collect()
        };
        run_sweep_jobs(exec, &refs, &jobs(&Sweep::jobs), case, |_| {}, &mut results).unwrap();
        let extra = jobs(&|_| extra_jobs(&extras()));
        run_sweep_jobs(exec, &refs, &extra, case, |_| {}, &mut results).unwrap();
        results
    };
    let expected: Vec<String> = plain.iter().map(timeless).collect();
    let single = over(&SingleProcess);
    assert_eq!(single.iter().map(timeless).collect::<Vec<_>>(), expected);
    for ranks in [2, 3] {
        for (rank, results) in ThreadRanks::run(ranks, over).iter().enumerate() {
            let got: Vec<String> = results.iter().map(timeless).collect();
            assert_eq!(got, expected, "{ranks} ranks, rank {rank}");
        }
    }
}
