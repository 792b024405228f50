//! Wheel–rail contact forces of the mounted vehicles.
//!
//! Wheel j of a vehicle is at `x = start + v t − offset_j`. The rail displacement under it is
//! read with the rail element's shape functions `N(ξ)`; the penetration is
//! `δ = N·u_rail + r(x) − u_wheel` and the contact law gives `P(δ) ≥ 0`. On the left-hand side
//! of `M ü + C u̇ + K u + g = f` the contact adds `g_wheel = −P` (it pushes the wheel up) and
//! `g_rail = +P N` (it pushes the rail down). Outside the beam the rail is taken as rigid
//! (`N·u_rail = 0`), so a vehicle may start on or run off onto firm ground.

use crate::assembly::StructuralModel;

/// One term of a held wheel's closure and its time derivatives: `(dof, [w, ẇ, ẅ])`.
pub type HeldTerm = (usize, [f64; 3]);

/// A wheel's own equation of motion, for the force of a permanent contact:
/// `P = Σ (m a + c v + k u) − f` over the wheel DOF's rows of M, C, K and its constant load.
#[derive(Debug, Clone, Default)]
pub struct WheelRow {
    /// `(dof, m, c, k)` of the wheel DOF's row.
    pub(crate) entries: Vec<(usize, f64, f64, f64)>,
    /// The wheel DOF's external force (its weight, a constant vehicle force), N.
    pub(crate) force: f64,
}

/// Where a wheel meets the rail at one instant.
struct WheelPoint {
    /// Penetration δ, m.
    penetration: f64,
    /// Rail DOFs and their weights (empty off the beam).
    rail: [(usize, f64); 4],
    /// Number of valid entries in `rail`.
    len: usize,
}

/// A wheel whose contact oscillation the time step does not resolve.
#[derive(Debug, Clone, PartialEq)]
pub struct UnresolvedContact {
    /// Vehicle name.
    pub vehicle: String,
    /// Wheel, 1-based.
    pub wheel: usize,
    /// The wheel's frequency on its contact spring, √(k/m)/2π, Hz (k the contact's stiffness
    /// at the nominal wheel load, m the wheel's mass).
    pub frequency: f64,
    /// ωΔt at the run's time step.
    pub omega_dt: f64,
}

impl std::fmt::Display for UnresolvedContact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "wheel {} of `{}`: its contact frequency {:.0} Hz (wheel mass on the contact stiffness at the \
             nominal load) has ωΔt = {:.2}, fewer than 10 steps a period: average acceleration keeps such an \
             oscillation undamped (the contact force can alternate step by step); use a scheme with \
             numerical damping (HHT-α, generalised-α with ρ∞ < 1) or a time step below {:.2e} s",
            self.wheel,
            self.vehicle,
            self.frequency,
            self.omega_dt,
            UNRESOLVED_OMEGA_DT / (2.0 * std::f64::consts::PI * self.frequency)
        )
    }
}

/// ωΔt above which a contact's oscillation counts as unresolved: 2π/10, ten steps a period.
pub const UNRESOLVED_OMEGA_DT: f64 = 2.0 * std::f64::consts::PI / 10.0;

impl StructuralModel {
    /// The wheels whose contact oscillation, a wheel of mass m on the contact's stiffness k at
    /// its nominal load, is not resolved by the time step `dt` (ωΔt above
    /// [`UNRESOLVED_OMEGA_DT`]). The rail's flexibility in series only lowers the true
    /// frequency, so a wheel not listed is resolved.
    pub fn unresolved_contacts(&self, dt: f64) -> Vec<UnresolvedContact> {
        let Some(contact) = &self.contact else { return Vec::new() };
        let wheel_dofs: Vec<usize> =
            self.vehicles.iter().flat_map(|v| v.wheels.iter().map(|w| w.0)).collect();
        let mut mass = vec![0.0; wheel_dofs.len()];
        for (r, c, m) in crate::linalg::entries(&self.mass) {
            if r == c
                && let Some(k) = wheel_dofs.iter().position(|&d| d == r)
            {
                mass[k] += m;
            }
        }
        let mut out = Vec::new();
        let mut k = 0;
        for veh in &self.vehicles {
            for j in 0..veh.wheels.len() {
                let (m, stiffness) = (mass[k], contact.nominal_stiffness(veh.nominal_load));
                k += 1;
                if !(m > 0.0 && stiffness > 0.0) {
                    continue;
                }
                let omega = (stiffness / m).sqrt();
                if omega * dt > UNRESOLVED_OMEGA_DT {
                    out.push(UnresolvedContact {
                        vehicle: veh.name.clone(),
                        wheel: j + 1,
                        frequency: omega / (2.0 * std::f64::consts::PI),
                        omega_dt: omega * dt,
                    });
                }
            }
        }
        out
    }

