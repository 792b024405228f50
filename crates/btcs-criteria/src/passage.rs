//! The criteria of a train passage (the reference paper (Poliakov), section 3; `docs/criteria.md`): the D₂ vector
//! of space–time integrals of the rail-bed load (d21, d22, d23), the derailment safety R_min
//! and the wheel unloading ΔQ/Q, the comfort W_max, and the statistics of the rail-bed load
//! under the wheels of one car (the reference paper's figures 7–9).
//!
//! Every criterion reads the [`Response`] only. The integrals need the bed force at every
//! support and every step, which no probe history holds, so those criteria ask the model stage
//! for a `bed-integral` probe ([`Criterion::probes`]) that accumulates them during the run.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::probe::{BedMeasure, ProbeSpec, Quantity};
use btcs_model::register_plugin;
use btcs_model::registry::kind;
use btcs_model::response::{BodyPosition, Channel, ChannelKind, Response};
use serde::{Deserialize, Serialize};

use crate::keys::Window;
pub use crate::signal::{en1990_cutoff, low_pass};
use crate::{Basis, Criterion, CriterionError, Keys, Limits, Span};

/// The reference paper's minimum admissible wheel–rail force, N (derailment safety).
pub const R_LIMIT: f64 = 23_814.0;
/// The reference paper's maximum car-body vertical acceleration, m/s² (comfort).
pub const W_LIMIT: f64 = 0.35;
/// EN 1990 A2.4.4.2.1's limit of the deck acceleration on ballasted track, m/s².
pub const DECK_LIMIT: f64 = 3.5;

fn missing(criterion: &str, what: &str, response: &Response) -> CriterionError {
    CriterionError::MissingProbe {
        criterion: criterion.to_string(),
        probe: what.to_string(),
        known: response.channels.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", "),
    }
}

/// Samples of `c` inside the time window: the criterion's own (for `"each-in-zone"`, the
/// channel's time in the zone), else the passage window of the response (the train inside the
/// zone of interest), else all of them.
fn windowed<'r>(
    response: &'r Response,
    c: &'r Channel,
    window: Option<Window>,
) -> impl Iterator<Item = f64> + 'r {
    within(response, &c.values, Window::of(window, c, response))
}

/// What a criterion of moving points (wheels, car bodies) read: `channels` over its span's
/// window, and with `"each-in-zone"` each over its own.
fn moving_basis<'r>(
    channels: impl Iterator<Item = &'r Channel>,
    keys: &Keys,
    span: Span,
    response: &Response,
) -> Basis {
    let list: Vec<&Channel> = channels.collect();
    let each = matches!(keys.window, Some(Window::EachInZone(_)));
    Basis {
        channels: list.iter().map(|c| c.name.clone()).collect(),
        window: Basis::window_of(span, response),
        cutoff: None,
        channel_windows: if each {
            list.iter().map(|c| Window::of(keys.window, c, response)).collect()
        } else {
            Vec::new()
        },
    }
}

/// Values of `values` (one per sample of `response.time`) inside `window`; all of them
/// without one (the criteria whose default is the whole run).
fn within<'r>(
    response: &'r Response,
    values: &'r [f64],
    window: Option<[f64; 2]>,
) -> impl Iterator<Item = f64> + 'r {
    let [t0, t1] = window.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    response.time.iter().zip(values).filter(move |(t, _)| **t >= t0 && **t <= t1).map(|(_, v)| *v)
}

/// What a wheel channel records.
#[derive(Clone, Copy)]
enum WheelQuantity {
    /// The contact force (`<vehicle>.wheel<j>.contact`).
    Contact,
    /// The bed load under the wheel (`<vehicle>.wheel<j>.bed-load`).
    BedLoad,
}

