//! The infinite-plate (surface) spline of Harder & Desmarais, "Interpolation using surface
//! splines", J. Aircraft 9(2) (1972) 189-191: the small deflection of an infinite plate bent by
//! point forces `F_i` at the grids `(x_i, y_i)`,
//!
//! `w(x, y) = a0 + a1 x + a2 y + Σ F_i r_i² ln r_i²`, `r_i² = (x − x_i)² + (y − y_i)²`,
//!
//! with the equilibrium conditions `Σ F_i = Σ x_i F_i = Σ y_i F_i = 0`, passes through the given
//! deflections `w_i` (the `N + 3` linear equations solved here once, for every mode at once).
//! It is the thin-plate spline of Duchon (1976), the minimum of the bending energy
//! `∫ (w_xx² + 2 w_xy² + w_yy²) dA` among all interpolants, so it reproduces any linear field
//! (a rigid heave or pitch) exactly; its slope `∂w/∂x = a1 + Σ 2 F_i (x − x_i)(ln r_i² + 1)` is
//! what piston theory needs (Eq 6-7). Nastran's SPLINE1 is this spline.
//!
//! The interpolant does not depend on the length unit (a change of scale adds `Σ F_i r_i²`
//! times a constant, which the equilibrium conditions make a constant, absorbed by `a0`): the
//! system is solved in coordinates scaled by the grids' extent, for its conditioning.

use faer::Mat;
use faer::linalg::solvers::Solve;

/// Largest number of spline grids: the dense `(N + 3)²` system (a fin mesh of the size the
/// dense FE solves, `crate::limits::MAX_MESH_ELEMENTS`, has about 1100 nodes).
pub const MAX_SPLINE_GRIDS: usize = 4000;

/// Why a set of grids cannot carry a spline.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    #[error("a surface spline needs at least 3 grids not on one line, got {0} grids")]
    TooFewGrids(usize),
    #[error(
        "{0} spline grids exceed the limit of {MAX_SPLINE_GRIDS} (the spline is a dense system)"
    )]
    TooManyGrids(usize),
    #[error("spline grids {0} and {1} (0-based) are at the same point ({2} m, {3} m)")]
    Coincident(usize, usize, f64, f64),
    #[error(
        "the spline grids lie on one line: a surface spline needs grids spread over the surface"
    )]
    Collinear,
    #[error("a grid coordinate or deflection is not finite")]
    NotFinite,
    #[error("the spline system is singular (relative residual {0:e})")]
    Singular(f64),
}

/// `r² ln r²` and its x derivative `2 (x − x_i)(ln r² + 1)` (both 0 at r = 0).
#[inline]
fn kernel(dx: f64, dy: f64) -> (f64, f64) {
    let r2 = dx * dx + dy * dy;
    if r2 == 0.0 {
        (0.0, 0.0)
    } else {
        let l = r2.ln();
        (r2 * l, 2.0 * dx * (l + 1.0))
    }
}

/// A surface spline through the grids, fitted to any number of fields (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceSpline {
    /// Grids in scaled coordinates `(p − centre) / scale`.
    grids: Vec<[f64; 2]>,
    centre: [f64; 2],
    scale: f64,
    /// `F_i` (rows 0..N) and `a0, a1, a2` (rows N..N+3) of each field, in scaled coordinates.
    coefficients: Mat<f64>,
}