    fn wheel_point(&self, v: usize, j: usize, t: f64, u: &[f64]) -> Option<WheelPoint> {
        self.contact.as_ref()?;
        // The closure's terms: the wheel (−1) first, then the rail under it.
        let mut terms = [(0usize, 0.0f64); 5];
        let (len, r) = self.wheel_terms(v, j, t, &mut terms);
        let mut p = WheelPoint {
            penetration: r + terms[..len].iter().map(|&(d, w)| w * u[d]).sum::<f64>(),
            rail: [(0, 0.0); 4],
            len: len - 1,
        };
        p.rail[..len - 1].copy_from_slice(&terms[1..len]);
        Some(p)
    }

    /// Sets every vehicle's vertical DOFs to the mean rail-top elevation `r(x)` under its
    /// wheels, and each wheel to the elevation under it: the first guess of the static start,
    /// at zero penetration, so that no wheel starts with a huge (irregularity-sized)
    /// penetration or none.
    pub fn place_vehicles_on_profile(&self, t: f64, u: &mut [f64]) {
        let Some(contact) = &self.contact else { return };
        for veh in &self.vehicles {
            let x = |off: f64| veh.start + veh.speed * t - off;
            let mean = veh.wheels.iter().map(|w| contact.irregularity.elevation(x(w.1))).sum::<f64>()
                / veh.wheels.len().max(1) as f64;
            for &d in &veh.dofs {
                if self.dofs[d].component == crate::assembly::Component::Displacement {
                    u[d] = mean;
                }
            }
            for &(d, off) in &veh.wheels {
                u[d] = contact.irregularity.elevation(x(off));
            }
        }
    }

    /// `true` when vehicles are mounted.
    pub fn has_vehicles(&self) -> bool {
        !self.vehicles.is_empty() && self.contact.is_some()
    }

    /// Total number of wheels over all vehicles (0 without contact settings).
    pub fn wheel_count(&self) -> usize {
        if self.contact.is_none() { 0 } else { self.vehicles.iter().map(|v| v.wheels.len()).sum() }
    }

    /// Vehicle and wheel of the `i`-th wheel counted over all vehicles.
    pub fn wheel_of(&self, mut i: usize) -> (usize, usize) {
        for (v, veh) in self.vehicles.iter().enumerate() {
            if i < veh.wheels.len() {
                return (v, i);
            }
            i -= veh.wheels.len();
        }
        panic!("wheel index out of range")
    }

    /// The penetration of wheel `j` of vehicle `v` as `δ = Σ wₖ u_{dₖ} + r`: writes the terms
    /// `(dₖ, wₖ)` (the wheel's DOF with −1, then the rail DOFs with their shape-function
    /// weights) into `terms` and returns `(count, r)`. Allocation-free.
    pub fn wheel_terms(&self, v: usize, j: usize, t: f64, terms: &mut [(usize, f64); 5]) -> (usize, f64) {
        let Some(contact) = &self.contact else { return (0, 0.0) };
        let veh = &self.vehicles[v];
        let (dof, offset) = veh.wheels[j];
        let x = veh.start + veh.speed * t - offset;
        terms[0] = (dof, -1.0);
        let mut len = 1;
        let b = &self.beams[veh.beam];
        if let Some((ei, xi)) = b.locate(x) {
            let e = &b.elements[ei];
            let n = b.element.displacement_weights(xi, e.length);
            for (d, w) in e.dofs.iter().zip(n) {
                if let Some(d) = d {
                    terms[len] = (*d, w);
                    len += 1;
                }
            }
        }
        (len, contact.irregularity.elevation(x))
    }

