//! Checkpoint and restart of decomposed protocol runs across rank counts (issue 30, point 3):
//! a compression and a flexure run checkpointed on 2 in-process ranks resume on 1 and on 3
//! ranks with the result and final state (particles, joint states, walls, ledger, breaks)
//! bitwise those of the uninterrupted run, with breaks on both sides of the restart; a
//! compression checkpointed on 2 × 2 cells resumes the same way on slabs of 1 and 3 ranks
//! (the checkpoint holds the global state: no format change); a plain run's checkpoint and a
//! decomposed run's do not stand in for each other (typed errors).

use std::path::Path;

use crate::common::{checkpointing, quick_prism, scratch_dir};
use crate::decomposed_common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_protocols::*;
use mesodem_scene::ThreadComm;
use mesodem_scene::decomposition::{CellGrid, GridComm};

/// Runs `run` with checkpoints every `every` steps at `path`: written on 2 ranks (the same
/// run as `uninterrupted`), then resumed from the file on 1 and on 3 ranks; each bitwise
/// `uninterrupted` by `key`.
fn resumes_on_one_and_three<R, F, K>(path: &Path, every: u64, uninterrupted: &R, run: F, key: K)
where
    R: serde::Serialize + Send,
    F: Fn(ThreadComm, Option<CheckpointConfig>) -> Result<R, ProtocolError> + Sync,
    K: Fn(&R) -> Vec<u8>,
{
    let written = on(2, |comm| run(comm, checkpointing(path, every, false)));
    assert!(
        key(&written) == key(uninterrupted),
        "writing checkpoints changed the run"
    );
    for ranks in [1, 3] {
        let resumed = on(ranks, |comm| run(comm, checkpointing(path, every, true)));
        assert!(
            key(&resumed) == key(uninterrupted),
            "resumed on {ranks} ranks"
        );
    }
}

