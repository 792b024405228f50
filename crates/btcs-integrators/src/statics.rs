//! Static equilibrium `K u + g(u, 0) = f(t₀)`: the state a dynamic run starts from, so that
//! self-weight (and later a standing train) causes no entry transient.

use btcs_model::linalg::{SolverChoice, entries, factorise, mul_vec_add, sparse_from_triplets};

use crate::error::{IntegrationError, StaticFailure};
use crate::system::{MAX_POINT_TERMS, PointConstraints, SecondOrderSystem};

/// Solves the static equilibrium at time `t0` by Newton's method with the full tangent of
/// the nonlinear forces (refactorised each iteration: this runs once per simulation).
/// The first iteration uses the reference (linear) stiffness — at u = 0 a compression-only
/// layer is exactly at its kink — and so does any iteration whose tangent is singular (every
/// layer under some body open). Converges when the update is below `1e-10` of the largest
/// displacement, or — after 20 iterations, when the nonlinear forces have settled on their
/// pattern — when Newton's updates stop contracting below `1e-6` of it: the round-off floor of the solve, which for a
/// long rail lifted off a tensionless bed lies near 1e-9 (a fixed test there never passes) —
/// or when the largest out-of-balance force is below `1e-8` of the largest load.
/// Failing both, the error gives the last correction and the largest residual force and its
/// place.
///
/// A tangent that has nearly lost a body (a sleeper lifted off both pad and ballast: K's
/// reference stiffness and the open connections' −k_ref cancel to round-off, not to the exact
/// zero a factorisation refuses) throws that body kilometres away. Such a step — one that
/// raises the out-of-balance force more than a thousandfold — is taken again on the
/// reference stiffness (every connection closed, as in the first iteration), which sets the
/// body down on its supports; the next iteration resumes Newton's method from there.
pub fn static_equilibrium(
    system: &dyn SecondOrderSystem,
    t0: f64,
    solver: SolverChoice,
) -> Result<Vec<f64>, IntegrationError> {
    if let Some(held) = system.constraints() {
        return held_equilibrium(system, held, t0, solver);
    }
    let n = system.dim();
    let mut f = vec![0.0; n];
    system.external_force(t0, &mut f);
    let zero = vec![0.0; n];
    let mut u = vec![0.0; n];
    system.static_initial_guess(t0, &mut u);
    let mut tangent = Vec::new();
    let k_entries: Vec<(usize, usize, f64)> = entries(system.stiffness()).collect();
    const ITERATIONS: usize = 60;
    /// Below this share of the largest displacement, an update that no longer halves is the
    /// solve's round-off, not progress.
    const FLOOR: f64 = 1e-6;
    /// Iterations before the two tests below apply: a problem Newton solves converges in a
    /// handful (and its result stays exactly as before these tests existed); one still going
    /// after this many is at its floor.
    const PATIENCE: usize = 20;
    /// The out-of-balance force, as a share of the largest load, that is equilibrium.
    const BALANCE: f64 = 1e-8;
    /// A Newton step raising the out-of-balance force by more than this factor is redone on
    /// the reference stiffness: measured on a γ, δ, α design of the full study whose plain
    /// iteration diverged, the step raised it 10¹⁵-fold; a converging iteration lowers it.
    const BLOW_UP: f64 = 1e3;
    let load = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (mut correction, mut largest, mut previous) = (f64::NAN, f64::NAN, f64::INFINITY);
    let mut residual = (0.0f64, 0usize);
    // The out-of-balance force f − K u − g(u, 0) at `u`, and its largest entry with its DOF.
    let out_of_balance = |u: &[f64]| {
        let mut r = f.clone();
        mul_vec_add(system.stiffness(), u, -1.0, &mut r);
        if let Some(nonlinear) = system.nonlinear() {
            let mut g = vec![0.0; n];
            nonlinear.add_nonlinear_forces(t0, u, &zero, &mut g);
            r.iter_mut().zip(&g).for_each(|(ri, gi)| *ri -= gi);
        }
        let largest =
            r.iter().enumerate().fold((0.0, 0), |m, (i, x)| if x.abs() > m.0 { (x.abs(), i) } else { m });
        (r, largest)
    };
    let reference = |k_entries: &[(usize, usize, f64)]| -> Result<_, IntegrationError> {
        let mut start = Vec::new();
        if let Some(nonlinear) = system.nonlinear() {
            nonlinear.static_start_tangent(t0, &mut start);
        }
        let mut only_start = k_entries.to_vec();
        only_start.extend(start.iter().map(|&(i, j, dk, _)| (i, j, dk)));
        factorise(&sparse_from_triplets(n, &only_start)?, solver)
            .map_err(|e| IntegrationError::Static(StaticFailure::Mechanism(e)))
    };
    for iteration in 0..ITERATIONS {
        let (mut r, at_u) = out_of_balance(&u);
        residual = at_u;
        // In balance to a hundred-millionth of the load: converged, even where a nearly free
        // part (a rail lifted off a tensionless bed) still moves by round-off and kinks.
        if iteration >= PATIENCE && system.nonlinear().is_some() && residual.0 <= BALANCE * load {
            return Ok(u);
        }
        tangent.clear();
        if let Some(nonlinear) = system.nonlinear() {
            if iteration > 0 {
                nonlinear.nonlinear_tangent(t0, &u, &zero, &mut tangent);
            } else {
                nonlinear.static_start_tangent(t0, &mut tangent);
            }
        }
        let mut kt = k_entries.clone();
        kt.extend(tangent.iter().map(|&(i, j, dk, _)| (i, j, dk)));
        let matrix = sparse_from_triplets(n, &kt)?;
        // A singular tangent means some body has lost all its supports at this iterate (a
        // wheel off the rail, a sleeper lifted off both pad and ballast): add the start
        // tangent (contact at the nominal wheel loads), and failing that use it alone with K.
        let mut s = match factorise(&matrix, solver) {
            Ok(s) => s,
            Err(_) => {
                let mut start = Vec::new();
                if let Some(nonlinear) = system.nonlinear() {
                    nonlinear.static_start_tangent(t0, &mut start);
                }
                let mut with_start = kt.clone();
                with_start.extend(start.iter().map(|&(i, j, dk, _)| (i, j, dk)));
                match factorise(&sparse_from_triplets(n, &with_start)?, solver) {
                    Ok(s) => s,
                    Err(_) => reference(&k_entries)?,
                }
            }
        };
        let rhs = r.clone();
        s.solve_in_place(&mut r);
        if iteration > 0 && system.nonlinear().is_some() && residual.0 > BALANCE * load {
            let trial: Vec<f64> = u.iter().zip(&r).map(|(ui, di)| ui + di).collect();
            let after = out_of_balance(&trial).1.0;
            // NaN counts as a blow-up.
            if after.is_nan() || after > BLOW_UP * residual.0 {
                r.copy_from_slice(&rhs);
                reference(&k_entries)?.solve_in_place(&mut r);
            }
        }
        let mut du_max = 0.0f64;
        for (ui, di) in u.iter_mut().zip(&r) {
            *ui += di;
            du_max = du_max.max(di.abs());
        }
        let u_max = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if !u_max.is_finite() {
            return Err(IntegrationError::Static(StaticFailure::Diverged));
        }
        if system.nonlinear().is_none() || du_max <= 1e-10 * u_max.max(1e-300) {
            return Ok(u);
        }
        if iteration >= PATIENCE && du_max <= FLOOR * u_max && du_max > 0.5 * previous {
            return Ok(u);
        }
        (correction, largest, previous) = (du_max, u_max, du_max);
        if iteration == ITERATIONS - 1 {
            break;
        }
    }
    Err(IntegrationError::Static(StaticFailure::NotConverged {
        iterations: ITERATIONS,
        correction,
        largest,
        residual: residual.0,
        location: system.describe_dof(residual.1),
    }))
}