/// The wheels' channels of `what`, optionally of one vehicle and one wheel (1-based), in
/// recording order.
fn wheel_channels<'r>(
    response: &'r Response,
    vehicle: Option<&'r str>,
    wheel: Option<usize>,
    what: WheelQuantity,
) -> impl Iterator<Item = &'r Channel> + 'r {
    response.channels.iter().filter(move |c| {
        let (v, j) = match (&c.kind, what) {
            (ChannelKind::WheelContact { vehicle, wheel }, WheelQuantity::Contact)
            | (ChannelKind::WheelBedLoad { vehicle, wheel }, WheelQuantity::BedLoad) => (vehicle, *wheel),
            _ => return false,
        };
        vehicle.is_none_or(|want| want == v) && wheel.is_none_or(|k| k == j)
    })
}

/// The car bodies' acceleration channels, optionally of one vehicle, at the centres only or
/// over the bogies too.
fn body_channels<'r>(
    response: &'r Response,
    vehicle: Option<&'r str>,
    centre_only: bool,
) -> impl Iterator<Item = &'r Channel> + 'r {
    response.channels.iter().filter(move |c| match &c.kind {
        ChannelKind::BodyAcceleration { vehicle: v, point } => {
            (!centre_only || point.at == BodyPosition::Centre) && vehicle.is_none_or(|want| want == v)
        }
        _ => false,
    })
}

/// One of the reference paper's D₂ integrals over a zone and the time the train is in it:
/// d21 = ∫∫ U² dx dt (`load`), d22 = ∫∫ (c_p(ẏ_rail − ẏ_bed))² dx dt (`damping`),
/// d23 = ∫∫ (U − Q)² dx dt (`deviation`), U the rail-bed load per metre (N/m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BedIntegral {
    /// Which integral.
    pub measure: BedMeasure,
    /// Target load Q of `deviation`, N/m (positive in compression).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<f64>,
    /// Layer whose load is integrated; default the top one (`pad` or `bed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layer: Option<String>,
    /// Zone `[from, to]`, m; default the bridge zone with its transitions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zone: Option<[f64; 2]>,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

impl BedIntegral {
    fn probe_name(&self) -> String {
        format!("criterion.{}", self.name())
    }
}

#[typetag::serde(name = "bed-integral")]
impl Criterion for BedIntegral {
    fn name(&self) -> String {
        self.keys.name_or(|| {
            match self.measure {
                BedMeasure::Load => "d21",
                BedMeasure::Damping => "d22",
                BedMeasure::Deviation => "d23",
            }
            .to_string()
        })
    }
    fn unit(&self, _response: &Response) -> String {
        "N^2 s/m".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let probe = self.probe_name();
        let c = response.channel(&probe).ok_or_else(|| missing(&self.name(), &probe, response))?;
        c.values.last().copied().ok_or_else(|| CriterionError::Empty(self.name()))
    }
    fn probes(&self) -> Vec<ProbeSpec> {
        let mut p = ProbeSpec::new(self.probe_name(), Quantity::BedIntegral);
        p.layer = self.layer.clone();
        p.measure = Some(self.measure);
        p.target = self.target;
        p.zone = self.zone;
        p.window = self.keys.times();
        vec![p]
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits::default())
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Passage)
    }
    fn basis(&self, response: &Response) -> Basis {
        // The space–time integral is accumulated over its own window inside the probe.
        Basis {
            channels: vec![self.probe_name()],
            window: Basis::window_of(self.span(), response),
            cutoff: None,
            channel_windows: Vec::new(),
        }
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if self.measure == BedMeasure::Deviation && self.target.is_none() {
            v.push(Issue::new(path.key("target"), "d23 (`deviation`) needs the target load Q, N/m"));
        }
        v.extend(self.keys.validate(path));
        self.keys.refuse_each_in_zone(path, "a bed integral is taken over the zone and the passage", &mut v);
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "bed-integral",
    ty: BedIntegral,
    summary: "the reference paper's d21 (load), d22 (damping) or d23 (deviation from Q) over a zone and the passage, N² s/m",
    example: r#"{ type = "bed-integral", measure = "deviation", target = 1.0e5 }"#,
}

/// R_min: the smallest wheel–rail contact force over the whole train, one vehicle or one
/// wheel, N. Default constraint: R_min ≥ 23 814 N (the reference paper's derailment limit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MinContactForce {
    /// Vehicle (`car2`); default every vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// Wheel (1-based); default every wheel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<usize>,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

