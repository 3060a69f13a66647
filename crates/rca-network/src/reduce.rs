//! Exact reductions that leave the two-terminal resistance unchanged: dangling trees carry no
//! current, and a chain of degree-2 nodes is one resistor of the summed resistance.
//!
//! Graph nodes 0 and 1 are the terminals; nodes `≥ 2` are free and `alive[v]` says whether
//! they are still in the network. Edge lists hold each node pair once (parallel edges merged).
//!
//! Everything here works on the topology only and records, as a [`Pass`], how each new edge's
//! conductance is made from the old ones, so that a network whose conductances change but
//! whose contacts do not (a sweep) replays the recipe instead of reducing again.
//!
//! A pass ([`reduce_pass`]) drops the dangling trees (free nodes with at most one neighbour,
//! repeatedly), then replaces every maximal chain of free degree-2 nodes by one edge of the
//! chain's summed resistance (a double-double sum, so a chain of a million contacts keeps its
//! digits; a chain that closes on itself carries no current and is dropped), both steps on one
//! compressed adjacency. Eliminating a chain can leave a new dangling tree, so passes repeat
//! ([`reduce_repeatedly`]) until one removes less than 2 % of the nodes left.

use rca_model::compensated::Dd;

/// One ingredient of an edge: an edge of the previous array, or a series chain of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    /// `g = g_prev[k]`.
    Edge(u32),
    /// `g = 1 / Σ 1/g_prev[k]` (double-double sum) over `chain_edges[start..start + len]`,
    /// in walk order.
    Chain { start: u32, len: u32 },
}

/// How the edges after a step are made from the edges before it: edge `i` is the sum, in
/// order, of `parts[out_start[i]..out_start[i + 1]]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Pass {
    pub out_start: Vec<u32>,
    pub parts: Vec<Part>,
    pub chain_edges: Vec<u32>,
}

impl Pass {
    fn new() -> Self {
        Pass {
            out_start: vec![0],
            ..Pass::default()
        }
    }

    /// Adds `part` to the edge being built.
    fn part(&mut self, part: Part) {
        self.parts.push(part);
    }

    /// Closes the edge being built.
    fn close(&mut self) {
        self.out_start.push(self.parts.len() as u32);
    }

    /// Conductances after the step from those before it (S).
    pub fn apply(&self, prev: &[f64]) -> Vec<f64> {
        let value = |p: &Part| match *p {
            Part::Edge(k) => prev[k as usize],
            Part::Chain { start, len } => {
                let mut r = Dd::default();
                for &k in &self.chain_edges[start as usize..(start + len) as usize] {
                    r.add(1.0 / prev[k as usize]);
                }
                1.0 / r.value()
            }
        };
        self.out_start
            .windows(2)
            .map(|w| {
                let parts = &self.parts[w[0] as usize..w[1] as usize];
                let mut g = value(&parts[0]);
                for p in &parts[1..] {
                    g += value(p);
                }
                g
            })
            .collect()
    }

    /// The step that keeps edges `kept` (indices into the previous array) unchanged.
    pub fn select(kept: impl Iterator<Item = usize>) -> Pass {
        let mut p = Pass::new();
        for k in kept {
            p.part(Part::Edge(k as u32));
            p.close();
        }
        p
    }
}

/// Neighbour lists `(neighbour, edge index)` of an edge list over `n` nodes, in compressed
/// form: node `v`'s neighbours are `list[start[v]..start[v + 1]]`.
struct Adjacency {
    start: Vec<u32>,
    list: Vec<(u32, u32)>,
}

impl Adjacency {
    fn new(n: usize, edges: &[(u32, u32)]) -> Self {
        // u32 indices: half the memory traffic of usize (networks stay far below 2^32).
        let mut start = vec![0u32; n + 1];
        for &(a, b) in edges {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut list = vec![(0u32, 0u32); start[n] as usize];
        for (k, &(a, b)) in edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            list[fill[a] as usize] = (b as u32, k as u32);
            fill[a] += 1;
            list[fill[b] as usize] = (a as u32, k as u32);
            fill[b] += 1;
        }
        Adjacency { start, list }
    }

    /// Neighbours `(node, edge index)` of `v`.
    fn of(&self, v: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.list[self.start[v] as usize..self.start[v + 1] as usize]
            .iter()
            .map(|&(w, e)| (w as usize, e as usize))
    }

    fn degree(&self, v: usize) -> usize {
        (self.start[v + 1] - self.start[v]) as usize
    }
}

