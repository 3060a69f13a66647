//! Exact reductions that leave the two-terminal resistance unchanged: dangling trees carry no
//! current, and a chain of degree-2 nodes is one resistor of the summed resistance.
//!
//! Graph nodes 0 and 1 are the terminals; nodes `≥ 2` are free and `alive[v]` says whether
//! they are still in the network. Edge lists hold each node pair once (parallel edges merged).

use rca_solver::compensated::Dd;

/// Neighbour lists `(neighbour, edge index)` of an edge list over `n` nodes, in compressed
/// form: node `v`'s neighbours are `list[start[v]..start[v + 1]]`.
struct Adjacency {
    start: Vec<u32>,
    list: Vec<(u32, u32)>,
}

impl Adjacency {
    fn new(n: usize, edges: &[(usize, usize, f64)]) -> Self {
        // u32 indices: half the memory traffic of usize (networks stay far below 2^32).
        let mut start = vec![0u32; n + 1];
        for &(a, b, _) in edges {
            start[a + 1] += 1;
            start[b + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut list = vec![(0u32, 0u32); start[n] as usize];
        for (k, &(a, b, _)) in edges.iter().enumerate() {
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

/// Repeatedly drops free nodes with at most one neighbour; returns how many.
pub(crate) fn prune_dangling(n: usize, edges: &[(usize, usize, f64)], alive: &mut [bool]) -> usize {
    let adj = Adjacency::new(n, edges);
    let mut degree: Vec<usize> = (0..n).map(|v| adj.degree(v)).collect();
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
    dropped
}

/// Replaces every maximal chain of free degree-2 nodes by one edge whose resistance is the
/// chain's summed resistance (a double-double sum, so a chain of a million contacts keeps its
/// digits). A chain that closes on itself carries no current and is dropped. Returns the new
/// edge list (sorted by node pair, parallel edges merged) and the number of nodes
/// eliminated. `edges` must be sorted by node pair.
pub(crate) fn eliminate_series(
    n: usize,
    edges: &[(usize, usize, f64)],
    alive: &mut [bool],
) -> (Vec<(usize, usize, f64)>, usize) {
    let adj = Adjacency::new(n, edges);
    let is_link = |v: usize| v >= 2 && adj.degree(v) == 2;
    let mut used = vec![false; edges.len()];
    let mut out: Vec<(usize, usize, f64)> = Vec::with_capacity(edges.len());
    let mut eliminated = 0;
    let mut interior: Vec<usize> = Vec::new();
    for start in 2..n {
        if !alive[start] || !is_link(start) || adj.of(start).any(|(_, e)| used[e]) {
            continue;
        }
        // Walk both ways from `start` to the chain's ends.
        let mut resistance = Dd::default();
        let mut ends = [0usize; 2];
        interior.clear();
        interior.push(start);
        for (side, (first, first_edge)) in adj.of(start).enumerate() {
            let (mut cur, mut e) = (first, first_edge);
            loop {
                used[e] = true;
                resistance.add(1.0 / edges[e].2);
                if cur == start || !is_link(cur) {
                    break;
                }
                interior.push(cur);
                // The other link of a degree-2 node (the same one for a double edge).
                let mut links = adj.of(cur);
                let first = links.next().unwrap_or((cur, e));
                let (next, ne) = if first.1 != e {
                    first
                } else {
                    links.next().unwrap_or(first)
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
            out.push((a, b, 1.0 / resistance.value()));
        }
    }
    // `edges` is sorted by (a, b) (the caller's invariant), so the edges kept are too: only
    // the few new chain edges need sorting, then one merge.
    out.sort_unstable_by_key(|&(a, b, _)| (a, b));
    let kept = edges
        .iter()
        .enumerate()
        .filter(|&(k, _)| !used[k])
        .map(|(_, &e)| e);
    let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(out.len() + edges.len());
    let mut push = |e: (usize, usize, f64)| match merged.last_mut() {
        Some(last) if last.0 == e.0 && last.1 == e.1 => last.2 += e.2,
        _ => merged.push(e),
    };
    let mut chains = out.into_iter().peekable();
    for e in kept {
        while let Some(&c) = chains.peek() {
            if (c.0, c.1) <= (e.0, e.1) {
                push(c);
                chains.next();
            } else {
                break;
            }
        }
        push(e);
    }
    chains.for_each(&mut push);
    debug_assert!(
        merged
            .windows(2)
            .all(|w| (w[0].0, w[0].1) < (w[1].0, w[1].1))
    );
    (merged, eliminated)
}
