//! The time-step loop allocates nothing: a counting global allocator watches 2000 steps of
//! the Frýba model (load vector, Newmark/HHT step, probe recording), for both solvers.

// The counting global allocator must implement `GlobalAlloc`, an unsafe trait: the one
// place in the workspace that needs unsafe code (denied everywhere else).
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;

use common::Edit;

use btcs::integrators::{HhtAlpha, Integrator, Newmark, State, StepOptions};
use btcs::model::ProbeRecorder;
use btcs::model::linalg::SolverChoice;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the test harness's own threads (spawning the next
    /// test, reporting the last) must not count against the stepping loop.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn count() {
    // `try_with`: the thread-local may already be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let text = include_str!("../examples/verification/fryba.toml")
        .edit("# undamped: no [structure.beams.damping]", "damping = { ratio = 0.02 }");
    let s = btcs::diagnostics::parse(&text, "f.toml", btcs::diagnostics::Format::Toml).unwrap();
    let model = btcs::prepare(&s).unwrap().model;
    let n = model.structure.dim();
    for choice in [SolverChoice::Banded, SolverChoice::SparseCholesky] {
        for scheme in [&Newmark::average_acceleration() as &dyn Integrator, &HhtAlpha { alpha: -0.1 }] {
            let options = StepOptions { solver: choice, ..StepOptions::default() };
            let mut stepper = scheme.prepare(&model, 1e-4, 0.0, State::at_rest(n), &options).unwrap();
            let mut recorder = ProbeRecorder::new(model.probes.clone(), 2000, 1);
            let before = allocations();
            for k in 0..2000 {
                stepper.step().unwrap();
                let st = stepper.state();
                recorder.record(&model.structure, k + 1, stepper.time(), &st.u, &st.v, &st.a);
            }
            let during = allocations() - before;
            assert_eq!(during, 0, "{} with {choice:?}: {during} allocations in 2000 steps", scheme.label());
        }
    }
}

/// Steps a car over a 60 m track with the given pad and ballast laws for 1000 steps and
/// asserts: no refactorisation, no halved step, no allocation.
fn car_over_track_allocates_nothing(pad: &str, ballast: &str) {
    car_text_allocates_nothing(&common::car_over_track(pad, ballast, 80.0, 40.0, 3.0e-4, 0.1));
}

fn car_text_allocates_nothing(text: &str) {
    let s = btcs::diagnostics::parse(text, "car.toml", btcs::diagnostics::Format::Toml).unwrap();
    let model = btcs::prepare(&s).unwrap().model;
    let mut initial = State::at_rest(model.structure.dim());
    initial.u = btcs::integrators::static_equilibrium(&model, 0.0, SolverChoice::Auto).unwrap();
    let mut stepper =
        HhtAlpha { alpha: -0.05 }.prepare(&model, 1e-4, 0.0, initial, &StepOptions::default()).unwrap();
    let mut recorder = ProbeRecorder::new(model.probes.clone(), 1000, 1);
    let before = allocations();
    for k in 0..1000 {
        stepper.step().unwrap();
        let st = stepper.state();
        recorder.record(&model.structure, k + 1, stepper.time(), &st.u, &st.v, &st.a);
    }
    let during = allocations() - before;
    let stats = stepper.stats();
    assert_eq!(stats.subdivided_steps, 0);
    assert!(stats.refactorisations == 0, "{} refactorisations", stats.refactorisations);
    assert_eq!(during, 0, "{during} allocations in 1000 steps");
}

/// A 10-DOF car on unilateral Hertz contact over a discrete track: the contact's exact point
/// solution and its column pool run without allocating (a linear bed: no field forces).
#[test]
fn a_car_over_the_track_steps_without_allocating() {
    car_over_track_allocates_nothing(
        r#"{ type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }"#,
        r#"{ type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }"#,
    );
}

/// The same car held on the rail (permanent contact): the multipliers' small system and the
/// pool of compliance columns, refilled as the wheels cross elements, allocate nothing.
#[test]
fn a_car_held_on_the_rail_steps_without_allocating() {
    let text = common::car_over_track(
        r#"{ type = "kelvin-voigt", stiffness = 6.5e7, damping = 7.5e4 }"#,
        r#"{ type = "kelvin-voigt", stiffness = 1.3775e8, damping = 5.88e4 }"#,
        80.0,
        40.0,
        3.0e-4,
        0.1,
    )
    .edit("[contact]", "[contact]\nlaw = { type = \"permanent\" }");
    car_text_allocates_nothing(&text);
}

/// The reference paper's nonlinear bed — pads that lift onto their fastening's friction (v₀ = 0.01 m/s),
/// tensionless ballast — under the same car: with the local correction of the bed's forces
/// the iteration needs no refactorisation, so it allocates nothing either.
#[test]
fn a_car_over_the_nonlinear_bed_steps_without_allocating() {
    car_over_track_allocates_nothing(
        r#"{ type = "direction-dependent", stiffness = 6.5e7, damping = 7.5e4, friction = 5.0e3 }"#,
        r#"{ type = "tensionless", stiffness = 1.3775e8, damping = 5.88e4 }"#,
    );
}

#[test]
fn the_counter_sees_this_threads_allocations() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    assert!(allocations() > before && v.len() == 64);
}
