//! The time-step loop allocates nothing: a counting global allocator watches 2000 steps of
//! the Frýba model (load vector, Newmark/HHT step, probe recording), for both solvers.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use btcs::integrators::{HhtAlpha, Integrator, Newmark, State, StepOptions};
use btcs::model::ProbeRecorder;
use btcs::model::linalg::SolverChoice;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let text = include_str!("../examples/verification/fryba.toml")
        .replace("# undamped: no [structure.beams.damping]", "damping = { ratio = 0.02 }");
    let s = btcs::diagnostics::parse(&text, "f.toml", btcs::diagnostics::Format::Toml).unwrap();
    let model = btcs::prepare(&s).unwrap().model;
    let n = model.structure.dim();
    for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
        for scheme in [&Newmark::average_acceleration() as &dyn Integrator, &HhtAlpha { alpha: -0.1 }] {
            let options = StepOptions { solver: choice, ..StepOptions::default() };
            let mut stepper = scheme.prepare(&model, 1e-4, 0.0, State::at_rest(n), &options).unwrap();
            let mut recorder = ProbeRecorder::new(model.probes.clone(), 2000, 1);
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            for k in 0..2000 {
                stepper.step().unwrap();
                let st = stepper.state();
                recorder.record(&model.structure, k + 1, stepper.time(), &st.u, &st.v, &st.a);
            }
            let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
            assert_eq!(during, 0, "{} with {choice:?}: {during} allocations in 2000 steps", scheme.label());
        }
    }
}
