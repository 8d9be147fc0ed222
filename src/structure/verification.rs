//! Verification of the structural models against published and closed-form results.

use crate::geometry::Planform;
use crate::structure::assembly::PLATE_DOFS_PER_NODE;
use crate::structure::beam::{BeamEnd, BeamStructure};
use crate::structure::constraints::DofTransformBuilder;
use crate::structure::eigen::{column, m_inner};
use crate::structure::fem::mitc4::PlateSection;
use crate::structure::fin::{FinRoot, FinStructure, RIGID_PITCH_NAME, ThicknessDistribution};
use crate::structure::mesh::QuadMesh;
use crate::structure::modal::{ModeKind, ModeShapeField};
use crate::structure::plate::{EdgeCondition, PlateEdges, RectangularPlate};
use crate::structure::plate_solve::solve_plate;

use EdgeCondition::{Clamped, Free, SimplySupported};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Square plate a = 1 m, h/a = 0.01, steel-like, ν = 0.3 (Leissa's tables use ν = 0.3).
fn square(edges: PlateEdges, n: usize, n_modes: usize) -> RectangularPlate {
    RectangularPlate {
        length_x_m: 1.0,
        width_y_m: 1.0,
        thickness_m: 0.01,
        young_pa: 200e9,
        poisson_ratio: 0.3,
        density_kg_m3: 7800.0,
        edges,
        n_x: n,
        n_y: n,
        n_modes,
        damping_ratio: 0.0,
    }
}

fn lambdas(plate: &RectangularPlate) -> Vec<f64> {
    let modes = plate.build().expect("verification plate builds");
    modes
        .modal
        .modes
        .iter()
        .map(|m| plate.frequency_parameter(m.frequency_hz))
        .collect()
}

fn max_rel_error(got: &[f64], expected: &[f64]) -> f64 {
    got.iter()
        .zip(expected)
        .map(|(g, e)| ((g - e) / e).abs())
        .fold(0.0, f64::max)
}

/// Cantilever (clamped at y = 0, CFFF) square plate: Leissa (1969) Table 4.46 / §4.3.
const LEISSA_CFFF: [f64; 5] = [3.4917, 8.5246, 21.429, 27.331, 31.111];
/// SSSS square: λ = π² (m² + n²) (Leissa 1969, Eq 4.25, exact): (1,1), (1,2), (2,1), (2,2).
const LEISSA_SSSS: [f64; 4] = [19.7392, 49.348, 49.348, 78.957];
/// CCCC square: Leissa (1969) Table 4.23: 35.985, 73.39 (double), 108.22.
const LEISSA_CCCC: [f64; 4] = [35.985, 73.39, 73.39, 108.22];

fn cantilever_edges() -> PlateEdges {
    PlateEdges {
        x_min: Free,
        x_max: Free,
        y_min: Clamped,
        y_max: Free,
    }
}

/// Convergence study 4 × 4 → 8 × 8 → 16 × 16 for one Leissa case (printed for
/// docs/verification.md). Returns the max relative errors per mesh and the Richardson
/// extrapolation `(4 λ16 − λ8)/3` of the O(h²) bilinear element.
struct Convergence {
    errors: [f64; 3],
    fine: Vec<f64>,
    extrapolated: Vec<f64>,
}

fn convergence(name: &str, edges: PlateEdges, expected: &[f64]) -> Convergence {
    let mut errors = [0.0; 3];
    let mut results = Vec::new();
    for (k, n) in [4, 8, 16].into_iter().enumerate() {
        let got = lambdas(&square(edges, n, expected.len()));
        errors[k] = max_rel_error(&got, expected);
        println!(
            "{name} {n}x{n}: λ = {:?}, max rel. error {:.3} %",
            got.iter()
                .map(|v| (v * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            100.0 * errors[k]
        );
        results.push(got);
    }
    let extrapolated: Vec<f64> = results[2]
        .iter()
        .zip(&results[1])
        .map(|(f, c)| (4.0 * f - c) / 3.0)
        .collect();
    println!(
        "{name} Richardson (8, 16): λ = {:?}, max rel. error {:.3} %",
        extrapolated
            .iter()
            .map(|v| (v * 1e4).round() / 1e4)
            .collect::<Vec<_>>(),
        100.0 * max_rel_error(&extrapolated, expected)
    );
    Convergence {
        errors,
        fine: results.pop().expect("three meshes were solved"),
        extrapolated,
    }
}

/// Leissa (1969) SSSS square: λ1 = 2π² = 19.7392, λ2,3 = 5π² = 49.348, λ4 = 8π². Error falls
/// monotonically (O(h²)); at 16 × 16 λ1 is within 0.5 % and all within 2 %; the Richardson
/// extrapolation of 8 × 8 and 16 × 16 is within 0.5 % for all four.
#[test]
fn simply_supported_square_plate_matches_leissa_and_converges() {
    let c = convergence("SSSS", PlateEdges::all(SimplySupported), &LEISSA_SSSS);
    let e = c.errors;
    assert!(e[2] < e[1] && e[1] < e[0], "{e:?}");
    assert!(e[2] < 0.02, "{e:?}");
    assert!(
        max_rel_error(&c.fine[..1], &LEISSA_SSSS[..1]) < 0.005,
        "{:?}",
        c.fine
    );
    assert!(
        max_rel_error(&c.extrapolated, &LEISSA_SSSS) < 0.005,
        "{:?}",
        c.extrapolated
    );
}

/// Leissa (1969) CCCC square: λ1 = 35.985, λ2,3 = 73.39, λ4 = 108.22. Error falls
/// monotonically; at 16 × 16 λ1 is within 1 % and all within 3 %; the Richardson extrapolation
/// of 8 × 8 and 16 × 16 is within 1 % for all four.
#[test]
fn clamped_square_plate_matches_leissa_and_converges() {
    let c = convergence("CCCC", PlateEdges::all(Clamped), &LEISSA_CCCC);
    let e = c.errors;
    assert!(e[2] < e[1] && e[1] < e[0], "{e:?}");
    assert!(e[2] < 0.03, "{e:?}");
    assert!(
        max_rel_error(&c.fine[..1], &LEISSA_CCCC[..1]) < 0.01,
        "{:?}",
        c.fine
    );
    assert!(
        max_rel_error(&c.extrapolated, &LEISSA_CCCC) < 0.01,
        "{:?}",
        c.extrapolated
    );
}

/// Leissa (1969) cantilever square plate CFFF: λ1..5 = 3.4917, 8.5246, 21.429, 27.331,
/// 31.111; error falls monotonically, all five within 1 % at 16 × 16, λ2 within 0.2 %, λ1
/// within 0.6 %. (Leissa's 1969 cantilever values are Ritz upper bounds; λ1 converges
/// slightly below 3.4917, towards ≈ 3.47, from above.)
#[test]
fn cantilever_square_plate_matches_leissa_and_converges() {
    let c = convergence("CFFF", cantilever_edges(), &LEISSA_CFFF);
    let e = c.errors;
    assert!(e[2] < e[1] && e[1] < e[0], "{e:?}");
    assert!(e[2] < 0.01, "{e:?}");
    assert!(
        max_rel_error(&c.fine[..1], &LEISSA_CFFF[..1]) < 0.006,
        "{:?}",
        c.fine
    );
    assert!(
        max_rel_error(&c.fine[1..2], &LEISSA_CFFF[1..2]) < 0.002,
        "{:?}",
        c.fine
    );
}

/// The fin builder with a clamped root on a square planform is the Leissa CFFF cantilever
/// (same numbers through the fin path, root at y = 0), and the shape heuristic names the first
/// five modes as Leissa's figures show them: first bending, first torsion, second bending
/// (λ ≈ 21.4, near the beam value 4.694² = 22.0), chordwise bending, second torsion.
#[test]
fn clamped_square_fin_is_the_leissa_cantilever() {
    let mut fin = FinStructure::uniform(
        Planform::rectangle(1.0, 1.0),
        0.01,
        200e9,
        0.3,
        7800.0,
        0.25,
    );
    fin.root = FinRoot::Clamped;
    fin.n_span = 12;
    fin.n_chord = 12;
    let modes = fin.build().unwrap();
    let d: f64 = 200e9 * 1e-6 / (12.0 * (1.0 - 0.09));
    let got: Vec<f64> = modes
        .modal
        .modes
        .iter()
        .map(|m| TWO_PI * m.frequency_hz * (7800.0 * 0.01 / d).sqrt())
        .collect();
    assert!(max_rel_error(&got, &LEISSA_CFFF) < 0.015, "{got:?}");
    let names: Vec<&str> = modes
        .modal
        .modes
        .iter()
        .map(|m| m.description.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "first bending",
            "first torsion",
            "second bending",
            "first chordwise bending",
            "second torsion"
        ]
    );
    assert!(modes.modal.relative_pitch.iter().all(|&p| p == 0.0));
}

/// Distorted-mesh cantilever: the square CFFF plate meshed with trapezoidal, skewed interior
/// elements (boundary unchanged) stays within 2.5 % of Leissa (1969) for all five modes and
/// within 1 % of the regular mesh for the first two: no shear locking or distortion trouble.
#[test]
fn distorted_mesh_cantilever_stays_close_to_leissa() {
    let n = 12;
    let mesh = QuadMesh::structured(n, n, |u, v| {
        [
            u + 0.3 * u * (1.0 - u) * (1.0 - 2.0 * v),
            v + 0.2 * v * (1.0 - v) * (1.0 - 2.0 * u),
        ]
    })
    .unwrap();
    let section = PlateSection {
        young_pa: 200e9,
        poisson_ratio: 0.3,
        density_kg_m3: 7800.0,
        thickness_m: 0.01,
    };
    let sections = vec![section; mesh.elements.len()];
    let mut tb = DofTransformBuilder::new(PLATE_DOFS_PER_NODE * mesh.n_nodes());
    for j in 0..=n {
        let node = mesh.node_index(0, j);
        (0..3).for_each(|d| tb.fix(PLATE_DOFS_PER_NODE * node + d));
    }
    let t = tb.build();
    let solved = solve_plate(&mesh, &sections, &t, &[], 5, &[]).unwrap();
    let scale = (7800.0 * 0.01 / section.flexural_rigidity_nm()).sqrt();
    let got: Vec<f64> = solved.set.omega_rad_s.iter().map(|w| w * scale).collect();
    println!("distorted 12x12 CFFF: {got:?}");
    assert!(max_rel_error(&got, &LEISSA_CFFF) < 0.025, "{got:?}");
    let regular = lambdas(&square(cantilever_edges(), n, 2));
    assert!(
        max_rel_error(&got[..2], &regular) < 0.01,
        "{got:?} vs {regular:?}"
    );
}

/// Modes are mass-normalized and M-orthogonal: Φᵀ M Φ = I (to round-off).
#[test]
fn modes_are_mass_normalized_and_orthogonal() {
    let fin = FinStructure::uniform(
        Planform {
            root_chord_m: 0.1,
            tip_chord_m: 0.05,
            span_m: 0.08,
            sweep_le_rad: 0.5,
        },
        0.002,
        71e9,
        0.33,
        2800.0,
        0.25,
    );
    let p = fin.planform;
    let mesh = QuadMesh::structured(8, 12, |u, v| {
        let (x, y) = p.point(v, u);
        [x, y]
    })
    .unwrap();
    let section = PlateSection {
        young_pa: 71e9,
        poisson_ratio: 0.33,
        density_kg_m3: 2800.0,
        thickness_m: 0.002,
    };
    let mut tb = DofTransformBuilder::new(PLATE_DOFS_PER_NODE * mesh.n_nodes());
    for j in 0..=8 {
        let node = mesh.node_index(0, j);
        (0..3).for_each(|d| tb.fix(PLATE_DOFS_PER_NODE * node + d));
    }
    let solved = solve_plate(&mesh, &vec![section; 96], &tb.build(), &[], 6, &[]).unwrap();
    for a in 0..6 {
        for b in 0..6 {
            let g = m_inner(
                &solved.m_r,
                &column(&solved.set.vectors, a),
                &column(&solved.set.vectors, b),
            );
            let expected = if a == b { 1.0 } else { 0.0 };
            assert!((g - expected).abs() < 1e-10, "({a}, {b}): {g}");
        }
    }
}

fn reference_fin(span_m: f64) -> FinStructure {
    FinStructure::uniform(
        Planform::rectangle(0.1, span_m),
        0.002,
        71e9,
        0.33,
        2800.0,
        0.25,
    )
}

/// Rigid pitch: with the hinge free, mode 1 is rigid (ω = 0, found rigid by the solver's
/// tolerance), named "fin rigid pitch", and its shape is exactly w = −(x − x_h) θ, ∂w/∂x = −θ
/// with θ = 1/√I_h, I_h the hinge moment of inertia of a rectangular plate (closed form
/// ρ h s [(c − x_h)³ + x_h³]/3 plus rotary inertia ρ h³/12 c s).
#[test]
fn free_hinge_gives_exact_rigid_pitch_mode() {
    let span = 0.08;
    let modes = reference_fin(span).build().unwrap();
    let m0 = &modes.modal.modes[0];
    assert_eq!(m0.kind, ModeKind::Rigid);
    assert_eq!(m0.frequency_hz, 0.0);
    assert_eq!(m0.description, RIGID_PITCH_NAME);
    assert_eq!(modes.modal.stiffness[(0, 0)], 0.0);
    assert!(
        modes.modal.modes[1..]
            .iter()
            .all(|m| m.kind == ModeKind::Elastic)
    );
    let (c, h, rho, xh): (f64, f64, f64, f64) = (0.1, 0.002, 2800.0, 0.025);
    let inertia =
        rho * h * span * ((c - xh).powi(3) + xh.powi(3)) / 3.0 + rho * h.powi(3) / 12.0 * c * span;
    let theta = modes.modal.relative_pitch[0];
    assert!(
        (theta - 1.0 / inertia.sqrt()).abs() < 1e-9 * theta,
        "{theta}"
    );
    let (mut w, mut s) = (vec![0.0; 5], vec![0.0; 5]);
    for (x, y) in [
        (0.0, 0.0),
        (0.1, 0.08),
        (0.037, 0.051),
        (0.025, 0.02),
        (0.1, 0.0),
    ] {
        modes.shapes.try_eval(x, y, &mut w, &mut s).unwrap();
        assert!(
            (w[0] + (x - xh) * theta).abs() < 1e-12 * theta,
            "w at ({x}, {y})"
        );
        assert!((s[0] + theta).abs() < 1e-12 * theta);
    }
}

/// Pitch spring: the frequencies rise monotonically with the spring (Rayleigh's theorem) and
/// with a very stiff spring approach the clamped-root plate's (within 0.1 %).
#[test]
fn stiff_pitch_spring_approaches_clamped_root() {
    let mut clamped = reference_fin(0.08);
    clamped.root = FinRoot::Clamped;
    clamped.n_modes = 4;
    let f_clamped: Vec<f64> = clamped
        .build()
        .unwrap()
        .modal
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let mut previous = vec![0.0; 4];
    for k in [10.0, 1e3, 1e5, 1e9] {
        let mut fin = reference_fin(0.08);
        fin.root = FinRoot::Hinged {
            pitch_spring_nm_per_rad: k,
            pitch_inertia_kg_m2: 0.0,
        };
        fin.n_modes = 4;
        let f: Vec<f64> = fin
            .build()
            .unwrap()
            .modal
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect();
        assert!(
            f.iter().zip(&previous).all(|(a, b)| a >= b),
            "{f:?} after {previous:?}"
        );
        assert!(
            f.iter()
                .zip(&f_clamped)
                .all(|(a, b)| *a <= b * (1.0 + 1e-9))
        );
        previous = f;
    }
    assert!(
        max_rel_error(&previous, &f_clamped) < 1e-3,
        "{previous:?} vs {f_clamped:?}"
    );
}

/// Wedge section (`ThicknessDistribution::Linear` with a trailing-edge ratio ≠ 1): the free-hinge
/// rigid pitch mode is θ = 1/√I_h with the closed form of a plate of thickness
/// h(x) = a + b x: I_h = ρ s {(a + b x_h)[(c − x_h)³ + x_h³]/3 + b[(c − x_h)⁴ − x_h⁴]/4} plus the
/// rotary inertia ρ s [h(c)⁴ − h(0)⁴]/(48 b). The elements carry their centroid thickness, so
/// the discrete inertia converges to it at second order in the chordwise element size.
#[test]
fn wedge_section_pitch_inertia_converges_to_its_closed_form() {
    let (c, hm, rho, xh, span, ratio): (f64, f64, f64, f64, f64, f64) =
        (0.1, 0.002, 2800.0, 0.025, 0.08, 1.8);
    let (a, b) = (hm * (2.0 - ratio), 2.0 * (ratio - 1.0) * hm / c);
    let inertia = rho
        * span
        * ((a + b * xh) * ((c - xh).powi(3) + xh.powi(3)) / 3.0
            + b * ((c - xh).powi(4) - xh.powi(4)) / 4.0
            + ((a + b * c).powi(4) - a.powi(4)) / (48.0 * b));
    let expected = 1.0 / inertia.sqrt();
    let error = |n_chord: usize| {
        let mut fin = reference_fin(span);
        fin.n_chord = n_chord;
        fin.thickness = ThicknessDistribution::Linear {
            root_m: hm,
            tip_m: hm,
            trailing_edge_ratio: ratio,
        };
        let modes = fin.build().unwrap();
        assert_eq!(modes.modal.modes[0].description, RIGID_PITCH_NAME);
        (modes.modal.relative_pitch[0] - expected) / expected
    };
    let (e8, e16) = (error(8), error(16));
    assert!(e8.abs() < 3e-3, "8 chordwise elements: {e8:e}");
    let order = (e8 / e16).log2();
    assert!(
        (1.8..2.2).contains(&order),
        "{e8:e} → {e16:e}: order {order}"
    );
    // The uniform section (ratio 1) is the plate's exact closed form (see above); the mass of
    // the wedge equals it (the chord average is the mid-chord thickness).
}

/// Fictitious pitch inertia: with inertia J on θ and a soft spring K, the pitch mode is the
/// single-DOF oscillator √(K/(J + I_h))/2π, I_h the fin's hinge inertia (closed form for a
/// rectangular plate, see `free_hinge_gives_exact_rigid_pitch_mode`).
#[test]
fn fictitious_pitch_inertia_lowers_pitch_frequency_to_oscillator_limit() {
    let mut fin = reference_fin(0.08);
    let (k, j) = (50.0, 1e-2);
    fin.root = FinRoot::Hinged {
        pitch_spring_nm_per_rad: k,
        pitch_inertia_kg_m2: j,
    };
    let modes = fin.build().unwrap();
    let (c, h, rho, xh, span): (f64, f64, f64, f64, f64) = (0.1, 0.002, 2800.0, 0.025, 0.08);
    let i_h =
        rho * h * span * ((c - xh).powi(3) + xh.powi(3)) / 3.0 + rho * h.powi(3) / 12.0 * c * span;
    let expected = (k / (j + i_h)).sqrt() / TWO_PI;
    let m0 = &modes.modal.modes[0];
    assert_eq!(m0.description, "fin pitch");
    assert!(
        (m0.frequency_hz - expected).abs() < 1e-3 * expected,
        "{} vs {expected}",
        m0.frequency_hz
    );
}

fn beam(left: BeamEnd, right: BeamEnd, n_modes: usize) -> BeamStructure {
    BeamStructure {
        length_m: 2.0,
        bending_stiffness_n_m2: 5e3,
        mass_per_length_kg_m: 3.0,
        n_elements: 20,
        end_x_min: left,
        end_x_max: right,
        n_modes,
        damping_ratio: 0.02,
    }
}

fn beta_l(b: &BeamStructure, f_hz: f64) -> f64 {
    (TWO_PI * f_hz).sqrt()
        * (b.mass_per_length_kg_m * b.length_m.powi(4) / b.bending_stiffness_n_m2).powf(0.25)
}

/// Euler–Bernoulli cantilever: βL = 1.875104, 4.694091, 7.854757 (Blevins 1979, Table 8-1),
/// to 1e-5 with 20 Hermite elements.
#[test]
fn cantilever_beam_matches_closed_form_roots() {
    let b = beam(BeamEnd::Clamped, BeamEnd::Free, 3);
    let modes = b.build().unwrap();
    for (m, expected) in modes.modal.modes.iter().zip([1.875104, 4.694091, 7.854757]) {
        assert!(
            (beta_l(&b, m.frequency_hz) - expected).abs() < 1e-5 * expected,
            "{m:?}"
        );
    }
    assert_eq!(modes.modal.modes[2].description, "third bending");
    let zeta_term =
        modes.modal.damping[(0, 0)] / (2.0 * TWO_PI * modes.modal.modes[0].frequency_hz);
    assert!((zeta_term - 0.02).abs() < 1e-12);
}

/// Free-free beam: two rigid modes (heave, pitch; ω = 0) then βL = 4.730041 (Blevins 1979).
#[test]
fn free_free_beam_has_two_rigid_modes_then_closed_form_root() {
    let b = beam(BeamEnd::Free, BeamEnd::Free, 3);
    let modes = b.build().unwrap();
    assert_eq!(modes.modal.modes[0].kind, ModeKind::Rigid);
    assert_eq!(modes.modal.modes[0].description, "rigid heave");
    assert_eq!(modes.modal.modes[1].description, "rigid pitch");
    assert_eq!(modes.modal.modes[1].frequency_hz, 0.0);
    assert!((beta_l(&b, modes.modal.modes[2].frequency_hz) - 4.730041).abs() < 1e-5 * 4.73);
    // Mass-normalized heave of a uniform beam: w = 1/√(ρA L).
    let (mut w, mut s) = ([0.0; 3], [0.0; 3]);
    modes.shapes.eval(0.7, 0.0, &mut w, &mut s);
    assert!((w[0] - 1.0 / 6f64.sqrt()).abs() < 1e-12 && s[0].abs() < 1e-12);
}

/// Pinned-pinned beam: βL = nπ (closed form), to 1e-4 with 20 elements.
#[test]
fn pinned_pinned_beam_roots_are_n_pi() {
    let b = beam(BeamEnd::Pinned, BeamEnd::Pinned, 3);
    let modes = b.build().unwrap();
    for (n, m) in modes.modal.modes.iter().enumerate() {
        let expected = std::f64::consts::PI * (n + 1) as f64;
        assert!((beta_l(&b, m.frequency_hz) - expected).abs() < 1e-4 * expected);
    }
}

/// Coarse meshes and impossible requests are errors, not panics.
#[test]
fn too_coarse_meshes_are_errors() {
    let b = BeamStructure {
        n_elements: 3,
        ..beam(BeamEnd::Clamped, BeamEnd::Free, 4)
    };
    assert!(b.build().is_err());
    let mut fin = reference_fin(0.08);
    fin.n_span = 1;
    fin.n_chord = 1;
    fin.n_modes = 20;
    assert!(matches!(
        fin.build(),
        Err(crate::structure::StructureError::TooManyModes { requested: 20, .. })
    ));
    let mut fin = reference_fin(0.08);
    fin.n_span = 2;
    fin.n_chord = 2;
    fin.n_modes = 10;
    assert!(matches!(
        fin.build(),
        Err(crate::structure::StructureError::MeshTooCoarse { .. })
    ));
}

/// Calibration for the lead (not a check): the span of the reference aluminium fin (c = 0.1 m,
/// h = 2 mm, hinge 25 %, 12 × 8 mesh, pitch free) whose first elastic mode is at 202 Hz.
#[test]
#[ignore]
fn calibrate_reference_fin_span_for_202_hz() {
    let f1 = |span: f64| reference_fin(span).build().unwrap().modal.modes[1].frequency_hz;
    let (mut lo, mut hi) = (0.03, 0.4);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f1(mid) > 202.0 { lo = mid } else { hi = mid }
    }
    let span = 0.5 * (lo + hi);
    let t0 = std::time::Instant::now();
    let modes = reference_fin(span).build().unwrap();
    let elapsed = t0.elapsed();
    println!(
        "span = {span:.6} m, build + solve {elapsed:?}, mass {:.4} kg, {} DOFs",
        modes.mass_kg, modes.n_dofs
    );
    for m in &modes.modal.modes {
        println!(
            "mode {}: {:9.3} Hz  {:?}  {}",
            m.number, m.frequency_hz, m.kind, m.description
        );
    }
    println!("relative pitch: {:?}", modes.modal.relative_pitch);
}

fn swept_fin() -> FinStructure {
    let mut fin = FinStructure::uniform(
        Planform {
            root_chord_m: 0.1,
            tip_chord_m: 0.05,
            span_m: 0.08,
            sweep_le_rad: 0.5,
        },
        0.002,
        71e9,
        0.33,
        2800.0,
        0.25,
    );
    fin.thickness = ThicknessDistribution::Linear {
        root_m: 0.003,
        tip_m: 0.001,
        trailing_edge_ratio: 1.0,
    };
    fin
}

/// Fin mass with linear spanwise thickness: thickness is constant per element (taken at the
/// centroid), which is exact on an untapered planform and O(Δy²) on a tapered one; compare with
/// the closed form ρ ∫ h(y) c(y) dy (exact to 1e-12 untapered, 0.1 % tapered on 12 spanwise
/// elements).
#[test]
fn tapered_fin_mass_matches_closed_form() {
    let modes = swept_fin().build().unwrap();
    // h = 0.003 − 0.025 y, c = 0.1 − 0.625 y on 0 ≤ y ≤ 0.08.
    let s: f64 = 0.08;
    let integral = 0.003 * 0.1 * s - (0.003 * 0.625 + 0.025 * 0.1) * s * s / 2.0
        + 0.025 * 0.625 * s.powi(3) / 3.0;
    let expected = 2800.0 * integral;
    assert!(
        (modes.mass_kg - expected).abs() < 1e-3 * expected,
        "{} vs {expected}",
        modes.mass_kg
    );
    let mut rect = swept_fin();
    rect.planform = Planform::rectangle(0.1, 0.08);
    let m = rect.build().unwrap().mass_kg;
    let expected = 2800.0 * 0.1 * 0.08 * 0.002;
    assert!((m - expected).abs() < 1e-12 * expected, "{m} vs {expected}");
}

/// Modulus zones: a split at chord fraction 1 puts every element in the front zone and 0 in the
/// rear zone, reproducing the uniform fins of those moduli; scaling both moduli by s scales
/// all frequencies by √s (dimensional analysis of K φ = ω² M φ).
#[test]
fn modulus_zones_select_elements_and_frequencies_scale_with_modulus() {
    let freqs = |fin: &FinStructure| -> Vec<f64> {
        fin.build()
            .unwrap()
            .modal
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    };
    let mut zoned = swept_fin();
    zoned.young_front_pa = 2.0 * 71e9;
    zoned.young_rear_pa = 0.5 * 71e9;
    zoned.zone_split_chord_fraction = 1.0;
    let mut uniform = swept_fin();
    uniform.young_front_pa = 2.0 * 71e9;
    uniform.young_rear_pa = 2.0 * 71e9;
    assert_eq!(freqs(&zoned), freqs(&uniform));
    zoned.zone_split_chord_fraction = 0.0;
    let f_rear = freqs(&zoned);
    let f_base = freqs(&swept_fin());
    for (a, b) in f_rear.iter().zip(&f_base).skip(1) {
        assert!((a / b - 0.5f64.sqrt()).abs() < 1e-9, "{a} {b}");
    }
    // A real split (E2/E0 = 0.1: rear 0.1 E0, front 1.9 E0) lies between the extremes.
    zoned.young_front_pa = 1.9 * 71e9;
    zoned.young_rear_pa = 0.1 * 71e9;
    zoned.zone_split_chord_fraction = 0.5;
    let f_split = freqs(&zoned);
    assert!(f_split[1] > (0.1f64).sqrt() * f_base[1] && f_split[1] < (1.9f64).sqrt() * f_base[1]);
}

/// Swept tapered fin with free hinge: rigid pitch first, then first bending; the mode-shape
/// field reproduces the nodal values at nodes, is continuous across element edges, and clamps
/// (eval) or rejects (try_eval) points off the planform.
#[test]
fn swept_fin_shape_field_interpolates_nodes_and_handles_boundary() {
    let modes = swept_fin().build().unwrap();
    assert_eq!(modes.modal.modes[0].description, RIGID_PITCH_NAME);
    assert_eq!(modes.modal.modes[1].description, "first bending");
    let shapes = &modes.shapes;
    let n = shapes.n_modes();
    let (mut w, mut s) = (vec![0.0; n], vec![0.0; n]);
    let mesh = shapes.mesh().clone();
    for node in [0, 5, 17, 40, mesh.n_nodes() - 1] {
        let [x, y] = mesh.nodes[node];
        shapes.try_eval(x, y, &mut w, &mut s).unwrap();
        for (j, wj) in w.iter().enumerate() {
            assert!((wj - shapes.nodal_w(j)[node]).abs() < 1e-10 * wj.abs().max(1.0));
        }
    }
    // Continuity across the edge between elements 0 and 1 (shared nodes 1 and 10).
    let [xa, ya] = mesh.nodes[1];
    let [xb, yb] = mesh.nodes[mesh.node_index(1, 1)];
    let (xm, ym) = (0.5 * (xa + xb), 0.5 * (ya + yb));
    let (mut w2, mut s2) = (vec![0.0; n], vec![0.0; n]);
    shapes.eval(xm - 1e-12, ym, &mut w, &mut s);
    shapes.eval(xm + 1e-12, ym, &mut w2, &mut s2);
    for j in 0..n {
        assert!((w[j] - w2[j]).abs() < 1e-8 * w[j].abs().max(1.0));
        assert!((s[j] - s2[j]).abs() < 1e-8 * s[j].abs().max(1.0));
    }
    // Off the planform beyond the root trailing edge.
    assert!(shapes.try_eval(0.11, 0.0, &mut w, &mut s).is_err());
    shapes.eval(0.11, 0.0, &mut w, &mut s);
    shapes.try_eval(0.1, 0.0, &mut w2, &mut s2).unwrap();
    assert!(
        w.iter()
            .zip(&w2)
            .all(|(a, b)| (a - b).abs() < 1e-12 * a.abs().max(1.0))
    );
}

/// A completely free plate (FFFF) has exactly three rigid modes (heave and two rotations,
/// ω = 0), found by the rigid tolerance without any known shapes, then elastic modes.
#[test]
fn free_plate_has_three_rigid_modes() {
    let plate = square(PlateEdges::all(Free), 8, 5);
    let modes = plate.build().unwrap();
    let kinds: Vec<ModeKind> = modes.modal.modes.iter().map(|m| m.kind).collect();
    assert_eq!(&kinds[..3], &[ModeKind::Rigid; 3]);
    assert_eq!(&kinds[3..], &[ModeKind::Elastic; 2]);
    assert!(
        modes.modal.modes[..3]
            .iter()
            .all(|m| m.frequency_hz == 0.0 && m.description == "rigid")
    );
    for m in &modes.modal.modes {
        println!(
            "FFFF {} {:.4} {}",
            m.number,
            plate.frequency_parameter(m.frequency_hz),
            m.description
        );
    }
}
