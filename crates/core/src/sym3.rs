//! Full 3D symmetric tensor for plane strain (components xx, yy, zz, xy; xz = yz = 0).
//!
//! Even in 2D the out-of-plane normal component `zz` is carried: it enters the mean stress, the
//! Lode angle and every constitutive model. Strains are tensor strains (`xy` is half the
//! engineering shear strain), so the double contraction counts the shear component twice.

use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// Symmetric 3×3 tensor with independent components `xx, yy, zz, xy` (`xz = yz = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sym3 {
    /// Horizontal normal component.
    pub xx: f64,
    /// Vertical normal component.
    pub yy: f64,
    /// Out-of-plane normal component.
    pub zz: f64,
    /// In-plane shear component (tensor component; for strain, half the engineering γ).
    pub xy: f64,
}

impl Sym3 {
    /// The zero tensor.
    pub const ZERO: Sym3 = Sym3 {
        xx: 0.0,
        yy: 0.0,
        zz: 0.0,
        xy: 0.0,
    };
    /// The identity tensor.
    pub const IDENTITY: Sym3 = Sym3 {
        xx: 1.0,
        yy: 1.0,
        zz: 1.0,
        xy: 0.0,
    };

    /// Builds a tensor from its four independent components.
    #[inline]
    pub const fn new(xx: f64, yy: f64, zz: f64, xy: f64) -> Self {
        Sym3 { xx, yy, zz, xy }
    }

    /// Isotropic tensor `s I`.
    #[inline]
    pub const fn iso(s: f64) -> Self {
        Sym3::new(s, s, s, 0.0)
    }

    /// Components as an array in the fixed order `[xx, yy, zz, xy]`.
    #[inline]
    pub const fn to_array(self) -> [f64; 4] {
        [self.xx, self.yy, self.zz, self.xy]
    }

    /// Builds a tensor from an array in the order `[xx, yy, zz, xy]`.
    #[inline]
    pub const fn from_array(a: [f64; 4]) -> Self {
        Sym3::new(a[0], a[1], a[2], a[3])
    }

    /// Trace `xx + yy + zz`.
    #[inline]
    pub fn trace(self) -> f64 {
        self.xx + self.yy + self.zz
    }

    /// Mean of the normal components, `tr/3`.
    #[inline]
    pub fn mean(self) -> f64 {
        self.trace() / 3.0
    }

    /// Deviatoric part `A − (tr A / 3) I`.
    #[inline]
    pub fn dev(self) -> Sym3 {
        let m = self.mean();
        Sym3::new(self.xx - m, self.yy - m, self.zz - m, self.xy)
    }

    /// Double contraction `A : B = A_ij B_ij` (the shear component counts twice).
    #[inline]
    pub fn ddot(self, o: Sym3) -> f64 {
        self.xx * o.xx + self.yy * o.yy + self.zz * o.zz + 2.0 * self.xy * o.xy
    }

    /// Frobenius norm `sqrt(A : A)`.
    #[inline]
    pub fn norm(self) -> f64 {
        self.ddot(self).sqrt()
    }

    /// Matrix square `A · A` (stays in the same plane-strain structure).
    #[inline]
    pub fn square(self) -> Sym3 {
        Sym3::new(
            self.xx * self.xx + self.xy * self.xy,
            self.yy * self.yy + self.xy * self.xy,
            self.zz * self.zz,
            self.xy * (self.xx + self.yy),
        )
    }

    /// `tr(A³)`.
    #[inline]
    pub fn trace_cube(self) -> f64 {
        self.square().ddot(self)
    }

    /// Determinant.
    #[inline]
    pub fn det(self) -> f64 {
        self.zz * (self.xx * self.yy - self.xy * self.xy)
    }

    /// Von Mises equivalent `q = sqrt(3/2 s:s)` of the deviatoric part.
    #[inline]
    pub fn von_mises(self) -> f64 {
        let s = self.dev();
        (1.5 * s.ddot(s)).sqrt()
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.xx.is_finite() && self.yy.is_finite() && self.zz.is_finite() && self.xy.is_finite()
    }

    /// Principal decomposition of the in-plane 2×2 block: returns `(s1, s2, c, s)` such that the
    /// block equals `Qᵀ diag(s1, s2) Q` with `Q = [[c, s], [-s, c]]` (rotation by the angle whose
    /// cosine and sine are `c`, `s`), `s1 ≥ s2`.
    pub fn principal_in_plane(self) -> (f64, f64, f64, f64) {
        let centre = 0.5 * (self.xx + self.yy);
        let half = 0.5 * (self.xx - self.yy);
        let radius = (half * half + self.xy * self.xy).sqrt();
        if radius == 0.0 {
            return (centre, centre, 1.0, 0.0);
        }
        // Angle of the first principal direction from the x axis.
        let theta = 0.5 * self.xy.atan2(half);
        (centre + radius, centre - radius, theta.cos(), theta.sin())
    }

