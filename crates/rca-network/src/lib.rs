//! The contact network between two electrodes and its reduction to what carries current.
//!
//! Architecture invariant: nodes are row indices with conductances already computed; this
//! crate knows nothing of dumps, materials or geometry. It decides connectivity with
//! petgraph, merges ideally-attached particles into their electrode, drops components that do
//! not join the cathode to the anode and dangling trees (which carry no current), and hands
//! the rest to [`rca_solver`] as a [`GroundedNetwork`].
//!
//! [`ContactNetwork::reduce`] is [`ContactNetwork::plan`] then [`ReductionPlan::apply`]. The
//! plan works on the topology alone: ideal attachments merged into their electrode, parallel
//! edges summed, the component joining the electrodes found with petgraph's `UnionFind` and
//! renumbered compactly (so the cost follows the network, not the frame), then the dangling
//! trees and series chains of `reduce.rs`. It records how each reduced conductance is made
//! from the contacts', so a sweep applies one plan to every value with the same contacts;
//! `apply` checks every conductance first (not finite and positive: [`SolveError::BadEdge`]).

use petgraph::unionfind::UnionFind;
mod reduce;

use rca_solver::{GroundedNetwork, GroundedNetworkBuilder, SolveError, Terminal};

/// How a particle is attached to an electrode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attachment {
    /// Through a conductance in S.
    Conductance(f64),
    /// At the electrode's potential.
    Ideal,
}

/// Conductive particles, their contacts and their electrode attachments.
#[derive(Clone, Debug, Default)]
pub struct ContactNetwork {
    /// Number of nodes (rows); nodes without edges are ignored.
    pub n_nodes: usize,
    /// `(a, b, g)`: conductance `g` in S between nodes `a ≠ b`.
    pub edges: Vec<(u32, u32, f64)>,
    /// Attachments to the cathode (source, 1 V).
    pub cathode: Vec<(u32, Attachment)>,
    /// Attachments to the anode (sink, 0 V).
    pub anode: Vec<(u32, Attachment)>,
}

/// What reduction found.
#[derive(Debug)]
pub enum Reduction {
    /// No path from cathode to anode: infinite resistance.
    Open,
    /// A particle is ideally attached to both electrodes: zero resistance.
    Short {
        /// One such node.
        node: u32,
    },
    /// A network to solve.
    Connected {
        /// The grounded system.
        grounded: GroundedNetwork,
        /// Node (row) of each free unknown, in solver order.
        nodes: Vec<u32>,
    },
}

/// Counts from a reduction, for reporting.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReductionStats {
    /// Nodes in the component joining the electrodes, before pruning.
    pub n_component: usize,
    /// Nodes removed as dangling trees.
    pub n_dangling: usize,
    /// Nodes eliminated exactly as interior nodes of series chains.
    pub n_series: usize,
    /// Free unknowns passed to the solver.
    pub n_network: usize,
}

const CATHODE: usize = 0;
const ANODE: usize = 1;

impl ContactNetwork {
    /// Reduces the network to the part that carries current.
    ///
    /// Edges must have positive finite conductance between distinct nodes; a bad one is
    /// returned as the solver's [`SolveError`].
    pub fn reduce(&self) -> Result<(Reduction, ReductionStats), SolveError> {
        self.reduce_with(true)
    }

    /// As [`reduce`](Self::reduce), but with `prune = false` every node of the
    /// cathode–anode component stays an unknown (dangling trees and series chains included),
    /// so the solution has a potential for each of them — for field output, at a higher
    /// solve cost.
    pub fn reduce_with(&self, prune: bool) -> Result<(Reduction, ReductionStats), SolveError> {
        self.plan(prune)?.apply(self)
    }

    /// Conductances of the edges, then of the conductance attachments (cathode, then anode),
    /// in order: the inputs of a [`ReductionPlan`].
    fn conductances(&self) -> Vec<f64> {
        let attached = self
            .cathode
            .iter()
            .chain(&self.anode)
            .filter_map(|&(_, a)| match a {
                Attachment::Conductance(g) => Some(g),
                Attachment::Ideal => None,
            });
        self.edges.iter().map(|e| e.2).chain(attached).collect()
    }

