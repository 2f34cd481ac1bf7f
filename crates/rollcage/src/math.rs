//! Small 3D math: vectors, quaternions and 3x3 matrices in `f64`.
//!
//! Written here rather than taken from a crate so that every operation is plain IEEE
//! arithmetic in a fixed order (no fused multiply-add, no platform `libm`): the same
//! inputs give the same bits natively and in wasm. Transcendental functions go through
//! the pure-Rust `libm` crate, re-exported below as [`sin`], [`cos`], [`atan2`] and friends.

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Sine (radians), bit-identical on every platform.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
/// Cosine (radians), bit-identical on every platform.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
/// Sine and cosine of one angle (radians) with one argument reduction: the same bits as
/// [`sin`] and [`cos`] (libm's `sincos` shares their kernels; the test below compares
/// them over a million angles).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
/// Tangent (radians), bit-identical on every platform.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}
/// Four-quadrant arc tangent of `y / x` (radians, in [-pi, pi]).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
/// Arc tangent (radians, in [-pi/2, pi/2]).
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}
/// Arc sine (radians), input clamped to [-1, 1] so rounding never produces NaN.
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x.clamp(-1.0, 1.0))
}
/// Inverse hyperbolic tangent.
#[inline]
pub fn atanh(x: f64) -> f64 {
    libm::atanh(x)
}
/// Exponential.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}
/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Square root. IEEE 754 requires it correctly rounded, so `f64::sqrt` is the same on
/// every platform; it is wrapped here so the simulation has one door to math functions.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// Projected Gauss-Seidel for the contact stops: impulses `lambda[..n] >= 0` (updated
/// in place, from the values passed in) with `K lambda >= dv` where they push, `K` the
/// contacts' inverse mass matrix in the first `n` rows and columns of `k` (symmetric,
/// positive semi-definite, positive diagonal). `sweeps` passes in index order, each
/// impulse kept non-negative. Each pass lowers `lambda^T K lambda / 2 - dv^T lambda`, so
/// the impulses never grow past what the contacts need, even where several contacts
/// on one face make `K` singular.
pub(crate) fn projected_gauss_seidel<const N: usize>(
    k: &[[f64; N]; N],
    dv: &[f64; N],
    n: usize,
    sweeps: usize,
    lambda: &mut [f64; N],
) {
    for _ in 0..sweeps {
        for i in 0..n {
            let mut kl = 0.0;
            for j in 0..n {
                kl += k[i][j] * lambda[j];
            }
            lambda[i] = (lambda[i] + (dv[i] - kl) / k[i][i]).max(0.0);
        }
    }
}

/// Solves the `n x n` linear system held in the first `n` rows of `sys`, its matrix in
/// columns `0..n` and its right-hand side in the last column (`M - 1`), by Gaussian
/// elimination with partial pivoting; `sys` is overwritten. Returns the solution in the
/// first `n` entries (the rest 0). For the contact dampers' `I + dt W C` systems, which
/// are never singular; a singular one gives non-finite entries.
pub(crate) fn solve_augmented<const M: usize>(sys: &mut [[f64; M]], n: usize) -> [f64; M] {
    let rhs = M - 1;
    for p in 0..n {
        let mut best = p;
        for r in p + 1..n {
            if sys[r][p].abs() > sys[best][p].abs() {
                best = r;
            }
        }
        sys.swap(p, best);
        let pivot_row = sys[p];
        for row in &mut sys[p + 1..n] {
            let f = row[p] / pivot_row[p];
            if f != 0.0 {
                for (x, y) in row[p..n].iter_mut().zip(&pivot_row[p..n]) {
                    *x -= f * y;
                }
                row[rhs] -= f * pivot_row[rhs];
            }
        }
    }
    let mut x = [0.0; M];
    for r in (0..n).rev() {
        let mut sum = sys[r][rhs];
        for col in r + 1..n {
            sum -= sys[r][col] * x[col];
        }
        x[r] = sum / sys[r][r];
    }
    x
}

/// A 3-vector (m, m/s, N, ... as the field that holds it says).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