#[typetag::serde(name = "min-contact-force")]
impl Criterion for MinContactForce {
    fn name(&self) -> String {
        self.keys.name_or(|| "R_min".into())
    }
    fn unit(&self, _response: &Response) -> String {
        "N".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let mut min = f64::INFINITY;
        let mut any = false;
        for c in wheel_channels(response, self.vehicle.as_deref(), self.wheel, WheelQuantity::Contact) {
            any = true;
            min = windowed(response, c, self.keys.window).fold(min, f64::min);
        }
        if !any {
            return Err(missing(&self.name(), "<vehicle>.wheel<j>.contact", response));
        }
        if !min.is_finite() {
            return Err(CriterionError::Empty(self.name()));
        }
        Ok(min)
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits { lower: Some(R_LIMIT), upper: None })
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Passage)
    }
    fn basis(&self, response: &Response) -> Basis {
        let channels = wheel_channels(response, self.vehicle.as_deref(), self.wheel, WheelQuantity::Contact);
        moving_basis(channels, &self.keys, self.span(), response)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        if self.wheel == Some(0) {
            v.push(Issue::new(path.key("wheel"), "wheels are numbered from 1"));
        }
        v.extend(self.keys.validate(path));
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "min-contact-force",
    ty: MinContactForce,
    summary: "R_min: smallest wheel-rail force of the train, a vehicle or a wheel, N (limit ≥ 23.814 kN)",
    example: r#"{ type = "min-contact-force", vehicle = "car2" }"#,
}

/// ΔQ/Q: the largest wheel unloading relative to the static wheel load, max over wheels of
/// (Q₀ − min P)/Q₀, Q₀ the wheel's force in the first record (the static start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WheelUnloading {
    /// Vehicle; default every vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

#[typetag::serde(name = "wheel-unloading")]
impl Criterion for WheelUnloading {
    fn name(&self) -> String {
        self.keys.name_or(|| "dQ/Q".into())
    }
    fn unit(&self, _response: &Response) -> String {
        "1".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let mut worst = f64::NEG_INFINITY;
        for c in wheel_channels(response, self.vehicle.as_deref(), None, WheelQuantity::Contact) {
            let Some(&q0) = c.values.first() else { continue };
            if q0 > 0.0 {
                let min = windowed(response, c, self.keys.window).fold(f64::INFINITY, f64::min);
                worst = worst.max((q0 - min) / q0);
            }
        }
        if worst.is_finite() {
            Ok(worst)
        } else {
            Err(missing(&self.name(), "<vehicle>.wheel<j>.contact", response))
        }
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Passage)
    }
    fn basis(&self, response: &Response) -> Basis {
        let channels = wheel_channels(response, self.vehicle.as_deref(), None, WheelQuantity::Contact);
        moving_basis(channels, &self.keys, self.span(), response)
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits::default())
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "wheel-unloading",
    ty: WheelUnloading,
    summary: "ΔQ/Q: largest wheel unloading relative to the static wheel load",
    example: r#"{ type = "wheel-unloading", upper = 0.6 }"#,
}

/// W_max: the largest car-body vertical acceleration (absolute), at the body centres and over
/// the bogies, of the train or one vehicle, m/s². Default constraint: W_max ≤ 0.35 m/s².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MaxBodyAcceleration {
    /// Vehicle; default every vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// `true`: the body centres only; default also over the bogies.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub centre_only: bool,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

