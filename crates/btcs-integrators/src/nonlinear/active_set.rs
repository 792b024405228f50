//! The active-set solver: one solve per step on a nonlinear passage.
//!
//! In a step only a few nonlinear forces are off their linear reference: the wheel–rail
//! contacts, and the bed connections near the wheels that lift, land or slide. Every other
//! connection sits on the branch that S already contains and contributes nothing. The
//! solver therefore works on the *active set* A — every contact, and every bed connection
//! whose force is not zero at the last state or at a guess of the new one — and on nothing else.
//!
//! Writing the new acceleration as `a = S⁻¹(r − c′ Σ_{j∈A} pⱼ bⱼ)`, the closures of the active
//! points are
//!
//! ```text
//! δᵢ(p) = bᵢᵀũ + sᵢ + c_u zᵢ − c′c_u Σⱼ Wᵢⱼ pⱼ,    δ̇ᵢ(p) = bᵢᵀṽ + c_v zᵢ − c′c_v Σⱼ Wᵢⱼ pⱼ,
//! zᵢ = (S⁻¹bᵢ)ᵀ r,    W = Bᵀ S⁻¹ B,
//! ```
//!
//! and the forces solve the small system `pᵢ = Fᵢ(δᵢ(p), δ̇ᵢ(p))` (Fᵢ: the contact law, or the
//! connection's departure from its reference). `zᵢ` and `W` come from compliance columns
//! `S⁻¹eₖ` kept in a store (`columns.rs`): one solve per DOF, once per run, truncated where
//! they are negligible. Points whose columns do not overlap do not interact, so the small
//! system falls apart into clusters (a bogie's wheels and the pads around them), each solved
//! by Newton's method with a backtracking line search on its dense Jacobian
//! `I + diag(∂F/∂δ · c′c_u + ∂F/∂δ̇ · c′c_v) W`. Then **one** solve gives the whole state.
//!
//! **Nothing is lost by the active set.** After the solve every point and every bed connection
//! is evaluated at the true new state: a step is accepted only when every active force agrees
//! with its law and every inactive connection is on its reference, both to
//! `tolerance × max(‖f‖∞, max |p|)` — the same test whatever the set was. A connection found off
//! its reference joins the set and the small problem is solved again from the true state
//! (`δ⁰ = δ(a)`, `p⁰` the forces a was solved with), followed by one more solve. So the set
//! only decides how much work a step takes, never its answer.

use btcs_model::linalg::dense::dot;
use btcs_model::linalg::{LinearSolver, SparseMatrix};

use super::cluster_jacobian::ClusterJacobian;
use super::columns::Columns;
use super::{NonlinearSolver, StepEquation, views};
use crate::error::IntegrationError;
use crate::stepper::{StepOptions, StepStats};
use crate::system::{FieldRegion, MAX_FIELD_TERMS, SecondOrderSystem, State};

/// Terms of the largest point (a bed connection between a rail and a deck element).
const TERMS: usize = MAX_FIELD_TERMS;

/// Most Newton iterations of one cluster.
const MAX_NEWTON: usize = 50;

/// Newton's method stops when the forces agree with their laws to this fraction of the
/// step's tolerance.
const NEWTON_FRACTION: f64 = 1e-3;

/// A Newton step's product W Δp is read off its own equation in rows where |fᵢ Wᵢᵢ| (the
/// row's coupling through W against the identity) is at least this: the division then loses
/// at most round-off / RECOVERABLE of the product's natural size W Δp, far below the
/// iteration's goal (1e-9 of the forces); other rows are multiplied out.
const RECOVERABLE: f64 = 1e-3;

/// A chord step that shrinks the residual by less than this factor gets a fresh Jacobian.
const CHORD_CONTRACTION: f64 = 0.25;

/// Entries of S⁻¹ below this fraction of the geometric mean of their two DOFs' compliances
/// couple nothing in the small problem: points coupled only that weakly are solved in
/// separate clusters. What that leaves out is bounded by the final check at the true state,
/// which would send a step that missed by more than the tolerance into a further pass. On the
/// 8-car passage (measured, BENCHMARKS.md): 1e-10 merges whole bridge spans into clusters of
/// 64–150 points, 1e-8 is no faster; 1e-6 splits them with no further pass and criteria within 5e-9
/// of 1e-10's, 17.1 → 14.3 s; 1e-5 needs 425 further passes and moves criteria by 5e-6, and
/// 1e-4 34 600 passes.
const INTERACTION: f64 = 1e-6;

/// A force is "zero" (its connection on the reference branch) below this fraction of the
/// step's tolerance: round-off of `k δ + c δ̇ − k₀ δ − c₀ δ̇` on the reference branch is far
/// below it, the tolerance far above.
const ZERO_FRACTION: f64 = 1e-3;

