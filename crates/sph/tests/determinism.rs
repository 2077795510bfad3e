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
                    elastic_initialisation: true,
                    damping: 20.0,
                    equilibrium: None,
                },
                duration: 0.05,
                stabilisation: StabilisationParams::geostatic(),
            },
            Stage {
                name: "shake".into(),
                kind: StageKind::Dynamic { damping: 0.0 },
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
    assert!(a.model().step() > 100);
    assert_eq!(a.model().step(), b.model().step());
    assert_eq!(a.model().time().to_bits(), b.model().time().to_bits());
    let pa = &a.model().particles;
    let pb = &b.model().particles;
    for i in 0..pa.len() {
        assert_eq!(pa.position[i], pb.position[i], "position of particle {i}");
        assert_eq!(
            pa.velocity_half[i], pb.velocity_half[i],
            "velocity of particle {i}"
        );
        assert_eq!(pa.stress[i], pb.stress[i], "stress of particle {i}");
    }
}

#[test]
fn saturated_model_is_bitwise_identical_with_one_and_two_threads() {
    // 1,200 saturated particles (more than two parallel tasks of PAR_MIN_LEN), pore pressure
    // integrated while the base shakes.
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let column = geosph_sph::verification::SaturatedColumn {
                width_cells: 40,
                height_cells: 30,
                spacing: 0.5,
                young_modulus: 40e6,
                poisson_ratio: 0.3,
                density: 2000.0,
                void_ratio: 0.8,
                permeability: 1e-3,
                water_bulk_modulus: 1e9,
                gravity: 9.81,
                inertial: true,
                surface_exchange: Default::default(),
            };
            let mut spec = column.spec();
            spec.base_motion = Some((
                Motion::Ricker(Ricker::new(0.05, 6.0)),
                Component::Horizontal,
            ));
            let mut sim = Simulation::build(spec).unwrap();
            let stages = [Stage {
                name: "shake".into(),
                kind: StageKind::Dynamic { damping: 0.0 },
                duration: 0.02,
                stabilisation: StabilisationParams::default(),
            }];
            sim.run(&stages, &mut NoObserver).unwrap();
            sim
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.model().step() > 100);
    for i in 0..a.model().particles.len() {
        assert_eq!(
            a.model().particles.position[i],
            b.model().particles.position[i]
        );
        assert_eq!(
            a.model().particles.pore_pressure[i].to_bits(),
            b.model().particles.pore_pressure[i].to_bits()
        );
        assert_eq!(a.model().particles.stress[i], b.model().particles.stress[i]);
    }
}
