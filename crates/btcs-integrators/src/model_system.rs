//! The model stage's [`Model`] seen as a [`SecondOrderSystem`], and its probe recorder seen as
//! an [`Observer`]: the only place where this crate meets the model.

use std::ops::ControlFlow;

use btcs_model::linalg::SparseMatrix;
use btcs_model::{Model, ProbeRecorder};

use crate::executor::Observer;
use crate::system::{
    ConstraintTerm, FieldPoints, FieldRegion, MAX_FIELD_TERMS, MAX_POINT_TERMS, NonlinearForces,
    PointConstraints, PointForces, SecondOrderSystem, State,
};

impl SecondOrderSystem for Model {
    fn dim(&self) -> usize {
        self.structure.dim()
    }
    fn mass(&self) -> &SparseMatrix {
        &self.structure.mass
    }
    fn damping(&self) -> &SparseMatrix {
        &self.structure.damping
    }
    fn stiffness(&self) -> &SparseMatrix {
        &self.structure.stiffness
    }
    fn external_force(&self, t: f64, out: &mut [f64]) {
        Model::external_force(self, t, out)
    }
    fn describe_dof(&self, dof: usize) -> String {
        self.structure.describe_dof(dof)
    }
    fn nonlinear(&self) -> Option<&dyn NonlinearForces> {
        self.nonlinear.then_some(self as &dyn NonlinearForces)
    }
    fn static_initial_guess(&self, t: f64, u: &mut [f64]) {
        self.structure.place_vehicles_on_profile(t, u);
    }
    fn constraints(&self) -> Option<&dyn PointConstraints> {
        (self.structure.permanent_contact() && self.structure.wheel_count() > 0)
            .then_some(self as &dyn PointConstraints)
    }
}

/// A permanent contact's wheels, each held on its rail.
impl PointConstraints for Model {
    fn constraint_count(&self) -> usize {
        self.structure.wheel_count()
    }
    fn constraint_terms(
        &self,
        i: usize,
        t: f64,
        terms: &mut [ConstraintTerm; MAX_POINT_TERMS],
    ) -> (usize, [f64; 3]) {
        let (v, j) = self.structure.wheel_of(i);
        self.structure.held_wheel_terms(v, j, t, terms)
    }
    fn describe_constraint(&self, i: usize, t: f64) -> String {
        let (v, j) = self.structure.wheel_of(i);
        format!("{} (held on the rail)", self.structure.describe_wheel(v, j, t))
    }
}

impl NonlinearForces for Model {
    fn add_nonlinear_forces(&self, t: f64, u: &[f64], v: &[f64], out: &mut [f64]) {
        self.structure.connections.add_pseudo_forces(u, v, out);
        self.structure.add_contact_forces(t, u, out);
    }
    fn nonlinear_tangent(&self, t: f64, u: &[f64], v: &[f64], out: &mut Vec<(usize, usize, f64, f64)>) {
        self.structure.connections.tangent_corrections(u, v, out);
        self.structure.contact_tangent(t, u, false, out);
    }
    fn points(&self) -> Option<&dyn PointForces> {
        (self.structure.wheel_count() > 0).then_some(self as &dyn PointForces)
    }
    fn field_points(&self) -> Option<&dyn FieldPoints> {
        (!self.nonlinear_connections.is_empty()).then_some(self as &dyn FieldPoints)
    }
    fn has_field_forces(&self) -> bool {
        self.structure.connections.any_nonlinear()
    }
    fn add_field_forces(&self, _t: f64, u: &[f64], v: &[f64], out: &mut [f64]) {
        self.structure.connections.add_pseudo_forces(u, v, out);
    }
    fn field_tangent(&self, _t: f64, u: &[f64], v: &[f64], out: &mut Vec<(usize, usize, f64, f64)>) {
        self.structure.connections.tangent_corrections(u, v, out);
    }
    fn static_start_tangent(&self, t: f64, out: &mut Vec<(usize, usize, f64, f64)>) {
        let zero = vec![0.0; self.structure.dim()];
        self.structure.contact_tangent(t, &zero, true, out);
    }
}

impl PointForces for Model {
    fn point_count(&self) -> usize {
        self.structure.wheel_count()
    }
    fn point_terms(&self, i: usize, t: f64, terms: &mut [(usize, f64); MAX_POINT_TERMS]) -> (usize, f64) {
        let (v, j) = self.structure.wheel_of(i);
        self.structure.wheel_terms(v, j, t, terms)
    }
    fn point_law(&self, _i: usize, closure: f64) -> (f64, f64) {
        self.structure.contact.as_ref().map_or((0.0, 0.0), |c| c.force(closure))
    }
    fn describe_point(&self, i: usize, t: f64) -> String {
        let (v, j) = self.structure.wheel_of(i);
        self.structure.describe_wheel(v, j, t)
    }
}

impl FieldPoints for Model {
    fn field_point_count(&self) -> usize {
        self.nonlinear_connections.len()
    }
    fn field_point_terms(&self, i: usize, terms: &mut [(usize, f64); MAX_FIELD_TERMS]) -> usize {
        let own = self.structure.connections.terms_of(self.nonlinear_connections[i]);
        if own.len() > MAX_FIELD_TERMS {
            return 0;
        }
        terms[..own.len()].copy_from_slice(own);
        own.len()
    }
    fn field_point_law(&self, i: usize, closure: f64, rate: f64) -> (f64, f64, f64) {
        self.structure.connections.departure(self.nonlinear_connections[i], closure, rate)
    }
    fn field_point_region(&self, i: usize) -> Option<FieldRegion> {
        let ((k0, c0), r) = self.structure.connections.reference_region(self.nonlinear_connections[i])?;
        Some(FieldRegion {
            closure_from: r.closure_from,
            stiffness: k0,
            damping: c0,
            force_from: r.force_from,
        })
    }
}

/// Records a model's probes as the run goes.
pub struct ModelRecorder<'m> {
    /// The model whose connections the bed probes read.
    pub model: &'m Model,
    /// The recorder.
    pub recorder: ProbeRecorder,
}

impl Observer for ModelRecorder<'_> {
    fn observe(&mut self, step: usize, t: f64, s: &State) -> ControlFlow<()> {
        self.recorder.record(&self.model.structure, step, t, &s.u, &s.v, &s.a);
        ControlFlow::Continue(())
    }
    fn finish(&mut self, step: usize, t: f64, s: &State) {
        self.recorder.record_last(&self.model.structure, step, t, &s.u, &s.v, &s.a);
    }
}