/// One point of the small problem: a contact or an active bed connection.
#[derive(Debug, Clone, Copy)]
struct Item {
    /// `id < points`: contact `id`; else bed connection `id − points`.
    id: usize,
    len: usize,
    terms: [(usize, f64); TERMS],
    /// The column of each term's DOF in the store.
    col: [usize; TERMS],
    /// The contact's offset sᵢ (rail irregularity); 0 for a connection.
    offset: f64,
    /// Closure and rate with the forces `p0`.
    closure0: f64,
    rate0: f64,
    p0: f64,
    /// Current force, its law's value and slopes at the current closure.
    p: f64,
    residual: f64,
    slope_d: f64,
    slope_r: f64,
    cluster: usize,
}

impl Item {
    fn new(id: usize, len: usize, terms: [(usize, f64); TERMS], offset: f64, p: f64) -> Self {
        Self {
            id,
            len,
            terms,
            col: [0; TERMS],
            offset,
            closure0: 0.0,
            rate0: 0.0,
            p0: 0.0,
            p,
            residual: 0.0,
            slope_d: 0.0,
            slope_r: 0.0,
            cluster: 0,
        }
    }
    fn terms(&self) -> &[(usize, f64)] {
        &self.terms[..self.len]
    }
}

/// The active-set solver and its workspace (see the module docs).
pub(crate) struct ActiveSet {
    points: usize,
    field_terms: Vec<[(usize, f64); TERMS]>,
    field_len: Vec<usize>,
    /// Where each connection is on its reference ([`FieldRegion::EMPTY`] where its law
    /// states none): tested inline before its law is called.
    regions: Vec<FieldRegion>,
    /// Force of every point (contacts, then connections) at the last converged state; a
    /// connection with force 0 is inactive.
    last: Vec<f64>,
    /// Whether connection j is in the set of this step.
    in_set: Vec<bool>,
    /// Closure and rate of every connection at the last two converged states,
    /// `[δₙ, δ̇ₙ, δₙ₋₁, δ̇ₙ₋₁]`, and its closure's acceleration bᵀaₙ, for the selection's
    /// guesses; closure, rate and acceleration at the state being checked.
    history: Vec<[f64; 4]>,
    accel: Vec<f64>,
    closure_now: Vec<[f64; 3]>,
    items: Vec<Item>,
    columns: Columns,
    /// `colₖᵀ r` of this step per DOF, valid where `z_stamp == stamp`.
    z: Vec<f64>,
    z_stamp: Vec<u64>,
    stamp: u64,
    /// Clustering: a bitmap of the DOFs the items use, per DOF the first item using it and
    /// the furthest end of the near reaches of its columns (`near_hi`); union–find parents;
    /// the counting sort's run starts, each item's place and the items in their new order.
    dof_marks: Vec<u64>,
    dof_first: Vec<usize>,
    dof_reach: Vec<usize>,
    parent: Vec<usize>,
    cluster_start: Vec<usize>,
    order: Vec<usize>,
    sorted: Vec<Item>,
    cluster_ptr: Vec<usize>,
    /// Dense W of the clusters, row-major, one after the other; the Newton matrix of the one
    /// being solved.
    w: Vec<f64>,
    w_ptr: Vec<usize>,
    jacobian: ClusterJacobian,
    step: Vec<f64>,
    trial: Vec<f64>,
    /// A cluster's Newton workspace: the forces' changes p − p⁰, the products W (p − p⁰) at
    /// the current and at the trial forces, W Δp and the right-hand side −R of the step.
    change: Vec<f64>,
    wp: Vec<f64>,
    wp_trial: Vec<f64>,
    w_step: Vec<f64>,
    rhs: Vec<f64>,
    tolerance: f64,
    max_iterations: usize,
    /// Every connection in the set (`StepOptions::all_connections_active`).
    all: bool,
}

