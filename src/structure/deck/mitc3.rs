//! MITC3 plate element: the three-node Mindlin–Reissner triangle of the MITC family of the
//! fin's MITC4 quad ([`crate::structure::fem::mitc4`]), for a deck's `CTRIA3`.
//!
//! Lee & Bathe, "Development of MITC isotropic triangular shell finite elements", Computers &
//! Structures 82 (2004) 945-962, §3 (the MITC3 element, plate form). Linear `w`, `βx`, `βy`;
//! the covariant transverse shear strains are tied at the edge midpoints,
//! `ẽ_rt = e_rt⁽¹⁾ + c s`, `ẽ_st = e_st⁽²⁾ − c r`, `c = e_rt⁽³⁾ − e_rt⁽¹⁾ − e_st⁽³⁾ + e_st⁽²⁾`, with
//! the tying points (1) `(r, s) = (½, 0)`, (2) `(0, ½)`, (3) `(½, ½)`: the tangential shear of
//! each edge is constant, that of the interpolated field at the edge's midpoint, so the
//! element is spatially isotropic (its matrices do not depend on which node is first).
//!
//! Linear rotations with a constant tangential shear per edge impose, in the thin limit, about
//! as many Kirchhoff constraints as the mesh has freedoms: the plain MITC3 locks on thin plates
//! (100 % too stiff in the first mode of a simply supported square of h/a = 0.01 on 4 × 4
//! squares, 2 % on 16 × 16, measured). The shear term is therefore stabilized as for the
//! low-order Reissner–Mindlin elements of Pitkäranta (1988, Numer. Math. 53) and Lyly,
//! Stenberg & Vihinen (1993, Comput. Methods Appl. Mech. Engrg. 110): the shear stiffness
//! `k G h` becomes `k G h · h² / (h² + α h_K²)`, `h_K` the element's longest edge and
//! `α` = [`SHEAR_STABILIZATION`]. It vanishes as the mesh is refined (the element converges to
//! the Mindlin plate) and leaves the constant-curvature and rigid-body states, which carry no
//! shear, exact.
//!
//! The conventions are the MITC4's: DOFs `(w, βx, βy)` node by node, `βx = ∂w/∂x` in the
//! Kirchhoff limit, shear strains `γ = ∇w − β`, curvatures `(∂βx/∂x, ∂βy/∂y, ∂βx/∂y + ∂βy/∂x)`,
//! bending `D_b`, shear `k G h` with `k = 5/6`, consistent mass with the rotary inertia
//! `ρ h³/12`. Node order counter-clockwise: natural coordinates (0, 0), (1, 0), (0, 1). The
//! bending strains are constant (one-point rule, exact); the assumed shear is linear, its
//! energy integrated by the three-point rule at (1/6, 1/6), (2/3, 1/6), (1/6, 2/3) (exact for
//! quadratics); the mass `∫ hᵢ hⱼ dA = A (1 + δᵢⱼ) / 12` exactly.

use crate::structure::error::StructureError;
use crate::structure::fem::mitc4::{PlateSection, SHEAR_CORRECTION};

/// The shear stabilization α of `k G h · h² / (h² + α h_K²)`, `h_K` the longest edge (see the
/// module doc): 0.1, chosen by the convergence study of `structure::deck::tests` (on Leissa's
/// simply supported square, h/a = 0.01, 0.2 and 0.4 over-soften the coarse meshes; 0, the
/// plain MITC3, is 100 % too stiff on 4 × 4 and 2-7 % on 16 × 16).
pub const SHEAR_STABILIZATION: f64 = 0.1;

/// 9 × 9 element stiffness and mass, DOF order `(w, βx, βy)` node by node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mitc3Matrices {
    pub stiffness: [[f64; 9]; 9],
    pub mass: [[f64; 9]; 9],
}

/// Linear shape functions at (r, s).
fn shape(r: f64, s: f64) -> [f64; 3] {
    [1.0 - r - s, r, s]
}

const D_R: [f64; 3] = [-1.0, 1.0, 0.0];
const D_S: [f64; 3] = [-1.0, 0.0, 1.0];

