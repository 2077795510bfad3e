//! SPH operators: kernel correction matrix, corrected gradient, Laplacian normalisation and the
//! velocity gradient (theory.md 1.5–1.7, eqs. 4–12).
//!
//! Every operator is a gather: particle `i` sums over its own pairs and writes only its own
//! entry, so the result is independent of the number of threads.

use crate::kernel::CubicSpline;
use crate::neighbours::{NeighbourList, PAIR_CHUNK, PairList};
use geosph_core::vec2::Mat2;
use geosph_core::{Sym3, Vec2};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Below this `|det L⁻¹|` a particle's neighbourhood is too sparse or one-sided to invert the
/// correction matrix; it falls back to `L = I` (theory.md 1.5, safeguard).
const CORRECTION_DET_MIN: f64 = 0.1;

/// The correction matrix `L = M⁻¹` of a neighbourhood sum `M = Σ_j V_j ∇_i W_ij ⊗ x_ji`, or
/// `None` where the neighbourhood is too sparse or one-sided to invert (theory.md 1.5).
pub(crate) fn invert_correction(m: &Mat2) -> Option<Mat2> {
    (m.det().abs() >= CORRECTION_DET_MIN)
        .then(|| m.inverse())
        .flatten()
}

/// `∇v = G Lᵀ` for the sum `G^{αγ} = Σ_j V_j (v_j − v_i)^α ∇W^γ`: `(∇v)^{αβ} = G^{αγ} L^{βγ}`.
#[inline]
fn times_correction(g: &Mat2, l: &Mat2) -> Mat2 {
    let (gm, l) = (&g.m, &l.m);
    Mat2 {
        m: [
            [
                gm[0][0] * l[0][0] + gm[0][1] * l[0][1],
                gm[0][0] * l[1][0] + gm[0][1] * l[1][1],
            ],
            [
                gm[1][0] * l[0][0] + gm[1][1] * l[0][1],
                gm[1][0] * l[1][0] + gm[1][1] * l[1][1],
            ],
        ],
    }
}

/// Rebuilds the step's `pairs` from the Verlet `candidates` and computes, in the same pass, for
/// each real particle the correction matrix
/// `L_i = [Σ_j V_j ∇_i W_ij ⊗ (x_j − x_i)]⁻¹` (theory.md eq. 5, the seed's typo fixed), the
/// Laplacian normalisation `K_i = ½ Σ_j V_j x_ji · ∇_i W_ij` (eq. 7) and the Shepard sum
/// `Σ_j V_j W_ij` including the particle itself: about 1 inside the
/// material and 0.6 on a free surface. Returns how many particles fell back to `L = I`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pairs_and_corrections(
    candidates: &NeighbourList,
    pairs: &mut PairList,
    positions: &[Vec2],
    kernel: &CubicSpline,
    volume: &[f64],
    correction: &mut [Mat2],
    laplacian_norm: &mut [f64],
    kernel_sum: &mut [f64],
) -> usize {
    let n = candidates.len();
    let fallbacks = AtomicUsize::new(0);
    let w0 = kernel.value(0.0);
    let outputs = correction[..n]
        .par_chunks_mut(PAIR_CHUNK)
        .zip(laplacian_norm[..n].par_chunks_mut(PAIR_CHUNK))
        .zip(kernel_sum[..n].par_chunks_mut(PAIR_CHUNK));
    pairs.build_with(
        candidates,
        positions,
        kernel,
        outputs,
        |out, k, pairs, values| {
            let ((l, kn), ks) = out;
            let i = pairs.particle();
            let mut m = Mat2::ZERO;
            let mut kk = 0.0;
            let mut sum = volume[i] * w0;
            for (p, &w) in pairs.zip(values) {
                let vj = volume[p.j as usize];
                // x_j − x_i = −x_ij.
                let xji = -p.xij;
                m.add_outer(p.grad, xji, vj);
                kk += vj * xji.dot(p.grad);
                sum += vj * w;
            }
            kn[k] = 0.5 * kk;
            ks[k] = sum;
            l[k] = invert_correction(&m).unwrap_or_else(|| {
                fallbacks.fetch_add(1, Ordering::Relaxed);
                Mat2::IDENTITY
            });
        },
    );
    fallbacks.into_inner()
}

/// Corrected gradient of a scalar field, `∇f_i = Σ_j V_j (f_j − f_i) L_i ∇_i W_ij` (eq. 4): the
/// operator the solver's passes apply inline, on its own for the tests of gradient
/// reproduction.
#[cfg(test)]
pub(crate) fn scalar_gradient(
    pairs: &PairList,
    positions: &[Vec2],
    volume: &[f64],
    correction: &[Mat2],
    field: &[f64],
    out: &mut [Vec2],
) {
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, g)| {
            let mut s = Vec2::ZERO;
            for p in pairs.of(i, positions) {
                let j = p.j as usize;
                s += p.grad * (volume[j] * (field[j] - field[i]));
            }
            *g = correction[i].mul_vec(s);
        });
}

