//! The MPI transport of [`super::Executor`] (feature `mpi`, rsmpi): gather and broadcast
//! in chunks of at most 2³⁰ bytes.

use mesodem_scene::RankComm;
use mesodem_scene::decomposition::MpiComm;
use mpi::Threading;
use mpi::topology::{Color, Communicator, SimpleCommunicator};
use mpi::traits::{Destination, Root, Source};

use super::Executor;
use crate::error::{Result, RunnerError};

/// Largest message of one MPI call (counts are C `int`s): payloads go in chunks of this.
const CHUNK: usize = 1 << 30;

/// The MPI world communicator (rsmpi). Dropping it finalises MPI. Only the thread that
/// created it calls MPI (`MPI_THREAD_FUNNELED`); rayon's workers never do.
pub struct MpiWorld {
    world: SimpleCommunicator,
    // finalises MPI when dropped, after `world`
    _universe: mpi::environment::Universe,
}

impl std::fmt::Debug for MpiWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiWorld")
            .field("rank", &self.world.rank())
            .field("size", &self.world.size())
            .finish()
    }
}

impl MpiWorld {
    /// Initialises MPI (once per process).
    pub fn initialize() -> Result<Self> {
        let (universe, _level) =
            mpi::initialize_with_threading(Threading::Funneled).ok_or_else(|| {
                RunnerError::Distribution {
                    rank: 0,
                    message: "MPI is already initialised in this process".into(),
                }
            })?;
        Ok(Self {
            world: universe.world(),
            _universe: universe,
        })
    }

    /// The world communicator (for programs that exchange their own messages).
    #[must_use]
    pub fn communicator(&self) -> &SimpleCommunicator {
        &self.world
    }
}

impl Executor for MpiWorld {
    fn rank(&self) -> usize {
        usize::try_from(self.world.rank()).unwrap_or(0)
    }
    fn ranks(&self) -> usize {
        usize::try_from(self.world.size()).unwrap_or(1)
    }
    fn gather(&self, payload: Vec<u8>) -> Result<Option<Vec<Vec<u8>>>> {
        let size = self.world.size();
        if self.world.rank() != 0 {
            let root = self.world.process_at_rank(0);
            root.send(&(payload.len() as u64));
            for chunk in payload.chunks(CHUNK) {
                root.send(chunk);
            }
            return Ok(None);
        }
        let mut all = vec![payload];
        for r in 1..size {
            let peer = self.world.process_at_rank(r);
            let (len, _) = peer.receive::<u64>();
            let len = usize::try_from(len).map_err(|_| RunnerError::Distribution {
                rank: r as usize,
                message: format!("announced {len} bytes, more than this machine addresses"),
            })?;
            let mut bytes = Vec::with_capacity(len);
            while bytes.len() < len {
                let (chunk, _) = peer.receive_vec::<u8>();
                bytes.extend_from_slice(&chunk);
            }
            all.push(bytes);
        }
        Ok(Some(all))
    }
    /// The world split by `MPI_Comm_split` into groups of `ranks_per_run` consecutive ranks
    /// (in world-rank order), then duplicated for the decomposition.
    fn run_group(&self, ranks_per_run: usize) -> Result<Box<dyn RankComm>> {
        let group = self.rank() / ranks_per_run.max(1);
        let fail = |message: String| RunnerError::Distribution {
            rank: self.rank(),
            message,
        };
        let color = i32::try_from(group).map_err(|_| fail(format!("run group {group}")))?;
        let sub = self
            .world
            .split_by_color(Color::with_value(color))
            .ok_or_else(|| fail(format!("MPI_Comm_split gave run group {group} no ranks")))?;
        Ok(Box::new(MpiComm::new(&sub)))
    }
    fn broadcast(&self, payload: Option<Vec<u8>>) -> Result<Vec<u8>> {
        let root = self.world.process_at_rank(0);
        let mut bytes = payload.unwrap_or_default();
        let mut len = bytes.len() as u64;
        root.broadcast_into(&mut len);
        let len = usize::try_from(len).map_err(|_| RunnerError::Distribution {
            rank: 0,
            message: format!("broadcast {len} bytes, more than this machine addresses"),
        })?;
        bytes.resize(len, 0);
        for chunk in bytes.chunks_mut(CHUNK) {
            root.broadcast_into(chunk);
        }
        Ok(bytes)
    }
}
