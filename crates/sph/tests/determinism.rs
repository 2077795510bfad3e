//! Results are bitwise identical with 1 and 2 threads (every pass is a gather; reductions are
//! either exact (max/min) or sequential).

mod common;

use common::*;
use geosph_motion::{Component, Motion, Ricker};
use geosph_sph::Simulation;
use geosph_sph::observer::NoObserver;
use geosph_sph::stabilisation::StabilisationParams;
use geosph_sph::stage::{Stage, StageKind};

fn run(threads: usize) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let motion = Motion::Ricker(Ricker::new(0.05, 6.0));
        // Wider than one neighbour-list chunk (512 particles) so that threads really split work.
        let spec = column(
            40,
            30,
            0.5,
            FREE_SLIP,
            FIXED,
            9.81,
            Some((motion, Component::Horizontal)),
        );
        let mut sim = Simulation::build(spec).unwrap();
        let stages = [
            Stage {
                name: "geostatic".into(),
                kind: StageKind::Geostatic {
                    damping: 20.0,
                    equilibrium: None,
                },
                duration: 0.05,
                stabilisation: StabilisationParams::default(),
            },
            Stage {
                name: "shake".into(),
                kind: StageKind::Dynamic,
                duration: 0.1,
                stabilisation: StabilisationParams::default(),
            },
        ];
        sim.run(&stages, &mut NoObserver).unwrap();
        sim
    })
}

#[test]
fn one_and_two_threads_give_bitwise_identical_results() {
    let a = run(1);
    let b = run(2);
    assert!(a.step > 100);
    assert_eq!(a.step, b.step);
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    let pa = &a.particles;
    let pb = &b.particles;
    for i in 0..pa.len() {
        assert_eq!(pa.position[i], pb.position[i], "position of particle {i}");
        assert_eq!(
            pa.velocity_half[i], pb.velocity_half[i],
            "velocity of particle {i}"
        );
        assert_eq!(pa.stress[i], pb.stress[i], "stress of particle {i}");
    }
}