/// The static equilibrium of a linear system with held points: `K u + Σ λₖ bₖ = f`,
/// `bₖᵀu + sₖ = 0`, one saddle-point solve. K alone may be singular (a vehicle held up only by
/// its wheels' constraints), so the solve is on `K + κ Σ bₖbₖᵀ` with the load `f − κ Σ sₖbₖ`:
/// the added terms vanish where the constraints hold, so u and λ are those of the problem as
/// written; κ, the stiffest diagonal entry of K, only conditions the matrix.
fn held_equilibrium(
    system: &dyn SecondOrderSystem,
    held: &dyn PointConstraints,
    t0: f64,
    solver: SolverChoice,
) -> Result<Vec<f64>, IntegrationError> {
    if system.nonlinear().is_some() {
        return Err(IntegrationError::Misuse(
            "held points (constraints) with nonlinear forces: the constrained static solve is linear",
        ));
    }
    let n = system.dim();
    let mut f = vec![0.0; n];
    system.external_force(t0, &mut f);
    let mut k: Vec<(usize, usize, f64)> = entries(system.stiffness()).collect();
    let kappa = k.iter().filter(|e| e.0 == e.1).fold(0.0f64, |m, e| m.max(e.2.abs())).max(1.0);
    let mut terms = [(0usize, [0.0f64; 3]); MAX_POINT_TERMS];
    let (mut b, mut h) = (Vec::new(), Vec::new());
    for i in 0..held.constraint_count() {
        let (len, [s, _, _]) = held.constraint_terms(i, t0, &mut terms);
        let bi: Vec<(usize, f64)> = terms[..len].iter().map(|&(d, [w, _, _])| (d, w)).collect();
        for &(p, wp) in &bi {
            f[p] -= kappa * s * wp;
            for &(q, wq) in &bi {
                k.push((p, q, kappa * wp * wq));
            }
        }
        b.push(bi);
        h.push(-s);
    }
    let mut s = factorise(&sparse_from_triplets(n, &k)?, solver)
        .map_err(|e| IntegrationError::Static(StaticFailure::Mechanism(e)))?;
    super::constraints::solve_saddle(s.as_mut(), &b, &b, &h, &mut f).ok_or_else(|| {
        IntegrationError::SingularConstraints {
            time: t0,
            step: 0,
            location: (0..held.constraint_count())
                .map(|i| held.describe_constraint(i, t0))
                .collect::<Vec<_>>()
                .join("; "),
        }
    })?;
    if f.iter().any(|x| !x.is_finite()) {
        return Err(IntegrationError::Static(StaticFailure::Diverged));
    }
    Ok(f)
}
