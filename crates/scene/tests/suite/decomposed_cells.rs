//! Cells (Pₓ × P_y, docs/scale-out.md, "Decomposition"): a bonded prism between closing
//! platens on 2 × 2, 3 × 2, 2 × 3 and 3 × 3 in-process cells is bitwise the one-rank run
//! (particles, forces, platen reactions at every step, ledger, cracks), with bonds breaking
//! across cell faces and corners and ghosts taken from corner neighbours; particles migrate
//! across faces and, a disk on the diagonal, across a corner; a checkpoint written on cells
//! resumes bitwise on slabs and on other cells; grids that do not fit are typed errors.

use crate::common::{
    PlatenReactions, RunFigures, assert_bitwise_equal, flying_bar, material, platen_prism,
    rank_zero,
};
use mesodem_contact::LinearLaw;
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_scene::decomposition::{CellGrid, DecomposedStateOf, GridComm, RankWalls};
use mesodem_scene::{DecomposedScene, Scene, SceneError, ThreadComm, WallSet};

const R: f64 = 1e-3;

/// What a run on a grid leaves, from rank 0, with what the ranks saw of the partition.
struct Outcome {
    run: RunFigures,
    /// Per rank, after each step: the global ids it owns.
    owned: Vec<Vec<Vec<u32>>>,
    /// Per rank: the most ghosts it held of each neighbour at once, `(neighbour, ghosts)`.
    ghosts: Vec<Vec<(usize, usize)>>,
}

/// `steps` steps of `scene` on the in-process ranks of `grid`.
fn on_grid<W: RankWalls + PlatenReactions>(
    scene: &Scene<mesodem_contact::FlatJointedMaterial, W>,
    grid: CellGrid,
    steps: u64,
) -> Outcome {
    let t0 = std::time::Instant::now();
    let per_rank = ThreadComm::run(grid.ranks().unwrap(), |comm| {
        let comm = GridComm::new(comm, grid).unwrap();
        let mut d = DecomposedScene::new(scene, comm).unwrap();
        let (mut platens, mut owned) = (Vec::new(), Vec::new());
        let mut ghosts: Vec<(usize, usize)> = d.neighbours().iter().map(|&q| (q, 0)).collect();
        for _ in 0..steps {
            d.step().unwrap();
            platens.push(d.walls().reactions());
            owned.push(d.local_ids()[..d.owned_count()].to_vec());
            for (most, (_, now)) in ghosts.iter_mut().zip(d.ghost_counts()) {
                most.1 = most.1.max(now);
            }
        }
        (RunFigures::gathered(&mut d, platens), (owned, ghosts))
    })
    .unwrap();
    let (run, seen) = rank_zero(per_rank);
    let (owned, ghosts) = seen.into_iter().unzip();
    eprintln!(
        "{} × {} cells: {:.1} s",
        grid.columns,
        grid.rows,
        t0.elapsed().as_secs_f64()
    );
    Outcome { run, owned, ghosts }
}

/// Breaks between particles owned by different cells: `(across a face or a corner, across a
/// corner only)`, a corner pair being one whose cells differ in both column and row.
fn across_cells(o: &Outcome, grid: CellGrid) -> (usize, usize) {
    let cell = |r: u32| grid.cell(r as usize);
    let corner = |(a, b): (u32, u32)| {
        let ((ca, ra), (cb, rb)) = (cell(a), cell(b));
        ca != cb && ra != rb
    };
    let across = o
        .run
        .cracks
        .iter()
        .filter(|c| c.ranks.0 != c.ranks.1)
        .count();
    let corners = o.run.cracks.iter().filter(|c| corner(c.ranks)).count();
    (across, corners)
}

