//! What an integrator integrates: a second-order system `M ü + C u̇ + K u + g = f(t)`: a small
//! base trait ([`SecondOrderSystem`]) and optional views of its nonlinear forces
//! ([`NonlinearForces`], and within them [`PointForces`] and [`FieldPoints`]).
//!
//! Integrators are written against [`SecondOrderSystem`] only, in the manner of diffsol's
//! `OdeEquations`: they never learn that the degrees of freedom belong to beams, sleepers or
//! vehicles. The model stage's [`btcs_model::Model`] implements it (see [`crate::model_system`]);
//! so does the plain [`LinearSystem`] used in tests and by library users.

use btcs_model::linalg::SparseMatrix;

/// Most entries of a point nonlinearity's vector `bᵢ` (a wheel and the four DOFs of the rail
/// element under it need five).
pub const MAX_POINT_TERMS: usize = 5;

/// Most entries of a field point's vector `bᵢ` (a connection between a rail element and a
/// deck element reads four DOFs of each).
pub const MAX_FIELD_TERMS: usize = 8;

/// A second-order system `M ü + C u̇ + K u + g(u, u̇) = f(t)`: the small base every scheme
/// needs (matrices, load, where a DOF is), with the nonlinear forces `g` as an optional view.
pub trait SecondOrderSystem {
    /// Number of degrees of freedom.
    fn dim(&self) -> usize;
    /// Mass matrix M (symmetric positive definite).
    fn mass(&self) -> &SparseMatrix;
    /// Damping matrix C (symmetric positive semi-definite).
    fn damping(&self) -> &SparseMatrix;
    /// Stiffness matrix K (symmetric positive semi-definite).
    fn stiffness(&self) -> &SparseMatrix;
    /// Writes the external load `f(t)` into `out`, overwriting it. Called every step: it must
    /// not allocate.
    fn external_force(&self, t: f64, out: &mut [f64]);
    /// Says where a degree of freedom is (subsystem and place), for error reports.
    fn describe_dof(&self, dof: usize) -> String {
        format!("degree of freedom {dof}")
    }
    /// The forces beyond M, C, K (nonlinear layers, contact), if the system has any.
    fn nonlinear(&self) -> Option<&dyn NonlinearForces> {
        None
    }
    /// Linear constraints held by multipliers (wheels held on their rail), if the system has
    /// any.
    fn constraints(&self) -> Option<&dyn PointConstraints> {
        None
    }
    /// A first guess of the static displacements (e.g. every wheel on its rail-top profile).
    /// Default: at rest, u = 0.
    fn static_initial_guess(&self, _t: f64, _u: &mut [f64]) {}
}

/// The nonlinear internal forces `g(t, u, u̇)` of a system — the part not in K and C — with
/// two optional finer views that let a solver work on them point by point.
pub trait NonlinearForces {
    /// Adds `g` to `out` (they act on the left-hand side: `M ü + C u̇ + K u + g = f`). Called
    /// in every iteration of every step: it must not allocate.
    fn add_nonlinear_forces(&self, t: f64, u: &[f64], v: &[f64], out: &mut [f64]);
    /// Pushes the tangent of `g` as `(i, j, ∂gᵢ/∂uⱼ, ∂gᵢ/∂u̇ⱼ)` triplets: used to refresh
    /// an iteration matrix and by the static equilibrium (rare, so it may allocate).
    fn nonlinear_tangent(&self, _t: f64, _u: &[f64], _v: &[f64], _out: &mut Vec<(usize, usize, f64, f64)>) {}
    /// The *point nonlinearities* among them (wheel–rail contacts), if any.
    fn points(&self) -> Option<&dyn PointForces> {
        None
    }
    /// The *field points* among them (the rail bed's nonlinear connections), if any.
    fn field_points(&self) -> Option<&dyn FieldPoints> {
        None
    }
    /// `true` when there are nonlinear forces besides the point nonlinearities.
    fn has_field_forces(&self) -> bool {
        self.points().is_none()
    }
    /// [`add_nonlinear_forces`](Self::add_nonlinear_forces) without the point nonlinearities.
    fn add_field_forces(&self, t: f64, u: &[f64], v: &[f64], out: &mut [f64]) {
        self.add_nonlinear_forces(t, u, v, out)
    }
    /// [`nonlinear_tangent`](Self::nonlinear_tangent) without the point nonlinearities.
    fn field_tangent(&self, t: f64, u: &[f64], v: &[f64], out: &mut Vec<(usize, usize, f64, f64)>) {
        self.nonlinear_tangent(t, u, v, out)
    }
    /// Tangent triplets to use in the first iteration of the static start, when the state is
    /// still at rest: e.g. wheel–rail contact at the nominal wheel load (at zero penetration a
    /// Hertz contact has no stiffness and the vehicle would float). Default: none.
    fn static_start_tangent(&self, _t: f64, _out: &mut Vec<(usize, usize, f64, f64)>) {}
}

