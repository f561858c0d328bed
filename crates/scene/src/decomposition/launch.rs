//! The start of a program that steps a decomposed run on the ranks `mpirun` starts, or on
//! in-process ranks (`--thread-ranks R`, no MPI), over slabs or over Pₓ × P_y cells
//! (`--cells PxXPy`), and prints rank 0's summary line: the shared body of the
//! `decomposed_mpi` (mesodem-scene) and `decomposed_protocols_mpi` (mesodem-protocols)
//! examples (`launch`, with feature `mpi`), and their command-line walk ([`each_flag`], which
//! the in-process `decomposed_throughput` example uses too).

#[cfg(feature = "mpi")]
use mpi::topology::Communicator;

use super::{CellGrid, RankComm};
#[cfg(feature = "mpi")]
use super::{GridComm, MpiComm, ThreadComm, grid_comm::check_grid};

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

/// The command line of a launched program: `[--steps N] [--thread-ranks R] [--cells PxXPy]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RankArgs {
    /// The steps (`--steps`; the program's default without it).
    pub steps: u64,
    /// The in-process rank count (`--thread-ranks`; `None`: the MPI ranks).
    pub thread_ranks: Option<usize>,
    /// The ranks as Pₓ × P_y cells (`--cells PxXPy`, e.g. `2x2`; `None`: slabs along x).
    pub cells: Option<CellGrid>,
}

/// Reads the command line `[--steps N] [--thread-ranks R] [--cells PxXPy]` ([`RankArgs`]),
/// `default_steps` without `--steps`.
///
/// Errors: an unknown flag, a flag without its value, a value that is not a whole number;
/// for `--cells`, [`crate::SceneError::CellGridSyntax`] or [`crate::SceneError::CellGrid`]
/// (no column or no row). Whether the grid has one cell per rank is `launch`'s check
/// (feature `mpi`).
pub fn rank_args(default_steps: u64) -> Result<RankArgs, LaunchError> {
    let mut args = RankArgs {
        steps: default_steps,
        thread_ranks: None,
        cells: None,
    };
    each_flag(|flag, value| {
        match flag {
            "--steps" => args.steps = value()?.parse()?,
            "--thread-ranks" => args.thread_ranks = Some(value()?.parse::<usize>()?),
            "--cells" => args.cells = Some(value()?.parse::<CellGrid>()?),
            other => return Err(format!("unknown argument {other}").into()),
        }
        Ok(())
    })?;
    Ok(args)
}

/// FNV-1a, 64 bits, over bytes.
pub fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Runs `program` on `thread_ranks` in-process ranks, or on the MPI world when `None`, the
/// ranks as `cells` when given ([`GridComm`]) and as slabs along x otherwise, and prints
/// rank 0's line, marked `(in-process ranks)` or `(MPI)`, with `, Pₓ × P_y cells` on cells.
/// An error of the program on an MPI rank is printed with its rank and aborts the world.
///
/// Errors: [`crate::SceneError::CellGrid`] when `cells` has not one cell per rank (limit: the
/// rank count), before any rank runs; the in-process ranks' errors.
#[cfg(feature = "mpi")]
pub fn launch<P: RankProgram>(
    program: &P,
    thread_ranks: Option<usize>,
    cells: Option<CellGrid>,
) -> Result<(), LaunchError> {
    let on = |how: &str| match cells {
        Some(g) => format!("({how}, {} × {} cells)", g.columns, g.rows),
        None => format!("({how})"),
    };
    if let Some(ranks) = thread_ranks {
        if let Some(grid) = cells {
            check_grid(grid, ranks)?;
        }
        let lines = ThreadComm::run(ranks, |comm| {
            run_on_grid(program, comm, cells).map_err(|e| e.to_string())
        })?;
        for line in lines {
            if let Some(l) = line? {
                println!("{l} {}", on("in-process ranks"));
            }
        }
        return Ok(());
    }
    let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)
        .ok_or("MPI is already initialised")?;
    let world = universe.world();
    let comm = MpiComm::new(&world);
    if let Some(grid) = cells {
        // every rank refuses the same grid, so none waits for another
        check_grid(grid, comm.ranks())?;
    }
    match run_on_grid(program, comm, cells) {
        Ok(Some(line)) => println!("{line} {}", on("MPI")),
        Ok(None) => {}
        Err(e) => {
            eprintln!("rank {}: error: {e}", world.rank());
            world.abort(1);
        }
    }
    Ok(())
}

/// Runs `program` on `comm`, its ranks as `cells` when given ([`GridComm`]), as slabs along x
/// otherwise.
#[cfg(feature = "mpi")]
fn run_on_grid<P: RankProgram, C: RankComm>(
    program: &P,
    comm: C,
    cells: Option<CellGrid>,
) -> Result<Option<String>, LaunchError> {
    match cells {
        Some(grid) => program.run_on(GridComm::new(comm, grid)?),
        None => program.run_on(comm),
    }
}
