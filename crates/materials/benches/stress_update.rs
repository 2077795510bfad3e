//! Cost of one SANISAND-Sf stress update (the call every sand particle makes every time step),
//! for an elastic increment inside the cone and a plastic increment on its surface, at the
//! strain increment size of an SPH step (about 1e-6 to 1e-5).
//!
//! Run: `cargo bench -p geosph-materials --bench stress_update`.

use criterion::{Criterion, black_box, criterion_main};
use geosph_core::Sym3;
use geosph_materials::{
    ConstitutiveModel, Mcc, MccParams, Sanisand, SanisandParams, SemifluidParams,
};

fn liquefiable_sf() -> Sanisand {
    Sanisand {
        params: SanisandParams {
            z_max: 30.0,
            c_z: 3000.0,
            ..SanisandParams::toyoura(0.81)
        },
        sf: Some(SemifluidParams {
            x: 20.0,
            c_l: 600.0,
            p_th: 25e3,
            f_l: 0.01,
            n_l: 8.0,
            c_r: 0.0,
            normalise: false,
        }),
    }
}

fn bench(c: &mut Criterion) {
    let m = liquefiable_sf();
    // Elastic: an isotropic state and a small shear increment that stays inside the cone.
    let s0 = Sym3::iso(60e3);
    let st0 = m.initial_state(&s0);
    let de_el = Sym3::new(0.0, 0.0, 0.0, 2e-7);
    c.bench_function("sanisand-sf elastic increment", |b| {
        b.iter(|| {
            let (mut s, mut st) = (s0, st0);
            m.update(&mut s, &mut st, black_box(&de_el)).unwrap();
            black_box(s)
        })
    });
    // Plastic: load in shear until on the surface, then time one further loading increment.
    let de = Sym3::new(0.0, 0.0, 0.0, 5e-6);
    let (mut s1, mut st1) = (s0, st0);
    for _ in 0..200 {
        m.update(&mut s1, &mut st1, &de).unwrap();
    }
    assert!(m.yield_function(&s1, &st1.alpha).abs() < 1e-3 * s1.mean());
    c.bench_function("sanisand-sf plastic increment", |b| {
        b.iter(|| {
            let (mut s, mut st) = (s1, st1);
            m.update(&mut s, &mut st, black_box(&de)).unwrap();
            black_box(s)
        })
    });
    let mcc = Mcc {
        params: MccParams::new(0.02, 0.13, MccParams::m_from_friction_angle(25.0), 0.7, 1.0),
    };
    let sm = Sym3::iso(100e3);
    let stm = mcc.initial_state(&sm);
    let de_m = Sym3::new(-2.5e-6, 5e-6, -2.5e-6, 0.0);
    c.bench_function("mcc plastic increment", |b| {
        b.iter(|| {
            let (mut s, mut st) = (sm, stm);
            mcc.update(&mut s, &mut st, black_box(&de_m)).unwrap();
            black_box(s)
        })
    });
}

// The macros generate undocumented items.
#[allow(missing_docs)]
mod harness {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(harness::benches);
