//! Using btcs as a library: build a model in code, run it, read a probe history — no file.
//!
//! Run with `cargo run --release --example library`.

use btcs::criteria::{ProbeStatistic, Statistic};
use btcs::integrators::HhtAlpha;
use btcs::model::{
    BeamSpec, Damping, EulerBernoulli, MovingForce, ProbeSpec, Quantity, Share, StructureSpec,
};
use btcs::{AnalysisSpec, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Two 20 m spans, continuous over the middle support, 1 % damping at modes 1 and 2.
    let deck = BeamSpec {
        damping: Damping { ratio: Some(0.01), modes: Some([1, 2]), ..Damping::default() },
        ..BeamSpec::over_spans(
            "deck",
            vec![20.0, 20.0],
            0.5,
            Box::new(EulerBernoulli {
                youngs_modulus: 3.45e10,
                second_moment: 8.0,
                mass_per_length: 25_000.0,
            }),
        )
    };
    // A bogie: two 170 kN axles 2.5 m apart.
    let bogie = MovingForce { load: 1.7e5, offsets: vec![0.0, 2.5], start: 0.0, beam: None };
    let scenario = Scenario {
        title: "library example".into(),
        // The deck is the whole cross-section and the axle loads are whole axles (explicit
        // loads are applied as written; a library train would be applied in full too).
        share: Share::WholeTrack,
        structure: StructureSpec { beams: vec![deck] },
        loads: vec![Box::new(bogie)],
        probes: vec![ProbeSpec { x: 10.0, ..ProbeSpec::new("w_span1", Quantity::Displacement) }],
        criteria: vec![Box::new(ProbeStatistic::new("w_span1", Statistic::AbsMax))],
        // Everything else at its default: no gravity, no track, no vehicles, every step recorded.
        ..Scenario::new(
            300.0 / 3.6,
            AnalysisSpec {
                free_vibration: 0.5,
                integrator: Box::new(HhtAlpha { alpha: -0.05 }),
                ..AnalysisSpec::with_time_step(5e-4)
            },
        )
    };

    let outcome = btcs::simulate(&scenario)?;
    let w = outcome.response.channel("w_span1").expect("probe recorded");
    let (i_min, w_min) =
        w.values.iter().enumerate().fold((0, 0.0), |acc, (i, &v)| if v < acc.1 { (i, v) } else { acc });
    println!(
        "{} DOF, {} steps: largest deflection at x = 10 m is {:.3} mm at t = {:.3} s (criterion {} = {:.4e} {})",
        outcome.run.dofs,
        outcome.run.steps,
        -w_min * 1e3,
        outcome.response.time[i_min],
        outcome.criteria[0].name,
        outcome.criteria[0].value,
        outcome.criteria[0].unit,
    );
    Ok(())
}
