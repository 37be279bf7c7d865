//! The aggregates of the two-level preconditioner: clusters of particles that touch, found on
//! the contact graph by greedy aggregation (a particle whose neighbours are all unaggregated
//! starts an aggregate with them; the particles left join a neighbour's aggregate), then, on the
//! graph of those aggregates, each joined with a few of its most strongly connected neighbours,
//! so an aggregate is a cluster a few contacts across, some 40-60 spheres of a 3D packing. Every pass
//! runs in index order, so the aggregates do not depend on the thread count.

/// No aggregate (a particle without solved unknowns).
pub(super) const NONE: u32 = u32::MAX;

/// A partition of the active particles into aggregates.
pub(super) struct Aggregates {
    /// The aggregate of each particle, or [`NONE`].
    pub of: Vec<u32>,
    /// The members of each aggregate, in index order: aggregate `a` holds
    /// `members[start[a]..start[a + 1]]`.
    pub start: Vec<usize>,
    /// See `start`.
    pub members: Vec<u32>,
}

/// An undirected graph in compressed rows (each edge in both rows, no self loops).
struct Graph {
    start: Vec<usize>,
    adj: Vec<u32>,
    /// How many edges join each pair (contacts between two aggregates).
    weight: Vec<u32>,
}

impl Graph {
    /// The graph of `n` nodes and the given edges (self loops and repeats allowed; dropped).
    fn new(n: usize, edges: impl Iterator<Item = (usize, usize)> + Clone) -> Graph {
        let mut start = vec![0usize; n + 1];
        for (a, b) in edges.clone() {
            if a != b {
                start[a + 1] += 1;
                start[b + 1] += 1;
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut adj = vec![0u32; start[n]];
        for (a, b) in edges {
            if a != b {
                adj[fill[a]] = b as u32;
                fill[a] += 1;
                adj[fill[b]] = a as u32;
                fill[b] += 1;
            }
        }
        // Sorted, repeats removed: the passes then read neighbours in index order.
        let mut out_start = vec![0usize; n + 1];
        let mut out = Vec::with_capacity(adj.len());
        let mut weight: Vec<u32> = Vec::with_capacity(adj.len());
        for i in 0..n {
            let row = &mut adj[start[i]..start[i + 1]];
            row.sort_unstable();
            let mut last = None;
            for &j in row.iter() {
                if last == Some(j) {
                    if let Some(w) = weight.last_mut() {
                        *w += 1;
                    }
                } else {
                    out.push(j);
                    weight.push(1);
                    last = Some(j);
                }
            }
            out_start[i + 1] = out.len();
        }
        Graph {
            start: out_start,
            adj: out,
            weight,
        }
    }

    fn neighbours(&self, i: usize) -> &[u32] {
        &self.adj[self.start[i]..self.start[i + 1]]
    }

    fn weights(&self, i: usize) -> &[u32] {
        &self.weight[self.start[i]..self.start[i + 1]]
    }
}

/// One greedy pass over the active nodes of `g`: the aggregate of each node ([`NONE`] for the
/// inactive ones) and the number of aggregates. Without `cap`, a node whose neighbours are all
/// unaggregated starts an aggregate with all of them; with `cap`, every unaggregated node
/// starts one with at most `cap` of its unaggregated neighbours, the most strongly connected
/// first (on the graph of first-pass aggregates, whose degree is high, the uncapped rule
/// would merge some twenty of them).
fn greedy(g: &Graph, active: &[bool], cap: Option<usize>) -> (Vec<u32>, usize) {
    let n = active.len();
    let mut of = vec![NONE; n];
    let mut count = 0u32;
    let mut pick: Vec<(u32, u32)> = Vec::new();
    for i in 0..n {
        if !active[i] || of[i] != NONE {
            continue;
        }
        let free = |j: u32| !active[j as usize] || of[j as usize] == NONE;
        match cap {
            None => {
                if g.neighbours(i).iter().all(|&j| free(j)) {
                    of[i] = count;
                    for &j in g.neighbours(i) {
                        if active[j as usize] {
                            of[j as usize] = count;
                        }
                    }
                    count += 1;
                }
            }
            Some(cap) => {
                pick.clear();
                pick.extend(
                    g.neighbours(i)
                        .iter()
                        .zip(g.weights(i))
                        .filter(|(j, _)| active[**j as usize] && of[**j as usize] == NONE)
                        .map(|(j, w)| (*w, *j)),
                );
                // Heaviest first, ties by index: deterministic.
                pick.sort_by(|x, y| y.0.cmp(&x.0).then(x.1.cmp(&y.1)));
                if !pick.is_empty() {
                    of[i] = count;
                    for &(_, j) in pick.iter().take(cap) {
                        of[j as usize] = count;
                    }
                    count += 1;
                }
            }
        }
    }
    // A node left has an aggregated neighbour (else it would have started an aggregate): it
    // joins the first one's, read from the roots' pass only, so that no chains form.
    let first = of.clone();
    for i in 0..n {
        if active[i] && of[i] == NONE {
            of[i] = g
                .neighbours(i)
                .iter()
                .map(|&j| first[j as usize])
                .find(|&a| a != NONE)
                .unwrap_or_else(|| {
                    count += 1;
                    count - 1
                });
        }
    }
    (of, count as usize)
}

impl Aggregates {
    /// The aggregates of `n` particles joined by `edges` (the contacts' ends); particles with
    /// `active[p] == false` (no solved unknowns) belong to none. `passes` greedy passes (1:
    /// a particle and its neighbours; each further one joins an aggregate with at most `cap`
    /// of its neighbouring aggregates).
    pub fn new(
        n: usize,
        edges: impl Iterator<Item = (usize, usize)> + Clone,
        active: &[bool],
        passes: usize,
        cap: usize,
    ) -> Aggregates {
        let g = Graph::new(n, edges.clone());
        let (mut of, mut count) = greedy(&g, active, None);
        for _ in 1..passes {
            let coarse_edges = edges.clone().filter_map(|(a, b)| {
                let (x, y) = (of[a], of[b]);
                (x != NONE && y != NONE && x != y).then_some((x as usize, y as usize))
            });
            let gc = Graph::new(count, coarse_edges);
            let (up, c2) = greedy(&gc, &vec![true; count], Some(cap));
            for a in of.iter_mut().filter(|a| **a != NONE) {
                *a = up[*a as usize];
            }
            count = c2;
        }
        let mut start = vec![0usize; count + 1];
        for &a in of.iter().filter(|a| **a != NONE) {
            start[a as usize + 1] += 1;
        }
        for a in 0..count {
            start[a + 1] += start[a];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; start[count]];
        for (p, &a) in of.iter().enumerate() {
            if a != NONE {
                members[fill[a as usize]] = p as u32;
                fill[a as usize] += 1;
            }
        }
        Aggregates { of, start, members }
    }

    /// The number of aggregates.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// The members of aggregate `a`.
    pub fn members(&self, a: usize) -> &[u32] {
        &self.members[self.start[a]..self.start[a + 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a chain every active node is in exactly one aggregate, aggregates are connected runs,
    /// and an inactive node is in none.
    #[test]
    fn a_chain_is_cut_into_connected_runs() {
        let n = 20;
        let edges = (0..n - 1).map(|i| (i, i + 1));
        let mut active = vec![true; n];
        active[7] = false;
        let agg = Aggregates::new(n, edges, &active, 1, 3);
        assert_eq!(agg.of[7], NONE);
        let total: usize = (0..agg.len()).map(|a| agg.members(a).len()).sum();
        assert_eq!(total, n - 1);
        for a in 0..agg.len() {
            let m = agg.members(a);
            assert!(!m.is_empty());
            for w in m.windows(2) {
                assert_eq!(w[1], w[0] + 1, "aggregate {a} = {m:?} is not a run");
            }
            assert!(!m.contains(&7));
        }
        // Roots at 0, 3 (neighbours 2, 4), ...: three nodes a run away from the ends.
        assert_eq!(agg.members(0), &[0, 1]);
        assert_eq!(agg.members(1), &[2, 3, 4]);
    }

    /// The second pass merges first-pass aggregates: fewer, larger aggregates, each a union of
    /// first-pass ones.
    #[test]
    fn two_passes_coarsen_further() {
        let (nx, ny) = (12, 12);
        let id = |i: usize, j: usize| i * ny + j;
        let mut e = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                if i + 1 < nx {
                    e.push((id(i, j), id(i + 1, j)));
                }
                if j + 1 < ny {
                    e.push((id(i, j), id(i, j + 1)));
                }
            }
        }
        let active = vec![true; nx * ny];
        let one = Aggregates::new(nx * ny, e.iter().copied(), &active, 1, 3);
        let two = Aggregates::new(nx * ny, e.iter().copied(), &active, 2, 3);
        assert!(two.len() * 2 <= one.len(), "{} vs {}", two.len(), one.len());
        for a in 0..one.len() {
            let m = one.members(a);
            assert!(
                m.iter()
                    .all(|&p| two.of[p as usize] == two.of[m[0] as usize])
            );
        }
    }
}
