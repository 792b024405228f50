//! The zero-phase Butterworth low-pass of the deck-acceleration criterion against scipy's
//! `sosfiltfilt(butter(4, fc, fs=fs, output="sos"), x)` on the same signal
//! (`tests/data/low_pass_reference.csv`, written by `bench/scipy/low_pass_reference.py`).

use btcs::criteria::signal::low_pass;

const REFERENCE: &str = include_str!("data/low_pass_reference.csv");

#[test]
fn the_low_pass_is_scipys_sosfiltfilt() {
    // The same 4th-order Butterworth (bilinear transform with pre-warping: scipy's `butter`),
    // run forwards and backwards, with scipy's treatment of the ends (odd extension by 15
    // samples, each pass started in the steady state of its first value). Tolerance 1e-9 of
    // the signal's largest value everywhere (round-off of two 2 000-sample recursions).
    // Before the ends were treated alike, each pass started at rest at the first value it
    // met: the interior agreed to 3.7e-14, the first and last 0.4 s differed by up to 22 %.
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for line in REFERENCE.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let (a, b) = line.split_once(',').unwrap();
        x.push(a.parse::<f64>().unwrap());
        y.push(b.parse::<f64>().unwrap());
    }
    assert_eq!(x.len(), 2000);
    let ours = low_pass(&x, 30.0, 1000.0);
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst =
        |range: std::ops::Range<usize>| range.map(|i| (ours[i] - y[i]).abs()).fold(0.0f64, f64::max) / peak;
    let (interior, ends) = (worst(400..1600), worst(0..400).max(worst(1600..2000)));
    println!(
        "low-pass against scipy: interior {interior:.2e}, ends {ends:.2e} of the signal's peak {peak:.3}"
    );
    assert!(interior < 1e-9 && ends < 1e-9, "interior {interior:e}, ends {ends:e}");
    // The filter removes what lies above the cutoff: the 61 and 180 Hz parts are gone, the
    // 4 Hz part stays (its amplitude 0.8 within 1 %), as in scipy's result.
    let amplitude = |s: &[f64], f: f64| {
        let (mut c, mut d) = (0.0, 0.0);
        // One second (whole periods of every component, so they are orthogonal).
        for (i, v) in s.iter().enumerate().take(1500).skip(500) {
            let phase = 2.0 * std::f64::consts::PI * f * i as f64 / 1000.0;
            (c, d) = (c + v * phase.cos(), d + v * phase.sin());
        }
        2.0 * (c * c + d * d).sqrt() / 1000.0
    };
    for (f, expected) in [(4.0, 0.8), (61.0, 0.0), (180.0, 0.0)] {
        let a = amplitude(&ours, f);
        println!("{f} Hz: amplitude {a:.4}");
        assert!((a - expected).abs() < 0.01 + 0.01 * expected, "{f} Hz: amplitude {a}");
    }
}