impl ActiveSet {
    /// The solver for `system`, when every one of its nonlinear forces is a point (contacts
    /// and field points with vectors); `None` otherwise (the pseudo-force iteration then
    /// takes over). The warm start is the forces at the initial state.
    pub(crate) fn new(
        system: &dyn SecondOrderSystem,
        effective: &SparseMatrix,
        initial: &State,
        t0: f64,
        options: &StepOptions,
    ) -> Option<Self> {
        let forces = system.nonlinear()?;
        let (pv, fv) = views(system);
        let points = pv.point_count();
        let fields = fv.field_point_count();
        let mut field_terms = vec![[(0usize, 0.0f64); TERMS]; fields];
        let mut field_len = vec![0usize; fields];
        for j in 0..fields {
            field_len[j] = fv.field_point_terms(j, &mut field_terms[j]);
            if field_len[j] == 0 {
                return None;
            }
        }
        if fields == 0 && forces.has_field_forces() {
            return None;
        }
        let regions = (0..fields).map(|j| fv.field_point_region(j).unwrap_or(FieldRegion::EMPTY)).collect();
        let n = system.dim();
        let mut last = vec![0.0; points + fields];
        let mut t5 = [(0usize, 0.0f64); crate::system::MAX_POINT_TERMS];
        for (i, p) in last.iter_mut().enumerate().take(points) {
            let (len, s) = pv.point_terms(i, t0, &mut t5);
            let d = s + t5[..len].iter().map(|&(k, w)| w * initial.u[k]).sum::<f64>();
            *p = pv.point_law(i, d).0;
        }
        let mut scale = 0.0f64;
        let mut history = vec![[0.0; 4]; fields];
        let mut accel = vec![0.0; fields];
        for j in 0..fields {
            let terms = &field_terms[j][..field_len[j]];
            let (d, r) = closure(terms, &initial.u, &initial.v);
            history[j] = [d, r, d, r];
            accel[j] = terms.iter().map(|&(k, w)| w * initial.a[k]).sum();
            let h = fv.field_point_law(j, d, r).0;
            last[points + j] = h;
            scale = scale.max(h.abs());
        }
        // Forces at round-off level of the reference branch count as zero.
        let floor = 1e-12 * scale;
        for p in &mut last[points..] {
            if p.abs() <= floor {
                *p = 0.0;
            }
        }
        let capacity = points + fields;
        // Room for every contact's DOFs and a few hundred connections' at once; the store of
        // columns for a few thousand DOFs of a few hundred entries each.
        let typical = (points * 5 + 512).min(capacity * TERMS);
        Some(Self {
            points,
            field_terms,
            field_len,
            regions,
            last,
            in_set: vec![false; fields],
            history,
            accel,
            closure_now: vec![[0.0; 3]; fields],
            items: Vec::with_capacity(capacity),
            columns: Columns::new(n, (4096usize).min(n) * 512, effective),
            z: vec![0.0; n],
            z_stamp: vec![0; n],
            stamp: 0,
            dof_marks: vec![0; n.div_ceil(64)],
            dof_first: vec![0; n],
            dof_reach: vec![0; n],
            parent: Vec::with_capacity(capacity),
            cluster_start: Vec::with_capacity(capacity + 1),
            order: Vec::with_capacity(capacity),
            sorted: Vec::with_capacity(capacity),
            cluster_ptr: Vec::with_capacity(capacity + 1),
            w: Vec::with_capacity(typical * 64),
            w_ptr: Vec::with_capacity(capacity + 1),
            jacobian: ClusterJacobian::with_capacity(capacity, typical * 64),
            step: Vec::with_capacity(capacity),
            trial: Vec::with_capacity(capacity),
            change: Vec::with_capacity(capacity),
            wp: Vec::with_capacity(capacity),
            wp_trial: Vec::with_capacity(capacity),
            w_step: Vec::with_capacity(capacity),
            rhs: Vec::with_capacity(capacity),
            tolerance: options.tolerance,
            max_iterations: options.max_iterations.max(1),
            all: options.all_connections_active,
        })
    }

    /// Makes sure every item's DOFs have their columns; restarts if the store was cleared
    /// (and grows the store if it had to be cleared twice for one step's columns).
    fn fetch_columns(&mut self, s: &mut dyn LinearSolver, stats: &mut StepStats) {
        let mut restarts = 0;
        loop {
            let before = self.columns.solves;
            let mut cleared = false;
            for it in self.items.iter_mut() {
                for l in 0..it.len {
                    let (k, c) = self.columns.get(it.terms[l].0, s, INTERACTION);
                    it.col[l] = k;
                    cleared |= c;
                }
            }
            let solved = self.columns.solves - before;
            stats.solves += solved;
            stats.column_solves += solved;
            if !cleared {
                return;
            }
            restarts += 1;
            if restarts > 1 {
                self.columns.grow();
            }
        }
    }