impl Vec3 {
    /// (0, 0, 0).
    pub const ZERO: Vec3 = Vec3::new(0.0, 0.0, 0.0);
    /// Unit x.
    pub const X: Vec3 = Vec3::new(1.0, 0.0, 0.0);
    /// Unit y.
    pub const Y: Vec3 = Vec3::new(0.0, 1.0, 0.0);
    /// Unit z (world up).
    pub const Z: Vec3 = Vec3::new(0.0, 0.0, 1.0);

    /// Builds a vector from its components.
    #[inline]
    pub const fn new(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3 { x, y, z }
    }
    /// `(v, v, v)`.
    #[inline]
    pub const fn splat(v: f64) -> Vec3 {
        Vec3 { x: v, y: v, z: v }
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product `self x o` (right-handed).
    #[inline]
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Squared length.
    #[inline]
    pub fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// Length.
    #[inline]
    pub fn length(self) -> f64 {
        sqrt(self.length_squared())
    }
    /// The smaller of each component of `self` and `o` (`f64::min`: a NaN gives the
    /// other).
    #[inline]
    pub fn min(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }
    /// The larger of each component of `self` and `o` (`f64::max`: a NaN gives the
    /// other).
    #[inline]
    pub fn max(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }
    /// `self` shortened to length `max` (> 0) if it is longer, in its own direction even
    /// where its squared length overflows: it is scaled by its largest component before
    /// it is measured. A vector with a NaN or infinite component comes back as it is.
    #[inline]
    pub fn at_most_length(self, max: f64) -> Vec3 {
        if self.length_squared() <= max * max {
            return self;
        }
        self.shortened_to(max)
    }
    /// The slow half of [`Vec3::at_most_length`], for a vector longer than `max` (or
    /// overflowing, or not finite).
    #[cold]
    fn shortened_to(self, max: f64) -> Vec3 {
        let m = self.x.abs().max(self.y.abs()).max(self.z.abs());
        if !(m.is_finite() && m > 0.0) {
            return self;
        }
        let u = self * (1.0 / m);
        let length = u.length();
        if m * length > max {
            u * (max / length)
        } else {
            self
        }
    }
    /// Unit vector in the same direction, or zero for a (near) zero vector.
    #[inline]
    pub fn normalize_or_zero(self) -> Vec3 {
        let l2 = self.length_squared();
        if l2 > 1e-300 {
            self * (1.0 / sqrt(l2))
        } else {
            Vec3::ZERO
        }
    }
    /// The part of `self` perpendicular to the unit vector `n`.
    #[inline]
    pub fn reject_from(self, n: Vec3) -> Vec3 {
        self - n * self.dot(n)
    }
    /// True when every component is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Components as an array `[x, y, z]`.
    #[inline]
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
    /// Vector from an array `[x, y, z]`.
    #[inline]
    pub fn from_array(a: [f64; 3]) -> Vec3 {
        Vec3::new(a[0], a[1], a[2])
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    #[inline]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    #[inline]
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Vec3;
    #[inline]
    fn mul(self, s: f64) -> Vec3 {
        Vec3::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    #[inline]
    fn mul(self, v: Vec3) -> Vec3 {
        v * self
    }
}
impl Div<f64> for Vec3 {
    type Output = Vec3;
    #[inline]
    fn div(self, s: f64) -> Vec3 {
        Vec3::new(self.x / s, self.y / s, self.z / s)
    }
}
impl AddAssign for Vec3 {
    #[inline]
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3 {
    #[inline]
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}
impl MulAssign<f64> for Vec3 {
    #[inline]
    fn mul_assign(&mut self, s: f64) {
        *self = *self * s;
    }
}

/// A unit quaternion `w + xi + yj + zk` for a rotation. Storage and array order is
/// `[x, y, z, w]` (scalar last), the order glam, three.js and Rapier use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
    /// Scalar component.
    pub w: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// Rotation of `angle` radians about the unit `axis` (right-hand rule).
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let a = axis.normalize_or_zero();
        let (s, c) = sin_cos(angle * 0.5);
        Quat {
            x: a.x * s,
            y: a.y * s,
            z: a.z * s,
            w: c,
        }
    }

    /// Rotation from yaw (about world z), then pitch (about the new y), then roll (about
    /// the new x), all in radians: the Z-Y'-X'' (Tait-Bryan) convention of ISO 8855.
    /// Positive pitch lowers the nose (ISO 8855: rotation about +y with x forward, z up);
    /// positive roll lowers the right side.
    pub fn from_yaw_pitch_roll(yaw: f64, pitch: f64, roll: f64) -> Quat {
        Quat::from_axis_angle(Vec3::Z, yaw)
            * Quat::from_axis_angle(Vec3::Y, pitch)
            * Quat::from_axis_angle(Vec3::X, roll)
    }

    /// Hamilton product.
    #[inline]
    pub fn mul_quat(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    /// Rotates a vector: `q v q*`.
    #[inline]
    pub fn rotate(self, v: Vec3) -> Vec3 {
        // v' = v + 2 q_v x (q_v x v + w v)
        let qv = Vec3::new(self.x, self.y, self.z);
        let t = qv.cross(v) + v * self.w;
        v + qv.cross(t) * 2.0
    }

    /// Rotates a vector by the inverse rotation.
    #[inline]
    pub fn inverse_rotate(self, v: Vec3) -> Vec3 {
        self.conjugate().rotate(v)
    }

    /// The inverse of a unit quaternion.
    #[inline]
    pub fn conjugate(self) -> Quat {
        Quat {
            x: -self.x,
            y: -self.y,
            z: -self.z,
            w: self.w,
        }
    }

    /// Rescales to unit length (identity for a degenerate quaternion).
    #[inline]
    pub fn normalize(self) -> Quat {
        let n2 = self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w;
        if n2 > 1e-300 && n2.is_finite() {
            let s = 1.0 / sqrt(n2);
            Quat {
                x: self.x * s,
                y: self.y * s,
                z: self.z * s,
                w: self.w * s,
            }
        } else {
            Quat::IDENTITY
        }
    }

    /// Normalised linear interpolation from `self` (`t` = 0) to `o` (`t` = 1) along the
    /// shorter arc (`o` is negated when the two are more than half a turn apart as
    /// 4-vectors): what drawing between two physics steps needs. Close to slerp for the
    /// small angles of one step; the angular speed it draws is not exactly uniform for
    /// large ones.
    pub fn nlerp(self, o: Quat, t: f64) -> Quat {
        let d = self.x * o.x + self.y * o.y + self.z * o.z + self.w * o.w;
        let s = if d < 0.0 { -1.0 } else { 1.0 };
        Quat::from_array([
            self.x + (s * o.x - self.x) * t,
            self.y + (s * o.y - self.y) * t,
            self.z + (s * o.z - self.z) * t,
            self.w + (s * o.w - self.w) * t,
        ])
        .normalize()
    }

    /// The rotation matrix of this unit quaternion.
    pub fn to_mat3(self) -> Mat3 {
        let (x, y, z, w) = (self.x, self.y, self.z, self.w);
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, yy, zz) = (x * x2, y * y2, z * z2);
        let (xy, xz, yz) = (x * y2, x * z2, y * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        Mat3 {
            rows: [
                [1.0 - (yy + zz), xy - wz, xz + wy],
                [xy + wz, 1.0 - (xx + zz), yz - wx],
                [xz - wy, yz + wx, 1.0 - (xx + yy)],
            ],
        }
    }

    /// Components as `[x, y, z, w]`.
    #[inline]
    pub fn to_array(self) -> [f64; 4] {
        [self.x, self.y, self.z, self.w]
    }
    /// Quaternion from `[x, y, z, w]`.
    #[inline]
    pub fn from_array(a: [f64; 4]) -> Quat {
        Quat {
            x: a[0],
            y: a[1],
            z: a[2],
            w: a[3],
        }
    }
    /// True when every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite() && self.w.is_finite()
    }
}

impl Mul for Quat {
    type Output = Quat;
    #[inline]
    fn mul(self, o: Quat) -> Quat {
        self.mul_quat(o)
    }
}

/// A 3x3 matrix, row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat3 {
    /// `rows[r][c]`.
    pub rows: [[f64; 3]; 3],
}

impl Mat3 {
    /// The zero matrix.
    pub const ZERO: Mat3 = Mat3 {
        rows: [[0.0; 3]; 3],
    };