    /// The reduction's topology: what is open, shorted, dropped or merged, and the recipe that
    /// makes the reduced conductances from the contacts'. It depends on which nodes touch and
    /// which attachments are ideal, never on the conductance values, so one plan serves every
    /// network with the same contacts ([`ReductionPlan::matches`]).
    pub fn plan(&self, prune: bool) -> Result<ReductionPlan, SolveError> {
        self.check_rows()?;
        let key = |list: &[(u32, Attachment)]| -> Vec<(u32, bool)> {
            list.iter()
                .map(|&(r, a)| (r, a == Attachment::Ideal))
                .collect()
        };
        let mut plan = ReductionPlan {
            edges: self.edges.iter().map(|&(a, b, _)| (a, b)).collect(),
            cathode: key(&self.cathode),
            anode: key(&self.anode),
            prune,
            outcome: PlanOutcome::Open,
        };
        let touched = TouchedRows::of(self);
        let (merged, shorted) = self.merge_ideal(&touched);
        if let Some(node) = shorted {
            plan.outcome = PlanOutcome::Short { node };
            return Ok(plan);
        }
        let (edges, first) = merge_parallel(self.graph_edges(&touched, &merged));
        let mut passes = vec![first];
        let Some(alive) = joining_component(&edges, &merged) else {
            return Ok(plan);
        };
        let n_component = alive.iter().filter(|&&a| a).count();
        let (original, in_component, edges) = renumber_component(&alive, edges);
        passes.push(in_component);
        let m = original.len();
        let mut alive = vec![true; m];
        // `prune = false` keeps the component whole, for field output.
        let (edges, n_dangling, n_series) = if prune {
            reduce::reduce_repeatedly(m, edges, &mut alive, &mut passes)
        } else {
            (edges, 0, 0)
        };
        let (ops, nodes) = build_ops(&edges, &alive, &original, &touched.rows_of);
        let stats = ReductionStats {
            n_component,
            n_dangling,
            n_series,
            n_network: nodes.len(),
        };
        plan.outcome = PlanOutcome::Connected {
            passes,
            ops,
            nodes,
            stats,
        };
        Ok(plan)
    }

    /// Errors if an edge joins a node to itself or a row out of range, or an attachment names
    /// a row out of range, as [`SolveError::BadEdge`] with the item's number among the inputs
    /// of a [`ReductionPlan`] (edges, then conductance attachments).
    fn check_rows(&self) -> Result<(), SolveError> {
        let n = self.n_nodes;
        let bad = |edge: usize, a: u32, b: u32, g: f64| SolveError::BadEdge {
            edge,
            a: a as usize,
            b: b as usize,
            g,
        };
        for (k, &(a, b, g)) in self.edges.iter().enumerate() {
            if a as usize >= n || b as usize >= n || a == b {
                return Err(bad(k, a, b, g));
            }
        }
        let mut item = self.edges.len();
        for &(row, a) in self.cathode.iter().chain(&self.anode) {
            let g = match a {
                Attachment::Conductance(g) => g,
                Attachment::Ideal => f64::NAN,
            };
            if row as usize >= n {
                return Err(bad(item, row, row, g));
            }
            if matches!(a, Attachment::Conductance(_)) {
                item += 1;
            }
        }
        Ok(())
    }

    /// Graph node of each touched row after the ideal attachments map their rows onto the
    /// electrode node (indexed by graph node, see [`TouchedRows::graph_node`]), and the first
    /// row (in touched order) ideally attached to both electrodes, if any: a short.
    fn merge_ideal(&self, touched: &TouchedRows) -> (Vec<u32>, Option<u32>) {
        let nl = touched.len();
        let mut merged: Vec<u32> = (0..nl as u32 + 2).collect();
        let mut ideal = vec![[false; 2]; nl];
        for (t, list) in [&self.cathode, &self.anode].into_iter().enumerate() {
            for &(row, a) in list {
                if a == Attachment::Ideal {
                    ideal[touched.graph_node(row) as usize - 2][t] = true;
                    merged[touched.graph_node(row) as usize] = t as u32;
                }
            }
        }
        let shorted = ideal
            .iter()
            .position(|f| f[0] && f[1])
            .map(|node| touched.rows_of[node]);
        (merged, shorted)
    }