    /// Groups the items into clusters of points whose columns overlap (they interact through
    /// W; points of different clusters do not), sorts the items by cluster and assembles
    /// each cluster's W.
    fn cluster(&mut self) {
        let m = self.items.len();
        // Two items interact where S⁻¹ couples a DOF d of one to a later DOF e of the other by
        // more than [`INTERACTION`] (relative to the two DOFs' compliances): e then lies in
        // d's near reach `[d, near_hi)` (S⁻¹ is symmetric, so looking forward from each DOF
        // suffices). Items whose DOFs' reaches overlap — found in one sweep over the DOFs in
        // order — join one cluster: a little more merging than an entry-by-entry test (an
        // overlap whose entry itself is below the threshold), never less, for one sweep over
        // the items' DOFs instead of a scan of each one's neighbours (clustering with W: 9.4 % →
        // 6.8 % of the 8-car step). Items that share a DOF join at once; the DOFs in use are
        // marked in a bitmap, so the sweep visits them in order without sorting them.
        self.parent.clear();
        self.parent.extend(0..m);
        for i in 0..m {
            let it = &self.items[i];
            for l in 0..it.len {
                let d = it.terms[l].0;
                let hi = self.columns.span(it.col[l]).near_hi.max(d + 1);
                let (word, bit) = (d / 64, 1u64 << (d % 64));
                if self.dof_marks[word] & bit == 0 {
                    self.dof_marks[word] |= bit;
                    self.dof_first[d] = i;
                    self.dof_reach[d] = hi;
                } else {
                    union(&mut self.parent, self.dof_first[d], i);
                    self.dof_reach[d] = self.dof_reach[d].max(hi);
                }
            }
        }
        // `reach`: the end of the run of overlapping reaches so far; `holder`: an item in it.
        // The marks are cleared as they are read.
        let (mut reach, mut holder) = (0usize, usize::MAX);
        for word in 0..self.dof_marks.len() {
            let mut bits = std::mem::take(&mut self.dof_marks[word]);
            while bits != 0 {
                let d = word * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let i = self.dof_first[d];
                if holder != usize::MAX && d < reach {
                    union(&mut self.parent, holder, i);
                } else {
                    holder = i;
                }
                reach = reach.max(self.dof_reach[d]);
            }
        }
        for i in 0..m {
            let root = find(&mut self.parent, i);
            self.items[i].cluster = root;
        }
        self.sort_by_cluster();
        self.cluster_ptr.clear();
        self.w_ptr.clear();
        self.w.clear();
        for i in 0..m {
            if i == 0 || self.items[i].cluster != self.items[i - 1].cluster {
                self.cluster_ptr.push(i);
            }
        }
        self.cluster_ptr.push(m);
        for c in 0..self.cluster_ptr.len() - 1 {
            let (a, b) = (self.cluster_ptr[c], self.cluster_ptr[c + 1]);
            self.w_ptr.push(self.w.len());
            let m = b - a;
            let w0 = self.w.len();
            self.w.resize(w0 + m * m, 0.0);
            // W is symmetric (S is): the upper triangle from the columns, mirrored.
            for i in 0..m {
                for j in i..m {
                    let (ii, jj) = (&self.items[a + i], &self.items[a + j]);
                    let mut wij = 0.0;
                    for l in 0..jj.len {
                        let (lo, values) = self.columns.values(jj.col[l]);
                        let wl = jj.terms[l].1;
                        for &(d, wk) in ii.terms() {
                            if let Some(&x) = d.checked_sub(lo).and_then(|o| values.get(o)) {
                                wij += wl * wk * x;
                            }
                        }
                    }
                    self.w[w0 + i * m + j] = wij;
                    self.w[w0 + j * m + i] = wij;
                }
            }
        }
        self.w_ptr.push(self.w.len());
    }

    /// Orders the items by (cluster, id). While they are in id order (every step's first pass:
    /// contacts, then connections as the selection met them), a stable counting sort on the
    /// cluster (its root, an item index) does it with one move per item; a further pass,
    /// whose joined connections come last, sorts.
    fn sort_by_cluster(&mut self) {
        let m = self.items.len();
        if !self.items.windows(2).all(|w| w[0].id < w[1].id) {
            self.items.sort_unstable_by_key(|it| (it.cluster, it.id));
            return;
        }
        // Start of every root's run: counts, then their prefix sums.
        self.cluster_start.clear();
        self.cluster_start.resize(m + 1, 0);
        for it in &self.items {
            self.cluster_start[it.cluster + 1] += 1;
        }
        for r in 0..m {
            self.cluster_start[r + 1] += self.cluster_start[r];
        }
        // Where each item goes, then one gathering copy (an item is a few hundred bytes).
        self.order.clear();
        self.order.resize(m, 0);
        for (k, it) in self.items.iter().enumerate() {
            let at = &mut self.cluster_start[it.cluster];
            self.order[*at] = k;
            *at += 1;
        }
        self.sorted.clear();
        self.sorted.extend(self.order.iter().map(|&k| self.items[k]));
        std::mem::swap(&mut self.items, &mut self.sorted);
    }

