//! Natural frequencies and static responses of FE beams against closed forms: simply
//! supported, clamped, cantilever, continuous and hinged two-span beams, point springs.

mod common;

use std::f64::consts::PI;

use btcs::model::linalg::{SolverChoice, factorise};
use btcs::model::{BeamSpec, StructuralModel};
use common::parse;

const E: f64 = 2.943e10;
const I: f64 = 2.9;
const M: f64 = 2303.0;

fn beam(extra: &str) -> BeamSpec {
    let s = parse(&format!(
        r#"
        speed = 1.0
        [analysis]
        time_step = 1e-3
        [[structure.beams]]
        name = "b"
        element_length = 0.5
        element = {{ type = "euler-bernoulli", youngs_modulus = {E:e}, second_moment = {I:e}, mass_per_length = {M:e} }}
        {extra}
        "#
    ));
    s.structure.beams[0].clone()
}

/// f = (λL)² / (2π L²) · √(EI/m) for the eigenvalue parameter λL of a boundary condition.
fn frequency(lambda_l: f64, l: f64) -> f64 {
    lambda_l * lambda_l / (2.0 * PI * l * l) * (E * I / M).sqrt()
}

/// The FE frequencies against `expected`, each within `tol` (the engineering tolerance) and
/// within its regression bound: ten times the error measured per mode (VALIDATION.md).
fn assert_frequencies(spec: BeamSpec, expected: &[f64], tol: f64, measured: &[f64]) {
    let model = StructuralModel::assemble(&[spec]).unwrap();
    let f = model.natural_frequencies(expected.len()).unwrap();
    assert_eq!(measured.len(), expected.len());
    for (j, (fe, ex)) in f.iter().zip(expected).enumerate() {
        let err = (fe - ex).abs() / ex;
        println!("mode {}: FE {fe:.6} Hz, closed form {ex:.6} Hz, error {err:.2e}", j + 1);
        common::check_error(
            &format!("mode {}: {fe} Hz against {ex} Hz", j + 1),
            err,
            tol,
            10.0 * measured[j],
        );
    }
}

#[test]
fn simply_supported_first_three_frequencies() {
    let l = 25.0;
    let exact: Vec<f64> = (1..=3).map(|j| frequency(j as f64 * PI, l)).collect();
    assert_frequencies(beam("length = 25.0"), &exact, 1e-3, &[1.1e-8, 1.7e-7, 8.8e-7]);
}

#[test]
fn clamped_clamped_and_cantilever() {
    let l = 25.0;
    // βL roots of cos βL cosh βL = 1 (clamped–clamped) and = −1 (cantilever).
    let cc = [4.730040745, 7.853204624, 10.99560784];
    let cf = [1.875104069, 4.694091133, 7.854757438];
    assert_frequencies(
        beam(
            r#"length = 25.0
        left_end = "clamped"
        right_end = "clamped""#,
        ),
        &cc.map(|x| frequency(x, l)),
        1e-3,
        &[5.6e-8, 4.2e-7, 1.6e-6],
    );
    assert_frequencies(
        beam(
            r#"length = 25.0
        left_end = "clamped"
        right_end = "free""#,
        ),
        &cf.map(|x| frequency(x, l)),
        1e-3,
        &[6.5e-10, 5.4e-8, 4.2e-7],
    );
}

#[test]
fn two_span_continuous_and_hinged() {
    let l = 20.0;
    // Continuous over the middle support: antisymmetric modes are simply supported span modes
    // (λL = π, 2π), symmetric ones clamped–pinned span modes (λL = 3.9266).
    assert_frequencies(
        beam("spans = [20.0, 20.0]"),
        &[frequency(PI, l), frequency(3.926602312, l), frequency(2.0 * PI, l)],
        1e-3,
        &[2.6e-8, 6.5e-8, 4.2e-7],
    );
    // Simply supported spans in a row: two independent spans, each frequency twice.
    assert_frequencies(
        beam("spans = [20.0, 20.0]\ncontinuous = false"),
        &[frequency(PI, l), frequency(PI, l), frequency(2.0 * PI, l), frequency(2.0 * PI, l)],
        1e-3,
        &[2.6e-8, 2.6e-8, 4.2e-7, 4.2e-7],
    );
}

