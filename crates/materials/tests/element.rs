//! The element-test driver against the closed forms of linear elasticity (issue 3, item 2).
//! Nothing here depends on the soil models being implemented.

use geosph_core::Sym3;
use geosph_materials::element::{
    COLUMNS, Drainage, DriverSettings, ElementError, ElementTest, End, InitialStress, ShearControl,
    Test,
};
use geosph_materials::{AnyModel, LinearElastic};

const E: f64 = 60e6;
const NU: f64 = 0.3;

fn elastic() -> LinearElastic {
    LinearElastic {
        young_modulus: E,
        poisson_ratio: NU,
    }
}

fn test(initial: InitialStress, test: Test) -> ElementTest {
    ElementTest {
        model: AnyModel::LinearElastic(elastic()),
        initial,
        void_ratio: Some(0.7),
        test,
        settings: DriverSettings::default(),
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1.0)
}

#[test]
fn drained_triaxial_holds_the_radial_stress() {
    let p0 = 100e3;
    let ea = 0.01;
    let h = test(
        InitialStress::Isotropic(p0),
        Test::Triaxial {
            drainage: Drainage::Drained,
            axial_strain: ea,
            steps: 50,
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.rows.len(), 51);
    assert_eq!(h.end, Some(End::Completed));
    let g = elastic().shear_modulus();
    for r in &h.rows {
        // Radial stresses held, axial stress from Young's modulus, radial strain −ν ε_a.
        assert!(close(r.stress.xx, p0, 1e-9), "{}", r.stress.xx);
        assert!(close(r.stress.zz, p0, 1e-9));
        let a = r.strain.yy;
        assert!(close(r.q, E * a, 1e-7), "q {} vs {}", r.q, E * a);
        // q = 3G ε_q with ε_q = 2/3 (ε_a − ε_r).
        let eq = 2.0 / 3.0 * (r.strain.yy - r.strain.xx);
        assert!(close(r.q, 3.0 * g * eq, 1e-7));
        assert!(close(r.strain.xx, -NU * a, 1e-7));
        assert!(close(r.p, p0 + r.q / 3.0, 1e-9));
        assert_eq!(r.u_excess, 0.0);
        assert_eq!(r.ru, 0.0);
        // e follows the volume change ε_v = (1 − 2ν) ε_a.
        let ev = (1.0 - 2.0 * NU) * a;
        assert!(close(r.e, 1.7 * (-ev).exp() - 1.0, 1e-7));
    }
    assert!(close(h.rows.last().unwrap().strain.yy, ea, 1e-12));
}

#[test]
fn undrained_triaxial_keeps_p_for_an_elastic_material() {
    let p0 = 200e3;
    let h = test(
        InitialStress::Isotropic(p0),
        Test::Triaxial {
            drainage: Drainage::Undrained,
            axial_strain: 0.005,
            steps: 20,
        },
    )
    .run()
    .unwrap();
    let g = elastic().shear_modulus();
    for r in &h.rows {
        assert!(r.volumetric_strain().abs() < 1e-15);
        assert!(close(r.p, p0, 1e-12));
        assert!(close(r.q, 3.0 * g * r.strain.yy, 1e-9));
        // Total radial stress constant: u = q/3 here.
        assert!(close(r.u_excess, r.q / 3.0, 1e-9));
        assert!(close(r.ru, r.u_excess / p0, 1e-12));
    }
    // Extension: negative axial strain gives a negative signed deviator.
    let h = test(
        InitialStress::Isotropic(p0),
        Test::Triaxial {
            drainage: Drainage::Undrained,
            axial_strain: -0.002,
            steps: 4,
        },
    )
    .run()
    .unwrap();
    let last = h.rows.last().unwrap();
    assert!(close(last.q_signed(), -3.0 * g * 0.002, 1e-9));
    assert!(last.u_excess < 0.0);
}

#[test]
fn drained_triaxial_from_an_anisotropic_state() {
    let s0 = Sym3::new(50e3, 100e3, 60e3, 0.0);
    let h = test(
        InitialStress::Full(s0),
        Test::Triaxial {
            drainage: Drainage::Drained,
            axial_strain: 0.002,
            steps: 10,
        },
    )
    .run()
    .unwrap();
    let last = h.rows.last().unwrap();
    assert!(close(last.stress.xx, 50e3, 1e-9));
    assert!(close(last.stress.zz, 60e3, 1e-9));
    assert!(close(last.stress.yy, 100e3 + E * 0.002, 1e-7));
}

#[test]
fn simple_shear_gives_tau_equal_g_gamma() {
    let s0 = Sym3::new(50e3, 100e3, 50e3, 0.0);
    let g = elastic().shear_modulus();
    for drainage in [Drainage::Undrained, Drainage::Drained] {
        let h = test(
            InitialStress::Full(s0),
            Test::SimpleShear {
                drainage,
                control: ShearControl::Strain {
                    gamma_amplitude: 0.001,
                    cycles: 1.0,
                    steps_per_cycle: 40,
                },
                max_shear_strain: 0.1,
                max_steps: 1_000_000,
            },
        )
        .run()
        .unwrap();
        assert_eq!(h.rows.len(), 41);
        for r in &h.rows {
            assert!(close(r.stress.xy, g * r.gamma(), 1e-9), "{drainage:?}");
            assert_eq!(r.strain.xx, 0.0);
            assert_eq!(r.strain.zz, 0.0);
            assert!(r.strain.yy.abs() < 1e-15);
            assert!(close(r.stress.yy, 100e3, 1e-9));
            assert!(r.u_excess.abs() < 1e-6 && r.ru.abs() < 1e-12);
        }
        // The peak of the first quarter cycle.
        assert!(close(h.rows[10].gamma(), 0.001, 1e-12));
        assert!(close(h.rows[10].cycles, 0.25, 1e-12));
        assert!(close(h.rows[30].gamma(), -0.001, 1e-12));
    }
}

#[test]
fn strain_path_reproduces_the_elastic_stiffness() {
    let m = elastic();
    let (g, k) = (m.shear_modulus(), m.bulk_modulus());
    let lambda = k - 2.0 / 3.0 * g;
    let incs = vec![
        Sym3::new(1e-4, -2e-4, 0.0, 5e-5),
        Sym3::new(0.0, 3e-4, 1e-4, -1e-4),
        Sym3::new(-1e-4, 0.0, 0.0, 0.0),
    ];
    let s0 = Sym3::new(80e3, 120e3, 80e3, 10e3);
    let h = test(
        InitialStress::Full(s0),
        Test::StrainPath {
            increments: incs.clone(),
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.rows.len(), 4);
    let mut total = Sym3::ZERO;
    for (k, de) in incs.iter().enumerate() {
        total += *de;
        let r = &h.rows[k + 1];
        let expected = s0 + Sym3::iso(lambda * total.trace()) + total * (2.0 * g);
        assert!((r.stress - expected).norm() < 1e-9 * expected.norm());
        assert!((r.strain - total).norm() < 1e-18);
        assert_eq!(r.step, k + 1);
    }
    assert_eq!(h.column_names(), COLUMNS.to_vec());
}

#[test]
fn strain_controlled_cycles_are_counted() {
    let h = test(
        InitialStress::Isotropic(100e3),
        Test::SimpleShear {
            drainage: Drainage::Undrained,
            control: ShearControl::Strain {
                gamma_amplitude: 0.04,
                cycles: 3.0,
                steps_per_cycle: 100,
            },
            max_shear_strain: 1.0,
            max_steps: 1_000_000,
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.rows.len(), 301);
    assert!(close(h.rows.last().unwrap().cycles, 3.0, 1e-12));
    let s = h.cyclic_summary();
    // |γ| = 3 % is first reached three quarters of the way up the first quarter cycle.
    let c = s.cycles_to_gamma.unwrap();
    assert!((c - 0.1875).abs() < 1e-9, "{c}");
    // An elastic material builds no pore pressure.
    assert_eq!(s.cycles_to_ru, None);
    assert_eq!(s.final_ru, Some(0.0));
    assert!(close(s.cycles, 3.0, 1e-12));

    // The shear-strain limit stops the test.
    let h = test(
        InitialStress::Isotropic(100e3),
        Test::SimpleShear {
            drainage: Drainage::Undrained,
            control: ShearControl::Strain {
                gamma_amplitude: 0.04,
                cycles: 3.0,
                steps_per_cycle: 100,
            },
            max_shear_strain: 0.02,
            max_steps: 1_000_000,
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.end, Some(End::MaxShearStrain));
    let n = h.rows.len();
    assert!(h.rows[n - 1].gamma() >= 0.02 && h.rows[n - 2].gamma() < 0.02);
}

#[test]
fn stress_controlled_cycles_reverse_at_the_target() {
    let sv = 100e3;
    let csr = 0.2;
    let g = elastic().shear_modulus();
    let h = test(
        InitialStress::Full(Sym3::new(50e3, sv, 50e3, 0.0)),
        Test::SimpleShear {
            drainage: Drainage::Drained,
            control: ShearControl::Stress {
                csr,
                cycles: 2.0,
                gamma_increment: 7e-6,
            },
            max_shear_strain: 0.1,
            max_steps: 1_000_000,
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.end, Some(End::Completed));
    let amp = csr * sv;
    let peak = h.rows.iter().map(|r| r.stress.xy).fold(f64::MIN, f64::max);
    let trough = h.rows.iter().map(|r| r.stress.xy).fold(f64::MAX, f64::min);
    assert!(close(peak, amp, 1e-6), "{peak}");
    assert!(close(trough, -amp, 1e-6), "{trough}");
    // Two full cycles: four peaks; cycles are monotonic and end at 2.
    let peaks = h
        .rows
        .iter()
        .filter(|r| (r.stress.xy.abs() - amp).abs() < 1e-6 * amp)
        .count();
    assert_eq!(peaks, 4);
    assert!(h.rows.windows(2).all(|w| w[1].cycles >= w[0].cycles));
    assert!(close(h.rows.last().unwrap().cycles, 2.0, 1e-12));
    // Elastic: the strain at the peaks is the elastic one.
    let gmax = h.rows.iter().map(|r| r.gamma()).fold(f64::MIN, f64::max);
    assert!(close(gmax, amp / g, 1e-6));
    for r in &h.rows {
        assert!(close(r.stress.yy, sv, 1e-9));
    }
}

#[test]
fn a_step_limit_stops_a_stress_controlled_test_cleanly() {
    let h = test(
        InitialStress::Isotropic(100e3),
        Test::SimpleShear {
            drainage: Drainage::Undrained,
            control: ShearControl::Stress {
                csr: 0.1,
                cycles: 10.0,
                gamma_increment: 1e-7,
            },
            max_shear_strain: 0.1,
            max_steps: 25,
        },
    )
    .run()
    .unwrap();
    assert_eq!(h.end, Some(End::StepLimit));
    assert_eq!(h.rows.len(), 26);
}

#[test]
fn a_non_finite_increment_is_an_error_not_a_panic() {
    let r = test(
        InitialStress::Isotropic(100e3),
        Test::StrainPath {
            increments: vec![
                Sym3::new(1e-4, 0.0, 0.0, 0.0),
                Sym3::new(f64::NAN, 0.0, 0.0, 0.0),
            ],
        },
    )
    .run();
    let f = r.unwrap_err();
    assert!(matches!(f.error, ElementError::Invalid(_)));

    // A model failure mid-test keeps the rows computed so far: an increment that overflows.
    let r = test(
        InitialStress::Isotropic(100e3),
        Test::StrainPath {
            increments: vec![
                Sym3::new(1e-4, 0.0, 0.0, 0.0),
                Sym3::new(1e305, 0.0, 0.0, 0.0),
            ],
        },
    )
    .run();
    let f = r.unwrap_err();
    assert_eq!(f.error.step(), 2);
    assert!(matches!(f.error, ElementError::Model { step: 2, .. }));
    assert_eq!(f.history.rows.len(), 2);
    assert!(f.to_string().starts_with("step 2:"), "{f}");
}