    /// Newton's method on every cluster: `pᵢ = Fᵢ(δᵢ(p), δ̇ᵢ(p))`. Returns the worst residual
    /// left and its item when a cluster does not settle.
    fn solve_clusters(
        &mut self,
        system: &dyn SecondOrderSystem,
        eq: &StepEquation,
        goal: f64,
        stats: &mut StepStats,
    ) -> Result<(), (usize, f64)> {
        let (c_d, c_r) = (eq.weight * eq.c_u, eq.weight * eq.c_v);
        let points = self.points;
        for c in 0..self.cluster_ptr.len() - 1 {
            let (a, b) = (self.cluster_ptr[c], self.cluster_ptr[c + 1]);
            let m = b - a;
            let w = &self.w[self.w_ptr[c]..self.w_ptr[c] + m * m];
            // W (p − p⁰) once, the forces' changes side by side so that each row meets them in
            // one contiguous dot product (the items are a few hundred bytes apart); after that
            // every Newton step brings its own product (below).
            self.change.clear();
            self.change.extend(self.items[a..b].iter().map(|it| it.p - it.p0));
            self.wp.clear();
            self.wp.extend((0..m).map(|i| dot(&w[i * m..(i + 1) * m], &self.change)));
            let mut norm = residuals(&mut self.items[a..b], points, system, &self.wp, c_d, c_r);
            let mut iterations = 0;
            // The Jacobian is factorised when the iteration starts and again only when the last
            // step shrank the residual by less than [`CHORD_CONTRACTION`] (a chord method
            // while the laws' slopes stay put, Newton's where they switch branch).
            let mut factorised = false;
            let mut last_norm = f64::INFINITY;
            while norm > goal {
                if iterations == MAX_NEWTON {
                    return Err(worst(&self.items[a..b], norm));
                }
                iterations += 1;
                if !factorised || norm > CHORD_CONTRACTION * last_norm {
                    // J = I + diag(f) W, f = F_d c_d + F_r c_r (cluster_jacobian.rs)
                    let f = self.items[a..b].iter().map(|it| it.slope_d * c_d + it.slope_r * c_r);
                    stats.cluster_factorisations += 1;
                    if !self.jacobian.factorise(w, f, m) {
                        return Err(worst(&self.items[a..b], norm));
                    }
                    factorised = true;
                }
                self.rhs.clear();
                self.rhs.extend(self.items[a..b].iter().map(|it| -it.residual));
                self.jacobian.solve(w, &self.rhs, &mut self.step);
                // W Δp from the step's own equation: J Δp = −R with J = I + diag(f) W gives
                // (W Δp)ᵢ = (−Rᵢ − Δpᵢ)/fᵢ, m divisions instead of m² products. Where fᵢ Wᵢᵢ is
                // below [`RECOVERABLE`] the row says too little about W Δp (a connection on
                // its reference branch, a wheel off the rail): it is multiplied out.
                self.w_step.clear();
                for (i, &f) in self.jacobian.scaling().iter().enumerate() {
                    self.w_step.push(if (f * w[i * m + i]).abs() >= RECOVERABLE {
                        (self.rhs[i] - self.step[i]) / f
                    } else {
                        dot(&w[i * m..(i + 1) * m], &self.step)
                    });
                }
                self.trial.clear();
                self.trial.extend(self.items[a..b].iter().map(|it| it.p));
                let mut lambda = 1.0;
                let mut accepted = false;
                for _ in 0..40 {
                    for i in 0..m {
                        self.items[a + i].p = self.trial[i] + lambda * self.step[i];
                    }
                    self.wp_trial.clear();
                    self.wp_trial.extend(self.wp.iter().zip(&self.w_step).map(|(&x, &y)| x + lambda * y));
                    let new_norm = residuals(&mut self.items[a..b], points, system, &self.wp_trial, c_d, c_r);
                    if new_norm < norm {
                        last_norm = norm;
                        norm = new_norm;
                        std::mem::swap(&mut self.wp, &mut self.wp_trial);
                        accepted = true;
                        break;
                    }
                    lambda *= 0.5;
                }
                if !accepted {
                    for i in 0..m {
                        self.items[a + i].p = self.trial[i];
                    }
                    let back = residuals(&mut self.items[a..b], points, system, &self.wp, c_d, c_r);
                    if factorised && last_norm.is_finite() {
                        // The chord's old Jacobian may point the wrong way: retry with a fresh one.
                        last_norm = 0.0;
                        norm = back;
                        continue;
                    }
                    return Err(worst(&self.items[a..b], back));
                }
            }
            stats.newton_iterations += iterations;
        }
        Ok(())
    }
}

