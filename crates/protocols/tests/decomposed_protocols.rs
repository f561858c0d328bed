//! Protocols on a decomposed scene (`decomposed_loading`): 1, 2 and 3 in-process ranks give
//! bitwise the same compression result, with bonds breaking across the slab faces.

mod common;

use common::{genesis, genesis_material};
use mesodem_packing::Geometry;
use mesodem_protocols::*;
use mesodem_scene::ThreadComm;
use mesodem_scene::decomposition::Slabs;

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

#[test]
fn quick_prism_compression_is_bitwise_equal_on_one_two_and_three_ranks() {
    let prism = genesis(Geometry::QUICK_PRISM, 5);
    let law = genesis_material(&prism, 15e6, 100e6, 0.35);
    let cfg = CompressionConfig {
        platen_velocity: 0.5,
        ramp_time: 2e-6,
        run: RunConfig {
            max_steps: 3000,
            sample_every: 50,
            ..RunConfig::default()
        },
        ..CompressionConfig::default()
    };
    let on = |ranks: usize| -> CompressionResult {
        let t0 = std::time::Instant::now();
        let mut all = ThreadComm::run(ranks, |comm| {
            run_compression_decomposed(&prism, law, law.linear, &cfg, comm)
        })
        .unwrap()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
        for r in &all[1..] {
            assert_eq!(bits(r), bits(&all[0]), "every rank gets the same result");
        }
        eprintln!("{ranks} rank(s): {:.1} s", t0.elapsed().as_secs_f64());
        all.remove(0)
    };
    let one = on(1);
    let m = &one.measurements;
    eprintln!(
        "stop {:?}, {} steps, {} breaks, peak {:?}",
        m.stop,
        m.steps,
        m.cracks.len(),
        m.peak.map(|p| p.stress)
    );
    assert!(m.cracks.len() > 20, "the prism must break");
    for ranks in [2, 3] {
        let r = on(ranks);
        assert_eq!(bits(&r), bits(&one), "{ranks} ranks");
        // breaks between particles whose centres started in different slabs
        let slabs = Slabs::equal_counts(&prism.particles.position, ranks).unwrap();
        let slab = |i: mesodem_core::ParticleId| slabs.owner(prism.particles.position[i.index()].x);
        let across = m
            .cracks
            .iter()
            .filter(|c| slab(c.particles.0) != slab(c.particles.1))
            .count();
        eprintln!("{ranks} ranks: {across} breaks across faces");
        assert!(across > 0);
    }
}
