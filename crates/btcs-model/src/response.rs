//! Response histories: the data passed from the time integration to the criteria.

use crate::assembly::StructuralModel;
use crate::foundation::Reaction;
use crate::probe::{CompiledProbe, ProbeKind};

/// A position on a car body whose vertical acceleration is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyPosition {
    /// The body's centre of mass.
    Centre,
    /// Over the front bogie.
    Front,
    /// Over the rear bogie.
    Rear,
}

/// A recorded point of a vehicle's body: which body (`None` for a vehicle of one body,
/// named `body`; `Some(k)`, 1-based, for `body<k>` of an articulated set) and where on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BodyPoint {
    /// Which body.
    pub body: Option<usize>,
    /// Where on it.
    pub at: BodyPosition,
}

impl BodyPoint {
    /// The point's part of a channel name: `body.acceleration`, `body2.acceleration.front`.
    pub fn suffix(&self) -> String {
        let body = self.body.map_or_else(|| "body".to_string(), |k| format!("body{k}"));
        match self.at {
            BodyPosition::Centre => format!("{body}.acceleration"),
            BodyPosition::Front => format!("{body}.acceleration.front"),
            BodyPosition::Rear => format!("{body}.acceleration.rear"),
        }
    }
}

/// What a channel records, for the stages that read histories by meaning — the criteria and
/// the figures — instead of by name. The model sets it where it makes the channel; a reader
/// of `histories.csv`, which holds names only, recovers it with [`ChannelKind::of_name`].
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChannelKind {
    /// A probe of the scenario's `[[probes]]` (or any channel of no other kind).
    Probe,
    /// The contact force of wheel `wheel` (1-based) of vehicle `vehicle`, N.
    WheelContact {
        /// Vehicle name.
        vehicle: String,
        /// Wheel, 1-based.
        wheel: usize,
    },
    /// The rail-bed load under that wheel (the top layer's support nearest to it), N.
    WheelBedLoad {
        /// Vehicle name.
        vehicle: String,
        /// Wheel, 1-based.
        wheel: usize,
    },
    /// The vertical displacement of wheel `wheel` (1-based) of vehicle `vehicle`, m (from
    /// its unloaded position, positive up), recorded with `[output] wheels = true`.
    WheelDisplacement {
        /// Vehicle name.
        vehicle: String,
        /// Wheel, 1-based.
        wheel: usize,
    },
    /// That wheel's vertical velocity, m/s.
    WheelVelocity {
        /// Vehicle name.
        vehicle: String,
        /// Wheel, 1-based.
        wheel: usize,
    },
    /// A car body's vertical acceleration at `point`, m/s².
    BodyAcceleration {
        /// Vehicle name.
        vehicle: String,
        /// Where on which body.
        point: BodyPoint,
    },
}

impl ChannelKind {
    /// The channel name the model gives a channel of this kind (`car2.wheel1.contact`,
    /// `car2.wheel1.bed-load`, `car2.body.acceleration.front`); `None` for a probe, which is
    /// named by the scenario.
    pub fn name(&self) -> Option<String> {
        match self {
            ChannelKind::Probe => None,
            ChannelKind::WheelContact { vehicle, wheel } => Some(format!("{vehicle}.wheel{wheel}.contact")),
            ChannelKind::WheelBedLoad { vehicle, wheel } => Some(format!("{vehicle}.wheel{wheel}.bed-load")),
            ChannelKind::WheelDisplacement { vehicle, wheel } => {
                Some(format!("{vehicle}.wheel{wheel}.displacement"))
            }
            ChannelKind::WheelVelocity { vehicle, wheel } => Some(format!("{vehicle}.wheel{wheel}.velocity")),
            ChannelKind::BodyAcceleration { vehicle, point } => Some(format!("{vehicle}.{}", point.suffix())),
        }
    }

    /// The kind of a channel read back by name, among the vehicles `vehicles` of the run (a
    /// name of no vehicle is a probe); the inverse of [`ChannelKind::name`].
    pub fn of_name(name: &str, vehicles: &[&str]) -> Self {
        // The longest vehicle name that prefixes `name.` (a vehicle may be named `car1.x`).
        let Some((vehicle, rest)) = vehicles
            .iter()
            .filter_map(|v| name.strip_prefix(v).and_then(|r| r.strip_prefix('.')).map(|r| (*v, r)))
            .max_by_key(|(v, _)| v.len())
        else {
            return ChannelKind::Probe;
        };
        let vehicle = vehicle.to_string();
        let wheel = |r: &str, what: &str| {
            r.strip_prefix("wheel")
                .and_then(|r| r.strip_suffix(what))
                .and_then(|k| k.strip_suffix('.'))
                .and_then(|k| k.parse::<usize>().ok())
                .filter(|&k| k > 0)
        };
        if let Some(w) = wheel(rest, "contact") {
            return ChannelKind::WheelContact { vehicle, wheel: w };
        }
        if let Some(w) = wheel(rest, "bed-load") {
            return ChannelKind::WheelBedLoad { vehicle, wheel: w };
        }
        if let Some(w) = wheel(rest, "displacement") {
            return ChannelKind::WheelDisplacement { vehicle, wheel: w };
        }
        if let Some(w) = wheel(rest, "velocity") {
            return ChannelKind::WheelVelocity { vehicle, wheel: w };
        }
        let (head, at) = match (rest.strip_suffix(".front"), rest.strip_suffix(".rear")) {
            (Some(h), _) => (h, BodyPosition::Front),
            (_, Some(h)) => (h, BodyPosition::Rear),
            _ => (rest, BodyPosition::Centre),
        };
        let body = match head.strip_suffix(".acceleration") {
            Some("body") => Some(None),
            Some(b) => {
                b.strip_prefix("body").and_then(|k| k.parse::<usize>().ok()).filter(|&k| k > 0).map(Some)
            }
            None => None,
        };
        match body {
            Some(body) => ChannelKind::BodyAcceleration { vehicle, point: BodyPoint { body, at } },
            None => ChannelKind::Probe,
        }
    }