    /// All edges in graph-node space (`merged`), electrodes included, as `(a, b, input)` with
    /// `a < b` and the input each comes from (edges, then conductance attachments), sorted by
    /// node pair with the inputs of one pair in input order; edges within one merged node are
    /// left out.
    fn graph_edges(&self, touched: &TouchedRows, merged: &[u32]) -> Vec<(u32, u32, u32)> {
        let g_of = |row: u32| touched.graph_node(row);
        // The attachments come first: their electrode end is node 0 or 1, below every
        // particle, so with sorted attachment and contact lists (as the contact search and the
        // surface search deliver them) the whole list is sorted without a sort.
        let mut all: Vec<(u32, u32, u32)> =
            Vec::with_capacity(self.edges.len() + self.cathode.len() + self.anode.len());
        let mut item = self.edges.len() as u32;
        for (t, list) in [&self.cathode, &self.anode].into_iter().enumerate() {
            for &(row, a) in list {
                if let Attachment::Conductance(_) = a {
                    all.push((merged[g_of(row) as usize], t as u32, item));
                    item += 1;
                }
            }
        }
        for (k, &(a, b, _)) in self.edges.iter().enumerate() {
            all.push((merged[g_of(a) as usize], merged[g_of(b) as usize], k as u32));
        }
        all.retain(|&(a, b, _)| a != b);
        for x in &mut all {
            if x.0 > x.1 {
                *x = (x.1, x.0, x.2);
            }
        }
        if !all.is_sorted_by_key(|x| (x.0, x.1)) {
            // Stable: parallel edges keep the order of the inputs, whatever the sort.
            all.sort_by_key(|x| (x.0, x.1));
        }
        all
    }
}

/// The rows that take part, those with a contact or an attachment (in a burden frame a third
/// of the particles conduct), numbered in row order: that keeps every list built from them
/// sorted exactly as row numbers would, at the cost of one pass over the rows.
struct TouchedRows {
    /// Number of each row among the touched ones (`u32::MAX` for a row not touched).
    local: Vec<u32>,
    /// Row of each touched number.
    rows_of: Vec<u32>,
}

impl TouchedRows {
    /// The touched rows of `net` (whose rows are checked).
    fn of(net: &ContactNetwork) -> Self {
        let n = net.n_nodes;
        const TOUCHED: u32 = u32::MAX - 1;
        let mut local = vec![u32::MAX; n];
        for &(a, b, _) in &net.edges {
            local[a as usize] = TOUCHED;
            local[b as usize] = TOUCHED;
        }
        for &(row, _) in net.cathode.iter().chain(&net.anode) {
            local[row as usize] = TOUCHED;
        }
        // Touched rows numbered in row order without a branch per row (a third are touched).
        let mut count = 0u32;
        for l in local.iter_mut() {
            let touched = *l == TOUCHED;
            *l = if touched { count } else { u32::MAX };
            count += u32::from(touched);
        }
        let nl = count as usize;
        let mut rows_of: Vec<u32> = vec![0; nl + 1];
        for (row, &l) in local.iter().enumerate() {
            // Untouched rows write the spare last slot.
            rows_of[(l as usize).min(nl)] = row as u32;
        }
        rows_of.truncate(nl);
        TouchedRows { local, rows_of }
    }

    /// Number of touched rows.
    fn len(&self) -> usize {
        self.rows_of.len()
    }

    /// Graph node of a touched row: 0 = cathode, 1 = anode, 2 + k = the k-th touched row.
    fn graph_node(&self, row: u32) -> u32 {
        self.local[row as usize] + 2
    }
}

/// Parallel edges merged: the distinct node pairs of `all` (sorted by node pair, as
/// [`ContactNetwork::graph_edges`] gives it) and the pass from the inputs to them, each pair's
/// conductance the sum of its inputs' in order.
fn merge_parallel(all: Vec<(u32, u32, u32)>) -> (Vec<(u32, u32)>, reduce::Pass) {
    let mut first = reduce::Pass::select(std::iter::empty());
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(all.len());
    for &(a, b, k) in &all {
        first.parts.push(reduce::Part::Edge(k));
        let end = first.parts.len() as u32;
        if edges.last() == Some(&(a, b)) {
            // Another contact between the same two nodes: the edge grows by one part.
            if let Some(last) = first.out_start.last_mut() {
                *last = end;
            }
        } else {
            edges.push((a, b));
            first.out_start.push(end);
        }
    }
    (edges, first)
}