/// Migrations seen between consecutive steps: `(all, across a corner)`.
fn migrations(o: &Outcome, grid: CellGrid, n: usize) -> (usize, usize) {
    let steps = o.owned[0].len();
    let owner_at = |k: usize| {
        let mut owner = vec![usize::MAX; n];
        for (rank, per_step) in o.owned.iter().enumerate() {
            for &g in &per_step[k] {
                owner[g as usize] = rank;
            }
        }
        assert!(
            owner.iter().all(|&r| r != usize::MAX),
            "every particle owned"
        );
        owner
    };
    let (mut all, mut corners) = (0, 0);
    let mut before = owner_at(0);
    for k in 1..steps {
        let now = owner_at(k);
        for (&a, &b) in before.iter().zip(&now) {
            if a != b {
                all += 1;
                let ((ca, ra), (cb, rb)) = (grid.cell(a), grid.cell(b));
                if ca != cb && ra != rb {
                    corners += 1;
                }
            }
        }
        before = now;
    }
    (all, corners)
}

#[test]
fn cells_are_bitwise_one_rank_and_break_bonds_across_faces_and_corners() {
    let scene = platen_prism(R);
    let one = on_grid(&scene, CellGrid::slabs(1), 700);
    assert!(one.run.cracks.len() > 20, "the prism should crack");
    for grid in [
        CellGrid::cells(2, 2),
        CellGrid::cells(3, 2),
        CellGrid::cells(2, 3),
        CellGrid::cells(3, 3),
    ] {
        let cells = on_grid(&scene, grid, 700);
        one.run.assert_same(&cells.run);
        let (across, corners) = across_cells(&cells, grid);
        // the most ghosts any rank held of a corner neighbour
        let corner_ghosts = cells
            .ghosts
            .iter()
            .enumerate()
            .flat_map(|(rank, g)| g.iter().map(move |&(q, k)| (rank, q, k)))
            .filter(|&(rank, q, _)| {
                let ((ca, ra), (cb, rb)) = (grid.cell(rank), grid.cell(q));
                ca != cb && ra != rb
            })
            .map(|(_, _, k)| k)
            .max()
            .unwrap_or(0);
        eprintln!(
            "{} × {}: {} breaks, {across} across cells, {corners} of them across a corner; \
             up to {corner_ghosts} ghosts of a corner neighbour; neighbours of rank 0: {:?}",
            grid.columns,
            grid.rows,
            cells.run.cracks.len(),
            cells.ghosts[0]
        );
        assert!(across > 0, "bonds break across cells");
        assert!(corner_ghosts > 0, "corner neighbours send ghosts");
    }
    // the centre of 3 × 3 has all 8 neighbours
    let grid = CellGrid::cells(3, 3);
    let centre = on_grid(&scene, grid, 1);
    assert_eq!(centre.ghosts[4].len(), 8);
}

#[test]
fn a_bonded_bar_flying_diagonally_migrates_across_cells_and_stays_bitwise() {
    // a bonded bar flying along (1, 1) at 20 m/s a component: 5 mm each way in 1,500 steps
    let s = flying_bar(R, Vec2::splat(20.0));
    let n = s.particles().len();
    let one = on_grid(&s, CellGrid::slabs(1), 1500);
    for grid in [CellGrid::cells(2, 2), CellGrid::cells(3, 2)] {
        let cells = on_grid(&s, grid, 1500);
        one.run.assert_same(&cells.run);
        let (all, corners) = migrations(&cells, grid, n);
        eprintln!(
            "{} × {}: {all} migrations, {corners} across a corner",
            grid.columns, grid.rows
        );
        assert!(all >= 10);
    }
}