/// Reduction passes ([`reduce_pass`]) over `edges` (the component over `n` nodes, sorted by
/// node pair, every free node alive in `alive`) until neither dangling trees nor series chains
/// change much: eliminating a chain that closes on itself can leave a new dangling tree behind.
/// Each pass costs a full sweep of the network while later passes remove ever fewer nodes (in
/// a burden frame: 55 %, 18 %, 7 %, 3 %, 1 %, …, over a dozen passes), so passes stop once one
/// removes less than 2 % of what is left: the rest is cheaper for the solver.
///
/// Appends each pass's recipe to `passes`; returns the last edge list and the numbers of nodes
/// dropped as dangling trees and eliminated in series chains.
pub(crate) fn reduce_repeatedly(
    n: usize,
    mut edges: Vec<(u32, u32)>,
    alive: &mut [bool],
    passes: &mut Vec<Pass>,
) -> (Vec<(u32, u32)>, usize, usize) {
    let (mut n_dangling, mut n_series) = (0, 0);
    let mut remaining = n - 2;
    loop {
        let (reduced, pass, dropped, eliminated) = reduce_pass(n, &edges, alive);
        passes.push(pass);
        edges = reduced;
        n_dangling += dropped;
        n_series += eliminated;
        let removed = dropped + eliminated;
        if removed == 0 || removed * 50 < remaining {
            break;
        }
        remaining -= removed;
    }
    (edges, n_dangling, n_series)
}

/// One pass of the reduction over `edges` (sorted by node pair, every endpoint alive): first
/// the dangling trees (free nodes with at most one neighbour, repeatedly) are dropped, then
/// every maximal chain of free degree-2 nodes is replaced by one edge whose resistance is the
/// chain's summed resistance (a double-double sum, so a chain of a million contacts keeps its
/// digits); a chain that closes on itself carries no current and is dropped. Both steps share
/// one adjacency: an edge survives the first step when both its ends do.
///
/// Returns the new edge list (sorted by node pair, parallel edges merged), the recipe of its
/// conductances from those of `edges`, and the numbers of nodes dropped and eliminated.
pub(crate) fn reduce_pass(
    n: usize,
    edges: &[(u32, u32)],
    alive: &mut [bool],
) -> (Vec<(u32, u32)>, Pass, usize, usize) {
    let adj = Adjacency::new(n, edges);
    let (degree, dropped) = drop_dangling_trees(&adj, n, alive);
    let live: Vec<bool> = edges
        .iter()
        .map(|&(a, b)| alive[a as usize] && alive[b as usize])
        .collect();
    // Series chains, over the surviving edges only.
    let survivors = Survivors {
        adj: &adj,
        degree: &degree,
        live: &live,
    };
    let mut pass = Pass::new();
    let (used, chains, eliminated) =
        eliminate_chains(&survivors, n, edges.len(), alive, &mut pass.chain_edges);
    let out = merge_chain_edges(edges, &used, &live, chains, &mut pass);
    debug_assert!(out.windows(2).all(|w| w[0] < w[1]));
    debug_assert_eq!(pass.out_start.len(), out.len() + 1);
    (out, pass, dropped, eliminated)
}

/// Drops the dangling trees: marks dead in `alive` every free node left with at most one
/// neighbour, repeatedly. Returns each node's number of surviving edges (kept up to date at
/// every surviving node) and the number of nodes dropped.
fn drop_dangling_trees(adj: &Adjacency, n: usize, alive: &mut [bool]) -> (Vec<u32>, usize) {
    let mut degree: Vec<u32> = (0..n).map(|v| adj.degree(v) as u32).collect();
    let mut stack: Vec<usize> = (2..n).filter(|&v| alive[v] && degree[v] <= 1).collect();
    let mut dropped = 0;
    while let Some(v) = stack.pop() {
        if !alive[v] {
            continue;
        }
        alive[v] = false;
        dropped += 1;
        for (w, _) in adj.of(v) {
            if w >= 2 && alive[w] {
                degree[w] -= 1;
                if degree[w] <= 1 {
                    stack.push(w);
                }
            }
        }
    }
    (degree, dropped)
}

/// What survives the dangling trees, as the series-chain walk sees it.
struct Survivors<'a> {
    /// Neighbour lists of the pass's edges, dead ones included.
    adj: &'a Adjacency,
    /// Surviving edges at each surviving node.
    degree: &'a [u32],
    /// Whether each edge survives (both its ends do).
    live: &'a [bool],
}

impl Survivors<'_> {
    /// Surviving neighbours `(node, edge index)` of `v`.
    fn links(&self, v: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.adj.of(v).filter(|&(_, e)| self.live[e])
    }

    /// Whether `v` is a free node with two surviving edges: a link of a chain.
    fn is_link(&self, v: usize) -> bool {
        v >= 2 && self.degree[v] == 2
    }
}

/// A new chain edge `(a, b, start, len)`: between nodes `a < b`, made of the edges
/// `chain_edges[start..start + len]` of the pass.
type ChainEdge = (u32, u32, u32, u32);

