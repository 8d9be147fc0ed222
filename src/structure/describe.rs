//! Mode-shape heuristics on structured plate meshes: names for elastic modes and the
//! mesh-resolution check.
//!
//! All work on the nodal deflections `w` of one mode; values below 1e-3 of the mode's
//! largest |w| are treated as zero (they are noise on a nodal line).
//!
//! * **Fin shape class** ([`fin_shape_class`]): at each spanwise row of nodes fit
//!   `w ≈ a + b (x − x̄)` by least squares. The mode's mean-square *bending* part is the mean of
//!   `a²`, its *torsion* part the mean of `b² var(x)`, its *chordwise* part the mean squared
//!   residual. The largest part names the class. Callers number classes in frequency order
//!   ("first bending", "second bending", "first torsion", "first chordwise bending").
//! * **Plate half-waves** ([`plate_half_waves`]): sign changes + 1 along the node row and the
//!   node column through the node of largest |w|: "(m, n)" with m along x, n along y.
//!   Modes of equal frequency (the (1, 2)/(2, 1) pair of a square plate) come out of the solver
//!   as arbitrary combinations; their counts describe the combination (a diagonal nodal line
//!   reads as (2, 2)).
//! * **Resolution** ([`check_resolution`]): the largest number of sign changes (nodal lines
//!   crossed) along any row (x) or column (y) of nodes must not exceed half the number of
//!   elements in that direction, i.e. about two elements per half-wave; otherwise
//!   [`StructureError::MeshTooCoarse`].

use crate::structure::error::StructureError;
use crate::structure::mesh::QuadMesh;

const ZERO_FRACTION: f64 = 1e-3;

/// What a fin mode mostly is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinShapeClass {
    Bending,
    Torsion,
    ChordwiseBending,
}

impl FinShapeClass {
    /// Noun used in mode names.
    pub fn noun(self) -> &'static str {
        match self {
            FinShapeClass::Bending => "bending",
            FinShapeClass::Torsion => "torsion",
            FinShapeClass::ChordwiseBending => "chordwise bending",
        }
    }
}