#[test]
fn a_disk_on_the_diagonal_migrates_across_the_corner() {
    // resting disks at ((i + ½) s, (j + ½) s), i ≠ j, s = 4 R: the x and y centres are the
    // same multiset, so the x and y faces are the same numbers; a free disk on the empty
    // diagonal, flying along (1, 1), keeps x = y bit for bit and crosses both faces at once
    let s = 4.0 * R;
    let mut p = Particles::new(1.0);
    for i in 0..6 {
        for j in (0..6).filter(|&j| j != i) {
            let c = Vec2::new((f64::from(i) + 0.5) * s, (f64::from(j) + 0.5) * s);
            p.push_disk(c, R, 2500.0, Phase::Paste).unwrap();
        }
    }
    let mover = p
        .push_disk(Vec2::splat(0.25 * s), R, 2500.0, Phase::Paste)
        .unwrap();
    p.velocity[mover.index()] = Vec2::splat(90.0);
    let n = p.len();
    let scene = Scene::builder(p, material())
        .skin(0.05 * R)
        .time_step(1e-7)
        .build()
        .unwrap();
    let grid = CellGrid::cells(2, 2);
    let one = on_grid(&scene, CellGrid::slabs(1), 1200);
    let cells = on_grid(&scene, grid, 1200);
    one.run.assert_same(&cells.run);
    let x = one.run.particles.position[mover.index()];
    assert_eq!(x.x.to_bits(), x.y.to_bits());
    // from cell (0, 0), rank 0, straight to cell (1, 1), rank 3
    let owner = |k: usize| (0..4).find(|&r| cells.owned[r][k].contains(&mover.0));
    assert_eq!(owner(0), Some(0));
    assert_eq!(owner(1199), Some(3));
    assert!((0..1200).all(|k| matches!(owner(k), Some(0) | Some(3))));
    assert_eq!(migrations(&cells, grid, n), (1, 1));
}

/// The prism's particles, platen reactions per step, ledger and cracks after `before` steps
/// on `writer`'s cells, a checkpoint through bytes, and `after` steps on `reader`'s.
fn resumed(
    scene: &Scene<mesodem_contact::FlatJointedMaterial, WallSet<LinearLaw>>,
    (before, after): (u64, u64),
    writer: CellGrid,
    reader: CellGrid,
) -> Outcome {
    type State = DecomposedStateOf<mesodem_contact::FlatJointedMaterial, WallSet<LinearLaw>, ()>;
    let saved = ThreadComm::run(writer.ranks().unwrap(), |comm| {
        let mut d = DecomposedScene::new(scene, GridComm::new(comm, writer).unwrap()).unwrap();
        let mut platens = Vec::new();
        for _ in 0..before {
            d.step().unwrap();
            platens.push(d.walls().reactions());
        }
        (
            platens,
            postcard::to_allocvec(&d.checkpoint().unwrap()).unwrap(),
        )
    })
    .unwrap();
    let (history, bytes) = saved.into_iter().next().unwrap();
    let mut per_rank = ThreadComm::run(reader.ranks().unwrap(), |comm| {
        let state: State = postcard::from_bytes(&bytes).unwrap();
        let comm = GridComm::new(comm, reader).unwrap();
        let mut d = DecomposedScene::restore(scene, state, comm).unwrap();
        let mut platens = history.clone();
        for _ in 0..after {
            d.step().unwrap();
            platens.push(d.walls().reactions());
        }
        RunFigures::gathered(&mut d, platens)
    })
    .unwrap();
    Outcome {
        run: per_rank.remove(0),
        owned: Vec::new(),
        ghosts: Vec::new(),
    }
}

#[test]
fn a_checkpoint_on_cells_resumes_bitwise_on_slabs_and_on_other_cells() {
    let scene = platen_prism(R);
    let (before, after) = (300, 400);
    let whole = on_grid(&scene, CellGrid::slabs(1), before + after);
    assert!(
        whole.run.cracks.iter().any(|c| c.crack.step < before)
            && whole.run.cracks.iter().any(|c| c.crack.step >= before),
        "breaks on both sides of the restart"
    );
    for reader in [
        CellGrid::slabs(1),
        CellGrid::slabs(3),
        CellGrid::cells(3, 2),
    ] {
        let r = resumed(&scene, (before, after), CellGrid::cells(2, 2), reader);
        // the ledger restarts with the decomposition, the rebuild count is bookkeeping
        assert_bitwise_equal(&whole.run.particles, &r.run.particles);
        assert_eq!(whole.run.platens, r.run.platens);
        assert_eq!(whole.run.ledger, r.run.ledger);
        let keys = |o: &Outcome| o.run.cracks.iter().map(|c| c.crack).collect::<Vec<_>>();
        assert_eq!(keys(&whole), keys(&r));
    }
}

