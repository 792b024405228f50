//! Response histories: the data passed from the time integration to the criteria.

use crate::assembly::StructuralModel;
use crate::probe::{CompiledProbe, ProbeKind};

/// The recorded history of one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Probe name.
    pub name: String,
    /// SI unit of the values.
    pub unit: &'static str,
    /// One value per recorded time.
    pub values: Vec<f64>,
}

/// Time histories of every probe of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Response {
    /// Recorded times, s.
    pub time: Vec<f64>,
    /// One channel per probe, in scenario order.
    pub channels: Vec<Channel>,
    /// The passage window `[t_from, t_to]`, s: from the first axle entering the zone of
    /// interest to the last one leaving it (criteria without their own window use it);
    /// `None` when nothing moves through a zone.
    pub window: Option<[f64; 2]>,
    /// The bridge's three lowest distinct natural frequencies, Hz (for the EN 1990 cut-off of
    /// deck accelerations); empty without a bridge.
    pub bridge_frequencies: Vec<f64>,
}

impl Response {
    /// The channel named `name`.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// Records probes into a [`Response`] without allocating during the run: every buffer is
/// reserved for the announced number of records up front.
#[derive(Debug, Clone)]
pub struct ProbeRecorder {
    probes: Vec<CompiledProbe>,
    every: usize,
    response: Response,
    /// Per probe: (time, integrand) of the last step and the integral so far (energy and
    /// bed-integral probes, integrated over time by the trapezoidal rule every step).
    energy: Vec<(f64, f64, f64)>,
}

impl ProbeRecorder {
    /// A recorder for `steps` time steps (plus the initial state), keeping every `every`-th.
    pub fn new(probes: Vec<CompiledProbe>, steps: usize, every: usize) -> Self {
        let every = every.max(1);
        let records = steps / every + 2;
        let channels = probes
            .iter()
            .map(|p| Channel {
                name: p.name.clone(),
                unit: p.quantity.unit(),
                values: Vec::with_capacity(records),
            })
            .collect();
        let energy = vec![(f64::NAN, 0.0, 0.0); probes.len()];
        Self {
            probes,
            every,
            response: Response {
                time: Vec::with_capacity(records),
                channels,
                window: None,
                bridge_frequencies: vec![],
            },
            energy,
        }
    }

    /// Sees step `step` (0 = initial state): integrates energy probes (every step, by the
    /// trapezoidal rule) and records the probes if the step is due.
    #[inline]
    pub fn record(
        &mut self,
        structure: &StructuralModel,
        step: usize,
        t: f64,
        u: &[f64],
        v: &[f64],
        a: &[f64],
    ) {
        self.integrate_energy(structure, t, u, v, a);
        if step.is_multiple_of(self.every) {
            self.push(structure, t, u, v, a);
        }
    }

    /// Records the final step even when it is not a multiple of `every`.
    pub fn record_last(
        &mut self,
        structure: &StructuralModel,
        step: usize,
        t: f64,
        u: &[f64],
        v: &[f64],
        a: &[f64],
    ) {
        if !step.is_multiple_of(self.every) {
            self.push(structure, t, u, v, a);
        }
    }

    fn integrate_energy(&mut self, structure: &StructuralModel, t: f64, u: &[f64], v: &[f64], a: &[f64]) {
        for (p, e) in self.probes.iter().zip(self.energy.iter_mut()) {
            if let ProbeKind::BedEnergy { .. } | ProbeKind::BedIntegral { .. } = p.kind {
                let power = p.evaluate(structure, t, u, v, a);
                if e.0.is_finite() {
                    e.2 += 0.5 * (power + e.1) * (t - e.0);
                }
                (e.0, e.1) = (t, power);
            }
        }
    }

    fn push(&mut self, structure: &StructuralModel, t: f64, u: &[f64], v: &[f64], a: &[f64]) {
        self.response.time.push(t);
        for ((p, c), e) in self.probes.iter().zip(self.response.channels.iter_mut()).zip(&self.energy) {
            let value = match p.kind {
                ProbeKind::BedEnergy { .. } | ProbeKind::BedIntegral { .. } => e.2,
                _ => p.evaluate(structure, t, u, v, a),
            };
            c.values.push(value);
        }
    }

    /// The recorded response.
    pub fn into_response(self) -> Response {
        self.response
    }

    /// The histories recorded so far.
    pub fn response(&self) -> &Response {
        &self.response
    }
}
