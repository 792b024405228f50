//! Signal processing of recorded histories: the zero-phase Butterworth low-pass that deck
//! accelerations are read through, and EN 1990's cut-off frequency for it.
//!
//! Hand-written rather than taken from a DSP crate: a few lines, no allocation beyond the
//! padded copy, and checked against scipy's `sosfiltfilt` to round-off (`tests/filters.rs`).

/// EN 1990 A2.4.4.2.1's highest frequency to consider: max(30 Hz, 1.5 f₁, f₃).
pub fn en1990_cutoff(frequencies: &[f64]) -> f64 {
    let f1 = frequencies.first().copied().unwrap_or(0.0);
    let f3 = frequencies.get(2).copied().unwrap_or(0.0);
    30.0f64.max(1.5 * f1).max(f3)
}

/// Zero-phase 4th-order Butterworth low-pass of `x` sampled at `fs` Hz: two biquads by the
/// bilinear transform with pre-warping, run forwards then backwards, with the ends treated as
/// scipy's `sosfiltfilt` treats them — the signal extended at each end by its odd reflection
/// (`PAD` samples), and each pass started in the steady state of its first value — so that
/// the result is scipy's `sosfiltfilt(butter(4, fc, fs=fs, output="sos"), x)` to round-off
/// (`tests/filters.rs`) and a constant passes unchanged. No filtering at or above Nyquist.
pub fn low_pass(x: &[f64], cutoff: f64, fs: f64) -> Vec<f64> {
    if x.is_empty() || cutoff >= 0.5 * fs {
        return x.to_vec();
    }
    let k = (std::f64::consts::PI * cutoff / fs).tan();
    // [b0, b1, b2, a1, a2] per section, a0 = 1.
    let sections: Vec<[f64; 5]> = [0.541_196_100_146_197, 1.306_562_964_876_376_5]
        .iter()
        .map(|&q| {
            let norm = 1.0 / (1.0 + k / q + k * k);
            let b0 = k * k * norm;
            [b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm]
        })
        .collect();
    // scipy's default pad length, 3 (2 sections + 1), at most the signal's length − 1.
    const PAD: usize = 15;
    let n = x.len();
    let pad = PAD.min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    // One pass of the cascade in transposed direct form II, each section starting in the
    // steady state of a constant input equal to the first sample (scipy's `sosfilt_zi`).
    let pass = |v: &mut Vec<f64>| {
        let mut level = v[0];
        for s in &sections {
            let gain = (s[0] + s[1] + s[2]) / (1.0 + s[3] + s[4]);
            let y0 = gain * level;
            let mut z2 = s[2] * level - s[4] * y0;
            let mut z1 = s[1] * level - s[3] * y0 + z2;
            for u in v.iter_mut() {
                let y = s[0] * *u + z1;
                z1 = s[1] * *u - s[3] * y + z2;
                z2 = s[2] * *u - s[4] * y;
                *u = y;
            }
            level = y0;
        }
    };
    pass(&mut ext);
    ext.reverse();
    pass(&mut ext);
    ext.reverse();
    ext[pad..pad + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_low_pass_keeps_slow_motion_and_removes_fast() {
        let fs = 1000.0;
        let t: Vec<f64> = (0..4000).map(|i| i as f64 / fs).collect();
        let tau = std::f64::consts::TAU;
        let slow: Vec<f64> = t.iter().map(|t| (tau * 5.0 * t).sin()).collect();
        let mixed: Vec<f64> = t.iter().zip(&slow).map(|(t, s)| s + (tau * 150.0 * t).sin()).collect();
        let y = low_pass(&mixed, 30.0, fs);
        // Away from the ends, the 5 Hz wave is kept (gain |H(5)|² ≈ 1) and 150 Hz is gone.
        let worst = y[500..3500].iter().zip(&slow[500..3500]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 0.01, "{worst}");
        // A constant passes unchanged.
        assert!(low_pass(&[2.0; 100], 30.0, fs).iter().all(|v| (v - 2.0).abs() < 1e-12));
    }
}