    /// Where wheel `j` of vehicle `v` is at time `t`, for error reports.
    pub fn describe_wheel(&self, v: usize, j: usize, t: f64) -> String {
        let veh = &self.vehicles[v];
        let x = veh.start + veh.speed * t - veh.wheels[j].1;
        format!("vehicle `{}`, wheel {} at x = {x:.3} m", veh.name, j + 1)
    }

    /// Penetration δ of wheel `j` of vehicle `v` at time `t`, m (positive when the wheel presses
    /// into the rail, negative when airborne); `None` without contact settings.
    pub fn penetration(&self, v: usize, j: usize, t: f64, u: &[f64]) -> Option<f64> {
        self.wheel_point(v, j, t, u).map(|p| p.penetration)
    }

    /// `true` when the wheels are held on the rail (a permanent contact law): the contacts are
    /// then constraints ([`StructuralModel::held_wheel_terms`]), not forces.
    pub fn permanent_contact(&self) -> bool {
        self.contact.as_ref().is_some_and(|c| c.law.is_permanent())
    }

    /// The closure of a held wheel, `δ = Σ wₖ u_{dₖ} + r(x)` with `x = start + v t − offset`,
    /// and its time derivatives at constant speed: writes `(dₖ, [wₖ, ẇₖ, ẅₖ])` (the wheel's DOF
    /// with `[−1, 0, 0]` first, then the rail DOFs with `[N, v N′, v² N″]`) into `terms` and
    /// returns `(count, [r, v r′, v² r″])`. Allocation-free.
    pub fn held_wheel_terms(
        &self,
        v: usize,
        j: usize,
        t: f64,
        terms: &mut [HeldTerm; 5],
    ) -> (usize, [f64; 3]) {
        let Some(contact) = &self.contact else { return (0, [0.0; 3]) };
        let veh = &self.vehicles[v];
        let (dof, offset) = veh.wheels[j];
        let (speed, x) = (veh.speed, veh.start + veh.speed * t - offset);
        terms[0] = (dof, [-1.0, 0.0, 0.0]);
        let mut len = 1;
        let b = &self.beams[veh.beam];
        if let Some((ei, xi)) = b.locate(x) {
            let e = &b.elements[ei];
            let n = b.element.displacement_weights(xi, e.length);
            let (n1, n2) = b.element.displacement_derivative_weights(xi, e.length);
            for (k, d) in e.dofs.iter().enumerate() {
                if let Some(d) = d {
                    terms[len] = (*d, [n[k], speed * n1[k], speed * speed * n2[k]]);
                    len += 1;
                }
            }
        }
        let r = &contact.irregularity;
        (len, [r.elevation(x), speed * r.slope(x), speed * speed * r.curvature(x)])
    }

    /// Records each wheel DOF's rows of M, C, K and its constant load `load` (the full
    /// external force vector at rest), from which a permanent contact's force is read.
    pub fn set_wheel_rows(&mut self, load: &[f64]) {
        let Some(contact) = &mut self.contact else { return };
        let wheel_dofs: Vec<usize> =
            self.vehicles.iter().flat_map(|v| v.wheels.iter().map(|w| w.0)).collect();
        let mut rows: Vec<WheelRow> =
            wheel_dofs.iter().map(|&d| WheelRow { entries: Vec::new(), force: load[d] }).collect();
        let row_of = |r: usize| wheel_dofs.iter().position(|&d| d == r);
        let mut add = |matrix: &crate::linalg::SparseMatrix, slot: usize| {
            for (r, c, x) in crate::linalg::entries(matrix) {
                if let Some(k) = row_of(r) {
                    let mut e = (c, 0.0, 0.0, 0.0);
                    match slot {
                        0 => e.1 = x,
                        1 => e.2 = x,
                        _ => e.3 = x,
                    }
                    rows[k].entries.push(e);
                }
            }
        };
        add(&self.mass, 0);
        add(&self.damping, 1);
        add(&self.stiffness, 2);
        contact.rows = rows;
    }

