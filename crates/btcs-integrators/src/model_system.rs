//! The model stage's [`Model`] seen as a [`SecondOrderSystem`], and its probe recorder seen as
//! an [`Observer`]: the only place where this crate meets the model.

use std::ops::ControlFlow;

use btcs_model::linalg::SparseMatrix;
use btcs_model::{Model, ProbeRecorder};

use crate::executor::Observer;
use crate::system::{SecondOrderSystem, State};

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
}

impl Observer for ProbeRecorder {
    fn observe(&mut self, step: usize, t: f64, s: &State) -> ControlFlow<()> {
        self.record(step, t, &s.u, &s.v, &s.a);
        ControlFlow::Continue(())
    }
    fn finish(&mut self, step: usize, t: f64, s: &State) {
        self.record_last(step, t, &s.u, &s.v, &s.a);
    }
}