/// *Point nonlinearities*: forces `gᵢ = fᵢ(δᵢ) bᵢ` with the closure `δᵢ = bᵢᵀu + sᵢ(t)` along
/// a vector `bᵢ` of at most [`MAX_POINT_TERMS`] entries and a monotone law `fᵢ` (wheel–rail
/// contacts). They are part of [`NonlinearForces::add_nonlinear_forces`]; a stepper may solve
/// them exactly on their small compliance matrix, with
/// [`NonlinearForces::add_field_forces`] for the rest.
pub trait PointForces {
    /// Number of points.
    fn point_count(&self) -> usize;
    /// Point `i` at time `t`: writes `bᵢ` as `(dof, weight)` into `terms` and returns
    /// `(count, sᵢ)`. Must not allocate.
    fn point_terms(&self, i: usize, t: f64, terms: &mut [(usize, f64); MAX_POINT_TERMS]) -> (usize, f64);
    /// `(fᵢ(δ), fᵢ′(δ))` of point `i`.
    fn point_law(&self, i: usize, closure: f64) -> (f64, f64);
    /// Says what and where point `i` is at time `t`, for error reports.
    fn describe_point(&self, i: usize, _t: f64) -> String {
        format!("point nonlinearity {i}")
    }
}

/// One term of a point constraint: `(dof, [wₖ, ẇₖ, ẅₖ])`, its weight and the weight's first
/// and second time derivatives.
pub type ConstraintTerm = (usize, [f64; 3]);

/// *Point constraints*: `δᵢ(t, u) = bᵢ(t)ᵀu + sᵢ(t) = 0`, held by forces `λᵢ bᵢ` on the
/// left-hand side (`M ü + C u̇ + K u + Σ λᵢ bᵢ = f`) whose multipliers λᵢ the stepper solves
/// for — a wheel held on its rail (permanent contact), `bᵢ` the wheel (−1) and the rail's
/// shape functions under it, `sᵢ` the rail-top profile. The DOF of the first term is the
/// constraint's *follower*: after each step it is set so that `δᵢ = δ̇ᵢ = 0` hold exactly
/// (the step itself holds `δ̈ᵢ = 0`); a follower belongs to one constraint only and its
/// weight is not 0.
pub trait PointConstraints {
    /// Number of constraints.
    fn constraint_count(&self) -> usize;
    /// Constraint `i` at time `t`: writes its terms into `terms` and returns `(count, [s, ṡ, s̈])`.
    /// Must not allocate.
    fn constraint_terms(
        &self,
        i: usize,
        t: f64,
        terms: &mut [ConstraintTerm; MAX_POINT_TERMS],
    ) -> (usize, [f64; 3]);
    /// Says what and where constraint `i` is at time `t`, for error reports.
    fn describe_constraint(&self, i: usize, _t: f64) -> String {
        format!("constraint {i}")
    }
}

/// *Field points*: the field forces ([`NonlinearForces::add_field_forces`]) written as
/// `Σᵢ hᵢ(δᵢ, δ̇ᵢ) bᵢ` along fixed vectors `bᵢ`, with `δᵢ = bᵢᵀu` and `hᵢ` a layer's departure
/// from the linear reference in K and C (the rail bed's nonlinear connections). A solver may
/// then work on each force on its own compliance (`nonlinear/`).
pub trait FieldPoints {
    /// Number of field points.
    fn field_point_count(&self) -> usize;
    /// Field point `i`: writes `bᵢ` as `(dof, weight)` into `terms` and returns the count (0:
    /// this point has no vector of at most [`MAX_FIELD_TERMS`] entries). Must not allocate.
    fn field_point_terms(&self, i: usize, terms: &mut [(usize, f64); MAX_FIELD_TERMS]) -> usize;
    /// `(hᵢ, ∂hᵢ/∂δ, ∂hᵢ/∂δ̇)` of field point `i` at closure δ and rate δ̇.
    fn field_point_law(&self, i: usize, closure: f64, rate: f64) -> (f64, f64, f64);
    /// A region of (δ, δ̇) where field point `i`'s `hᵢ` and its slopes are exactly zero, if
    /// known: the solver then tests it inline instead of calling
    /// [`field_point_law`](Self::field_point_law). `None` (the default): no such shortcut.
    fn field_point_region(&self, _i: usize) -> Option<FieldRegion> {
        None
    }
}

