//! The regular lattice on which particles are created: each cell of spacing Δx holds at most
//! one particle at its centre, tagged with a material (theory.md 1.2–1.3).

use geosph_core::Vec2;

/// A regular lattice of cells; cell `(i, j)` is centred at `origin + ((i+½)Δx, (j+½)Δx)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// Lower-left corner of cell (0, 0), m.
    pub origin: Vec2,
    /// Particle spacing Δx, m.
    pub spacing: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Material index of each cell (row-major, `j * nx + i`), `None` where empty.
    pub cells: Vec<Option<u16>>,
}

impl Lattice {
    /// An empty lattice.
    pub fn new(origin: Vec2, spacing: f64, nx: usize, ny: usize) -> Self {
        Lattice {
            origin,
            spacing,
            nx,
            ny,
            cells: vec![None; nx * ny],
        }
    }

    /// Centre of cell `(i, j)` (indices may lie outside the lattice).
    #[inline]
    pub fn centre(&self, i: isize, j: isize) -> Vec2 {
        Vec2::new(
            self.origin.x + (i as f64 + 0.5) * self.spacing,
            self.origin.y + (j as f64 + 0.5) * self.spacing,
        )
    }

    /// Material of cell `(i, j)`, `None` if empty or outside.
    #[inline]
    pub fn get(&self, i: isize, j: isize) -> Option<u16> {
        if i < 0 || j < 0 || i >= self.nx as isize || j >= self.ny as isize {
            return None;
        }
        self.cells[j as usize * self.nx + i as usize]
    }

    /// Sets the material of cell `(i, j)`.
    pub fn set(&mut self, i: usize, j: usize, material: Option<u16>) {
        self.cells[j * self.nx + i] = material;
    }

    /// Number of occupied cells.
    pub fn occupied(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }
}