    /// Contact force of wheel `j` of vehicle `v` for the state `(u, u̇, ü)` at time `t`, N: the
    /// law's force at the penetration, or for a permanent contact the wheel's own equation
    /// `P = m ü + (C u̇ + K u)_wheel − f_wheel` (the multiplier that holds it on the rail; it
    /// may be negative, a pull).
    pub fn contact_force_of(&self, v: usize, j: usize, t: f64, u: &[f64], vel: &[f64], a: &[f64]) -> f64 {
        match &self.contact {
            Some(c) if c.law.is_permanent() => {
                let k = self.vehicles[..v].iter().map(|veh| veh.wheels.len()).sum::<usize>() + j;
                c.rows.get(k).map_or(0.0, |row| {
                    row.entries.iter().map(|&(d, m, cv, kv)| m * a[d] + cv * vel[d] + kv * u[d]).sum::<f64>()
                        - row.force
                })
            }
            _ => self.contact_force(v, j, t, u),
        }
    }

    /// Contact force of wheel `j` of vehicle `v` at time `t`, N (≥ 0 for unilateral laws).
    pub fn contact_force(&self, v: usize, j: usize, t: f64, u: &[f64]) -> f64 {
        match (self.wheel_point(v, j, t, u), &self.contact) {
            (Some(p), Some(c)) => c.force(p.penetration).0,
            _ => 0.0,
        }
    }

    /// Adds every wheel's contact force to the left-hand-side vector `out`. Allocation-free.
    pub fn add_contact_forces(&self, t: f64, u: &[f64], out: &mut [f64]) {
        let Some(contact) = self.contact.as_ref().filter(|c| !c.law.is_permanent()) else { return };
        for (v, veh) in self.vehicles.iter().enumerate() {
            for (j, &(dof, _)) in veh.wheels.iter().enumerate() {
                let Some(p) = self.wheel_point(v, j, t, u) else { continue };
                let (force, _) = contact.force(p.penetration);
                if force != 0.0 {
                    out[dof] -= force;
                    for &(d, w) in &p.rail[..p.len] {
                        out[d] += force * w;
                    }
                }
            }
        }
    }

    /// Pushes the contact tangent `(i, j, ∂gᵢ/∂uⱼ, 0)`; with `nominal`, the law's stiffness at
    /// the nominal wheel load instead of the current one (the static start, where the wheels
    /// have not yet pressed into the rail).
    pub fn contact_tangent(&self, t: f64, u: &[f64], nominal: bool, out: &mut Vec<(usize, usize, f64, f64)>) {
        let Some(contact) = self.contact.as_ref().filter(|c| !c.law.is_permanent()) else { return };
        for (v, veh) in self.vehicles.iter().enumerate() {
            for (j, &(dof, _)) in veh.wheels.iter().enumerate() {
                let Some(p) = self.wheel_point(v, j, t, u) else { continue };
                let k = if nominal {
                    contact.nominal_stiffness(veh.nominal_load)
                } else {
                    contact.force(p.penetration).1
                };
                if k == 0.0 {
                    continue;
                }
                // δ = N·u_rail − u_wheel; g_wheel = −P, g_rail = P N.
                let mut terms = [(dof, -1.0); 5];
                terms[1..=p.len].copy_from_slice(&p.rail[..p.len]);
                let terms = &terms[..=p.len];
                for &(a, wa) in terms {
                    for &(b, wb) in terms {
                        out.push((a, b, k * wa * wb, 0.0));
                    }
                }
            }
        }
    }
}
