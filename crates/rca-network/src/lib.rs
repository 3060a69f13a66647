//! The contact network between two electrodes and its reduction to what carries current.
//!
//! Architecture invariant: nodes are row indices with conductances already computed; this
//! crate knows nothing of dumps, materials or geometry. It decides connectivity with
//! petgraph, merges ideally-attached particles into their electrode, drops components that do
//! not join the cathode to the anode and dangling trees (which carry no current), and hands
//! the rest to [`rca_solver`] as a [`GroundedNetwork`].

use petgraph::unionfind::UnionFind;
mod reduce;

use rca_solver::{GroundedNetwork, GroundedNetworkBuilder, SolveError, Terminal};

use crate::reduce::{eliminate_series, prune_dangling};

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
        let n = self.n_nodes;
        let attached = self
            .cathode
            .iter()
            .chain(&self.anode)
            .filter_map(|&(row, a)| match a {
                Attachment::Conductance(g) => Some((row, row, g)),
                Attachment::Ideal => None,
            });
        for (edge, (a, b, g)) in self.edges.iter().copied().chain(attached).enumerate() {
            let bad_node = a as usize >= n || b as usize >= n;
            let is_edge = edge < self.edges.len();
            if !(g.is_finite() && g > 0.0) || bad_node || (is_edge && a == b) {
                return Err(SolveError::BadEdge {
                    edge,
                    a: a as usize,
                    b: b as usize,
                    g,
                });
            }
        }
        // Graph nodes: 0 = cathode, 1 = anode, 2 + k = row k.
        let g_of = |row: u32| row as usize + 2;
        // Ideal attachments map rows onto the electrode node.
        let mut merged: Vec<usize> = (0..n + 2).collect();
        let mut ideal = vec![[false; 2]; n];
        for (t, list) in [&self.cathode, &self.anode].into_iter().enumerate() {
            for &(row, a) in list {
                if a == Attachment::Ideal {
                    ideal[row as usize][t] = true;
                    merged[g_of(row)] = t;
                }
            }
        }
        if let Some(node) = ideal.iter().position(|f| f[0] && f[1]) {
            return Ok((
                Reduction::Short { node: node as u32 },
                ReductionStats::default(),
            ));
        }
        // All edges in graph-node space, electrodes included, parallel edges merged.
        let mut all: Vec<(usize, usize, f64)> =
            Vec::with_capacity(self.edges.len() + self.cathode.len() + self.anode.len());
        for &(a, b, g) in &self.edges {
            all.push((merged[g_of(a)], merged[g_of(b)], g));
        }
        for (t, list) in [&self.cathode, &self.anode].into_iter().enumerate() {
            for &(row, a) in list {
                if let Attachment::Conductance(g) = a {
                    all.push((merged[g_of(row)], t, g));
                }
            }
        }
        let mut edges: Vec<(usize, usize, f64)> = all
            .into_iter()
            .filter(|&(a, b, _)| a != b)
            .map(|(a, b, g)| if a < b { (a, b, g) } else { (b, a, g) })
            .collect();
        // Contact lists usually arrive sorted (the contact search emits them so).
        if !edges.is_sorted_by_key(|x| (x.0, x.1)) {
            edges.sort_unstable_by_key(|x| (x.0, x.1));
        }
        let mut dedup: Vec<(usize, usize, f64)> = Vec::with_capacity(edges.len());
        for e in edges {
            match dedup.last_mut() {
                Some(last) if last.0 == e.0 && last.1 == e.1 => last.2 += e.2,
                _ => dedup.push(e),
            }
        }
        let edges = dedup;

        let mut uf = UnionFind::<usize>::new(n + 2);
        for &(a, b, _) in &edges {
            uf.union(a, b);
        }
        if !uf.equiv(CATHODE, ANODE) {
            return Ok((Reduction::Open, ReductionStats::default()));
        }

        let root = uf.find(CATHODE);
        let alive: Vec<bool> = (0..n + 2)
            .map(|v| v >= 2 && merged[v] == v && uf.find(v) == root)
            .collect();
        let n_component = alive.iter().filter(|&&a| a).count();

        // Dangling trees and series chains, until neither changes anything: eliminating a
        // chain that closes on itself can leave a new dangling tree behind.
        // From here on only the component's nodes are numbered (terminals stay 0 and 1), so
        // the work is proportional to the network, not to the particles of the frame.
        let mut compact = vec![usize::MAX; n + 2];
        let mut original = vec![CATHODE, ANODE];
        compact[CATHODE] = CATHODE;
        compact[ANODE] = ANODE;
        for v in 2..n + 2 {
            if alive[v] {
                compact[v] = original.len();
                original.push(v);
            }
        }
        let m = original.len();
        let mut edges: Vec<(usize, usize, f64)> = edges
            .into_iter()
            .filter(|&(a, b, _)| (a < 2 || alive[a]) && (b < 2 || alive[b]))
            .map(|(a, b, g)| (compact[a], compact[b], g))
            .collect();
        let mut alive = vec![true; m];
        let (mut n_dangling, mut n_series) = (0, 0);
        // (`prune = false` keeps the component whole, for field output.) Each pass costs a
        // full sweep of the network while later passes remove ever fewer nodes (in a burden
        // frame: 55 %, 18 %, 7 %, 3 %, 1 %, …, over a dozen passes), so passes stop once one
        // removes less than 2 % of what is left: the rest is cheaper for the solver.
        let mut remaining = m - 2;
        if prune {
            loop {
                let dropped = prune_dangling(m, &edges, &mut alive);
                edges.retain(|&(a, b, _)| (a < 2 || alive[a]) && (b < 2 || alive[b]));
                let (reduced, eliminated) = eliminate_series(m, &edges, &mut alive);
                edges = reduced;
                n_dangling += dropped;
                n_series += eliminated;
                let removed = dropped + eliminated;
                if removed == 0 || removed * 50 < remaining {
                    break;
                }
                remaining -= removed;
            }
        }

        let mut index = vec![u32::MAX; m];
        let mut nodes = Vec::new();
        for v in 2..m {
            if alive[v] {
                index[v] = nodes.len() as u32;
                nodes.push((original[v] - 2) as u32);
            }
        }
        let mut b: GroundedNetworkBuilder = GroundedNetwork::builder(nodes.len());
        for &(x, y, g) in &edges {
            match (x, y) {
                (CATHODE, ANODE) => {
                    b.direct(g);
                }
                (t @ (CATHODE | ANODE), v) | (v, t @ (CATHODE | ANODE)) => {
                    if alive[v] {
                        let term = if t == CATHODE {
                            Terminal::Source
                        } else {
                            Terminal::Sink
                        };
                        b.terminal_edge(index[v] as usize, term, g);
                    }
                }
                (v, w) => {
                    if alive[v] && alive[w] {
                        b.edge(index[v] as usize, index[w] as usize, g);
                    }
                }
            }
        }
        let stats = ReductionStats {
            n_component,
            n_dangling,
            n_series,
            n_network: nodes.len(),
        };
        // Pruning keeps only the cathode–anode component, so no node floats here.
        let grounded = b.build()?;
        Ok((Reduction::Connected { grounded, nodes }, stats))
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
        let mut exact = rca_solver::compensated::Dd::default();
        for &gi in &gs {
            exact.add(1.0 / gi);
        }
        let r = resistance(&net).0.unwrap();
        let err = (r - exact.value()).abs() / exact.value();
        assert!(err < 1e-15, "{err:e}");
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