    /// Diagonal matrix.
    pub const fn diagonal(d: Vec3) -> Mat3 {
        Mat3 {
            rows: [[d.x, 0.0, 0.0], [0.0, d.y, 0.0], [0.0, 0.0, d.z]],
        }
    }

    /// The cross-product matrix of `v`: `skew(v) w = v x w`.
    pub const fn skew(v: Vec3) -> Mat3 {
        Mat3 {
            rows: [[0.0, -v.z, v.y], [v.z, 0.0, -v.x], [-v.y, v.x, 0.0]],
        }
    }

    /// Element-wise sum.
    pub fn add(&self, o: &Mat3) -> Mat3 {
        let mut out = *self;
        for r in 0..3 {
            for c in 0..3 {
                out.rows[r][c] += o.rows[r][c];
            }
        }
        out
    }

    /// Every element times `s`.
    pub fn scale(&self, s: f64) -> Mat3 {
        let mut out = *self;
        for row in out.rows.iter_mut() {
            for x in row.iter_mut() {
                *x *= s;
            }
        }
        out
    }

    /// Matrix times vector.
    #[inline]
    pub fn mul_vec(&self, v: Vec3) -> Vec3 {
        let r = &self.rows;
        Vec3::new(
            r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
            r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
            r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z,
        )
    }