#[test]
fn static_midspan_load_with_a_midspan_spring() {
    // w = P / (k + 48EI/L³): the spring and the beam act in parallel at mid-span.
    let (l, k, p): (f64, f64, f64) = (25.0, 5.0e8, 1.0e5);
    let model = StructuralModel::assemble(&[beam(&format!(
        "length = {l}\n[[structure.beams.springs]]\nx = 12.5\nstiffness = {k:e}"
    ))])
    .unwrap();
    let mut f = vec![0.0; model.dim()];
    model.add_point_force(0, 12.5, -p, &mut f);
    for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
        let mut solver = factorise(&model.stiffness, choice).unwrap();
        let mut u = f.clone();
        solver.solve_in_place(&mut u);
        let mid = model.beams[0].locate(12.5).unwrap();
        let dof = model.beams[0].elements[mid.0].dofs[0].unwrap();
        let exact = -p / (k + 48.0 * E * I / l.powi(3));
        assert!((u[dof] - exact).abs() / exact.abs() < 1e-10, "{} vs {exact}", u[dof]);
    }
}

#[test]
fn off_node_load_is_distributed_by_shape_functions() {
    // A load P at x = a, off the nodes, on a simply supported beam. With work-equivalent
    // (shape-function) nodal loads the nodal displacements of Hermite elements are exact:
    // w(x) = −P b x (L² − b² − x²) / (6 EI L) for x ≤ a, b = L − a (mirrored for x > a).
    // Inside the loaded element the cubic interpolation is not exact (the true deflection has a
    // kink in its third derivative under the load); there it is checked to 0.1 %.
    let (l, a, p): (f64, f64, f64) = (25.0, 7.3, 1.0e5);
    let model = StructuralModel::assemble(&[beam(&format!("length = {l}"))]).unwrap();
    let mut f = vec![0.0; model.dim()];
    assert!(model.add_point_force(0, a, -p, &mut f));
    let mut solver = factorise(&model.stiffness, SolverChoice::Auto).unwrap();
    solver.solve_in_place(&mut f);
    let b = l - a;
    let exact = |x: f64| {
        if x <= a {
            -p * b * x * (l * l - b * b - x * x) / (6.0 * E * I * l)
        } else {
            let xr = l - x;
            -p * a * xr * (l * l - a * a - xr * xr) / (6.0 * E * I * l)
        }
    };
    let w_at = |x: f64| {
        let (ei, xi) = model.beams[0].locate(x).unwrap();
        let e = &model.beams[0].elements[ei];
        let n = model.beams[0].element.displacement_weights(xi, e.length);
        e.dofs.iter().zip(n).map(|(d, n)| d.map_or(0.0, |d| f[d] * n)).sum::<f64>()
    };
    for x in [2.0, 5.0, 7.0, 7.5, 12.5, 20.0] {
        assert!(
            (w_at(x) - exact(x)).abs() / exact(x).abs() < 1e-10,
            "node x = {x}: {} vs {}",
            w_at(x),
            exact(x)
        );
    }
    let under = (w_at(a) - exact(a)).abs() / exact(a).abs();
    assert!(under < 1e-3, "under the load: {under:e}");
}

#[test]
fn rayleigh_damping_from_a_modal_ratio() {
    // ζ = 2 % matched at modes 1 and 3: the coefficients reproduce ζ at both frequencies.
    let spec = beam("length = 25.0\ndamping = { ratio = 0.02, modes = [1, 3] }");
    let model = StructuralModel::assemble(&[spec]).unwrap();
    let (a0, a1) = model.beams[0].rayleigh;
    let f = model.natural_frequencies(3).unwrap();
    for &k in &[0usize, 2] {
        let w = 2.0 * PI * f[k];
        let zeta = a0 / (2.0 * w) + a1 * w / 2.0;
        assert!((zeta - 0.02).abs() < 1e-9, "mode {}: ζ = {zeta}", k + 1);
    }
}
