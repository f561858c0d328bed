//! Halo-exchange microbenchmark for the domain decomposition of `docs/scale-out.md`: each rank
//! owns a slab of particles in a chain of slabs (periodic, so one rank exchanges with itself),
//! packs the ghost layer of each side from its SoA particle arrays into one buffer, swaps it
//! with its neighbours (`MPI_Sendrecv`, one per side) and unpacks what it receives; then one
//! `MPI_Allreduce` of an f64 (the global minimum of a time step or a stop criterion). A ghost
//! particle is 72 bytes: position, velocity, rotation, spin, radius, mass (f64) and its id.
//!
//! Usage (needs `--features mpi`):
//! `mpirun --allow-run-as-root -np 2 target/release/examples/halo_exchange [REPS]`
//! (`--allow-run-as-root` only as root). Prints one row per ghost-layer size: median wall time
//! per exchange of both sides (µs), the pack + unpack part, the bytes each rank sent per
//! exchange and the payload bandwidth; then the allreduce latency.

use mesodem_runner::mpi::collective::SystemOperation;
use mesodem_runner::mpi::point_to_point::send_receive_into;
use mesodem_runner::mpi::traits::*;
use mesodem_runner::{Executor, MpiWorld};

/// f64 words per ghost particle: x, y, vx, vy, θ, ω, r, m, id.
const WORDS: usize = 9;

/// The owned particles of a slab, structure of arrays.
struct Slab {
    columns: [Vec<f64>; WORDS],
}

impl Slab {
    fn new(n: usize, rank: usize) -> Self {
        let columns = std::array::from_fn(|w| {
            (0..n)
                .map(|i| (rank * n + i) as f64 * 1e-4 + w as f64)
                .collect()
        });
        Self { columns }
    }

    /// Copies the particles `ids` into `buf`, particle-major.
    fn pack(&self, ids: &[usize], buf: &mut [f64]) {
        for (&i, out) in ids.iter().zip(buf.chunks_exact_mut(WORDS)) {
            for (o, column) in out.iter_mut().zip(&self.columns) {
                *o = column[i];
            }
        }
    }
}

/// Ghost copies received from a neighbour, structure of arrays.
fn unpack(buf: &[f64], ghosts: &mut [Vec<f64>; WORDS]) {
    for (k, p) in buf.chunks_exact(WORDS).enumerate() {
        for (column, &v) in ghosts.iter_mut().zip(p) {
            column[k] = v;
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn run() -> Result<(), String> {
    let reps: usize = match std::env::args().nth(1) {
        Some(a) => a
            .parse()
            .map_err(|_| format!("REPS must be a whole number, got `{a}`"))?,
        None => 200,
    };
    if reps == 0 {
        return Err("REPS must be at least 1".into());
    }
    let world = MpiWorld::initialize().map_err(|e| e.to_string())?;
    let comm = world.communicator();
    let (rank, ranks) = (world.rank(), world.ranks());
    let left = comm.process_at_rank(((rank + ranks - 1) % ranks) as i32);
    let right = comm.process_at_rank(((rank + 1) % ranks) as i32);
    if rank == 0 {
        println!("halo exchange, {ranks} rank(s), {reps} repetitions, median per exchange");
        println!(
            "| ghost particles per side | bytes sent per rank | exchange (µs) | pack + unpack (µs) | payload bandwidth (GB/s) |"
        );
        println!("|---|---|---|---|---|");
    }
    for ghosts_per_side in [100usize, 1_000, 3_000, 10_000, 30_000] {
        // the slab owns 20 ghost layers' worth of particles; the ghost layers are strided picks
        let slab = Slab::new(20 * ghosts_per_side, rank);
        let low: Vec<usize> = (0..ghosts_per_side).map(|k| 20 * k).collect();
        let high: Vec<usize> = (0..ghosts_per_side).map(|k| 20 * k + 19).collect();
        let len = ghosts_per_side * WORDS;
        let (mut send_l, mut send_r) = (vec![0.0; len], vec![0.0; len]);
        let (mut recv_l, mut recv_r) = (vec![0.0; len], vec![0.0; len]);
        let mut ghosts_l: [Vec<f64>; WORDS] = std::array::from_fn(|_| vec![0.0; ghosts_per_side]);
        let mut ghosts_r: [Vec<f64>; WORDS] = std::array::from_fn(|_| vec![0.0; ghosts_per_side]);
        let (mut total, mut local) = (Vec::with_capacity(reps), Vec::with_capacity(reps));
        for _ in 0..reps + 5 {
            comm.barrier();
            let t0 = mpi_time();
            slab.pack(&low, &mut send_l);
            slab.pack(&high, &mut send_r);
            let t1 = mpi_time();
            // to the right, from the left; then to the left, from the right
            send_receive_into(&send_r[..], &right, &mut recv_l[..], &left);
            send_receive_into(&send_l[..], &left, &mut recv_r[..], &right);
            let t2 = mpi_time();
            unpack(&recv_l, &mut ghosts_l);
            unpack(&recv_r, &mut ghosts_r);
            let t3 = mpi_time();
            total.push(t3 - t0);
            local.push((t1 - t0) + (t3 - t2));
        }
        // the first five are warm-up
        let (t, l) = (median(total[5..].to_vec()), median(local[5..].to_vec()));
        // a received ghost is the neighbour's particle: check one word of each side
        let expect = |r: usize, i: usize| (r * 20 * ghosts_per_side + i) as f64 * 1e-4;
        let lr = (rank + ranks - 1) % ranks;
        if ghosts_l[0][1].to_bits() != expect(lr, 39).to_bits() {
            return Err(format!("rank {rank}: wrong ghost received from rank {lr}"));
        }
        let mut worst = [0.0f64; 2];
        comm.all_reduce_into(&[t, l][..], &mut worst[..], SystemOperation::max());
        if rank == 0 {
            let bytes = 2 * len * 8;
            println!(
                "| {ghosts_per_side} | {bytes} | {:.1} | {:.1} | {:.2} |",
                1e6 * worst[0],
                1e6 * worst[1],
                bytes as f64 / (worst[0] - worst[1]).max(1e-9) / 1e9
            );
        }
    }
    let mut lat = Vec::with_capacity(reps);
    for i in 0..reps + 5 {
        comm.barrier();
        let t0 = mpi_time();
        let x = (rank + i) as f64;
        let mut m = 0.0;
        comm.all_reduce_into(&x, &mut m, SystemOperation::min());
        lat.push(mpi_time() - t0);
    }
    let a = median(lat[5..].to_vec());
    let mut worst = 0.0;
    comm.all_reduce_into(&a, &mut worst, SystemOperation::max());
    if rank == 0 {
        println!("\nallreduce (min of one f64): {:.2} µs", 1e6 * worst);
    }
    Ok(())
}

fn mpi_time() -> f64 {
    mesodem_runner::mpi::time()
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