#[typetag::serde(name = "max-body-acceleration")]
impl Criterion for MaxBodyAcceleration {
    fn name(&self) -> String {
        self.keys.name_or(|| "W_max".into())
    }
    fn unit(&self, _response: &Response) -> String {
        "m/s^2".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let mut max = f64::NEG_INFINITY;
        let mut any = false;
        for c in body_channels(response, self.vehicle.as_deref(), self.centre_only) {
            any = true;
            max = windowed(response, c, self.keys.window).fold(max, |m, x| m.max(x.abs()));
        }
        if !any {
            return Err(missing(&self.name(), "<vehicle>.body.acceleration", response));
        }
        if max.is_finite() { Ok(max) } else { Err(CriterionError::Empty(self.name())) }
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits { lower: None, upper: Some(W_LIMIT) })
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Passage)
    }
    fn basis(&self, response: &Response) -> Basis {
        let channels = body_channels(response, self.vehicle.as_deref(), self.centre_only);
        moving_basis(channels, &self.keys, self.span(), response)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        v.extend(self.keys.validate(path));
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "max-body-acceleration",
    ty: MaxBodyAcceleration,
    summary: "W_max: largest car-body vertical acceleration (centre and over the bogies), m/s² (limit ≤ 0.35)",
    example: r#"{ type = "max-body-acceleration", vehicle = "car2" }"#,
}

/// Which statistic of the rail-bed load under the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LoadStatistic {
    /// Mean over the wheels and samples.
    Mean,
    /// Standard deviation over the wheels and samples (population).
    Std,
    /// Largest value.
    Max,
}

/// Mean, standard deviation or maximum of the rail-bed load directly under the wheels of one
/// vehicle (the `<vehicle>.wheel<j>.bed-load` histories), N per support — the reference paper's
/// figures 7–9.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BedLoadUnderWheels {
    /// Vehicle (`car2`).
    pub vehicle: String,
    /// Which statistic.
    pub statistic: LoadStatistic,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

#[typetag::serde(name = "bed-load-under-wheels")]
impl Criterion for BedLoadUnderWheels {
    fn name(&self) -> String {
        self.keys.name_or(|| {
            let s = match self.statistic {
                LoadStatistic::Mean => "mean",
                LoadStatistic::Std => "std",
                LoadStatistic::Max => "max",
            };
            format!("{}.bed-load.{s}", self.vehicle)
        })
    }
    fn unit(&self, _response: &Response) -> String {
        "N".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let (mut n, mut sum, mut sq, mut max) = (0usize, 0.0, 0.0, f64::NEG_INFINITY);
        for c in wheel_channels(response, Some(&self.vehicle), None, WheelQuantity::BedLoad) {
            for x in windowed(response, c, self.keys.window) {
                n += 1;
                sum += x;
                sq += x * x;
                max = max.max(x);
            }
        }
        if n == 0 {
            return Err(missing(&self.name(), &format!("{}.wheel<j>.bed-load", self.vehicle), response));
        }
        let mean = sum / n as f64;
        Ok(match self.statistic {
            LoadStatistic::Mean => mean,
            LoadStatistic::Std => (sq / n as f64 - mean * mean).max(0.0).sqrt(),
            LoadStatistic::Max => max,
        })
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits::default())
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Passage)
    }
    fn basis(&self, response: &Response) -> Basis {
        let channels = wheel_channels(response, Some(&self.vehicle), None, WheelQuantity::BedLoad);
        moving_basis(channels, &self.keys, self.span(), response)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = Vec::new();
        v.extend(self.keys.validate(path));
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "bed-load-under-wheels",
    ty: BedLoadUnderWheels,
    summary: "mean, std or max of the rail-bed load under the wheels of one vehicle, N (reference paper, figs. 7–9)",
    example: r#"{ type = "bed-load-under-wheels", vehicle = "car2", statistic = "std" }"#,
}

/// Peak deck vertical acceleration after a low-pass filter, m/s² — EN 1990 A2.4.4.2.1: the
/// limit (3.5 m/s² ballasted, 5 m/s² direct fastening) applies to frequencies up to
/// max(30 Hz, 1.5 f₁, f₃), which is the default `cutoff` (f₁, f₃ of the bare bridge beams from
/// the model; 30 Hz without a bridge).
/// The filter is a 4th-order Butterworth run forwards and backwards (zero phase; −6 dB at the
/// cutoff).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DeckAcceleration {
    /// Acceleration probes on the deck (e.g. at each mid-span).
    pub probes: Vec<String>,
    /// Cut-off frequency, Hz; default max(30 Hz, 1.5 f₁, f₃) of the bridge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub cutoff: Option<f64>,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