/// The free graph nodes of the component joining the cathode to the anode (`true` for a
/// node `≥ 2` that is its own `merged` node and in that component), or `None` when no path
/// joins them: an open circuit. `merged` has one entry per graph node.
fn joining_component(edges: &[(u32, u32)], merged: &[u32]) -> Option<Vec<bool>> {
    let n_graph = merged.len();
    let mut uf = UnionFind::<u32>::new(n_graph);
    for &(a, b) in edges {
        uf.union(a, b);
    }
    if !uf.equiv(CATHODE as u32, ANODE as u32) {
        return None;
    }
    let root = uf.find(CATHODE as u32);
    Some(
        (0..n_graph as u32)
            .map(|v| v >= 2 && merged[v as usize] == v && uf.find(v) == root)
            .collect(),
    )
}

/// The component's nodes numbered compactly (terminals stay 0 and 1), so that the work from
/// here on is proportional to the network, not to the particles of the frame: the graph node
/// of each new number, the pass that keeps the component's edges, and those edges renumbered.
/// The numbering is monotonic, so the edge list stays sorted.
fn renumber_component(
    alive: &[bool],
    edges: Vec<(u32, u32)>,
) -> (Vec<u32>, reduce::Pass, Vec<(u32, u32)>) {
    let n_graph = alive.len();
    let mut compact = vec![u32::MAX; n_graph];
    let mut original: Vec<u32> = vec![CATHODE as u32, ANODE as u32];
    compact[CATHODE] = CATHODE as u32;
    compact[ANODE] = ANODE as u32;
    for v in 2..n_graph {
        if alive[v] {
            compact[v] = original.len() as u32;
            original.push(v as u32);
        }
    }
    let keep = |&(a, b): &(u32, u32)| (a < 2 || alive[a as usize]) && (b < 2 || alive[b as usize]);
    let in_component = (0..edges.len()).filter(|&k| keep(&edges[k]));
    let pass = reduce::Pass::select(in_component);
    let edges: Vec<(u32, u32)> = edges
        .iter()
        .filter(|e| keep(e))
        .map(|&(a, b)| (compact[a as usize], compact[b as usize]))
        .collect();
    (original, pass, edges)
}

/// The solver's system from the reduced `edges` (compact numbering, `alive` per node): the
/// build step of each edge, by its index, and the row of each free unknown, in solver order.
/// `original` maps compact numbers to graph nodes, `rows_of` touched numbers to rows.
fn build_ops(
    edges: &[(u32, u32)],
    alive: &[bool],
    original: &[u32],
    rows_of: &[u32],
) -> (Vec<BuildOp>, Vec<u32>) {
    let m = alive.len();
    let mut index = vec![u32::MAX; m];
    let mut nodes = Vec::new();
    for v in 2..m {
        if alive[v] {
            index[v] = nodes.len() as u32;
            nodes.push(rows_of[original[v] as usize - 2]);
        }
    }
    let mut ops = Vec::with_capacity(edges.len());
    for (k, &(x, y)) in edges.iter().enumerate() {
        let k = k as u32;
        let (x, y) = (x as usize, y as usize);
        match (x, y) {
            (CATHODE, ANODE) => ops.push(BuildOp::Direct(k)),
            (t @ (CATHODE | ANODE), v) | (v, t @ (CATHODE | ANODE)) => {
                if alive[v] {
                    ops.push(BuildOp::Terminal(index[v], t == CATHODE, k));
                }
            }
            (v, w) => {
                if alive[v] && alive[w] {
                    ops.push(BuildOp::Edge(index[v], index[w], k));
                }
            }
        }
    }
    (ops, nodes)
}

/// One edge of the reduced system, by its index in the last pass's output.
#[derive(Clone, Copy, Debug)]
enum BuildOp {
    /// A direct cathode–anode conductance.
    Direct(u32),
    /// `(unknown, to the cathode?, edge)`.
    Terminal(u32, bool, u32),
    /// `(unknown, unknown, edge)`.
    Edge(u32, u32, u32),
}

