//! Connections: resilient layers between two bodies (or a body and the ground), governed by a
//! [`FoundationLaw`].
//!
//! A connection's closure is a linear functional of the displacements, `δ = Σ wᵢ uᵢ`
//! (`w = +1` on the lower body's DOF, `−1` on the upper body's; shape-function weights when a
//! body is a beam read between its nodes). Its reaction `r(δ, δ̇)` acts on the left-hand side
//! as the internal force `weight · r · w`. The linear reference `(k₀, c₀)` of each law is
//! assembled into K and C; [`ConnectionSet::add_pseudo_forces`] returns the rest, so the
//! time stepper iterates only on what is actually nonlinear.

use crate::foundation::{FoundationLaw, Reaction, ReferenceRegion};

/// One connection's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionItem {
    /// Index of its law in [`ConnectionSet::laws`].
    pub(crate) law: usize,
    /// Stiffness multiplier γ (controlling function).
    pub gamma: f64,
    /// Weight multiplying the reaction: 1 for a discrete support, `length/δ(x)` for an
    /// integration point of a distributed bed.
    pub weight: f64,
    /// Index of its layer name in the set's `layers`.
    pub layer: usize,
    /// Global x, m.
    pub x: f64,
    /// Length of track this connection stands for, m: the sleeper bay (half the distance to
    /// each neighbour) of a discrete support, the quadrature segment of a distributed bed's
    /// integration point. `weight · r / length` is the load per metre of track.
    pub length: f64,
}

/// The names of the layered track's resilient layers (the `[track]` keys of their laws):
/// what probes, criteria, γ(x) and reports name a layer by.
pub mod layer {
    /// Rail pads and fastenings, rail to sleeper (discrete bed): the top layer.
    pub const PAD: &str = "pad";
    /// Ballast, sleeper to ballast block (discrete bed).
    pub const BALLAST: &str = "ballast";
    /// Subgrade, ballast block to ground or deck (discrete bed).
    pub const SUBGRADE: &str = "subgrade";
    /// The whole bed per support (continuous formulation): the top layer.
    pub const BED: &str = "bed";
    /// Every layer the track generator makes.
    pub const ALL: [&str; 4] = [PAD, BALLAST, SUBGRADE, BED];
}

/// All connections of a structure, stored flat (no per-connection allocation).
#[derive(Debug, Clone, Default)]
pub struct ConnectionSet {
    /// The laws, shared by many connections.
    pub(crate) laws: Vec<Box<dyn FoundationLaw>>,
    /// Layer names (`"pad"`, `"ballast"`, `"bed"`, …).
    pub(crate) layers: Vec<String>,
    /// Per-connection parameters.
    pub items: Vec<ConnectionItem>,
    /// `terms[ptr[c]..ptr[c+1]]` are connection c's `(dof, weight)` closure terms.
    pub(crate) ptr: Vec<usize>,
    /// Closure terms.
    pub(crate) terms: Vec<(usize, f64)>,
    /// Stiffness coefficient a₁ of the track's Rayleigh damping: a linear dashpot `a₁k₀`
    /// beside every connection, assembled into C and part of each reported reaction.
    pub(crate) rayleigh_stiffness: f64,
}

impl ConnectionSet {
    /// Number of connections.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// `true` when there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Appends a connection.
    pub fn push(&mut self, item: ConnectionItem, terms: &[(usize, f64)]) {
        if self.ptr.is_empty() {
            self.ptr.push(0);
        }
        self.terms.extend_from_slice(terms);
        self.ptr.push(self.terms.len());
        self.items.push(item);
    }

    /// The closure terms of connection `c`.
    #[inline]
    pub fn terms_of(&self, c: usize) -> &[(usize, f64)] {
        &self.terms[self.ptr[c]..self.ptr[c + 1]]
    }

    /// `(δ, δ̇)` of connection `c`.
    #[inline]
    pub fn closure(&self, c: usize, u: &[f64], v: &[f64]) -> (f64, f64) {
        self.terms_of(c).iter().fold((0.0, 0.0), |(d, r), &(i, w)| (d + w * u[i], r + w * v[i]))
    }

    /// Reaction of connection `c` per support (without its weight), positive in compression:
    /// its law's, and the Rayleigh dashpot beside it.
    #[inline]
    pub fn reaction(&self, c: usize, u: &[f64], v: &[f64]) -> Reaction {
        let it = &self.items[c];
        let (d, rate) = self.closure(c, u, v);
        let mut r = self.laws[it.law].reaction(d, rate, it.gamma);
        if self.rayleigh_stiffness != 0.0 {
            let c = self.rayleigh_stiffness * self.laws[it.law].reference(it.gamma).0;
            r.force += c * rate;
            r.damping += c;
        }
        r
    }

    /// Power dissipated by connection `c` (weight included), W: its law's and its Rayleigh
    /// dashpot's.
    pub fn dissipation(&self, c: usize, u: &[f64], v: &[f64]) -> f64 {
        let it = &self.items[c];
        let law = &self.laws[it.law];
        let (d, rate) = self.closure(c, u, v);
        let dashpot = self.rayleigh_stiffness * law.reference(it.gamma).0 * rate * rate;
        it.weight * (law.dissipation(d, rate, it.gamma) + dashpot)
    }

    /// `true` when some law is nonlinear.
    pub fn any_nonlinear(&self) -> bool {
        self.items.iter().any(|it| !self.laws[it.law].is_linear())
    }

