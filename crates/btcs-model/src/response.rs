//! Response histories: the data passed from the time integration to the criteria.

use crate::probe::CompiledProbe;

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
        Self {
            probes,
            every,
            response: Response {
                time: Vec::with_capacity(records),
                channels,
            },
        }
    }

    /// Records step `step` (0 = initial state) if it is due.
    #[inline]
    pub fn record(&mut self, step: usize, t: f64, u: &[f64], v: &[f64], a: &[f64]) {
        if step % self.every != 0 {
            return;
        }
        self.response.time.push(t);
        for (p, c) in self.probes.iter().zip(self.response.channels.iter_mut()) {
            c.values.push(p.evaluate(u, v, a));
        }
    }

    /// Records the final step even when it is not a multiple of `every`.
    pub fn record_last(&mut self, step: usize, t: f64, u: &[f64], v: &[f64], a: &[f64]) {
        if step % self.every != 0 {
            self.response.time.push(t);
            for (p, c) in self.probes.iter().zip(self.response.channels.iter_mut()) {
                c.values.push(p.evaluate(u, v, a));
            }
        }
    }

    /// The recorded response.
    pub fn into_response(self) -> Response {
        self.response
    }
}