/// Where a field point is on its reference (`h = 0`, zero slopes): `δ ≥ closure_from` and
/// `stiffness·δ + damping·δ̇ > force_from`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldRegion {
    /// Least closure of the region.
    pub closure_from: f64,
    /// Coefficient of δ in the force condition.
    pub stiffness: f64,
    /// Coefficient of δ̇ in the force condition.
    pub damping: f64,
    /// The force condition's bound (`-∞`: none).
    pub force_from: f64,
}

impl FieldRegion {
    /// A region no state is in (for points without one).
    pub const EMPTY: Self =
        Self { closure_from: f64::INFINITY, stiffness: 0.0, damping: 0.0, force_from: f64::INFINITY };

    /// Whether (δ, δ̇) lies in the region (NaN never does).
    #[inline]
    pub fn contains(&self, closure: f64, rate: f64) -> bool {
        closure >= self.closure_from && self.stiffness * closure + self.damping * rate > self.force_from
    }
}

/// No point nonlinearities: the view a solver uses where a system has none.
pub(crate) struct NoPoints;

impl PointForces for NoPoints {
    fn point_count(&self) -> usize {
        0
    }
    fn point_terms(&self, _i: usize, _t: f64, _terms: &mut [(usize, f64); MAX_POINT_TERMS]) -> (usize, f64) {
        (0, 0.0)
    }
    fn point_law(&self, _i: usize, _closure: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// No field points: the view a solver uses where a system has none.
pub(crate) struct NoFieldPoints;

impl FieldPoints for NoFieldPoints {
    fn field_point_count(&self) -> usize {
        0
    }
    fn field_point_terms(&self, _i: usize, _terms: &mut [(usize, f64); MAX_FIELD_TERMS]) -> usize {
        0
    }
    fn field_point_law(&self, _i: usize, _closure: f64, _rate: f64) -> (f64, f64, f64) {
        (0.0, 0.0, 0.0)
    }
}

/// Displacements, velocities and accelerations at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Displacements u.
    pub u: Vec<f64>,
    /// Velocities u̇.
    pub v: Vec<f64>,
    /// Accelerations ü.
    pub a: Vec<f64>,
}

impl State {
    /// The state at rest, `u = u̇ = 0`.
    pub fn at_rest(n: usize) -> Self {
        Self { u: vec![0.0; n], v: vec![0.0; n], a: vec![0.0; n] }
    }
}

/// Type of the load function of a [`LinearSystem`].
pub type LoadFn = Box<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// A linear system given directly by its matrices and a load closure.
pub struct LinearSystem {
    /// M.
    pub mass: SparseMatrix,
    /// C.
    pub damping: SparseMatrix,
    /// K.
    pub stiffness: SparseMatrix,
    /// `f(t)` written into the slice; `None` = unloaded.
    pub load: Option<LoadFn>,
}

impl SecondOrderSystem for LinearSystem {
    fn dim(&self) -> usize {
        self.mass.nrows()
    }
    fn mass(&self) -> &SparseMatrix {
        &self.mass
    }
    fn damping(&self) -> &SparseMatrix {
        &self.damping
    }
    fn stiffness(&self) -> &SparseMatrix {
        &self.stiffness
    }
    fn external_force(&self, t: f64, out: &mut [f64]) {
        match &self.load {
            Some(f) => f(t, out),
            None => out.iter_mut().for_each(|x| *x = 0.0),
        }
    }
}

/// Energy `½ u̇ᵀ M u̇ + ½ uᵀ K u` of a state (J for a structural model).
pub fn mechanical_energy(system: &dyn SecondOrderSystem, state: &State) -> f64 {
    use btcs_model::linalg::quadratic_form;
    0.5 * quadratic_form(system.mass(), &state.v) + 0.5 * quadratic_form(system.stiffness(), &state.u)
}

/// Adds the point nonlinearities' forces `Σ fᵢ(bᵢᵀu + sᵢ) bᵢ` at `u` to `out`. Allocation-free.
pub fn add_point_forces(system: &dyn PointForces, t: f64, u: &[f64], out: &mut [f64]) {
    let mut terms = [(0usize, 0.0f64); MAX_POINT_TERMS];
    for i in 0..system.point_count() {
        let (len, s) = system.point_terms(i, t, &mut terms);
        let delta = s + terms[..len].iter().map(|&(d, w)| w * u[d]).sum::<f64>();
        let (f, _) = system.point_law(i, delta);
        if f != 0.0 {
            for &(d, w) in &terms[..len] {
                out[d] += f * w;
            }
        }
    }
}