impl SurfaceSpline {
    /// The spline through `values` (`N × n_fields`: the deflection of field j at grid i) at the
    /// grids `points` (m).
    pub fn fit(points: &[[f64; 2]], values: &Mat<f64>) -> Result<Self, SplineError> {
        let n = points.len();
        if n < 3 {
            return Err(SplineError::TooFewGrids(n));
        }
        if n > MAX_SPLINE_GRIDS {
            return Err(SplineError::TooManyGrids(n));
        }
        debug_assert_eq!(values.nrows(), n);
        if points.iter().flatten().any(|v| !v.is_finite())
            || (0..values.ncols()).any(|j| (0..n).any(|i| !values[(i, j)].is_finite()))
        {
            return Err(SplineError::NotFinite);
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let scale = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if scale <= 0.0 {
            return Err(SplineError::Collinear);
        }
        let grids: Vec<[f64; 2]> = points
            .iter()
            .map(|p| [(p[0] - centre[0]) / scale, (p[1] - centre[1]) / scale])
            .collect();
        // Coincident grids make two equal rows; grids on one line make P rank-deficient.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| grids[a][0].total_cmp(&grids[b][0]));
        const SAME: f64 = 1e-9;
        for (k, &a) in order.iter().enumerate() {
            for &b in &order[k + 1..] {
                if grids[b][0] - grids[a][0] > SAME {
                    break;
                }
                if (grids[b][1] - grids[a][1]).abs() <= SAME {
                    let (i, j) = (a.min(b), a.max(b));
                    return Err(SplineError::Coincident(i, j, points[i][0], points[i][1]));
                }
            }
        }
        // Spread across the best-fit line: the smallest singular value of the centred grids.
        let mean = grids
            .iter()
            .fold([0.0; 2], |m, g| [m[0] + g[0], m[1] + g[1]]);
        let mean = [mean[0] / n as f64, mean[1] / n as f64];
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for g in &grids {
            let (dx, dy) = (g[0] - mean[0], g[1] - mean[1]);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
        let tr = sxx + syy;
        let det = sxx * syy - sxy * sxy;
        let small = 0.5 * tr - (0.25 * tr * tr - det).max(0.0).sqrt();
        if small <= 1e-12 * tr {
            return Err(SplineError::Collinear);
        }
        let size = n + 3;
        let mut s = Mat::<f64>::zeros(size, size);
        for i in 0..n {
            for j in 0..n {
                s[(i, j)] = kernel(grids[i][0] - grids[j][0], grids[i][1] - grids[j][1]).0;
            }
            let row = [1.0, grids[i][0], grids[i][1]];
            for k in 0..3 {
                s[(i, n + k)] = row[k];
                s[(n + k, i)] = row[k];
            }
        }
        let mut rhs = Mat::<f64>::zeros(size, values.ncols());
        for j in 0..values.ncols() {
            for i in 0..n {
                rhs[(i, j)] = values[(i, j)];
            }
        }
        let coefficients = s.full_piv_lu().solve(&rhs);
        let residual = (&s * &coefficients - &rhs).norm_max();
        let reference = rhs.norm_max().max(f64::MIN_POSITIVE);
        let relative = residual / reference;
        if !relative.is_finite() || relative > 1e-9 {
            return Err(SplineError::Singular(relative));
        }
        Ok(Self {
            grids,
            centre,
            scale,
            coefficients,
        })
    }

    /// Number of fields.
    pub fn n_fields(&self) -> usize {
        self.coefficients.ncols()
    }

    /// Deflection `w[j]` and slope `∂w/∂x` `slope[j]` of every field at (x, y) (m).
    pub fn eval(&self, x_m: f64, y_m: f64, w: &mut [f64], slope: &mut [f64]) {
        let n = self.grids.len();
        let m = self.n_fields();
        let (x, y) = (
            (x_m - self.centre[0]) / self.scale,
            (y_m - self.centre[1]) / self.scale,
        );
        let c = &self.coefficients;
        for j in 0..m {
            w[j] = c[(n, j)] + c[(n + 1, j)] * x + c[(n + 2, j)] * y;
            slope[j] = c[(n + 1, j)];
        }
        for (i, g) in self.grids.iter().enumerate() {
            let (phi, dphi) = kernel(x - g[0], y - g[1]);
            for j in 0..m {
                w[j] += c[(i, j)] * phi;
                slope[j] += c[(i, j)] * dphi;
            }
        }
        // d/dx_m = (1 / scale) d/dx.
        for s in &mut slope[..m] {
            *s /= self.scale;
        }
    }
}

/// Mode shapes carried from a structure's grids to any point of the lifting surface by a
/// surface spline of each mode's grid deflections (a [`crate::structure::modal::ModeShapeField`]).
/// The planform point (x, y) of the aerodynamics is the grid point `(x + offset_x, y + offset_y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineModeShapes {
    spline: SurfaceSpline,
    offset_m: [f64; 2],
}

impl SplineModeShapes {
    /// `w` is `N × n_modes` (the deflection of mode j at grid i); `offset_m` the grid
    /// coordinates of the planform's origin.
    pub fn new(points: &[[f64; 2]], w: &Mat<f64>, offset_m: [f64; 2]) -> Result<Self, SplineError> {
        Ok(Self {
            spline: SurfaceSpline::fit(points, w)?,
            offset_m,
        })
    }