#[derive(Clone, Debug)]
enum PlanOutcome {
    Open,
    Short {
        node: u32,
    },
    Connected {
        passes: Vec<reduce::Pass>,
        ops: Vec<BuildOp>,
        nodes: Vec<u32>,
        stats: ReductionStats,
    },
}

/// The topology of a reduction and the recipe of its conductances ([`ContactNetwork::plan`]):
/// applied to any network with the same contacts and the same ideal attachments, it gives
/// exactly what [`ContactNetwork::reduce`] gives (which is `plan` then `apply`), without the
/// graph work — for sweeps, where only conductances change.
#[derive(Clone, Debug)]
pub struct ReductionPlan {
    edges: Vec<(u32, u32)>,
    cathode: Vec<(u32, bool)>,
    anode: Vec<(u32, bool)>,
    prune: bool,
    outcome: PlanOutcome,
}

impl ReductionPlan {
    /// Whether `net` has this plan's contacts and attachments (in the same order) and
    /// `prune` setting, so that [`apply`](Self::apply) is valid for it.
    pub fn matches(&self, net: &ContactNetwork, prune: bool) -> bool {
        let same = |list: &[(u32, Attachment)], key: &[(u32, bool)]| {
            list.len() == key.len()
                && list
                    .iter()
                    .zip(key)
                    .all(|(&(r, a), &(kr, ki))| r == kr && (a == Attachment::Ideal) == ki)
        };
        self.prune == prune
            && net.edges.len() == self.edges.len()
            && net
                .edges
                .iter()
                .zip(&self.edges)
                .all(|(e, k)| (e.0, e.1) == *k)
            && same(&net.cathode, &self.cathode)
            && same(&net.anode, &self.anode)
    }