/// The item of `items` to blame in an error, and the residual norm `norm`: one whose residual is
/// NaN or whose law returned a slope that is not finite (the cause of a refused factorisation)
/// before any other, else the one with the largest residual.
fn worst(items: &[Item], norm: f64) -> (usize, f64) {
    // `total_cmp` ranks a positive NaN above +∞, so a NaN residual comes first of all.
    let blame = |it: &Item| {
        let r = it.residual.abs();
        let finite = it.slope_d.is_finite() && it.slope_r.is_finite();
        if finite || r.is_nan() { r } else { f64::INFINITY }
    };
    let i = items.iter().max_by(|x, y| blame(x).total_cmp(&blame(y)));
    (i.map_or(0, |it| it.id), norm)
}

/// Residuals `Rᵢ = pᵢ − Fᵢ(δᵢ(p), δ̇ᵢ(p))` and slopes of a cluster's `items`, whose products
/// `(W (p − p⁰))ᵢ` are `wp`; returns max |Rᵢ|. `points`: the number of contacts (ids below it).
fn residuals(
    items: &mut [Item],
    points: usize,
    system: &dyn SecondOrderSystem,
    wp: &[f64],
    c_d: f64,
    c_r: f64,
) -> f64 {
    let (pv, fv) = views(system);
    let mut norm = 0.0f64;
    for (it, &wp) in items.iter_mut().zip(wp) {
        let d = it.closure0 - c_d * wp;
        let (f, fd, fr) = if it.id < points {
            let (f, fd) = pv.point_law(it.id, d);
            (f, fd, 0.0)
        } else {
            let r = it.rate0 - c_r * wp;
            fv.field_point_law(it.id - points, d, r)
        };
        it.residual = it.p - f;
        it.slope_d = fd;
        it.slope_r = fr;
        let r = it.residual.abs();
        norm = if r.is_nan() { f64::INFINITY } else { norm.max(r) };
    }
    norm
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb)] = ra.min(rb);
    }
}

/// `(bᵀu, bᵀv)`.
#[inline]
fn closure(terms: &[(usize, f64)], u: &[f64], v: &[f64]) -> (f64, f64) {
    terms.iter().fold((0.0, 0.0), |(d, r), &(k, w)| (d + w * u[k], r + w * v[k]))
}

/// `(bᵀ(ũ + c_u a), bᵀ(ṽ + c_v a))`: a closure at the new state without forming it.
#[inline]
fn closure_at(terms: &[(usize, f64)], eq: &StepEquation, a: &[f64]) -> (f64, f64) {
    let (d, r, _) = closure_at_with_accel(terms, eq, a);
    (d, r)
}

/// [`closure_at`] and `bᵀa`, the closure's acceleration, in one pass.
#[inline]
fn closure_at_with_accel(terms: &[(usize, f64)], eq: &StepEquation, a: &[f64]) -> (f64, f64, f64) {
    terms.iter().fold((0.0, 0.0, 0.0), |(d, r, s), &(k, w)| {
        (d + w * (eq.u_pred[k] + eq.c_u * a[k]), r + w * (eq.v_pred[k] + eq.c_v * a[k]), s + w * a[k])
    })
}

/// The largest inconsistency found by the check of a step, and where.
#[derive(Debug, Clone, Copy, Default)]
struct Worst {
    miss: f64,
    id: usize,
}

impl Worst {
    fn see(&mut self, miss: f64, id: usize) {
        // NaN counts as worst of all.
        if miss.is_nan() || miss > self.miss {
            *self = Self { miss, id };
        }
    }
}

impl NonlinearSolver for ActiveSet {
    fn solve(
        &mut self,
        system: &dyn SecondOrderSystem,
        s: &mut dyn LinearSolver,
        eq: &StepEquation,
        a: &mut [f64],
        g: &mut [f64],
        stats: &mut StepStats,
    ) -> Result<(), IntegrationError> {
        let zero = ZERO_FRACTION * self.tolerance * eq.f_scale.max(1.0);
        self.select(system, eq, zero);
        self.fetch_columns(s, stats);
        self.base_closures(eq);
        let mut iteration = 0;
        loop {
            iteration += 1;
            // The small problem, cluster by cluster.
            self.cluster();
            let scale = self.items.iter().fold(eq.f_scale, |m, it| m.max(it.p.abs()));
            let goal = NEWTON_FRACTION * self.tolerance * scale.max(1.0);
            if let Err((id, change)) = self.solve_clusters(system, eq, goal, stats) {
                return Err(self.not_converged(system, eq, iteration, change, id));
            }
            // One solve for the state with the new forces.
            a.copy_from_slice(eq.rhs);
            for it in &self.items {
                if it.p != 0.0 {
                    for &(k, w) in it.terms() {
                        a[k] -= eq.weight * it.p * w;
                    }
                }
            }
            s.solve_in_place(a);
            stats.solves += 1;
            if !a.iter().sum::<f64>().is_finite() {
                return Ok(()); // reported as divergence, with its place, by the stepper
            }
            // Every force against its law at the true state.
            let scale = self.items.iter().fold(eq.f_scale, |m, it| m.max(it.p.abs()));
            let allowed = self.tolerance * scale.max(1.0);
            let before = self.items.len();
            let worst = self.check(system, eq, a, zero, allowed);
            if worst.miss <= allowed {
                break;
            }
            if iteration >= self.max_iterations || !worst.miss.is_finite() {
                return Err(self.not_converged(system, eq, iteration, worst.miss, worst.id));
            }
            if self.items.len() > before {
                stats.missed_connections += self.items.len() - before;
                self.fetch_columns(s, stats);
            }
        }
        self.finish(g, zero, stats);
        Ok(())
    }
}

