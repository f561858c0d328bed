//! A bonded 1-D chain of flat-jointed disks carries a smooth pulse at the lattice wave speed
//! c = a·√(K_n/m), a = 2R, K_n = k_n·A = (E*/2R)·(2λR·t) = λE*t (deformability method).

use mesodem_contact::{ElasticProps, FlatJoint, FlatJointParams, PhaseTable};
use mesodem_core::{ParticleId, Particles, Phase, Vec2};
use mesodem_integrator::{Dof, DofSet};
use mesodem_scene::Scene;

#[test]
fn pulse_travels_at_lattice_wave_speed() {
    let (r, rho, e_star, n) = (1e-3, 2500.0, 29e9, 400usize);
    let mut p = Particles::new(1.0);
    for k in 0..n {
        p.push_disk(Vec2::new(2.0 * r * k as f64, 0.0), r, rho, Phase::Paste)
            .unwrap();
    }
    let params = FlatJointParams::new(
        PhaseTable::uniform(ElasticProps::new(e_star, 2.0).unwrap()),
        1e12,
        1e12,
        0.5,
        0.0,
    )
    .unwrap();
    let law = FlatJoint::new(params).unwrap();
    let mut s = Scene::builder(p, law).skin(0.1 * r).build().unwrap();
    assert_eq!(s.install_bonds_within(1e-9 * r).unwrap(), n - 1);
    let m = s.particles().mass[0];
    let a = 2.0 * r;
    let c = a * (e_star / m).sqrt(); // λ = 1, t = 1 m
    let dt = s.dt();
    // raised-cosine velocity pulse on particle 0, 40 spacings long (k·a ≈ 0.16: dispersion
    // c·cos(ka/2) costs 0.3 %)
    let tau = 40.0 * a / c;
    let v0 = 1e-3;
    let (i1, i2) = (100usize, 300usize);
    let mut peak = [(0.0f64, f64::NEG_INFINITY, 0.0f64, 0.0f64); 2]; // (t, v_max, v_prev, v_next)
    let mut hist = [[0.0f64; 3]; 2];
    let mut t_peak = [f64::NAN; 2];
    let steps = ((i2 as f64 * a / c + 2.0 * tau) / dt) as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let dof = if t < tau {
            let v = 0.5 * v0 * (1.0 - (2.0 * std::f64::consts::PI * t / tau).cos());
            DofSet {
                x: Dof::Velocity(v),
                y: Dof::Fixed,
                rotation: Dof::Fixed,
            }
        } else {
            DofSet {
                x: Dof::Fixed,
                y: Dof::Fixed,
                rotation: Dof::Fixed,
            }
        };
        s.constraints_mut().set(ParticleId(0), dof, n).unwrap();
        s.step().unwrap();
        for (q, &i) in [i1, i2].iter().enumerate() {
            let v = s.particles().velocity[i].x;
            hist[q] = [hist[q][1], hist[q][2], v];
            let [a0, a1, a2] = hist[q];
            if a1 > a0 && a1 >= a2 && a1 > peak[q].1 {
                // parabolic peak; velocities live at half steps t = (k − ½)Δt for the middle one
                let shift = 0.5 * (a0 - a2) / (a0 - 2.0 * a1 + a2);
                t_peak[q] = ((k as f64 - 1.0) + 0.5 + shift) * dt;
                peak[q] = (t_peak[q], a1, a0, a2);
            }
        }
    }
    let speed = (i2 - i1) as f64 * a / (t_peak[1] - t_peak[0]);
    let err = (speed - c).abs() / c;
    println!(
        "wave speed {speed:.2} m/s vs lattice {c:.2} m/s: error {err:.3e}; peak v {:.3e} / {:.3e}",
        peak[0].1, peak[1].1
    );
    assert!(err < 0.02);
    // the pulse arrives essentially undistorted (no spurious damping in the joint)
    assert!(peak[1].1 > 0.9 * peak[0].1 && peak[0].1 > 0.5 * v0);
}