    /// `|M| v`, each entry of the matrix taken by its magnitude: for a rotation `rot_wb`
    /// and a box's half extents `v` (body axes), the half extents of the box's world
    /// bounding box.
    #[inline]
    pub fn abs_mul_vec(&self, v: Vec3) -> Vec3 {
        let reach = |row: &[f64; 3]| row[0].abs() * v.x + row[1].abs() * v.y + row[2].abs() * v.z;
        let r = &self.rows;
        Vec3::new(reach(&r[0]), reach(&r[1]), reach(&r[2]))
    }

    /// Transpose.
    pub fn transpose(&self) -> Mat3 {
        let r = &self.rows;
        Mat3 {
            rows: [
                [r[0][0], r[1][0], r[2][0]],
                [r[0][1], r[1][1], r[2][1]],
                [r[0][2], r[1][2], r[2][2]],
            ],
        }
    }

    /// Matrix product.
    pub fn mul_mat(&self, o: &Mat3) -> Mat3 {
        let mut out = Mat3::ZERO;
        for r in 0..3 {
            for c in 0..3 {
                out.rows[r][c] = self.rows[r][0] * o.rows[0][c]
                    + self.rows[r][1] * o.rows[1][c]
                    + self.rows[r][2] * o.rows[2][c];
            }
        }
        out
    }

    /// Determinant.
    pub fn determinant(&self) -> f64 {
        let r = &self.rows;
        r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
    }

    /// Inverse, or `None` when the matrix is singular (|det| below 1e-300).
    pub fn inverse(&self) -> Option<Mat3> {
        let det = self.determinant();
        if !(det.abs() > 1e-300) || !det.is_finite() {
            return None;
        }
        let r = &self.rows;
        let inv_det = 1.0 / det;
        let cof = |a: usize, b: usize, c: usize, d: usize| r[a][b] * r[c][d] - r[a][d] * r[c][b];
        Some(Mat3 {
            rows: [
                [
                    cof(1, 1, 2, 2) * inv_det,
                    -cof(0, 1, 2, 2) * inv_det,
                    cof(0, 1, 1, 2) * inv_det,
                ],
                [
                    -cof(1, 0, 2, 2) * inv_det,
                    cof(0, 0, 2, 2) * inv_det,
                    -cof(0, 0, 1, 2) * inv_det,
                ],
                [
                    cof(1, 0, 2, 1) * inv_det,
                    -cof(0, 0, 2, 1) * inv_det,
                    cof(0, 0, 1, 1) * inv_det,
                ],
            ],
        })
    }