impl ActiveSet {
    /// The active set of a step: every contact; every connection with a force at the last
    /// state or at one of two guesses of the new state (see the comment inside).
    fn select(&mut self, system: &dyn SecondOrderSystem, eq: &StepEquation, zero: f64) {
        let points = self.points;
        let (pv, fv) = views(system);
        self.items.clear();
        let mut t5 = [(0usize, 0.0f64); crate::system::MAX_POINT_TERMS];
        for i in 0..points {
            let (len, offset) = pv.point_terms(i, eq.t, &mut t5);
            let mut terms = [(0usize, 0.0f64); TERMS];
            terms[..len].copy_from_slice(&t5[..len]);
            self.items.push(Item::new(i, len, terms, offset, self.last[i]));
        }
        for j in 0..self.field_terms.len() {
            let terms = &self.field_terms[j][..self.field_len[j]];
            let last = self.last[points + j];
            let active = self.all || last != 0.0 || {
                // Two guesses of the new closure: the state if the acceleration stayed what
                // it was (far closer than the predictor alone, which leaves out βΔt² a), and
                // that guess moved on by twice the closure's last change (a connection
                // approaching its kink is caught a step early). The first is linear in the
                // last state, ũ + c_u aₙ = uₙ + Δt vₙ + (p_u + c_u) aₙ: where the state is the
                // one this solver's last step left, the closures it kept give it without a
                // pass over the state.
                let [d1, r1, d0, r0] = self.history[j];
                let (d, r) = if eq.continues {
                    let acc = self.accel[j];
                    let (ku, kv) = (eq.p_u + eq.c_u, eq.p_v + eq.c_v);
                    let (d, r) = (d1 + eq.dt * r1 + ku * acc, r1 + kv * acc);
                    debug_assert!(
                        {
                            let (de, re) = closure_at(terms, eq, eq.a_start);
                            let size = d1.abs() + (eq.dt * r1).abs() + (ku * acc).abs();
                            (de - d).abs() <= 1e-9 * size + 1e-300
                                && (re - r).abs() <= 1e-9 * (r1.abs() + (kv * acc).abs()) + 1e-300
                        },
                        "connection {j}: the kept closures do not describe the last state"
                    );
                    (d, r)
                } else {
                    closure_at(terms, eq, eq.a_start)
                };
                let (d2, r2) = (d + 2.0 * (d1 - d0), r + 2.0 * (r1 - r0));
                let region = &self.regions[j];
                (!region.contains(d, r) && fv.field_point_law(j, d, r).0.abs() > zero)
                    || (!region.contains(d2, r2) && fv.field_point_law(j, d2, r2).0.abs() > zero)
            };
            self.in_set[j] = active;
            if active {
                self.items.push(Item::new(points + j, self.field_len[j], self.field_terms[j], 0.0, last));
            }
        }
    }

    /// The closures of the items without any nonlinear force: `bᵀũ + s + c_u (S⁻¹b)ᵀ r`
    /// (and the rates alike), the products `colₖᵀ r` once per DOF.
    fn base_closures(&mut self, eq: &StepEquation) {
        self.stamp += 1;
        for it in self.items.iter_mut() {
            let (mut d, mut r) = (it.offset, 0.0);
            let mut z = 0.0;
            for l in 0..it.len {
                let (k, w) = it.terms[l];
                d += w * eq.u_pred[k];
                r += w * eq.v_pred[k];
                if self.z_stamp[k] != self.stamp {
                    self.z[k] = self.columns.dot(it.col[l], eq.rhs);
                    self.z_stamp[k] = self.stamp;
                }
                z += w * self.z[k];
            }
            it.closure0 = d + eq.c_u * z;
            it.rate0 = r + eq.c_v * z;
            it.p0 = 0.0;
        }
    }