/// Kinematics of one particle from the velocity gradient (eqs. 10–12).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Kinematics {
    /// Strain rate (symmetric part of ∇v; zz = 0 in plane strain), tension positive, s⁻¹.
    pub strain_rate: Sym3,
    /// Spin `ω_xy = ½(∂v_x/∂y − ∂v_y/∂x)`, s⁻¹.
    pub spin: f64,
    /// Volumetric strain rate `Θ = ∇·v` (expansion positive), s⁻¹.
    pub divergence: f64,
    /// Porosity rate of eq. 20, `Σ_j V_j (1 − n_j)(v_j − v_i)·L_i∇_iW_ij`, s⁻¹.
    pub porosity_rate: f64,
}

/// Velocity gradient of each real particle from `velocity`:
/// `(∂v^α/∂x^β)_i = Σ_j V_j (v_j^α − v_i^α) (L_i ∇_i W_ij)^β` (eq. 10), and the porosity rate
/// of eq. 20 with the solid fractions `1 − porosity`.
pub(crate) fn velocity_gradient(
    pairs: &PairList,
    positions: &[Vec2],
    volume: &[f64],
    correction: &[Mat2],
    velocity: &[Vec2],
    porosity: &[f64],
    out: &mut [Kinematics],
) {
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, k)| {
            let vi = velocity[i];
            let li = &correction[i];
            // G^{αβ} = Σ V_j (v_j − v_i)^α ∇W^γ, then ∇v = G Lᵀ: (∇v)^{αβ} = G^{αγ} L^{βγ}.
            let mut g = Mat2::ZERO;
            let mut gs = Mat2::ZERO;
            for p in pairs.of(i, positions) {
                let j = p.j as usize;
                let dv = velocity[j] - vi;
                g.add_outer(dv, p.grad, volume[j]);
                gs.add_outer(dv, p.grad, volume[j] * (1.0 - porosity[j]));
            }
            let grad = times_correction(&g, li);
            let [[dvx_dx, dvx_dy], [dvy_dx, dvy_dy]] = grad.m;
            let l = &li.m;
            let gm = &gs.m;
            let solid =
                gm[0][0] * l[0][0] + gm[0][1] * l[0][1] + gm[1][0] * l[1][0] + gm[1][1] * l[1][1];
            *k = Kinematics {
                strain_rate: Sym3::new(dvx_dx, dvy_dy, 0.0, 0.5 * (dvx_dy + dvy_dx)),
                spin: 0.5 * (dvx_dy - dvy_dx),
                divergence: dvx_dx + dvy_dy,
                porosity_rate: solid,
            };
        });
}