#[typetag::serde(name = "deck-acceleration")]
impl Criterion for DeckAcceleration {
    fn name(&self) -> String {
        self.keys.name_or(|| "deck_a_max".into())
    }
    fn unit(&self, _response: &Response) -> String {
        "m/s^2".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let t = &response.time;
        if t.len() < 2 {
            return Err(CriterionError::Empty(self.name()));
        }
        let fs = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
        let mut peak = 0.0f64;
        for p in &self.probes {
            let c = response.channel(p).ok_or_else(|| missing(&self.name(), p, response))?;
            let cutoff = self.cutoff.unwrap_or_else(|| en1990_cutoff(&response.bridge_frequencies));
            // The whole record is filtered, then the window read: its edges are not those of
            // a shorter signal.
            let filtered = low_pass(&c.values, cutoff, fs);
            peak = within(response, &filtered, self.keys.times()).fold(peak, |m, x| m.max(x.abs()));
        }
        Ok(peak)
    }
    fn needs_bridge_frequencies(&self) -> bool {
        self.cutoff.is_none()
    }
    fn reads(&self, path: &KeyPath) -> Vec<(KeyPath, String)> {
        self.probes.iter().enumerate().map(|(i, p)| (path.key("probes").index(i), p.clone())).collect()
    }
    fn basis(&self, response: &Response) -> Basis {
        Basis {
            channels: self.probes.clone(),
            window: self.keys.times(),
            cutoff: Some(self.cutoff.unwrap_or_else(|| en1990_cutoff(&response.bridge_frequencies))),
            channel_windows: Vec::new(),
        }
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits { lower: None, upper: Some(DECK_LIMIT) })
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Run)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = self.keys.validate(path);
        if self.probes.is_empty() {
            v.push(Issue::new(path.key("probes"), "name the deck acceleration probes"));
        }
        self.keys.refuse_each_in_zone(path, "the deck's probes stand still", &mut v);
        v
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "deck-acceleration",
    ty: DeckAcceleration,
    summary: "peak deck acceleration below a cut-off (EN 1990 A2: max(30 Hz, 1.5 f1, f3)), m/s² (limit ≤ 3.5)",
    example: r#"{ type = "deck-acceleration", probes = ["deck_a_midspan2"] }"#,
}

/// Dynamic amplification of a deflection: max |w(t) − w(0)| over the run (or the window) divided by
/// max |w_static(t)|, the quasi-static deflection at the same point under the same loads at the
/// same positions (a `static-displacement` probe). w(0) — the self-weight deflection of the
/// static start — is removed, so the train must start off the span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DynamicAmplification {
    /// Beam of the point (`bridge`, a bridge zone's name).
    pub beam: String,
    /// x of the point, m (e.g. a mid-span).
    pub x: f64,
    /// Name, window and limits (the keys every criterion shares).
    #[serde(flatten)]
    pub keys: Keys,
}

impl DynamicAmplification {
    fn probe_names(&self) -> (String, String) {
        (format!("criterion.{}.w", self.name()), format!("criterion.{}.w_static", self.name()))
    }
}