    /// The vehicle this channel belongs to, if any.
    pub fn vehicle(&self) -> Option<&str> {
        match self {
            ChannelKind::Probe => None,
            ChannelKind::WheelContact { vehicle, .. }
            | ChannelKind::WheelBedLoad { vehicle, .. }
            | ChannelKind::WheelDisplacement { vehicle, .. }
            | ChannelKind::WheelVelocity { vehicle, .. }
            | ChannelKind::BodyAcceleration { vehicle, .. } => Some(vehicle),
        }
    }
}

/// The recorded history of one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Probe name.
    pub name: String,
    /// What it records.
    pub kind: ChannelKind,
    /// SI unit of the values.
    pub unit: &'static str,
    /// One value per recorded time.
    pub values: Vec<f64>,
    /// When the recorded point is inside the zone of interest, s: a wheel's own passage
    /// (from reaching the zone's start to leaving its end), a body's that of its car's
    /// wheels; `None` for a point at rest or without a zone. Criteria with
    /// `window = "each-in-zone"` read each channel over its own.
    pub inside: Option<[f64; 2]>,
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
    /// Every connection of any bed-integral probe (sorted, once each), and per connection
    /// its closure rate and reaction at the step being recorded: the integrals over one
    /// zone (d21–d23) share one evaluation of its connections a step instead of one each.
    bed_connections: Vec<usize>,
    bed_samples: Vec<(f64, Reaction)>,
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
                kind: p.channel.clone(),
                unit: p.quantity.unit(),
                values: Vec::with_capacity(records),
                inside: p.inside,
            })
            .collect();
        let energy = vec![(f64::NAN, 0.0, 0.0); probes.len()];
        let mut bed_connections: Vec<usize> =
            probes.iter().filter_map(|p| p.bed_integral_connections()).flatten().copied().collect();
        bed_connections.sort_unstable();
        bed_connections.dedup();
        let none = Reaction { force: 0.0, stiffness: 0.0, damping: 0.0 };
        let bed_samples = vec![(0.0, none); bed_connections.last().map_or(0, |&c| c + 1)];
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
            bed_connections,
            bed_samples,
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
        if self.probes.iter().any(|p| p.bed_integral_open(t)) {
            let connections = &structure.connections;
            for &c in &self.bed_connections {
                self.bed_samples[c] = (connections.closure(c, u, v).1, connections.reaction(c, u, v));
            }
        }
        let samples = &self.bed_samples;
        for (p, e) in self.probes.iter().zip(self.energy.iter_mut()) {
            let power = match p.kind {
                ProbeKind::BedIntegral { .. } => p.bed_integrand(structure, t, |c| samples[c]),
                ProbeKind::BedEnergy { .. } => p.evaluate(structure, t, u, v, a),
                _ => continue,
            };
            if e.0.is_finite() {
                e.2 += 0.5 * (power + e.1) * (t - e.0);
            }
            (e.0, e.1) = (t, power);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_names_and_kinds_are_inverse() {
        let vehicles = ["car1", "car2", "set.a"];
        let point = |body, at| BodyPoint { body, at };
        let kinds = [
            ChannelKind::WheelContact { vehicle: "car2".into(), wheel: 3 },
            ChannelKind::WheelBedLoad { vehicle: "car1".into(), wheel: 12 },
            ChannelKind::BodyAcceleration {
                vehicle: "car2".into(),
                point: point(None, BodyPosition::Centre),
            },
            ChannelKind::BodyAcceleration {
                vehicle: "set.a".into(),
                point: point(Some(2), BodyPosition::Front),
            },
            ChannelKind::BodyAcceleration { vehicle: "car1".into(), point: point(None, BodyPosition::Rear) },
        ];
        for k in kinds {
            let name = k.name().unwrap();
            assert_eq!(ChannelKind::of_name(&name, &vehicles), k, "{name}");
        }
        for probe in [
            "midspan_w",
            "car3.wheel1.contact",
            "car2.wheel0.contact",
            "car2.wheelx.contact",
            "car2.body0.acceleration",
            "car2.bodywork.acceleration",
            "car2.wheel1.contact.x",
        ] {
            assert_eq!(ChannelKind::of_name(probe, &vehicles), ChannelKind::Probe, "{probe}");
        }
    }
}