    /// Every force against its law at the state `a`: the items' misses, and the inactive
    /// connections' forces (those above `allowed` join the set for another pass). Makes the
    /// true state the base of a further pass (`δ⁰ = δ(a)`, `p⁰` = the forces `a` had).
    fn check(
        &mut self,
        system: &dyn SecondOrderSystem,
        eq: &StepEquation,
        a: &[f64],
        zero: f64,
        allowed: f64,
    ) -> Worst {
        let points = self.points;
        let (pv, fv) = views(system);
        let mut worst = Worst::default();
        for it in self.items.iter_mut() {
            let (d, r, acc) = closure_at_with_accel(it.terms(), eq, a);
            if it.id >= points {
                self.closure_now[it.id - points] = [d, r, acc];
            }
            let f = if it.id < points {
                pv.point_law(it.id, d + it.offset).0
            } else {
                fv.field_point_law(it.id - points, d, r).0
            };
            worst.see((f - it.p).abs(), it.id);
            it.closure0 = d + it.offset;
            it.rate0 = r;
            it.p0 = it.p;
        }
        for j in 0..self.field_terms.len() {
            if self.in_set[j] {
                continue;
            }
            let terms = &self.field_terms[j][..self.field_len[j]];
            let (d, r, acc) = closure_at_with_accel(terms, eq, a);
            self.closure_now[j] = [d, r, acc];
            if self.regions[j].contains(d, r) {
                continue;
            }
            let h = fv.field_point_law(j, d, r).0;
            // NaN is never below a bound: it is seen, and joins.
            let size = if h.is_nan() { f64::INFINITY } else { h.abs() };
            if size > zero {
                worst.see(size, points + j);
                if size > allowed {
                    // Missed by the set: it joins, from the state it was solved without.
                    self.in_set[j] = true;
                    let mut it = Item::new(points + j, self.field_len[j], self.field_terms[j], 0.0, h);
                    it.closure0 = d;
                    it.rate0 = r;
                    self.items.push(it);
                }
            }
        }
        worst
    }

    /// The forces of the converged state into `g` (nodal), and the warm start of the next
    /// step (connections whose force is zero leave the set).
    fn finish(&mut self, g: &mut [f64], zero: f64, stats: &mut StepStats) {
        let points = self.points;
        g.iter_mut().for_each(|x| *x = 0.0);
        for p in self.last[points..].iter_mut() {
            *p = 0.0;
        }
        for ((h, acc), &[d, r, a]) in self.history.iter_mut().zip(&mut self.accel).zip(&self.closure_now) {
            *h = [d, r, h[0], h[1]];
            *acc = a;
        }
        for it in &self.items {
            let keep = it.id < points || it.p.abs() > zero;
            self.last[it.id] = if keep { it.p } else { 0.0 };
            if keep && it.p != 0.0 {
                for &(k, w) in it.terms() {
                    g[k] += it.p * w;
                }
            }
        }
        stats.active_points += self.items.len();
        stats.most_active_points = stats.most_active_points.max(self.items.len());
    }

    fn not_converged(
        &self,
        system: &dyn SecondOrderSystem,
        eq: &StepEquation,
        iterations: usize,
        change: f64,
        id: usize,
    ) -> IntegrationError {
        let location = if id < self.points {
            views(system).0.describe_point(id, eq.t)
        } else {
            let j = id - self.points;
            format!("bed connection at {}", system.describe_dof(self.field_terms[j][0].0))
        };
        IntegrationError::NotConverged { time: eq.t, step: eq.step, iterations, change, location }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(id: usize, residual: f64, slope_d: f64, slope_r: f64) -> Item {
        let mut it = Item::new(id, 1, [(0, 1.0); TERMS], 0.0, 0.0);
        (it.residual, it.slope_d, it.slope_r) = (residual, slope_d, slope_r);
        it
    }

    /// A law that returns a slope that is not finite makes the factorisation fail; the error
    /// must name that item, not the one that happens to have the largest residual.
    #[test]
    fn the_item_with_a_slope_that_is_not_finite_is_blamed() {
        let big = item(3, 5.0e3, 1.0e8, 0.0);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(worst(&[big, item(7, 1.0, bad, 0.0)], 5.0e3), (7, 5.0e3));
            assert_eq!(worst(&[item(7, 1.0, 0.0, bad), big], 5.0e3), (7, 5.0e3));
        }
        // A NaN residual is blamed before a bad slope, the largest residual when all is finite.
        assert_eq!(worst(&[item(1, 1.0, f64::NAN, 0.0), item(2, f64::NAN, 1.0, 0.0)], 1.0).0, 2);
        assert_eq!(worst(&[item(1, -9.0e3, 1.0, 0.0), big, item(2, 4.0, 1.0, 0.0)], 9.0e3).0, 1);
    }
}