#[typetag::serde(name = "dynamic-amplification")]
impl Criterion for DynamicAmplification {
    fn name(&self) -> String {
        self.keys.name_or(|| "DAF".into())
    }
    fn unit(&self, _response: &Response) -> String {
        "1".into()
    }
    fn evaluate(&self, response: &Response) -> Result<f64, CriterionError> {
        let (dn, sn) = self.probe_names();
        let d = response.channel(&dn).ok_or_else(|| missing(&self.name(), &dn, response))?;
        let s = response.channel(&sn).ok_or_else(|| missing(&self.name(), &sn, response))?;
        let w0 = *d.values.first().ok_or_else(|| CriterionError::Empty(self.name()))?;
        let window = self.keys.times();
        let dynamic = within(response, &d.values, window).fold(0.0f64, |m, w| m.max((w - w0).abs()));
        let stat = within(response, &s.values, window).fold(0.0f64, |m, w| m.max(w.abs()));
        if stat == 0.0 {
            return Err(CriterionError::Empty(format!(
                "{} (no static deflection: no load reached the point)",
                self.name()
            )));
        }
        Ok(dynamic / stat)
    }
    fn basis(&self, _response: &Response) -> Basis {
        let (dn, sn) = self.probe_names();
        Basis { channels: vec![dn, sn], window: self.keys.times(), cutoff: None, channel_windows: Vec::new() }
    }
    fn span(&self) -> Span {
        self.keys.span_or(Span::Run)
    }
    fn validate(&self, path: &KeyPath) -> Vec<Issue> {
        let mut v = self.keys.validate(path);
        self.keys.refuse_each_in_zone(path, "a deflection probe stands still", &mut v);
        v
    }
    fn probes(&self) -> Vec<ProbeSpec> {
        let (dn, sn) = self.probe_names();
        let at = |name: String, q| ProbeSpec {
            beam: Some(self.beam.clone()),
            x: self.x,
            ..ProbeSpec::new(name, q)
        };
        vec![at(dn, Quantity::Displacement), at(sn, Quantity::StaticDisplacement)]
    }
    fn limits(&self) -> Limits {
        self.keys.limits_or(Limits::default())
    }
}

register_plugin! {
    kind: kind::CRITERION,
    name: "dynamic-amplification",
    ty: DynamicAmplification,
    summary: "dynamic amplification max|w − w(0)| / max|w_static| of a deflection (e.g. at a mid-span)",
    example: r#"{ type = "dynamic-amplification", beam = "bridge", x = 298.0 }"#,
}

#[cfg(test)]
mod tests {
    use super::*;
    use btcs_model::ChannelKind;

    fn response(channels: &[(&str, Vec<f64>)]) -> Response {
        let n = channels[0].1.len();
        Response {
            window: None,
            bridge_frequencies: vec![],
            time: (0..n).map(|i| i as f64 * 1e-3).collect(),
            channels: channels
                .iter()
                .map(|(name, values)| Channel {
                    name: name.to_string(),
                    kind: ChannelKind::Probe,
                    unit: "m",
                    values: values.clone(),
                    inside: None,
                })
                .collect(),
        }
    }