    /// The spline.
    pub fn spline(&self) -> &SurfaceSpline {
        &self.spline
    }
}

impl crate::structure::modal::ModeShapeField for SplineModeShapes {
    fn n_modes(&self) -> usize {
        self.spline.n_fields()
    }

    fn eval(&self, x_m: f64, y_m: f64, w: &mut [f64], slope: &mut [f64]) {
        self.spline
            .eval(x_m + self.offset_m[0], y_m + self.offset_m[1], w, slope);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scattered, non-grid set of points in a 0.1 × 0.08 m rectangle.
    fn scattered(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let t = k as f64;
                [
                    0.1 * (0.5 + 0.5 * (1.7 * t).sin()).fract().abs(),
                    0.08 * (0.37 * t + 0.1).fract(),
                ]
            })
            .collect()
    }

    fn grid(nx: usize, ny: usize, a: f64, b: f64) -> Vec<[f64; 2]> {
        let mut p = Vec::new();
        for i in 0..=ny {
            for j in 0..=nx {
                p.push([a * j as f64 / nx as f64, b * i as f64 / ny as f64]);
            }
        }
        p
    }

    /// Harder & Desmarais (1972): the polynomial part `a0 + a1 x + a2 y` is in the spline, so a
    /// linear field (rigid heave, pitch about any axis, roll) is reproduced exactly, with zero
    /// forces, anywhere (inside the grids and outside), slope included.
    #[test]
    fn linear_and_rigid_fields_are_reproduced_exactly() {
        let pts = scattered(40);
        let fields = [(0.003, 0.0, 0.0), (0.0, -1.0, 0.0), (0.01, 0.4, -0.7)];
        let values = Mat::<f64>::from_fn(pts.len(), fields.len(), |i, j| {
            let (a, b, c) = fields[j];
            a + b * (pts[i][0] - 0.025) + c * pts[i][1]
        });
        let s = SurfaceSpline::fit(&pts, &values).unwrap();
        let (mut w, mut sl) = ([0.0; 3], [0.0; 3]);
        for (x, y) in [(0.03, 0.02), (0.0, 0.0), (0.1, 0.08), (0.15, -0.02)] {
            s.eval(x, y, &mut w, &mut sl);
            for (j, &(a, b, c)) in fields.iter().enumerate() {
                let want = a + b * (x - 0.025) + c * y;
                assert!(
                    (w[j] - want).abs() < 1e-13,
                    "{j} at ({x}, {y}): {} vs {want}",
                    w[j]
                );
                assert!((sl[j] - b).abs() < 1e-11, "{j}: slope {} vs {b}", sl[j]);
            }
        }
    }

    /// Interpolation: the spline passes through every grid value.
    #[test]
    fn spline_passes_through_the_grid_values() {
        let pts = scattered(30);
        let values = Mat::<f64>::from_fn(pts.len(), 1, |i, _| {
            (20.0 * pts[i][0]).sin() * (15.0 * pts[i][1]).cos()
        });
        let s = SurfaceSpline::fit(&pts, &values).unwrap();
        let (mut w, mut sl) = ([0.0], [0.0]);
        for (i, p) in pts.iter().enumerate() {
            s.eval(p[0], p[1], &mut w, &mut sl);
            assert!((w[0] - values[(i, 0)]).abs() < 1e-12, "grid {i}");
        }
    }