    /// `R M R^T`: the matrix `self` (given in a body frame) expressed in the frame that
    /// `rot` maps the body frame into.
    pub fn rotated_by(&self, rot: &Mat3) -> Mat3 {
        rot.mul_mat(self).mul_mat(&rot.transpose())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_augmented_solves_a_system_that_needs_a_row_swap_and_ignores_the_unused_rows() {
        // x = (1, -2, 3): the first pivot is 0, so a row swap is needed; the 4th row and
        // column are outside n = 3 and stay untouched by the answer. Exact: every
        // intermediate is a small integer or half.
        let mut sys = [
            [0.0, 2.0, 1.0, 9.0, -1.0],
            [1.0, 1.0, 1.0, 9.0, 2.0],
            [2.0, 1.0, -1.0, 9.0, -3.0],
            [9.0, 9.0, 9.0, 9.0, 9.0],
        ];
        let x = solve_augmented(&mut sys, 3);
        assert_eq!(x, [1.0, -2.0, 3.0, 0.0, 0.0]);
    }

    #[test]
    fn sin_cos_is_the_same_bits_as_sin_and_cos() {
        // A million angles over [-8, 8] rad (several argument reductions) plus the edges.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut angles = vec![0.0, -0.0, 1e-300, core::f64::consts::PI, -1e6];
        for _ in 0..1_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            angles.push(((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 16.0);
        }
        for a in angles {
            let (s, c) = sin_cos(a);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (sin(a).to_bits(), cos(a).to_bits()),
                "{a}"
            );
        }
    }

    #[test]
    fn quaternion_rotation_matches_its_matrix() {
        let q = Quat::from_yaw_pitch_roll(0.7, -0.3, 1.1);
        let v = Vec3::new(0.3, -1.2, 2.5);
        let a = q.rotate(v);
        let b = q.to_mat3().mul_vec(v);
        // Two algebraically equal formulas; they differ only by rounding (1e-15 relative).
        assert!((a - b).length() < 1e-12);
        assert!((q.inverse_rotate(a) - v).length() < 1e-12);
    }

    #[test]
    fn yaw_of_a_quarter_turn_maps_forward_to_left() {
        let q = Quat::from_yaw_pitch_roll(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
        // ISO 8855: positive yaw turns x (forward) toward y (left).
        assert!((q.rotate(Vec3::X) - Vec3::Y).length() < 1e-12);
    }

    #[test]
    fn at_most_length_keeps_short_vectors_and_shortens_long_ones_along_themselves() {
        let short = Vec3::new(3.0, -4.0, 12.0); // length 13
        assert_eq!(
            short.at_most_length(13.0),
            short,
            "at the bound: unchanged bits"
        );
        let long = short.at_most_length(6.5);
        // Half the length, same direction, to a few ulps of the scaling.
        assert!((long - short * 0.5).length() < 1e-14, "{long:?}");
        // Components near f64::MAX: the squared length overflows, the direction stays.
        let huge = Vec3::new(1e308, -1e308, 0.0).at_most_length(1000.0);
        let want = Vec3::new(1.0, -1.0, 0.0) * (1000.0 / 2f64.sqrt());
        assert!((huge - want).length() < 1e-9, "{huge:?}");
        // Not finite: returned as it is (the caller refuses such states).
        let nan = Vec3::new(f64::NAN, 0.0, 0.0).at_most_length(1.0);
        assert!(nan.x.is_nan() && nan.y == 0.0);
    }

    #[test]
    fn matrix_inverse_times_matrix_is_identity() {
        let m = Mat3 {
            rows: [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]],
        };
        let p = m.mul_mat(&m.inverse().unwrap());
        for r in 0..3 {
            for c in 0..3 {
                let want = if r == c { 1.0 } else { 0.0 };
                // Rounding of a well-conditioned 3x3 inverse stays near machine epsilon.
                assert!((p.rows[r][c] - want).abs() < 1e-12);
            }
        }
    }
}