/// The gradient of the velocity of each real particle over its real neighbours only,
/// `(∇v)^{αβ} = Σ_j V_j (v_j − v_i)^α (L_i ∇_i W_ij)^β` (eq. 10) with `j < n_real`, as a
/// matrix `m[α][β]`: the input of the velocity diffusion of theory.md 3.3, which acts between
/// real particles only. Away from the boundaries `L_i` is the particle's correction matrix;
/// next to one it is inverted from the same real neighbours, so that the gradient stays exact
/// for a linear field (boundary particles carry the velocity their condition prescribes, a
/// mirror or a copy of the edge, not a continuation of the field). `None` where that matrix
/// cannot be inverted (a sparse or one-sided neighbourhood, theory.md 1.5): no diffusion there.
pub(crate) fn real_velocity_gradient(
    pairs: &PairList,
    positions: &[Vec2],
    volume: &[f64],
    correction: &[Mat2],
    velocity: &[Vec2],
    out: &mut [Option<Mat2>],
) {
    let n_real = out.len();
    out.par_iter_mut()
        .with_min_len(crate::PAR_MIN_LEN)
        .enumerate()
        .for_each(|(i, out)| {
            let vi = velocity[i];
            let mut g = Mat2::ZERO;
            let mut m = Mat2::ZERO;
            let mut touches = false;
            for p in pairs.of(i, positions) {
                let j = p.j as usize;
                if j >= n_real {
                    touches = true;
                    continue;
                }
                g.add_outer(velocity[j] - vi, p.grad, volume[j]);
                m.add_outer(p.grad, -p.xij, volume[j]);
            }
            // Next to a boundary, L from the same real neighbours; elsewhere the particle's
            // own, unless it fell back to I (not exact for a linear field).
            let l = if touches {
                invert_correction(&m)
            } else {
                (correction[i] != Mat2::IDENTITY).then_some(correction[i])
            };
            *out = l.map(|l| times_correction(&g, &l));
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::neighbours::CellGrid;

    fn lattice(n: usize, dx: f64, jitter: f64) -> Vec<Vec2> {
        let mut v = Vec::new();
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for j in 0..n {
            for i in 0..n {
                v.push(Vec2::new(
                    (i as f64 + 0.5) * dx + jitter * dx * rnd(),
                    (j as f64 + 0.5) * dx + jitter * dx * rnd(),
                ));
            }
        }
        v
    }

    #[test]
    fn corrected_gradient_reproduces_linear_fields_to_round_off() {
        // With the correction matrix the gradient of any linear field is exact, even on a
        // disordered cloud and at the free edges of the block (theory.md 1.5).
        for &jitter in &[0.0, 0.3] {
            let dx = 0.5;
            let pos = lattice(16, dx, jitter);
            let kernel = CubicSpline::new(1.2 * dx);
            let mut grid = CellGrid::default();
            grid.build(&pos, kernel.support(), None).unwrap();
            let mut list = NeighbourList::default();
            list.build(&grid, &pos, pos.len(), &kernel, 0.0, None);
            let mut pairs = PairList::default();
            let vol = vec![dx * dx; pos.len()];
            let mut l = vec![Mat2::IDENTITY; pos.len()];
            let mut k = vec![0.0; pos.len()];
            let mut ks = vec![0.0; pos.len()];
            let fallbacks = pairs_and_corrections(
                &list, &mut pairs, &pos, &kernel, &vol, &mut l, &mut k, &mut ks,
            );
            assert_eq!(fallbacks, 0);
            let f: Vec<f64> = pos.iter().map(|p| 3.0 * p.x - 7.5 * p.y + 2.0).collect();
            let mut g = vec![Vec2::ZERO; pos.len()];
            scalar_gradient(&pairs, &pos, &vol, &l, &f, &mut g);
            for gi in &g {
                assert!(
                    (gi.x - 3.0).abs() < 1e-11 && (gi.y + 7.5).abs() < 1e-11,
                    "{gi:?}"
                );
            }
            // Linear velocity field: v = (a x + b y, c x + d y).
            let v: Vec<Vec2> = pos
                .iter()
                .map(|p| Vec2::new(0.1 * p.x + 0.4 * p.y, -0.2 * p.x + 0.3 * p.y))
                .collect();
            let mut kin = vec![Kinematics::default(); pos.len()];
            velocity_gradient(&pairs, &pos, &vol, &l, &v, &vec![0.0; pos.len()], &mut kin);
            for kk in &kin {
                assert!((kk.strain_rate.xx - 0.1).abs() < 1e-12);
                assert!((kk.strain_rate.yy - 0.3).abs() < 1e-12);
                assert!((kk.strain_rate.xy - 0.1).abs() < 1e-12);
                assert!((kk.spin - 0.3).abs() < 1e-12);
                assert!((kk.divergence - 0.4).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn interior_correction_matrix_is_near_identity_and_laplacian_norm_near_one() {
        let dx = 0.5;
        let pos = lattice(20, dx, 0.0);
        let kernel = CubicSpline::new(1.2 * dx);
        let mut grid = CellGrid::default();
        grid.build(&pos, kernel.support(), None).unwrap();
        let mut list = NeighbourList::default();
        list.build(&grid, &pos, pos.len(), &kernel, 0.0, None);
        let mut pairs = PairList::default();
        let vol = vec![dx * dx; pos.len()];
        let mut l = vec![Mat2::IDENTITY; pos.len()];
        let mut k = vec![0.0; pos.len()];
        let mut ks = vec![0.0; pos.len()];
        pairs_and_corrections(
            &list, &mut pairs, &pos, &kernel, &vol, &mut l, &mut k, &mut ks,
        );
        let centre = 10 * 20 + 10;
        // Shepard sum: ≈ 1 inside, clearly lower on the free edge of the block.
        assert!((ks[centre] - 1.0).abs() < 0.01, "{}", ks[centre]);
        println!(
            "kernel sum: interior {:.4}, edge {:.4}, second row {:.4}, corner {:.4}",
            ks[centre],
            ks[10],
            ks[20 + 10],
            ks[0]
        );
        // Measured: 0.9998 inside, 0.785 on the edge row, 0.996 one row in, 0.614 at a corner;
        // the free-surface threshold of the pore-pressure module (0.85) sits between.
        assert!(ks[10] < 0.8 && ks[20 + 10] > 0.99);
        // Lattice sums of the cubic spline approximate the continuum moments to about 1 %.
        assert!((l[centre].m[0][0] - 1.0).abs() < 0.02, "{:?}", l[centre]);
        assert!(l[centre].m[0][1].abs() < 1e-12);
        assert!((k[centre] - 1.0).abs() < 0.02, "{}", k[centre]);
    }
}
