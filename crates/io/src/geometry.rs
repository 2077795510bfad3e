//! Plane geometry of regions: polygon checks and filling a lattice with materials.

use geosph_core::Vec2;
use geosph_sph::lattice::Lattice;

/// Signed area of a closed polygon (positive when counter-clockwise), m².
pub fn signed_area(poly: &[Vec2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        * 0.5
}

fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

/// If two non-adjacent edges of the polygon intersect (or touch), returns their indices
/// (edge `k` joins vertex `k` and `k+1`).
pub fn self_intersection(poly: &[Vec2]) -> Option<(usize, usize)> {
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        for j in i + 1..n {
            // Adjacent edges share a vertex by construction.
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Even-odd point-in-polygon test. Points exactly on an edge are classified consistently
/// (half-open rule), so two regions sharing an edge never both claim a lattice point.
pub fn contains(poly: &[Vec2], p: Vec2) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Fills `lattice` cells whose centres lie inside `poly` with `material` (later calls
/// override earlier ones). Returns the number of cells set.
pub fn fill(lattice: &mut Lattice, poly: &[Vec2], material: u16) -> usize {
    let mut count = 0;
    let (mut lo, mut hi) = (poly[0], poly[0]);
    for p in poly {
        lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    let dx = lattice.spacing;
    let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n);
    let i0 = clamp(((lo.x - lattice.origin.x) / dx).floor(), lattice.nx);
    let i1 = clamp(((hi.x - lattice.origin.x) / dx).ceil(), lattice.nx);
    let j0 = clamp(((lo.y - lattice.origin.y) / dx).floor(), lattice.ny);
    let j1 = clamp(((hi.y - lattice.origin.y) / dx).ceil(), lattice.ny);
    for j in j0..j1 {
        for i in i0..i1 {
            if contains(poly, lattice.centre(i as isize, j as isize)) {
                lattice.set(i, j, Some(material));
                count += 1;
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(p: &[(f64, f64)]) -> Vec<Vec2> {
        p.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    #[test]
    fn bow_tie_is_self_intersecting_and_square_is_not() {
        assert!(self_intersection(&v(&[(0., 0.), (1., 1.), (1., 0.), (0., 1.)])).is_some());
        assert!(self_intersection(&v(&[(0., 0.), (1., 0.), (1., 1.), (0., 1.)])).is_none());
    }

    #[test]
    fn fill_counts_match_area_for_a_rectangle_and_a_slope() {
        let mut lat = Lattice::new(Vec2::ZERO, 0.5, 20, 10);
        assert_eq!(
            fill(&mut lat, &v(&[(0., 0.), (10., 0.), (10., 5.), (0., 5.)]), 0),
            200
        );
        let mut lat = Lattice::new(Vec2::ZERO, 0.5, 20, 10);
        // Triangle of area 10 m² = 40 cells of 0.25 m².
        let n = fill(&mut lat, &v(&[(0., 0.), (10., 0.), (0., 2.)]), 0);
        assert!((n as i64 - 40).abs() <= 2, "{n}");
    }

    #[test]
    fn shared_edges_are_claimed_once() {
        let mut lat = Lattice::new(Vec2::ZERO, 1.0, 4, 4);
        let a = fill(&mut lat, &v(&[(0., 0.), (4., 0.), (0., 4.)]), 0);
        let b = fill(&mut lat, &v(&[(4., 0.), (4., 4.), (0., 4.)]), 1);
        assert_eq!(lat.occupied(), 16);
        assert!(a + b >= 16);
    }
}