    /// Convergence on a smooth field (a plate bending shape): the interior error of the value
    /// and of the slope falls as the grid is refined. For the thin-plate spline the error bound is
    /// O(h) in the native-space norm (Wendland, "Scattered Data Approximation", 2005, Thm 11.17)
    /// and the observed interior rate on smooth fields is about h²; we require the value error
    /// to fall by more than 3 and the slope error by more than 1.8 per halving of h.
    #[test]
    fn spline_converges_on_a_smooth_field() {
        let (a, b) = (0.1, 0.08);
        let f =
            |x: f64, y: f64| (1.3 * x / a).sin() * (y / b).powi(2) + 0.2 * (2.0 * x / a) * (y / b);
        let fx =
            |x: f64, y: f64| 1.3 / a * (1.3 * x / a).cos() * (y / b).powi(2) + 0.4 / a * (y / b);
        let mut errors = Vec::new();
        for n in [4, 8, 16] {
            let pts = grid(n, n, a, b);
            let values = Mat::<f64>::from_fn(pts.len(), 1, |i, _| f(pts[i][0], pts[i][1]));
            let s = SurfaceSpline::fit(&pts, &values).unwrap();
            let (mut ew, mut es) = (0.0f64, 0.0f64);
            let (mut w, mut sl) = ([0.0], [0.0]);
            for i in 1..10 {
                for j in 1..10 {
                    let (x, y) = (a * (0.25 + 0.05 * j as f64), b * (0.25 + 0.05 * i as f64));
                    s.eval(x, y, &mut w, &mut sl);
                    ew = ew.max((w[0] - f(x, y)).abs());
                    es = es.max((sl[0] - fx(x, y)).abs());
                }
            }
            errors.push((ew, es));
        }
        eprintln!("spline errors (w, dw/dx) on 4, 8, 16 divisions: {errors:?}");
        for k in 1..errors.len() {
            assert!(errors[k - 1].0 / errors[k].0 > 3.0, "{errors:?}");
            assert!(errors[k - 1].1 / errors[k].1 > 1.8, "{errors:?}");
        }
        assert!(errors[2].0 < 1e-4 && errors[2].1 < 1e-2 / a, "{errors:?}");
    }

    /// The spline does not depend on the length unit (module doc): the same grids in mm give
    /// the same field in mm.
    #[test]
    fn spline_is_independent_of_the_length_unit() {
        let pts = scattered(25);
        let values = Mat::<f64>::from_fn(pts.len(), 1, |i, _| (30.0 * pts[i][0] * pts[i][1]).sin());
        let s = SurfaceSpline::fit(&pts, &values).unwrap();
        let mm: Vec<[f64; 2]> = pts.iter().map(|p| [1e3 * p[0], 1e3 * p[1]]).collect();
        let s_mm = SurfaceSpline::fit(&mm, &values).unwrap();
        let (mut w, mut sl, mut w2, mut sl2) = ([0.0], [0.0], [0.0], [0.0]);
        s.eval(0.041, 0.033, &mut w, &mut sl);
        s_mm.eval(41.0, 33.0, &mut w2, &mut sl2);
        assert!((w[0] - w2[0]).abs() < 1e-12 && (sl[0] - 1e3 * sl2[0]).abs() < 1e-9);
    }

    /// Degenerate grid sets are refused, not solved.
    #[test]
    fn coincident_collinear_and_too_few_grids_are_errors() {
        let v = |n| Mat::<f64>::zeros(n, 1);
        assert_eq!(
            SurfaceSpline::fit(&[[0.0, 0.0], [1.0, 0.0]], &v(2)),
            Err(SplineError::TooFewGrids(2))
        );
        let line = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]];
        assert_eq!(
            SurfaceSpline::fit(&line, &v(4)),
            Err(SplineError::Collinear)
        );
        let dup = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]];
        assert!(matches!(
            SurfaceSpline::fit(&dup, &v(4)),
            Err(SplineError::Coincident(1, 3, ..))
        ));
    }
}
