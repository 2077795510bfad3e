//! Cell-linked-list neighbour search (theory.md 1.2, 6.5).
//!
//! Particles are binned into square cells of side at least the kernel support `2h`; the
//! neighbours of a particle are then among the particles of the 3×3 surrounding cells. With
//! periodic sides, cells wrap around in x and each candidate is tested at its image shifts
//! `−W, 0, +W`, so a narrow column correctly sees several images of the same particle.
//!
//! The list stores, for each real particle `i`, its pairs with the geometric quantities every
//! pass needs (`x_ij`, `W`, `∇_i W_ij`), computed once per step. The pair order is fixed by
//! the cell traversal and the particle index, never by the thread schedule.

use crate::kernel::CubicSpline;
use geosph_core::Vec2;
use rayon::prelude::*;

/// Periodicity of the domain in x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicX {
    /// Left edge of the period, m.
    pub x_min: f64,
    /// Period W, m.
    pub width: f64,
}

impl PeriodicX {
    /// Wraps `x` into `[x_min, x_min + W)`.
    #[inline]
    pub fn wrap(&self, x: f64) -> f64 {
        let mut u = (x - self.x_min).rem_euclid(self.width);
        if u >= self.width {
            u = 0.0;
        }
        self.x_min + u
    }
}

/// Particles binned into cells (a counting sort by cell, stable in particle index).
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    origin: Vec2,
    cell_x: f64,
    cell_y: f64,
    nx: usize,
    ny: usize,
    periodic: Option<PeriodicX>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    /// Positions in cell order (`sorted_pos[k] = positions[sorted[k]]`), so that candidate
    /// scans read contiguous memory.
    sorted_pos: Vec<Vec2>,
    fill: Vec<u32>,
}

/// A neighbour pair seen from particle `i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Index of the neighbour `j`.
    pub j: u32,
    /// `x_i − x_j` including any periodic shift, m.
    pub xij: Vec2,
    /// Kernel value `W_ij`, m⁻².
    pub w: f64,
    /// Uncorrected kernel gradient `∇_i W_ij`, m⁻³.
    pub grad: Vec2,
}

/// Error raised when positions cannot be binned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NeighbourError {
    /// A particle position is not finite.
    #[error("particle {index} has a non-finite position")]
    NonFinitePosition {
        /// Index of the offending particle.
        index: usize,
    },
    /// The particle cloud spans more cells than can be addressed.
    #[error("particles spread over {extent:.3e} m: the cell grid would be too large")]
    DomainTooLarge {
        /// Largest extent of the cloud, m.
        extent: f64,
    },
}

const MAX_CELLS: usize = 1 << 28;

