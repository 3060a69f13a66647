//! Exact reductions that leave the two-terminal resistance unchanged: dangling trees carry no
//! current, and a chain of degree-2 nodes is one resistor of the summed resistance.
//!
//! Graph nodes 0 and 1 are the terminals; nodes `≥ 2` are free and `alive[v]` says whether
//! they are still in the network. Edge lists hold each node pair once (parallel edges merged).
//!
//! Everything here works on the topology only and records, as a [`Pass`], how each new edge's
//! conductance is made from the old ones, so that a network whose conductances change but
//! whose contacts do not (a sweep) replays the recipe instead of reducing again.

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
    // Dangling trees. `degree[v]` stays the number of surviving edges at every surviving node.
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
    let live: Vec<bool> = edges
        .iter()
        .map(|&(a, b)| alive[a as usize] && alive[b as usize])
        .collect();
    // Series chains, over the surviving edges only.
    let links = |v: usize| adj.of(v).filter(|&(_, e)| live[e]);
    let is_link = |v: usize| v >= 2 && degree[v] == 2;
    let mut used = vec![false; edges.len()];
    // New chain edges: (a, b, start, len) into `chain_edges`.
    let mut chains: Vec<(u32, u32, u32, u32)> = Vec::new();
    let mut pass = Pass::new();
    let mut eliminated = 0;
    let mut interior: Vec<usize> = Vec::new();
    for start in 2..n {
        if !alive[start] || !is_link(start) || links(start).any(|(_, e)| used[e]) {
            continue;
        }
        // Walk both ways from `start` to the chain's ends.
        let first_edge = pass.chain_edges.len();
        let mut ends = [0usize; 2];
        interior.clear();
        interior.push(start);
        for (side, (first, first_e)) in links(start).enumerate() {
            let (mut cur, mut e) = (first, first_e);
            loop {
                used[e] = true;
                pass.chain_edges.push(e as u32);
                if cur == start || !is_link(cur) {
                    break;
                }
                interior.push(cur);
                // The other link of a degree-2 node (the same one for a double edge).
                let mut next_links = links(cur);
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
        interior.sort_unstable();
        interior.dedup();
        for &v in &interior {
            alive[v] = false;
        }
        eliminated += interior.len();
        if ends[0] != ends[1] {
            let (a, b) = (ends[0].min(ends[1]), ends[0].max(ends[1]));
            let len = pass.chain_edges.len() - first_edge;
            chains.push((a as u32, b as u32, first_edge as u32, len as u32));
        } else {
            pass.chain_edges.truncate(first_edge);
        }
    }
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
                push((a, b), Part::Chain { start, len }, &mut pass);
                pending.next();
            } else {
                break;
            }
        }
        push(e, Part::Edge(k as u32), &mut pass);
    }
    for (a, b, start, len) in pending {
        push((a, b), Part::Chain { start, len }, &mut pass);
    }
    if !out.is_empty() {
        pass.close();
    }
    debug_assert!(out.windows(2).all(|w| w[0] < w[1]));
    debug_assert_eq!(pass.out_start.len(), out.len() + 1);
    (out, pass, dropped, eliminated)
}
