//! The start of a program that steps a decomposed run on the ranks `mpirun` starts, or on
//! in-process ranks (`--thread-ranks R`, no MPI), and prints rank 0's summary line: the
//! shared body of the `decomposed_mpi` (mesodem-scene) and `decomposed_protocols_mpi`
//! (mesodem-protocols) examples (`launch`, with feature `mpi`), and their command-line walk
//! ([`each_flag`], which the in-process `decomposed_throughput` example uses too).

#[cfg(feature = "mpi")]
use mpi::topology::Communicator;

use super::RankComm;
#[cfg(feature = "mpi")]
use super::{MpiComm, ThreadComm};

/// An error of a launched program.
pub type LaunchError = Box<dyn std::error::Error>;

/// What a launched program does on each rank.
pub trait RankProgram: Sync {
    /// Runs on `comm`'s rank; rank 0 returns its summary line, the others `None`.
    fn run_on<C: RankComm>(&self, comm: C) -> Result<Option<String>, LaunchError>;
}

/// Walks the command line's flags in turn: `each(flag, value)`, where `value()` takes the
/// next argument as the flag's value (an error when there is none).
pub fn each_flag(
    mut each: impl FnMut(
        &str,
        &mut dyn FnMut() -> Result<String, LaunchError>,
    ) -> Result<(), LaunchError>,
) -> Result<(), LaunchError> {
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || {
            it.next()
                .ok_or_else(|| format!("{flag} needs a value").into())
        };
        each(&flag, &mut value)?;
    }
    Ok(())
}

/// The command line `[--steps N] [--thread-ranks R]`: the steps (`default_steps` without
/// `--steps`) and the in-process rank count (`None`: the MPI ranks).
pub fn rank_args(default_steps: u64) -> Result<(u64, Option<usize>), LaunchError> {
    let mut steps = default_steps;
    let mut thread_ranks = None;
    each_flag(|flag, value| {
        match flag {
            "--steps" => steps = value()?.parse()?,
            "--thread-ranks" => thread_ranks = Some(value()?.parse::<usize>()?),
            other => return Err(format!("unknown argument {other}").into()),
        }
        Ok(())
    })?;
    Ok((steps, thread_ranks))
}

/// FNV-1a, 64 bits, over bytes.
pub fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Runs `program` on `thread_ranks` in-process ranks, or on the MPI world when `None`, and
/// prints rank 0's line, marked `(in-process ranks)` or `(MPI)`. An error on an MPI rank is
/// printed with its rank and aborts the world.
#[cfg(feature = "mpi")]
pub fn launch<P: RankProgram>(program: &P, thread_ranks: Option<usize>) -> Result<(), LaunchError> {
    if let Some(ranks) = thread_ranks {
        let lines = ThreadComm::run(ranks, |comm| {
            program.run_on(comm).map_err(|e| e.to_string())
        })?;
        for line in lines {
            if let Some(l) = line? {
                println!("{l} (in-process ranks)");
            }
        }
        return Ok(());
    }
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .ok_or("MPI is already initialised")?;
    let world = universe.world();
    match program.run_on(MpiComm::new(&world)) {
        Ok(Some(line)) => println!("{line} (MPI)"),
        Ok(None) => {}
        Err(e) => {
            eprintln!("rank {}: error: {e}", world.rank());
            world.abort(1);
        }
    }
    Ok(())
}