impl CellGrid {
    /// Bins `positions` into cells of side at least `cell_size`.
    pub fn build(
        &mut self,
        positions: &[Vec2],
        cell_size: f64,
        periodic: Option<PeriodicX>,
    ) -> Result<(), NeighbourError> {
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (index, p) in positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(NeighbourError::NonFinitePosition { index });
            }
            lo.x = lo.x.min(p.x);
            lo.y = lo.y.min(p.y);
            hi.x = hi.x.max(p.x);
            hi.y = hi.y.max(p.y);
        }
        if positions.is_empty() {
            lo = Vec2::ZERO;
            hi = Vec2::ZERO;
        }
        let extent = (hi.x - lo.x).max(hi.y - lo.y);
        let (origin_x, cell_x, nx) = match periodic {
            Some(p) => {
                let nx = ((p.width / cell_size).floor() as usize).max(1);
                (p.x_min, p.width / nx as f64, nx)
            }
            None => {
                let nx = ((hi.x - lo.x) / cell_size).floor() as usize + 1;
                (lo.x, cell_size, nx)
            }
        };
        let ny = ((hi.y - lo.y) / cell_size).floor() as usize + 1;
        if nx.saturating_mul(ny) > MAX_CELLS {
            return Err(NeighbourError::DomainTooLarge { extent });
        }
        self.origin = Vec2::new(origin_x, lo.y);
        self.cell_x = cell_x;
        self.cell_y = cell_size;
        self.nx = nx;
        self.ny = ny;
        self.periodic = periodic;
        let ncell = nx * ny;
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for p in positions {
            let c = self.cell_of(*p);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(positions.len(), 0);
        self.sorted_pos.clear();
        self.sorted_pos.resize(positions.len(), Vec2::ZERO);
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&self.cell_start[..ncell]);
        for (i, p) in positions.iter().enumerate() {
            let c = self.cell_of(*p);
            let k = fill[c] as usize;
            self.sorted[k] = i as u32;
            self.sorted_pos[k] = *p;
            fill[c] += 1;
        }
        self.fill = fill;
        Ok(())
    }

    #[inline]
    fn cell_coords(&self, p: Vec2) -> (isize, isize) {
        let cx = ((p.x - self.origin.x) / self.cell_x).floor() as isize;
        let cy = ((p.y - self.origin.y) / self.cell_y).floor() as isize;
        (cx, cy)
    }

    #[inline]
    fn cell_of(&self, p: Vec2) -> usize {
        let (cx, cy) = self.cell_coords(p);
        let cx = if self.periodic.is_some() {
            cx.rem_euclid(self.nx as isize) as usize
        } else {
            cx.clamp(0, self.nx as isize - 1) as usize
        };
        let cy = cy.clamp(0, self.ny as isize - 1) as usize;
        cy * self.nx + cx
    }

    /// Calls `f(j, x_j)` for every particle `j` that may lie within one cell of `p`, once per
    /// periodic image (with `x_j` shifted by the period). Candidates still have to be
    /// distance-tested by the caller. The three cells of a row are contiguous in the sorted
    /// arrays, so each row is one slice.
    #[inline]
    pub fn for_each_candidate(&self, p: Vec2, mut f: impl FnMut(usize, Vec2)) {
        let (cx, cy) = self.cell_coords(p);
        let nx = self.nx as isize;
        // Column ranges [a, b] (inclusive) within one row, with the x shift of their images.
        let mut ranges = [(0isize, 0isize, 0.0f64); 3];
        let mut nr = 0;
        match self.periodic {
            None => {
                let (a, b) = ((cx - 1).max(0), (cx + 1).min(nx - 1));
                if a <= b {
                    ranges[0] = (a, b, 0.0);
                    nr = 1;
                }
            }
            Some(per) => {
                let c = cx.rem_euclid(nx);
                if nx < 3 {
                    // Every column is a neighbour column; test all three images.
                    for (k, s) in [-per.width, 0.0, per.width].into_iter().enumerate() {
                        ranges[k] = (0, nx - 1, s);
                    }
                    nr = 3;
                } else if c == 0 {
                    ranges[0] = (nx - 1, nx - 1, -per.width);
                    ranges[1] = (0, 1, 0.0);
                    nr = 2;
                } else if c == nx - 1 {
                    ranges[0] = (nx - 2, nx - 1, 0.0);
                    ranges[1] = (0, 0, per.width);
                    nr = 2;
                } else {
                    ranges[0] = (c - 1, c + 1, 0.0);
                    nr = 1;
                }
                // Stored positions are wrapped into [x_min, x_min + W) but the query point
                // may lie in another image (a probe): shift the candidates to that image.
                let offset = ((cx - c) / nx) as f64 * per.width;
                for r in &mut ranges[..nr] {
                    r.2 += offset;
                }
            }
        }
        for dy in -1..=1isize {
            let r = cy + dy;
            if r < 0 || r >= self.ny as isize {
                continue;
            }
            let row = r as usize * self.nx;
            for &(a, b, s) in &ranges[..nr] {
                let lo = self.cell_start[row + a as usize] as usize;
                let hi = self.cell_start[row + b as usize + 1] as usize;
                for k in lo..hi {
                    let q = self.sorted_pos[k];
                    f(self.sorted[k] as usize, Vec2::new(q.x + s, q.y));
                }
            }
        }
    }

    /// Calls `f(j, x_p − x_j, r)` for every particle within `radius` (≤ the cell size) of `p`.
    pub fn for_each_within(&self, p: Vec2, radius: f64, mut f: impl FnMut(usize, Vec2, f64)) {
        let r2max = radius * radius;
        self.for_each_candidate(p, |j, xj| {
            let d = p - xj;
            let r2 = d.norm2();
            if r2 < r2max {
                f(j, d, r2.sqrt());
            }
        });
    }
}

/// Neighbour lists of the real particles with per-pair kernel data, stored in fixed-size
/// chunks of particles (each chunk built by one task and never copied afterwards).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    n: usize,
    chunks: Vec<Vec<Pair>>,
    /// Per chunk: local offsets into its pairs, one more entry than particles in the chunk.
    offsets: Vec<Vec<u32>>,
}

const CHUNK: usize = 256;

