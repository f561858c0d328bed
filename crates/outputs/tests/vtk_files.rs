//! VTK files for the edge cases a reader trips on, written where `.ci/run` checks them with
//! VTK's own readers (`.ci/check_vtk.py`): empty crack and contact sets, titles with
//! newlines, and a recorded `.pvd` series of a small scene in which nothing breaks.
//!
//! The files go to `$MESODEM_VTK_OUT` when set (CI), else to a folder under the system's
//! temporary directory; the Rust checks here are structural, the Python check is the reader.

use std::path::PathBuf;

use mesodem_contact::{LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_outputs::{FrameRecorder, cracks_vtk, network_vtk, particles_vtk, particles_vtk_with};
use mesodem_protocols::ForceSegment;
use mesodem_scene::{Observer, Scene};

fn out_dir(name: &str) -> PathBuf {
    let base = std::env::var_os("MESODEM_VTK_OUT").map_or_else(
        || std::env::temp_dir().join(format!("mesodem-vtk-{}", std::process::id())),
        PathBuf::from,
    );
    let dir = base.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn three_disks() -> Particles {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    for k in 0..3 {
        // 1 µm overlaps between neighbours
        let x = f64::from(k) * (2.0 * r - 1e-6);
        p.push_disk(Vec2::new(x, 0.0), r, 2500.0, Phase::Paste)
            .unwrap();
    }
    p.phase[2] = Phase::Aggregate;
    p
}

/// A linear contact (k_n = k_s = 1 MN/m, μ 0.5) for the small recorded scenes.
fn linear_law() -> LinearLaw {
    LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Constant {
                normal: 1e6,
                shear: 1e6,
            },
            0.5,
            0.0,
        )
        .unwrap(),
    )
    .unwrap()
}

#[test]
fn legacy_edge_cases() {
    let dir = out_dir("legacy");
    let p = three_disks();
    let files = [
        ("no_cracks.vtk", cracks_vtk("a run\nwith no cracks", &[])),
        ("no_contacts.vtk", network_vtk("no contacts\r\n", &[])),
        (
            "one_contact.vtk",
            network_vtk(
                "one contact",
                &[ForceSegment {
                    a: Vec2::ZERO,
                    b: Vec2::X,
                    normal_force: 1.0,
                    shear_force: -2.0,
                }],
            ),
        ),
        (
            "particles.vtk",
            particles_vtk_with(
                &"a long title ".repeat(40),
                &p,
                &[0.0, 0.5, 1.0],
                Some(&p.position),
            ),
        ),
        (
            "no_particles.vtk",
            particles_vtk("\n", &Particles::new(1.0), &[]),
        ),
    ];
    for (name, text) in &files {
        assert!(text.lines().nth(1).map_or(0, str::len) <= 255);
        assert!(!text.lines().nth(1).unwrap().is_empty());
        std::fs::write(dir.join(name), text).unwrap();
    }
}

#[test]
fn a_recorded_series_without_breakage() {
    let dir = out_dir("series");
    let law = linear_law();
    let mut p = three_disks();
    p.velocity[0] = Vec2::new(1e-3, 2e-4);
    let mut scene: Scene<LinearLaw> = Scene::builder(p, law).time_step(1e-6).build().unwrap();
    let mut rec = FrameRecorder::with_frame_count(&dir, "three_disks", 95, 10);
    scene
        .run(0, &mut [&mut rec as &mut dyn Observer<Scene<LinearLaw>>])
        .unwrap();
    rec.observe(&scene).unwrap();
    scene
        .run(95, &mut [&mut rec as &mut dyn Observer<Scene<LinearLaw>>])
        .unwrap();
    rec.finish(&scene).unwrap();
    // step 0, every 10th step to 90, and the last (95)
    assert_eq!(rec.frame_count(), 11);
    let pvd = std::fs::read_to_string(rec.collection_path()).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), 11);
    assert!(pvd.contains("file=\"three_disks/three_disks_0010.vtu\""));
    let last = std::fs::read_to_string(dir.join("three_disks/three_disks_0010.vtu")).unwrap();
    assert!(last.contains("NumberOfPoints=\"3\""));
    for name in [
        "radius",
        "phase",
        "id",
        "displacement",
        "velocity",
        "damage",
        "normal_force",
        "shear_force",
        "broken_elements",
    ] {
        assert!(last.contains(&format!("Name=\"{name}\"")), "{name}");
    }
    assert_eq!(rec.written().len(), 12);
}

/// A recorder that keeps its frames in memory for a run of unknown length thins them as the
/// run goes (period 1, 2, 4, …), and what it writes after the run is, file for file, what a
/// file recorder with the final period writes during it.
#[test]
fn frames_kept_in_memory_are_the_file_recorders_frames_on_the_final_period() {
    let dir = out_dir("in_memory");
    let law = linear_law();
    let run = |rec: &mut FrameRecorder| {
        let mut p = three_disks();
        p.velocity[0] = Vec2::new(1e-3, 2e-4);
        let mut scene: Scene<LinearLaw> = Scene::builder(p, law).time_step(1e-6).build().unwrap();
        rec.observe(&scene).unwrap();
        scene
            .run(95, &mut [rec as &mut dyn Observer<Scene<LinearLaw>>])
            .unwrap();
        rec.finish(&scene).unwrap();
    };
    let mut memory = FrameRecorder::in_memory(4);
    run(&mut memory);
    let kept = memory.into_frames().unwrap();
    // on the period 1, 2, 4, 8, 16 the frames reach 2·4 + 1 and are halved: steps 0, 16, …,
    // 80 (4 to 8 on the final period), and the last state, step 95
    assert_eq!(kept.frames.len(), 7);
    let written = kept.write(&dir.join("memory"), "three_disks").unwrap();
    assert_eq!(written.len(), 8);
    // the period a replay takes for the run's 95 steps (what `write_series` does)
    assert_eq!(FrameRecorder::in_memory_period(95, 4), 16);
    let mut file = FrameRecorder::new(
        &dir.join("file"),
        "three_disks",
        FrameRecorder::in_memory_period(95, 4),
    );
    run(&mut file);
    assert_eq!(file.frame_count(), 7);
    for name in (0..7)
        .map(|k| format!("three_disks/three_disks_{k:04}.vtu"))
        .chain(["three_disks.pvd".to_string()])
    {
        let a = std::fs::read(dir.join("memory").join(&name)).unwrap();
        let b = std::fs::read(dir.join("file").join(&name)).unwrap();
        assert!(a == b, "{name} differs");
    }
}