#[test]
fn cell_grids_that_do_not_fit_are_typed_errors() {
    let first_error = |s: &Scene<mesodem_contact::FlatJointedMaterial>,
                       ranks: usize,
                       grid: CellGrid|
     -> SceneError {
        ThreadComm::run(ranks, |comm| match GridComm::new(comm, grid) {
            Ok(comm) => DecomposedScene::new(s, comm).err(),
            Err(e) => Some(e),
        })
        .unwrap()
        .into_iter()
        .next()
        .unwrap()
        .expect("refused")
    };
    let small = |positions: &[(f64, f64)]| {
        let mut p = Particles::new(1.0);
        for &(x, y) in positions {
            p.push_disk(Vec2::new(x, y), R, 2500.0, Phase::Paste)
                .unwrap();
        }
        Scene::builder(p, material())
            .time_step(1e-7)
            .build()
            .unwrap()
    };
    // a 3 × 3 lattice of touching disks: its middle row and column are one diameter across
    let lattice: Vec<(f64, f64)> = (0..9)
        .map(|k| (f64::from(k % 3) * 2.0 * R, f64::from(k / 3) * 2.0 * R))
        .collect();
    let square = small(&lattice);
    let diagonal = small(&[
        (0.0, 0.0),
        (2.0 * R, 2.0 * R),
        (10.0 * R, 10.0 * R),
        (12.0 * R, 12.0 * R),
    ]);
    type Refused = fn(&SceneError) -> bool;
    let cases: [(
        &Scene<mesodem_contact::FlatJointedMaterial>,
        usize,
        CellGrid,
        Refused,
    ); 6] = [
        (&square, 9, CellGrid::cells(3, 3), |e| {
            matches!(
                e,
                SceneError::CellTooNarrow {
                    line: "column",
                    index: 1,
                    ..
                }
            )
        }),
        (&square, 3, CellGrid::cells(1, 3), |e| {
            matches!(
                e,
                SceneError::CellTooNarrow {
                    line: "row",
                    index: 1,
                    ..
                }
            )
        }),
        (&square, 4, CellGrid::cells(3, 2), |e| {
            matches!(
                e,
                SceneError::CellGrid {
                    columns: 3,
                    rows: 2,
                    limit: 4,
                    ..
                }
            )
        }),
        (&square, 1, CellGrid::cells(1, 0), |e| {
            matches!(e, SceneError::CellGrid { limit: 1, .. })
        }),
        (&square, 10, CellGrid::cells(5, 2), |e| {
            matches!(
                e,
                SceneError::RankCount {
                    ranks: 10,
                    limit: 9,
                    ..
                }
            )
        }),
        (&diagonal, 4, CellGrid::cells(2, 2), |e| {
            matches!(
                e,
                SceneError::EmptyCell {
                    rank: 1,
                    column: 0,
                    row: 1,
                    ..
                }
            )
        }),
    ];
    for (scene, ranks, grid, refused) in cases {
        let e = first_error(scene, ranks, grid);
        assert!(
            refused(&e),
            "{} × {} on {ranks} ranks: {e}",
            grid.columns,
            grid.rows
        );
        eprintln!("{e}");
    }
    // a 2 × 2 grid has no interior column or row: the same lattice fits
    let ok = ThreadComm::run(4, |comm| {
        let comm = GridComm::new(comm, CellGrid::cells(2, 2)).unwrap();
        DecomposedScene::new(&square, comm).map(|d| d.owned_count())
    })
    .unwrap();
    let owned: Vec<usize> = ok.into_iter().map(Result::unwrap).collect();
    assert_eq!(owned.iter().sum::<usize>(), 9);
}