impl NeighbourList {
    /// Pairs of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Pair] {
        let (c, k) = (i / CHUNK, i % CHUNK);
        let off = &self.offsets[c];
        &self.chunks[c][off[k] as usize..off[k + 1] as usize]
    }

    /// Number of real particles the list covers.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when the list covers no particle.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Bytes held by the lists.
    pub fn bytes(&self) -> usize {
        self.chunks
            .iter()
            .map(|c| c.capacity() * std::mem::size_of::<Pair>())
            .sum::<usize>()
            + self.offsets.iter().map(|o| o.capacity() * 4).sum::<usize>()
    }

    /// Total number of pairs.
    pub fn pair_count(&self) -> usize {
        self.chunks.iter().map(|c| c.len()).sum()
    }

    /// Rebuilds the lists of particles `0..n_real` against all `positions`.
    pub fn build(
        &mut self,
        grid: &CellGrid,
        positions: &[Vec2],
        n_real: usize,
        kernel: &CubicSpline,
    ) {
        let nchunks = n_real.div_ceil(CHUNK);
        self.n = n_real;
        self.chunks.resize_with(nchunks, Vec::new);
        self.offsets.resize_with(nchunks, Vec::new);
        let support2 = kernel.support() * kernel.support();
        self.chunks
            .par_iter_mut()
            .zip(self.offsets.par_iter_mut())
            .enumerate()
            .for_each(|(c, (pairs, offsets))| {
                pairs.clear();
                offsets.clear();
                offsets.push(0);
                let end = ((c + 1) * CHUNK).min(n_real);
                for &xi in &positions[c * CHUNK..end] {
                    grid.for_each_candidate(xi, |j, xj| {
                        let xij = xi - xj;
                        let r2 = xij.norm2();
                        if r2 < support2 && r2 > 0.0 {
                            let r = r2.sqrt();
                            let (w, grad) = kernel.value_and_gradient(xij, r);
                            pairs.push(Pair {
                                j: j as u32,
                                xij,
                                w,
                                grad,
                            });
                        }
                    });
                    offsets.push(pairs.len() as u32);
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_force(
        positions: &[Vec2],
        i: usize,
        radius: f64,
        periodic: Option<PeriodicX>,
    ) -> Vec<(usize, i64)> {
        let mut out = Vec::new();
        let shifts: Vec<f64> = match periodic {
            Some(p) => vec![-p.width, 0.0, p.width],
            None => vec![0.0],
        };
        for (j, pj) in positions.iter().enumerate() {
            for &s in &shifts {
                if j == i && s == 0.0 {
                    continue;
                }
                let d = positions[i] - Vec2::new(pj.x + s, pj.y);
                let r2 = d.norm2();
                if r2 < radius * radius && r2 > 0.0 {
                    out.push((j, (s * 1e6).round() as i64));
                }
            }
        }
        out.sort();
        out
    }

    fn check(
        positions: Vec<Vec2>,
        h: f64,
        periodic: Option<PeriodicX>,
    ) -> Result<(), TestCaseError> {
        let kernel = CubicSpline::new(h);
        let mut grid = CellGrid::default();
        grid.build(&positions, kernel.support(), periodic).unwrap();
        let mut list = NeighbourList::default();
        list.build(&grid, &positions, positions.len(), &kernel);
        for i in 0..positions.len() {
            let mut got: Vec<(usize, i64)> = list
                .of(i)
                .iter()
                .map(|p| {
                    let shift = positions[i].x - p.xij.x - positions[p.j as usize].x;
                    (p.j as usize, (shift * 1e6).round() as i64)
                })
                .collect();
            got.sort();
            prop_assert_eq!(
                &got,
                &brute_force(&positions, i, kernel.support(), periodic)
            );
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn cell_list_equals_brute_force(
            pts in proptest::collection::vec((-5.0..5.0f64, -3.0..7.0f64), 1..400),
            h in 0.05..1.5f64,
        ) {
            let positions: Vec<Vec2> = pts.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
            check(positions, h, None)?;
        }

        #[test]
        fn periodic_cell_list_equals_brute_force(
            pts in proptest::collection::vec((0.0..1.0f64, -3.0..3.0f64), 1..300),
            width in 0.5..6.0f64,
            h in 0.1..0.8f64,
        ) {
            // Widths down to below 4h: a particle then sees two images of the same neighbour.
            let per = PeriodicX { x_min: -1.0, width };
            let positions: Vec<Vec2> = pts
                .into_iter()
                .map(|(u, y)| Vec2::new(per.wrap(-1.0 + u * width), y))
                .collect();
            // The period must exceed the support for the three-shift search to be complete.
            prop_assume!(width > 2.0 * h);
            check(positions, h, Some(per))?;
        }
    }
}