    /// Reference (linear) stiffness and damping triplets `weight · (k₀, c₀ + a₁k₀) · w wᵀ`,
    /// with `a₁` the stiffness coefficient of the layers' Rayleigh damping (0: none).
    pub fn reference_entries(&self, k: &mut Vec<(usize, usize, f64)>, c: &mut Vec<(usize, usize, f64)>) {
        for (ci, it) in self.items.iter().enumerate() {
            let (k0, c0) = self.laws[it.law].reference(it.gamma);
            let c0 = c0 + self.rayleigh_stiffness * k0;
            for &(i, wi) in self.terms_of(ci) {
                for &(j, wj) in self.terms_of(ci) {
                    if k0 != 0.0 {
                        k.push((i, j, it.weight * k0 * wi * wj));
                    }
                    if c0 != 0.0 {
                        c.push((i, j, it.weight * c0 * wi * wj));
                    }
                }
            }
        }
    }

    /// The nonlinear connections at a state: `(index, weight, (k₀, c₀), (δ, δ̇), reaction)`.
    /// Allocation-free.
    fn nonlinear_states<'s>(
        &'s self,
        u: &'s [f64],
        v: &'s [f64],
    ) -> impl Iterator<Item = (usize, f64, (f64, f64), (f64, f64), Reaction)> + 's {
        self.items.iter().enumerate().filter(|(_, it)| !self.laws[it.law].is_linear()).map(move |(ci, it)| {
            let law = &self.laws[it.law];
            let (d, rate) = self.closure(ci, u, v);
            (ci, it.weight, law.reference(it.gamma), (d, rate), law.reaction(d, rate, it.gamma))
        })
    }

    /// Indices of the connections whose law is nonlinear.
    pub fn nonlinear_indices(&self) -> Vec<usize> {
        (0..self.len()).filter(|&c| !self.laws[self.items[c].law].is_linear()).collect()
    }

    /// Connection `c`'s departure from its linear reference at closure δ and rate δ̇, with
    /// its derivatives: `weight · (r − k₀δ − c₀δ̇, k_t − k₀, c_t − c₀)`.
    #[inline]
    pub fn departure(&self, c: usize, closure: f64, rate: f64) -> (f64, f64, f64) {
        let it = &self.items[c];
        let law = &self.laws[it.law];
        let (k0, c0) = law.reference(it.gamma);
        let r = law.reaction(closure, rate, it.gamma);
        let w = it.weight;
        (w * (r.force - k0 * closure - c0 * rate), w * (r.stiffness - k0), w * (r.damping - c0))
    }

    /// Connection `c`'s reference `(k₀, c₀)` and the region of states where its law equals
    /// it exactly ([`FoundationLaw::reference_region`]), if the law states one.
    pub fn reference_region(&self, c: usize) -> Option<((f64, f64), ReferenceRegion)> {
        let it = &self.items[c];
        let law = &self.laws[it.law];
        law.reference_region(it.gamma).map(|r| (law.reference(it.gamma), r))
    }

    /// Adds the pseudo-forces `Σ weight · (r − k₀δ − c₀δ̇) · w` of the nonlinear connections
    /// to `out`. Allocation-free.
    pub fn add_pseudo_forces(&self, u: &[f64], v: &[f64], out: &mut [f64]) {
        for (ci, weight, (k0, c0), (d, rate), r) in self.nonlinear_states(u, v) {
            let dev = weight * (r.force - k0 * d - c0 * rate);
            if dev != 0.0 {
                for &(i, w) in self.terms_of(ci) {
                    out[i] += dev * w;
                }
            }
        }
    }

    /// Tangent corrections `(i, j, ΔK, ΔC)` of the nonlinear connections away from their
    /// reference: `weight · (k_t − k₀, c_t − c₀) · wᵢ wⱼ`.
    pub fn tangent_corrections(&self, u: &[f64], v: &[f64], out: &mut Vec<(usize, usize, f64, f64)>) {
        for (ci, weight, (k0, c0), _, r) in self.nonlinear_states(u, v) {
            let (dk, dc) = (weight * (r.stiffness - k0), weight * (r.damping - c0));
            if dk != 0.0 || dc != 0.0 {
                for &(i, wi) in self.terms_of(ci) {
                    for &(j, wj) in self.terms_of(ci) {
                        out.push((i, j, dk * wi * wj, dc * wi * wj));
                    }
                }
            }
        }
    }

    /// Index of the layer named `name`.
    pub fn layer_index(&self, name: &str) -> Option<usize> {
        self.layers.iter().position(|l| l == name)
    }

    /// The layer that carries the rail: the pads of a discrete bed, else a continuous bed.
    pub fn top_layer(&self) -> Option<usize> {
        self.layer_index(layer::PAD).or_else(|| self.layer_index(layer::BED))
    }

    /// The top layer's name when the structure has one, else `bed` (the name a probe that
    /// asks for the default layer reports as missing).
    pub fn top_layer_name(&self) -> &str {
        self.top_layer().map_or(layer::BED, |i| self.layers[i].as_str())
    }

    /// The connection of layer `layer` whose x is nearest to `x`.
    pub fn nearest(&self, layer: usize, x: f64) -> Option<usize> {
        self.items
            .iter()
            .enumerate()
            .filter(|(_, it)| it.layer == layer)
            .min_by(|a, b| (a.1.x - x).abs().total_cmp(&(b.1.x - x).abs()))
            .map(|(i, _)| i)
    }
}