    /// The reduction of `net` (which must [`match`](Self::matches) this plan).
    pub fn apply(&self, net: &ContactNetwork) -> Result<(Reduction, ReductionStats), SolveError> {
        let g = net.conductances();
        // Conductances are checked first, whatever the outcome, as the items were numbered.
        let mut rows = net.edges.iter().map(|e| (e.0, e.1)).chain(
            net.cathode
                .iter()
                .chain(&net.anode)
                .filter(|(_, a)| *a != Attachment::Ideal)
                .map(|&(r, _)| (r, r)),
        );
        for (edge, &v) in g.iter().enumerate() {
            let (a, b) = rows.next().unwrap_or((0, 0));
            if !(v.is_finite() && v > 0.0) {
                return Err(SolveError::BadEdge {
                    edge,
                    a: a as usize,
                    b: b as usize,
                    g: v,
                });
            }
        }
        match &self.outcome {
            PlanOutcome::Open => Ok((Reduction::Open, ReductionStats::default())),
            PlanOutcome::Short { node } => {
                Ok((Reduction::Short { node: *node }, ReductionStats::default()))
            }
            PlanOutcome::Connected {
                passes,
                ops,
                nodes,
                stats,
            } => {
                let mut g = g;
                for p in passes {
                    g = p.apply(&g);
                }
                let mut b: GroundedNetworkBuilder = GroundedNetwork::builder(nodes.len());
                for &op in ops {
                    match op {
                        BuildOp::Direct(k) => {
                            b.direct(g[k as usize]);
                        }
                        BuildOp::Terminal(v, source, k) => {
                            let t = if source {
                                Terminal::Source
                            } else {
                                Terminal::Sink
                            };
                            b.terminal_edge(v as usize, t, g[k as usize]);
                        }
                        BuildOp::Edge(v, w, k) => {
                            b.edge(v as usize, w as usize, g[k as usize]);
                        }
                    }
                }
                // Pruning keeps only the cathode–anode component, so no node floats here.
                let grounded = b.build()?;
                Ok((
                    Reduction::Connected {
                        grounded,
                        nodes: nodes.clone(),
                    },
                    *stats,
                ))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rca_solver::SolveOptions;

    fn resistance(net: &ContactNetwork) -> (Option<f64>, ReductionStats) {
        let (r, s) = net.reduce().unwrap();
        match r {
            Reduction::Open => (None, s),
            Reduction::Short { .. } => (Some(0.0), s),
            Reduction::Connected { grounded, .. } => (
                Some(
                    grounded
                        .solve(&SolveOptions::default())
                        .unwrap()
                        .resistance_ohm,
                ),
                s,
            ),
        }
    }

    #[test]
    fn chain_with_dangling_tree_and_floating_cluster() {
        // cathode –1S– 0 –1S– 1 –1S– anode; 2–3 hang off node 1 (dangling); 4–5 float.
        let net = ContactNetwork {
            n_nodes: 6,
            edges: vec![(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (4, 5, 1.0)],
            cathode: vec![(0, Attachment::Conductance(1.0))],
            anode: vec![(1, Attachment::Conductance(1.0))],
        };
        let (r, s) = resistance(&net);
        assert!((r.unwrap() - 3.0).abs() < 1e-15);
        assert_eq!(
            s,
            ReductionStats {
                n_component: 4,
                n_dangling: 2,
                // What is left is a chain: one resistor from cathode to anode.
                n_series: 2,
                n_network: 0
            }
        );
    }

    #[test]
    fn series_chains_are_eliminated_exactly() {
        // A ladder: two chains of 50 between the electrodes, joined by a rung in the middle,
        // plus a loop hanging off node 0 (carries no current) and a chain of a million.
        let mut edges = Vec::new();
        let chain = |start: u32, len: u32, g: f64, edges: &mut Vec<(u32, u32, f64)>| {
            for k in 0..len - 1 {
                edges.push((start + k, start + k + 1, g));
            }
        };
        chain(0, 50, 2.0, &mut edges);
        chain(50, 50, 3.0, &mut edges);
        edges.push((25, 75, 7.0));
        edges.push((0, 200, 1.0));
        edges.push((200, 201, 1.0));
        edges.push((201, 0, 1.0));
        let net = ContactNetwork {
            n_nodes: 202,
            edges,
            cathode: vec![
                (0, Attachment::Conductance(2.0)),
                (50, Attachment::Conductance(3.0)),
            ],
            anode: vec![
                (49, Attachment::Conductance(2.0)),
                (99, Attachment::Conductance(3.0)),
            ],
        };
        let (r, s) = resistance(&net);
        // Each path is 51 resistors of 1/g (two terminal contacts, 49 links); the rung joins
        // nodes at the same potential (26/51 of the way), so it carries no current.
        let (ra, rb) = (51.0 / 2.0, 51.0 / 3.0);
        let exact = ra * rb / (ra + rb);
        assert!(
            (r.unwrap() - exact).abs() / exact < 1e-14,
            "{r:?} vs {exact}"
        );
        assert_eq!(s.n_network, 2, "only the two rung ends remain: {s:?}");
        assert_eq!(s.n_series + s.n_network + s.n_dangling, s.n_component);

        let n = 1_000_000u32;
        let mut edges = Vec::new();
        chain(0, n, 1.0, &mut edges);
        let net = ContactNetwork {
            n_nodes: n as usize,
            edges,
            cathode: vec![(0, Attachment::Conductance(1.0))],
            anode: vec![(n - 1, Attachment::Conductance(1.0))],
        };
        let (r, s) = resistance(&net);
        assert!((r.unwrap() - (n + 1) as f64).abs() / (n + 1) as f64 <= 2.0 * f64::EPSILON);
        assert_eq!((s.n_series, s.n_network), (n as usize, 0));

        // The same million-link chain with conductances spread over six decades: the solver
        // alone reaches only ~3e-7 here (rca-solver's stiff tests); reduced first, 1e-15.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut g = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            10f64.powf(6.0 * (x >> 11) as f64 / (1u64 << 53) as f64)
        };
        let gs: Vec<f64> = (0..=n).map(|_| g()).collect();
        let edges = (0..n - 1).map(|k| (k, k + 1, gs[k as usize + 1])).collect();
        let net = ContactNetwork {
            n_nodes: n as usize,
            edges,
            cathode: vec![(0, Attachment::Conductance(gs[0]))],
            anode: vec![(n - 1, Attachment::Conductance(gs[n as usize]))],
        };
        let mut exact = rca_model::compensated::Dd::default();
        for &gi in &gs {
            exact.add(1.0 / gi);
        }
        let r = resistance(&net).0.unwrap();
        let err = (r - exact.value()).abs() / exact.value();
        assert!(err < 1e-15, "{err:e}");
    }

    #[test]
    fn a_plan_replays_exactly_for_new_conductances() {
        // A random contact network with chains, trees, parallel paths and attachments.
        let mut x = 0x853c_49e6_748f_ea9bu64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let n = 3000u32;
        let mut edges = Vec::new();
        for k in 1..n {
            edges.push(((rnd() % u64::from(k)) as u32, k, 1.0));
        }
        for _ in 0..800 {
            let (a, b) = ((rnd() % u64::from(n)) as u32, (rnd() % u64::from(n)) as u32);
            if a != b {
                edges.push((a.min(b), a.max(b), 1.0));
            }
        }
        let cathode: Vec<(u32, Attachment)> = (0..40)
            .map(|k| (k * 7, Attachment::Conductance(1.0)))
            .chain([(5, Attachment::Ideal)])
            .collect();
        let anode: Vec<(u32, Attachment)> = (0..40)
            .map(|k| (n - 1 - k * 11, Attachment::Conductance(1.0)))
            .collect();
        let mut net = ContactNetwork {
            n_nodes: n as usize,
            edges,
            cathode,
            anode,
        };
        let plan = net.plan(true).unwrap();
        let solve = |r: Reduction| match r {
            Reduction::Connected { grounded, .. } => {
                grounded
                    .solve(&SolveOptions::default())
                    .unwrap()
                    .resistance_ohm
            }
            other => panic!("{other:?}"),
        };
        for round in 0..3 {
            // New conductances over eight decades, same contacts.
            for e in &mut net.edges {
                e.2 = 10f64.powf((rnd() % 8000) as f64 / 1000.0 - 4.0);
            }
            for (_, a) in net.cathode.iter_mut().chain(net.anode.iter_mut()) {
                if let Attachment::Conductance(g) = a {
                    *g = 10f64.powf((rnd() % 4000) as f64 / 1000.0 - 2.0);
                }
            }
            assert!(plan.matches(&net, true));
            let (fresh, s1) = net.reduce().unwrap();
            let (replayed, s2) = plan.apply(&net).unwrap();
            assert_eq!(s1, s2);
            assert!(s2.n_series > 0 && s2.n_dangling > 0, "{s2:?}");
            let (a, b) = (solve(fresh), solve(replayed));
            assert_eq!(a.to_bits(), b.to_bits(), "round {round}: {a} vs {b}");
        }
        // Another topology does not match.
        let mut other = net.clone();
        other.edges[10].1 = (other.edges[10].1 + 1) % n;
        assert!(!plan.matches(&other, true));
        let mut other = net.clone();
        other.anode[0].1 = Attachment::Ideal;
        assert!(!plan.matches(&other, true));
        assert!(!plan.matches(&net, false));
        // A bad conductance is still caught when a plan is replayed.
        let mut bad = net.clone();
        bad.edges[3].2 = f64::NAN;
        assert!(matches!(
            plan.apply(&bad),
            Err(SolveError::BadEdge { edge: 3, .. })
        ));
    }

    #[test]
    fn open_short_and_ideal() {
        let mut net = ContactNetwork {
            n_nodes: 3,
            edges: vec![(0, 1, 2.0)],
            cathode: vec![(0, Attachment::Conductance(1.0))],
            anode: vec![(2, Attachment::Conductance(1.0))],
        };
        assert_eq!(resistance(&net).0, None);
        net.edges.push((1, 2, 2.0));
        assert!((resistance(&net).0.unwrap() - 3.0).abs() < 1e-15);
        // Ideal attachments remove the terminal resistances: 0.5 + 0.5.
        net.cathode[0].1 = Attachment::Ideal;
        net.anode[0].1 = Attachment::Ideal;
        assert!((resistance(&net).0.unwrap() - 1.0).abs() < 1e-15);
        // A particle touching both electrodes ideally shorts them.
        net.anode.push((0, Attachment::Ideal));
        assert!(matches!(
            net.reduce().unwrap().0,
            Reduction::Short { node: 0 }
        ));
        // Touching both through half-terms: the two in series, in parallel with the rest.
        let both = ContactNetwork {
            n_nodes: 1,
            edges: vec![],
            cathode: vec![(0, Attachment::Conductance(1.0))],
            anode: vec![(0, Attachment::Conductance(1.0))],
        };
        assert!((resistance(&both).0.unwrap() - 2.0).abs() < 1e-15);
    }
}