    #[test]
    fn deck_acceleration_reads_its_window_of_the_filtered_record() {
        // 2 Hz (far below the cut-off) at amplitude 1 over the first half second, 0.5 after.
        let a: Vec<f64> = (0..1000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let amplitude = if t < 0.5 { 1.0 } else { 0.5 };
                amplitude * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
            })
            .collect();
        let r = response(&[("deck_a", a)]);
        let whole =
            DeckAcceleration { probes: vec!["deck_a".into()], cutoff: Some(30.0), keys: Keys::default() };
        let late = DeckAcceleration { keys: Keys::window([0.6, 0.999]), ..whole.clone() };
        let (w, l) = (whole.evaluate(&r).unwrap(), late.evaluate(&r).unwrap());
        assert!((w - 1.0).abs() < 0.01, "{w}");
        assert!((l - 0.5).abs() < 0.01, "{l}");
        // The default limit unless the table gives one; any limit either side.
        assert_eq!(whole.limits(), Limits { lower: None, upper: Some(DECK_LIMIT) });
        let direct = DeckAcceleration { keys: Keys { upper: Some(5.0), ..Keys::default() }, ..whole };
        assert_eq!(direct.limits().upper, Some(5.0));
    }

    #[test]
    fn each_in_zone_reads_every_wheel_and_body_over_its_own_time_in_the_zone() {
        // Samples at t = 0 … 9 s. Two wheels of car1: wheel 1 inside over [2, 5] s, wheel 2
        // over [4, 7] s; the train's passage [2, 7] s. Each wheel dips outside its own window
        // but inside the passage: wheel 1 to 1 kN at t = 6, wheel 2 to 2 kN at t = 3.
        let time: Vec<f64> = (0..10).map(f64::from).collect();
        let mut f1 = vec![50e3; 10];
        f1[6] = 1e3;
        f1[3] = 30e3; // wheel 1's least force inside its own window
        let mut f2 = vec![50e3; 10];
        f2[3] = 2e3;
        f2[5] = 40e3; // wheel 2's
        let wheel = |j: usize, values: Vec<f64>, inside: [f64; 2]| Channel {
            name: format!("car1.wheel{j}.contact"),
            kind: ChannelKind::WheelContact { vehicle: "car1".into(), wheel: j },
            unit: "N",
            values,
            inside: Some(inside),
        };
        let body = |values: Vec<f64>, inside: Option<[f64; 2]>| Channel {
            name: "car1.body.acceleration".into(),
            kind: ChannelKind::BodyAcceleration {
                vehicle: "car1".into(),
                point: btcs_model::response::BodyPoint { body: None, at: BodyPosition::Centre },
            },
            unit: "m/s^2",
            values,
            inside,
        };
        let mut a = vec![0.1; 10];
        a[1] = 0.9; // before the car enters
        a[4] = 0.3;
        let r = Response {
            time,
            channels: vec![
                wheel(1, f1, [2.0, 5.0]),
                wheel(2, f2, [4.0, 7.0]),
                body(a.clone(), Some([2.0, 7.0])),
            ],
            window: Some([2.0, 7.0]),
            bridge_frequencies: vec![],
        };
        let passage = MinContactForce { vehicle: None, wheel: None, keys: Keys::default() };
        let each = MinContactForce { keys: Keys::each_in_zone(), ..passage.clone() };
        assert_eq!(passage.evaluate(&r).unwrap(), 1e3, "the passage window holds both dips");
        assert_eq!(each.evaluate(&r).unwrap(), 30e3, "each wheel over its own window");
        let basis = each.basis(&r);
        assert_eq!(basis.channel_windows, vec![Some([2.0, 5.0]), Some([4.0, 7.0])]);
        assert!(passage.basis(&r).channel_windows.is_empty());
        let w = MaxBodyAcceleration { vehicle: None, centre_only: true, keys: Keys::each_in_zone() };
        assert_eq!(w.evaluate(&r).unwrap(), 0.3);
        // A channel without a time in the zone reads the passage.
        let mut still = r.clone();
        still.channels[2] = body(a, None);
        still.window = Some([0.0, 9.0]);
        assert_eq!(w.evaluate(&still).unwrap(), 0.9);
        // Refused where it means nothing: fixed points.
        let deck =
            DeckAcceleration { probes: vec!["deck_a".into()], cutoff: None, keys: Keys::each_in_zone() };
        let issues = deck.validate(&KeyPath::root());
        assert!(issues.iter().any(|i| i.to_string().contains("each-in-zone")), "{issues:?}");
        assert!(each.validate(&KeyPath::root()).is_empty());
    }

    #[test]
    fn dynamic_amplification_over_a_window_and_the_default_limits() {
        let w = vec![0.0, -1.0, -3.0, -2.0, -1.0];
        let s = vec![0.0, -1.0, -2.0, -2.0, -0.5];
        let daf = DynamicAmplification { beam: "bridge".into(), x: 1.0, keys: Keys::default() };
        let r = response(&[("criterion.DAF.w", w), ("criterion.DAF.w_static", s)]);
        assert_eq!(daf.evaluate(&r).unwrap(), 1.5);
        // From t = 3 ms on: max |w − w(0)| = 2, max |w_static| = 2.
        let late = DynamicAmplification { keys: Keys::window([0.0025, 0.01]), ..daf };
        assert_eq!(late.evaluate(&r).unwrap(), 1.0);
        let r_min = MinContactForce { vehicle: None, wheel: None, keys: Keys::default() };
        assert_eq!(r_min.limits(), Limits { lower: Some(R_LIMIT), upper: None });
        let w_max = MaxBodyAcceleration { vehicle: None, centre_only: false, keys: Keys::default() };
        assert_eq!(w_max.limits(), Limits { lower: None, upper: Some(W_LIMIT) });
    }
}
