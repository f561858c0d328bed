//! VTK files for the edge cases a reader trips on, written where `.ci/run` checks them with
//! VTK's own readers (`tests/python/check_vtk.py`): empty crack and contact sets, titles with
//! newlines, and a recorded `.pvd` series of a small scene in which nothing breaks.
//!
//! The files go to `$MESODEM_VTK_OUT` when set (CI), else to a folder under the system's
//! temporary directory; the Rust checks here are structural, the Python check is the reader.

use std::path::PathBuf;

use mesodem_calibration::recorder::FrameRecorder;
use mesodem_calibration::vtk::{cracks_vtk, network_vtk, particles_vtk, particles_vtk_with};
use mesodem_contact::{LinearLaw, LinearParams, LinearStiffness};
use mesodem_core::{Particles, Phase, Vec2};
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
    let law = LinearLaw::new(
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
    .unwrap();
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