    /// Rebuilds an in-plane tensor (zz = 0) from principal values and the direction returned
    /// by [`Sym3::principal_in_plane`].
    pub fn from_principal_in_plane(s1: f64, s2: f64, c: f64, s: f64) -> Sym3 {
        // A = s1 d1⊗d1 + s2 d2⊗d2, with d1 = (c, s), d2 = (−s, c).
        Sym3::new(
            s1 * c * c + s2 * s * s,
            s1 * s * s + s2 * c * c,
            0.0,
            (s1 - s2) * c * s,
        )
    }

    /// Jaumann co-rotational increment `dt (ω A − A ω)` for an in-plane spin whose only
    /// independent component is `w = ω_xy = ½(∂v_x/∂y − ∂v_y/∂x)` (theory.md eq. 22).
    #[inline]
    pub fn jaumann_increment(self, w: f64, dt: f64) -> Sym3 {
        // ω = [[0, w], [−w, 0]];  (ωA − Aω)_xx = 2 w A_xy, _yy = −2 w A_xy,
        // _xy = w (A_yy − A_xx); zz unchanged by a rotation about z.
        Sym3::new(
            2.0 * w * self.xy * dt,
            -2.0 * w * self.xy * dt,
            0.0,
            w * (self.yy - self.xx) * dt,
        )
    }
}

impl Add for Sym3 {
    type Output = Sym3;
    #[inline]
    fn add(self, o: Sym3) -> Sym3 {
        Sym3::new(
            self.xx + o.xx,
            self.yy + o.yy,
            self.zz + o.zz,
            self.xy + o.xy,
        )
    }
}

impl Sub for Sym3 {
    type Output = Sym3;
    #[inline]
    fn sub(self, o: Sym3) -> Sym3 {
        Sym3::new(
            self.xx - o.xx,
            self.yy - o.yy,
            self.zz - o.zz,
            self.xy - o.xy,
        )
    }
}

impl Neg for Sym3 {
    type Output = Sym3;
    #[inline]
    fn neg(self) -> Sym3 {
        Sym3::new(-self.xx, -self.yy, -self.zz, -self.xy)
    }
}

impl Mul<f64> for Sym3 {
    type Output = Sym3;
    #[inline]
    fn mul(self, s: f64) -> Sym3 {
        Sym3::new(self.xx * s, self.yy * s, self.zz * s, self.xy * s)
    }
}

impl Mul<Sym3> for f64 {
    type Output = Sym3;
    #[inline]
    fn mul(self, t: Sym3) -> Sym3 {
        t * self
    }
}

impl AddAssign for Sym3 {
    #[inline]
    fn add_assign(&mut self, o: Sym3) {
        *self = *self + o;
    }
}

impl SubAssign for Sym3 {
    #[inline]
    fn sub_assign(&mut self, o: Sym3) {
        *self = *self - o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_sym3() -> impl Strategy<Value = Sym3> {
        (-1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64)
            .prop_map(|(a, b, c, d)| Sym3::new(a, b, c, d))
    }

    #[test]
    fn deviator_is_traceless() {
        let a = Sym3::new(3.0, -1.0, 7.0, 2.0);
        assert!(a.dev().trace().abs() < 1e-14);
    }

    #[test]
    fn von_mises_of_uniaxial_is_the_axial_stress() {
        assert!((Sym3::new(0.0, 5.0, 0.0, 0.0).von_mises() - 5.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn principal_round_trip(a in arb_sym3()) {
            let (s1, s2, c, s) = a.principal_in_plane();
            let b = Sym3::from_principal_in_plane(s1, s2, c, s);
            let scale = 1.0 + a.norm();
            prop_assert!((b.xx - a.xx).abs() < 1e-12 * scale);
            prop_assert!((b.yy - a.yy).abs() < 1e-12 * scale);
            prop_assert!((b.xy - a.xy).abs() < 1e-12 * scale);
            prop_assert!(s1 >= s2);
        }

        #[test]
        fn trace_cube_matches_eigenvalues(a in arb_sym3()) {
            let (s1, s2, _, _) = a.principal_in_plane();
            let expect = s1.powi(3) + s2.powi(3) + a.zz.powi(3);
            let scale = 1.0 + a.norm().powi(3);
            prop_assert!((a.trace_cube() - expect).abs() < 1e-9 * scale);
        }

        #[test]
        fn jaumann_increment_preserves_invariants_to_first_order(a in arb_sym3(), w in -1.0..1.0f64) {
            // A rotation changes no invariant: d(tr)=0 and d(A:A)=2 A:dA = 0.
            let d = a.jaumann_increment(w, 1.0);
            prop_assert!(d.trace().abs() < 1e-9 * (1.0 + a.norm()));
            prop_assert!(a.ddot(d).abs() < 1e-9 * (1.0 + a.norm() * a.norm()));
        }
    }
}