/// Replaces every maximal chain of links of `survivors` (over `n` nodes and `n_edges` edges)
/// by one edge: its interior nodes are marked dead in `alive`, its edges appended to
/// `chain_edges` in walk order. Returns which edges went into a chain, the new chain edges
/// (closed loops carry no current and give none), and the number of nodes eliminated.
fn eliminate_chains(
    survivors: &Survivors,
    n: usize,
    n_edges: usize,
    alive: &mut [bool],
    chain_edges: &mut Vec<u32>,
) -> (Vec<bool>, Vec<ChainEdge>, usize) {
    let mut used = vec![false; n_edges];
    let mut chains: Vec<ChainEdge> = Vec::new();
    let mut eliminated = 0;
    let mut interior: Vec<usize> = Vec::new();
    for start in 2..n {
        if !alive[start]
            || !survivors.is_link(start)
            || survivors.links(start).any(|(_, e)| used[e])
        {
            continue;
        }
        let first_edge = chain_edges.len();
        let ends = walk_chain(survivors, start, &mut used, chain_edges, &mut interior);
        interior.sort_unstable();
        interior.dedup();
        for &v in &interior {
            alive[v] = false;
        }
        eliminated += interior.len();
        if ends[0] != ends[1] {
            let (a, b) = (ends[0].min(ends[1]), ends[0].max(ends[1]));
            let len = chain_edges.len() - first_edge;
            chains.push((a as u32, b as u32, first_edge as u32, len as u32));
        } else {
            chain_edges.truncate(first_edge);
        }
    }
    (used, chains, eliminated)
}

/// Walks both ways from the link `start` to the ends of its chain, marking its edges in `used`
/// and appending them to `chain_edges` in walk order, and its interior nodes to `interior`
/// (cleared first; `start` first, unsorted, maybe repeated). Returns the two ends, `[start,
/// start]` for a closed loop.
fn walk_chain(
    survivors: &Survivors,
    start: usize,
    used: &mut [bool],
    chain_edges: &mut Vec<u32>,
    interior: &mut Vec<usize>,
) -> [usize; 2] {
    let mut ends = [0usize; 2];
    interior.clear();
    interior.push(start);
    for (side, (first, first_e)) in survivors.links(start).enumerate() {
        let (mut cur, mut e) = (first, first_e);
        loop {
            used[e] = true;
            chain_edges.push(e as u32);
            if cur == start || !survivors.is_link(cur) {
                break;
            }
            interior.push(cur);
            // The other link of a degree-2 node (the same one for a double edge).
            let mut next_links = survivors.links(cur);
            let first = next_links.next().unwrap_or((cur, e));
            let (next, ne) = if first.1 != e {
                first
            } else {
                next_links.next().unwrap_or(first)
            };
            cur = next;
            e = ne;
        }
        ends[side] = cur;
        if cur == start {
            // A closed loop of degree-2 nodes: the second walk would repeat the first.
            ends = [start, start];
            break;
        }
    }
    ends
}

/// The edges after the pass, sorted by node pair: the surviving `edges` (`live`) not `used` in
/// a chain, merged with the new `chains` (as [`eliminate_chains`] gives them); the parts of
/// each are recorded in `pass`.
fn merge_chain_edges(
    edges: &[(u32, u32)],
    used: &[bool],
    live: &[bool],
    mut chains: Vec<ChainEdge>,
    pass: &mut Pass,
) -> Vec<(u32, u32)> {
    // `edges` is sorted by (a, b) (the caller's invariant), so the edges kept are too: only
    // the few new chain edges need sorting, then one merge; parallel edges are summed in the
    // order they meet.
    chains.sort_unstable_by_key(|&(a, b, _, _)| (a, b));
    let mut out: Vec<(u32, u32)> = Vec::with_capacity(edges.len());
    let mut push = |key: (u32, u32), part: Part, pass: &mut Pass| {
        if out.last() != Some(&key) {
            if !out.is_empty() {
                pass.close();
            }
            out.push(key);
        }
        pass.part(part);
    };
    let mut pending = chains.into_iter().peekable();
    for (k, &e) in edges.iter().enumerate() {
        if used[k] || !live[k] {
            continue;
        }
        while let Some(&(a, b, start, len)) = pending.peek() {
            if (a, b) <= e {
                push((a, b), Part::Chain { start, len }, pass);
                pending.next();
            } else {
                break;
            }
        }
        push(e, Part::Edge(k as u32), pass);
    }
    for (a, b, start, len) in pending {
        push((a, b), Part::Chain { start, len }, pass);
    }
    if !out.is_empty() {
        pass.close();
    }
    out
}