fn max_abs(w: &[f64]) -> f64 {
    w.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Sign changes in a sequence, ignoring values with |v| ≤ `zero`.
pub fn sign_changes(values: impl Iterator<Item = f64>, zero: f64) -> usize {
    let mut last = 0.0f64;
    let mut count = 0;
    for v in values.filter(|v| v.abs() > zero) {
        if last != 0.0 && v.signum() != last.signum() {
            count += 1;
        }
        last = v;
    }
    count
}

/// Largest number of sign changes along rows (x) and along columns (y).
pub fn nodal_line_counts(mesh: &QuadMesh, w: &[f64]) -> (usize, usize) {
    let zero = ZERO_FRACTION * max_abs(w);
    let along_x = (0..=mesh.n_y)
        .map(|i| sign_changes((0..=mesh.n_x).map(|j| w[mesh.node_index(i, j)]), zero))
        .max()
        .unwrap_or(0);
    let along_y = (0..=mesh.n_x)
        .map(|j| sign_changes((0..=mesh.n_y).map(|i| w[mesh.node_index(i, j)]), zero))
        .max()
        .unwrap_or(0);
    (along_x, along_y)
}

/// Error when mode `mode_number` has fewer than about two elements per half-wave.
pub fn check_resolution(
    mode_number: usize,
    mesh: &QuadMesh,
    w: &[f64],
) -> Result<(), StructureError> {
    let (sx, sy) = nodal_line_counts(mesh, w);
    for (lines, elements, direction) in [(sx, mesh.n_x, "x"), (sy, mesh.n_y, "y")] {
        if 2 * lines > elements {
            return Err(StructureError::MeshTooCoarse {
                mode: mode_number,
                direction,
                nodal_lines: lines,
                elements,
            });
        }
    }
    Ok(())
}

/// Bending / torsion / chordwise-bending class of a fin mode (rows of nodes are spanwise
/// stations, see the module doc).
pub fn fin_shape_class(mesh: &QuadMesh, w: &[f64]) -> FinShapeClass {
    let nc = mesh.n_x + 1;
    let (mut bend, mut tors, mut chord) = (0.0, 0.0, 0.0);
    for i in 0..=mesh.n_y {
        let idx = |j: usize| mesh.node_index(i, j);
        let xbar = (0..nc).map(|j| mesh.nodes[idx(j)][0]).sum::<f64>() / nc as f64;
        let a = (0..nc).map(|j| w[idx(j)]).sum::<f64>() / nc as f64;
        let var = (0..nc)
            .map(|j| (mesh.nodes[idx(j)][0] - xbar).powi(2))
            .sum::<f64>()
            / nc as f64;
        let b = (0..nc)
            .map(|j| (mesh.nodes[idx(j)][0] - xbar) * w[idx(j)])
            .sum::<f64>()
            / (nc as f64 * var);
        let resid = (0..nc)
            .map(|j| (w[idx(j)] - a - b * (mesh.nodes[idx(j)][0] - xbar)).powi(2))
            .sum::<f64>()
            / nc as f64;
        bend += a * a;
        tors += b * b * var;
        chord += resid;
    }
    if bend >= tors && bend >= chord {
        FinShapeClass::Bending
    } else if tors >= chord {
        FinShapeClass::Torsion
    } else {
        FinShapeClass::ChordwiseBending
    }
}

/// Half-wave counts `(m along x, n along y)` through the node of largest |w|.
pub fn plate_half_waves(mesh: &QuadMesh, w: &[f64]) -> (usize, usize) {
    let zero = ZERO_FRACTION * max_abs(w);
    let peak = (0..w.len())
        .max_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
        .unwrap_or(0);
    let (pi, pj) = (peak / (mesh.n_x + 1), peak % (mesh.n_x + 1));
    let m = sign_changes((0..=mesh.n_x).map(|j| w[mesh.node_index(pi, j)]), zero) + 1;
    let n = sign_changes((0..=mesh.n_y).map(|i| w[mesh.node_index(i, pj)]), zero) + 1;
    (m, n)
}

/// Relative frequency difference below which two modes are one degenerate pair.
const DEGENERATE_FRACTION: f64 = 1e-4;

/// How far the nodal field `w` is from a product `f(x) g(y)`: `1 − σ₁² / ‖W‖²` of the matrix
/// `W` of nodal values (rows along y, columns along x), 0 for a separable shape. `σ₁` by power
/// iteration on `WᵀW` from a fixed start (deterministic).
fn non_separable_part(mesh: &QuadMesh, w: &[f64]) -> f64 {
    let (rows, cols) = (mesh.n_y + 1, mesh.n_x + 1);
    let at = |i: usize, j: usize| w[mesh.node_index(i, j)];
    let total: f64 = w.iter().map(|v| v * v).sum();
    if total == 0.0 {
        return 0.0;
    }
    // A start with no symmetry (a symmetric one is orthogonal to antisymmetric shapes).
    let mut v: Vec<f64> = (0..cols)
        .map(|j| 1.0 + (j as f64 * 0.754_877_666_246_692_7).fract())
        .collect();
    let mut sigma2 = 0.0;
    for _ in 0..50 {
        let u: Vec<f64> = (0..rows)
            .map(|i| (0..cols).map(|j| at(i, j) * v[j]).sum())
            .collect();
        let next: Vec<f64> = (0..cols)
            .map(|j| (0..rows).map(|i| at(i, j) * u[i]).sum())
            .collect();
        let norm = next.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        let vv: f64 = v.iter().map(|x| x * x).sum();
        // Rayleigh quotient of WᵀW: σ₁² from below.
        sigma2 = u.iter().map(|x| x * x).sum::<f64>() / vv;
        v = next.iter().map(|x| x / norm).collect();
    }
    (1.0 - sigma2 / total).max(0.0)
}

/// "plate mode (m, n)" names of plate modes, from their shapes. A degenerate pair (equal
/// frequencies to [`DEGENERATE_FRACTION`], like the (1, 3) and (3, 1) modes of a square plate)
/// comes out of the solver as arbitrary combinations of the two shapes, which the half-wave
/// count through the peak reads wrongly (both "(3, 3)"). For such a pair the combination
/// `cos θ a + sin θ b` closest to a separable shape `f(x) g(y)` (and its orthogonal partner) is
/// found over θ, and each mode is named after the pure shape it is closer to. The modes
/// themselves are not changed. `None` entries (rigid modes) are named "rigid".
pub fn plate_mode_names(
    mesh: &QuadMesh,
    shapes: &[Option<Vec<f64>>],
    omega: &[f64],
) -> Vec<String> {
    let label = |w: &[f64]| {
        let (m, n) = plate_half_waves(mesh, w);
        format!("plate mode ({m}, {n})")
    };
    let mut names: Vec<String> = shapes
        .iter()
        .map(|s| s.as_deref().map_or_else(|| "rigid".to_string(), label))
        .collect();
    let mut j = 0;
    while j + 1 < shapes.len() {
        let (Some(a), Some(b)) = (&shapes[j], &shapes[j + 1]) else {
            j += 1;
            continue;
        };
        let pair = (omega[j + 1] - omega[j]).abs() <= DEGENERATE_FRACTION * omega[j].abs();
        let triple = j + 2 < shapes.len()
            && (omega[j + 2] - omega[j + 1]).abs() <= DEGENERATE_FRACTION * omega[j + 1].abs();
        if !pair || triple {
            j += 1;
            continue;
        }
        let unit = |w: &[f64]| {
            let n = w
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE);
            w.iter().map(|v| v / n).collect::<Vec<f64>>()
        };
        let (a, b) = (unit(a), unit(b));
        let mix = |t: f64| -> Vec<f64> {
            a.iter()
                .zip(&b)
                .map(|(x, y)| t.cos() * x + t.sin() * y)
                .collect()
        };
        const STEPS: usize = 360;
        let theta = (0..STEPS)
            .map(|s| std::f64::consts::PI * s as f64 / STEPS as f64)
            .map(|t| (t, non_separable_part(mesh, &mix(t))))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map_or(0.0, |(t, _)| t);
        let (first, second) = (
            label(&mix(theta)),
            label(&mix(theta + std::f64::consts::FRAC_PI_2)),
        );
        if theta.cos().abs() >= theta.sin().abs() {
            names[j] = first;
            names[j + 1] = second;
        } else {
            names[j] = second;
            names[j + 1] = first;
        }
        j += 2;
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh() -> QuadMesh {
        QuadMesh::structured(6, 8, |u, v| [0.1 * u, 0.2 * v]).unwrap()
    }

    fn field(mesh: &QuadMesh, f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        mesh.nodes.iter().map(|&[x, y]| f(x, y)).collect()
    }

    /// Analytic shapes are classified as what they are: a cantilever bending shape y², a
    /// twist y (x − 0.05) and a chordwise camber (x − 0.05)² − c²/12.
    #[test]
    fn analytic_fin_shapes_are_classified() {
        let m = mesh();
        assert_eq!(
            fin_shape_class(&m, &field(&m, |_, y| y * y)),
            FinShapeClass::Bending
        );
        assert_eq!(
            fin_shape_class(&m, &field(&m, |x, y| y * (x - 0.05))),
            FinShapeClass::Torsion
        );
        assert_eq!(
            fin_shape_class(
                &m,
                &field(&m, |x, y| y * ((x - 0.05).powi(2) - 0.01 / 12.0))
            ),
            FinShapeClass::ChordwiseBending
        );
    }

    /// sin(2πx/a) sin(3πy/b) has (2, 3) half-waves; 5 half-waves along 6 elements is too coarse.
    #[test]
    fn half_waves_and_resolution_check() {
        let m = mesh();
        let pi = std::f64::consts::PI;
        let w = field(&m, |x, y| {
            (2.0 * pi * x / 0.1).sin() * (3.0 * pi * y / 0.2).sin()
        });
        assert_eq!(plate_half_waves(&m, &w), (2, 3));
        assert!(non_separable_part(&m, &w) < 1e-12);
        assert!(check_resolution(1, &m, &w).is_ok());
        let fine = field(&m, |x, _| (5.0 * pi * x / 0.1).sin());
        assert!(matches!(
            check_resolution(3, &m, &fine),
            Err(StructureError::MeshTooCoarse {
                mode: 3,
                direction: "x",
                ..
            })
        ));
    }

    /// The degenerate (1, 3)/(3, 1) pair of a square simply supported plate, given as the two
    /// 45° combinations (both read "(3, 3)" through their peak), is named (1, 3) and (3, 1);
    /// a lone mode keeps its half-wave count.
    #[test]
    fn a_degenerate_pair_is_named_from_its_pure_shapes() {
        let m = QuadMesh::structured(16, 16, |u, v| [0.3 * u, 0.3 * v]).unwrap();
        let pi = std::f64::consts::PI;
        let s = |p: f64, q: f64| {
            field(&m, move |x, y| {
                (p * pi * x / 0.3).sin() * (q * pi * y / 0.3).sin()
            })
        };
        let (a, b) = (s(1.0, 3.0), s(3.0, 1.0));
        let plus: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + y).collect();
        let minus: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        assert_eq!(plate_half_waves(&m, &plus), (3, 3));
        let omega = [1.0, 2.0, 2.0 * (1.0 + 1e-9)];
        let names = plate_mode_names(&m, &[None, Some(plus), Some(minus)], &omega);
        assert_eq!(names[0], "rigid");
        let mut pair = [names[1].clone(), names[2].clone()];
        pair.sort();
        assert_eq!(pair, ["plate mode (1, 3)", "plate mode (3, 1)"]);
        // Not degenerate: each is named through its own peak.
        let lone = plate_mode_names(&m, &[Some(s(2.0, 1.0)), Some(s(1.0, 2.0))], &[1.0, 1.1]);
        assert_eq!(lone, ["plate mode (2, 1)", "plate mode (1, 2)"]);
    }
}