#[test]
fn compression_checkpointed_on_two_ranks_resumes_bitwise_on_one_and_three() {
    let (prism, law) = quick_prism();
    let cfg = quick_compression();
    let run = |comm: ThreadComm, checkpoint: Option<CheckpointConfig>| {
        let mut c = cfg.clone();
        c.run.checkpoint = checkpoint;
        run_compression_decomposed(prism, law, law.linear, &c, comm)
    };
    let one = on(1, |comm| run(comm, None));
    let m = &one.result.measurements;
    let dir = scratch_dir("decomposed_restart", "compression");
    let path = dir.join("run.ckpt");
    // one checkpoint, after the breaks have started; more breaks after it
    let every = 1907;
    resumes_on_one_and_three(&path, every, &one, run, run_bits);
    let ck =
        Checkpoint::<WalledState<FlatJointedMaterial, LinearLaw>, CompressionSample, ()>::read(
            &path,
        )
        .unwrap();
    let progress = ck.progress.clone().unwrap();
    eprintln!(
        "compression: {} steps, {} breaks; checkpoint at loading step {} after {} breaks",
        m.steps,
        m.cracks.len(),
        progress.steps,
        progress.counted_cracks
    );
    assert_eq!(progress.steps, every);
    assert!(progress.counted_cracks > 0 && (progress.counted_cracks as usize) < m.cracks.len());
    // the resumed runs really continue the file: a mark put into its curve comes back
    let mut marked = ck;
    let first = &mut marked.progress.as_mut().unwrap().curve[0];
    first.stress += 1.0;
    let mark = first.stress;
    marked.write(&path).unwrap();
    let resumed = on(3, |comm| run(comm, checkpointing(&path, every, true)));
    assert_eq!(resumed.result.curve[0].stress.to_bits(), mark.to_bits());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compression_checkpointed_on_two_by_two_cells_resumes_bitwise_on_one_and_three_slabs() {
    let (prism, law) = quick_prism();
    let cfg = quick_compression();
    let run = |comm: GridComm<ThreadComm>, checkpoint: Option<CheckpointConfig>| {
        let mut c = cfg.clone();
        c.run.checkpoint = checkpoint;
        run_compression_decomposed(prism, law, law.linear, &c, comm)
    };
    let one = on_grid(CellGrid::slabs(1), |comm| run(comm, None));
    let dir = scratch_dir("decomposed_restart", "cells");
    let path = dir.join("run.ckpt");
    let every = 1907;
    let written = on_grid(CellGrid::cells(2, 2), |comm| {
        run(comm, checkpointing(&path, every, false))
    });
    assert!(
        run_bits(&written) == run_bits(&one),
        "cells and checkpoints"
    );
    for ranks in [1, 3] {
        let resumed = on_grid(CellGrid::slabs(ranks), |comm| {
            run(comm, checkpointing(&path, every, true))
        });
        assert!(
            run_bits(&resumed) == run_bits(&one),
            "resumed on {ranks} slabs"
        );
    }
    let ck =
        Checkpoint::<WalledState<FlatJointedMaterial, LinearLaw>, CompressionSample, ()>::read(
            &path,
        )
        .unwrap();
    let progress = ck.progress.unwrap();
    let m = &one.result.measurements;
    assert_eq!(progress.steps, every);
    assert!(progress.counted_cracks > 0 && (progress.counted_cracks as usize) < m.cracks.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn flexure_checkpointed_on_two_ranks_while_seating_or_loading_resumes_bitwise_on_one_and_three() {
    let (beam, law, supports) = quick_beam();
    let dir = scratch_dir("decomposed_restart", "flexure");
    let path = dir.join("run.ckpt");
    // (loading steps, checkpoint period, stage of the last checkpoint): a period longer than
    // the loading but shorter than the seating leaves a seating checkpoint; a shorter one a
    // loading checkpoint after the breaks have started
    for (max_steps, every, seating_stage) in [(900, 1001, true), (3000, 1100, false)] {
        let cfg = quick_flexure(max_steps);
        let run = |comm: ThreadComm, checkpoint: Option<CheckpointConfig>| {
            let mut c = cfg.clone();
            c.run.checkpoint = checkpoint;
            run_flexure_decomposed(&beam, law, supports, &c, comm)
        };
        let one = on(1, |comm| run(comm, None));
        let (r, m) = (&one.result, &one.result.measurements);
        assert!(every < r.seating.cycles);
        match seating_stage {
            true => assert!(m.steps < every),
            false => assert!(2 * every < m.steps && m.steps < 3 * every),
        }
        resumes_on_one_and_three(&path, every, &one, run, run_bits);
        type Ck =
            Checkpoint<WalledState<FlatJointedMaterial, LinearLaw>, FlexureSample, FlexureStage>;
        let ck = Ck::read(&path).unwrap();
        eprintln!(
            "flexure: {} seating cycles, {} loading steps, {} breaks; checkpoint {:?}, {:?}",
            r.seating.cycles,
            m.steps,
            m.cracks.len(),
            match ck.stage {
                FlexureStage::Seating { cycles } => format!("seating cycle {cycles}"),
                FlexureStage::Loading { .. } => "loading".to_string(),
            },
            ck.progress.as_ref().map(|p| (p.steps, p.counted_cracks))
        );
        assert_eq!(
            matches!(ck.stage, FlexureStage::Seating { .. }),
            seating_stage
        );
        if let Some(p) = ck.progress {
            assert_eq!(p.steps, 2 * every);
            assert!(p.counted_cracks > 0 && (p.counted_cracks as usize) < m.cracks.len());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A plain run's checkpoint is not a decomposed run's, nor the reverse: each is refused with
/// a typed error, never taken for the other.
#[test]
fn plain_and_decomposed_checkpoints_do_not_stand_in_for_each_other() {
    let (prism, law) = quick_prism();
    let dir = scratch_dir("decomposed_restart", "foreign");
    let path = dir.join("run.ckpt");
    let mut cfg = quick_compression();
    cfg.run.max_steps = 400;
    cfg.run.checkpoint = checkpointing(&path, 150, false);
    run_compression(prism, law, law.linear, &cfg).unwrap();
    cfg.run.checkpoint = checkpointing(&path, 150, true);
    let decomposed = ThreadComm::run(2, |comm| {
        run_compression_decomposed(prism, law, law.linear, &cfg, comm)
    })
    .unwrap();
    for r in decomposed {
        let e = r.expect_err("a plain checkpoint refused by a decomposed run");
        eprintln!("decomposed run on a plain checkpoint: {e}");
        assert!(matches!(e, ProtocolError::Checkpoint { .. }));
    }
    cfg.run.checkpoint = checkpointing(&path, 150, false);
    on(2, |comm| {
        run_compression_decomposed(prism, law, law.linear, &cfg, comm)
    });
    cfg.run.checkpoint = checkpointing(&path, 150, true);
    let e = run_compression(prism, law, law.linear, &cfg).unwrap_err();
    eprintln!("plain run on a decomposed checkpoint: {e}");
    assert!(matches!(e, ProtocolError::Checkpoint { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}