/// Covariant shear rows `(e_rt, e_st)` of the interpolated fields at (r, s); `j` is the
/// constant Jacobian `[[x_r, y_r], [x_s, y_s]]`.
fn covariant_shear_rows(j: &[[f64; 2]; 2], r: f64, s: f64) -> ([f64; 9], [f64; 9]) {
    let h = shape(r, s);
    let mut e_rt = [0.0; 9];
    let mut e_st = [0.0; 9];
    for i in 0..3 {
        e_rt[3 * i] = D_R[i];
        e_rt[3 * i + 1] = -h[i] * j[0][0];
        e_rt[3 * i + 2] = -h[i] * j[0][1];
        e_st[3 * i] = D_S[i];
        e_st[3 * i + 1] = -h[i] * j[1][0];
        e_st[3 * i + 2] = -h[i] * j[1][1];
    }
    (e_rt, e_st)
}

/// Stiffness and consistent mass of one MITC3 element with node coordinates `xy` (m,
/// counter-clockwise). `element` only labels the error of an inverted or collapsed triangle.
pub fn mitc3_matrices(
    xy: &[[f64; 2]; 3],
    section: &PlateSection,
    element: usize,
) -> Result<Mitc3Matrices, StructureError> {
    let j = [
        [xy[1][0] - xy[0][0], xy[1][1] - xy[0][1]],
        [xy[2][0] - xy[0][0], xy[2][1] - xy[0][1]],
    ];
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if det.is_nan() || det <= 0.0 {
        return Err(StructureError::DegenerateElement {
            element,
            det_j_m2: det,
        });
    }
    let area = 0.5 * det;
    let jinv = [
        [j[1][1] / det, -j[0][1] / det],
        [-j[1][0] / det, j[0][0] / det],
    ];
    let d = section.flexural_rigidity_nm();
    let nu = section.poisson_ratio;
    let db = [
        [d, nu * d, 0.0],
        [nu * d, d, 0.0],
        [0.0, 0.0, 0.5 * (1.0 - nu) * d],
    ];
    let shear_modulus = section.young_pa / (2.0 * (1.0 + nu));
    let h = section.thickness_m;
    let edge2 = (0..3)
        .map(|i| {
            let (p, q) = (xy[i], xy[(i + 1) % 3]);
            (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
        })
        .fold(0.0f64, f64::max);
    let ds = SHEAR_CORRECTION * shear_modulus * h * h * h / (h * h + SHEAR_STABILIZATION * edge2);
    let rho_h = section.density_kg_m3 * section.thickness_m;
    let rho_i = section.density_kg_m3 * section.thickness_m.powi(3) / 12.0;

    let mut k = [[0.0; 9]; 9];
    // Bending: constant curvatures.
    let mut bb = [[0.0; 9]; 3];
    for i in 0..3 {
        let nx = jinv[0][0] * D_R[i] + jinv[0][1] * D_S[i];
        let ny = jinv[1][0] * D_R[i] + jinv[1][1] * D_S[i];
        bb[0][3 * i + 1] = nx;
        bb[1][3 * i + 2] = ny;
        bb[2][3 * i + 1] = ny;
        bb[2][3 * i + 2] = nx;
    }
    for a in 0..9 {
        for b in 0..9 {
            let mut e = 0.0;
            for p in 0..3 {
                for q in 0..3 {
                    e += bb[p][a] * db[p][q] * bb[q][b];
                }
            }
            k[a][b] += e * area;
        }
    }
    // Assumed transverse shear.
    let (e_rt1, _) = covariant_shear_rows(&j, 0.5, 0.0);
    let (_, e_st2) = covariant_shear_rows(&j, 0.0, 0.5);
    let (e_rt3, e_st3) = covariant_shear_rows(&j, 0.5, 0.5);
    let c: [f64; 9] = std::array::from_fn(|a| e_rt3[a] - e_rt1[a] - e_st3[a] + e_st2[a]);
    for [r, s] in [
        [1.0 / 6.0, 1.0 / 6.0],
        [2.0 / 3.0, 1.0 / 6.0],
        [1.0 / 6.0, 2.0 / 3.0],
    ] {
        let mut bs = [[0.0; 9]; 2];
        for a in 0..9 {
            let t_r = e_rt1[a] + c[a] * s;
            let t_s = e_st2[a] - c[a] * r;
            bs[0][a] = jinv[0][0] * t_r + jinv[0][1] * t_s;
            bs[1][a] = jinv[1][0] * t_r + jinv[1][1] * t_s;
        }
        let w = area / 3.0;
        for a in 0..9 {
            for b in 0..9 {
                k[a][b] += ds * (bs[0][a] * bs[0][b] + bs[1][a] * bs[1][b]) * w;
            }
        }
    }
    // Consistent mass.
    let mut m = [[0.0; 9]; 9];
    for p in 0..3 {
        for q in 0..3 {
            let nn = area * if p == q { 2.0 } else { 1.0 } / 12.0;
            m[3 * p][3 * q] = rho_h * nn;
            m[3 * p + 1][3 * q + 1] = rho_i * nn;
            m[3 * p + 2][3 * q + 2] = rho_i * nn;
        }
    }
    Ok(Mitc3Matrices {
        stiffness: k,
        mass: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aluminium(h: f64) -> PlateSection {
        PlateSection {
            young_pa: 71e9,
            poisson_ratio: 0.33,
            density_kg_m3: 2800.0,
            thickness_m: h,
        }
    }

    const TRI: [[f64; 2]; 3] = [[0.01, 0.02], [0.13, 0.04], [0.05, 0.11]];

    fn energy(k: &[[f64; 9]; 9], u: &[f64; 9]) -> f64 {
        let mut e = 0.0;
        for a in 0..9 {
            for b in 0..9 {
                e += 0.5 * u[a] * k[a][b] * u[b];
            }
        }
        e
    }

    fn field(xy: &[[f64; 2]; 3], f: impl Fn(f64, f64) -> [f64; 3]) -> [f64; 9] {
        let mut u = [0.0; 9];
        for i in 0..3 {
            let v = f(xy[i][0], xy[i][1]);
            u[3 * i..3 * i + 3].copy_from_slice(&v);
        }
        u
    }

    fn area(xy: &[[f64; 2]; 3]) -> f64 {
        0.5 * ((xy[1][0] - xy[0][0]) * (xy[2][1] - xy[0][1])
            - (xy[2][0] - xy[0][0]) * (xy[1][1] - xy[0][1]))
    }

    /// Rigid-body fields (translation, the two rigid rotations with β = ∇w) carry no strain
    /// energy (the rigid-body part of the patch test).
    #[test]
    fn rigid_body_fields_have_zero_strain_energy() {
        let e = mitc3_matrices(&TRI, &aluminium(0.002), 0).unwrap();
        let kmax = e
            .stiffness
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        for (a, bx, by) in [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)] {
            let u = field(&TRI, |x, y| [a + bx * x + by * y, bx, by]);
            let f: Vec<f64> = e
                .stiffness
                .iter()
                .map(|row| row.iter().zip(&u).map(|(k, v)| k * v).sum())
                .collect();
            assert!(f.iter().all(|v| v.abs() < 1e-12 * kmax), "{f:?}");
        }
    }

    /// Constant curvature (w = x²/2 + x y + y²/3 with β = ∇w) is represented exactly: the tied
    /// edge shear of a quadratic w with its exact slopes vanishes on straight edges, and the
    /// energy is the pure bending ½ κᵀ D_b κ A (the constant-moment patch test).
    #[test]
    fn constant_curvature_energy_is_exact() {
        let s = aluminium(0.002);
        let e = mitc3_matrices(&TRI, &s, 0).unwrap();
        let u = field(&TRI, |x, y| {
            [0.5 * x * x + x * y + y * y / 3.0, x + y, x + 2.0 * y / 3.0]
        });
        let (kxx, kyy, kxy) = (1.0, 2.0 / 3.0, 2.0);
        let (d, nu) = (s.flexural_rigidity_nm(), s.poisson_ratio);
        let expected = 0.5
            * d
            * (kxx * kxx + kyy * kyy + 2.0 * nu * kxx * kyy + 0.5 * (1.0 - nu) * kxy * kxy)
            * area(&TRI);
        let got = energy(&e.stiffness, &u);
        assert!(
            (got - expected).abs() < 1e-12 * expected,
            "{got} vs {expected}"
        );
    }

    /// Spatial isotropy (Lee & Bathe 2004's first requirement): numbering the nodes from a
    /// different corner gives the same element; a rotated triangle with the rotated field the
    /// same energy.
    #[test]
    fn the_element_is_spatially_isotropic() {
        let s = aluminium(0.004);
        let e0 = mitc3_matrices(&TRI, &s, 0).unwrap();
        let kmax = e0
            .stiffness
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        // Cyclic renumbering: node i of the new element is node (i + 1) % 3 of the old.
        let xy1 = [TRI[1], TRI[2], TRI[0]];
        let e1 = mitc3_matrices(&xy1, &s, 0).unwrap();
        for a in 0..9 {
            for b in 0..9 {
                let (na, nb) = ((a / 3 + 1) % 3, (b / 3 + 1) % 3);
                let (oa, ob) = (3 * na + a % 3, 3 * nb + b % 3);
                assert!(
                    (e1.stiffness[a][b] - e0.stiffness[oa][ob]).abs() < 1e-12 * kmax,
                    "K[{a}][{b}]"
                );
                assert!((e1.mass[a][b] - e0.mass[oa][ob]).abs() < 1e-14 * e0.mass[0][0]);
            }
        }
        // A rotated element with a rotated field (including shear strains) stores the same
        // energy.
        let (c, sn) = (0.6f64, 0.8f64);
        let rot = |p: [f64; 2]| [c * p[0] - sn * p[1], sn * p[0] + c * p[1]];
        let xyr = TRI.map(rot);
        let er = mitc3_matrices(&xyr, &s, 0).unwrap();
        let f = |x: f64, y: f64| [x * x - 0.3 * x * y * y, 0.2 + y, 0.1 * x - y];
        let u = field(&TRI, f);
        let mut ur = [0.0; 9];
        for i in 0..3 {
            let [w, bx, by] = f(TRI[i][0], TRI[i][1]);
            ur[3 * i] = w;
            ur[3 * i + 1] = c * bx - sn * by;
            ur[3 * i + 2] = sn * bx + c * by;
        }
        let (a, b) = (energy(&e0.stiffness, &u), energy(&er.stiffness, &ur));
        assert!((a - b).abs() < 1e-12 * a, "{a} vs {b}");
    }

    /// The consistent mass integrates the element exactly: a uniform translation has the mass
    /// ρ h A, a uniform rotation the rotary inertia ρ h³/12 A.
    #[test]
    fn mass_matrix_reproduces_mass_and_rotary_inertia() {
        let s = aluminium(0.003);
        let e = mitc3_matrices(&TRI, &s, 0).unwrap();
        let (mut total, mut rotary) = (0.0, 0.0);
        for p in 0..3 {
            for q in 0..3 {
                total += e.mass[3 * p][3 * q];
                rotary += e.mass[3 * p + 1][3 * q + 1];
            }
        }
        let a = area(&TRI);
        let expected = s.density_kg_m3 * s.thickness_m * a;
        assert!((total - expected).abs() < 1e-15 * expected);
        let expected = s.density_kg_m3 * s.thickness_m.powi(3) / 12.0 * a;
        assert!((rotary - expected).abs() < 1e-15 * expected);
    }

    /// A clockwise or collapsed triangle is reported, not integrated.
    #[test]
    fn inverted_and_collapsed_triangles_are_errors() {
        let s = aluminium(0.002);
        for xy in [
            [TRI[0], TRI[2], TRI[1]],
            [
                TRI[0],
                TRI[1],
                [2.0 * TRI[1][0] - TRI[0][0], 2.0 * TRI[1][1] - TRI[0][1]],
            ],
        ] {
            assert!(matches!(
                mitc3_matrices(&xy, &s, 4),
                Err(StructureError::DegenerateElement { element: 4, .. })
            ));
        }
    }
}
