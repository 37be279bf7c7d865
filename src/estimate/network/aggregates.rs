//! The aggregates of the two-level preconditioner: clusters of particles that touch, found on
//! the contact graph by greedy aggregation (a particle whose neighbours are all unaggregated
//! starts an aggregate with them; the particles left join a neighbour's aggregate), done twice
//! (once on the particles, once on the graph of the first aggregates), so an aggregate is a
//! cluster two or three contacts across, a few tens of particles in a 3D packing. Every pass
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
        for i in 0..n {
            let row = &mut adj[start[i]..start[i + 1]];
            row.sort_unstable();
            let mut last = None;
            for &j in row.iter() {
                if last != Some(j) {
                    out.push(j);
                    last = Some(j);
                }
            }
            out_start[i + 1] = out.len();
        }
        Graph {
            start: out_start,
            adj: out,
        }
    }

    fn neighbours(&self, i: usize) -> &[u32] {
        &self.adj[self.start[i]..self.start[i + 1]]
    }
}

/// One greedy pass over the active nodes of `g`: the aggregate of each node ([`NONE`] for the
/// inactive ones) and the number of aggregates.
fn greedy(g: &Graph, active: &[bool]) -> (Vec<u32>, usize) {
    let n = active.len();
    let mut of = vec![NONE; n];
    let mut count = 0u32;
    for i in 0..n {
        let free = |j: u32| !active[j as usize] || of[j as usize] == NONE;
        if active[i] && of[i] == NONE && g.neighbours(i).iter().all(|&j| free(j)) {
            of[i] = count;
            for &j in g.neighbours(i) {
                if active[j as usize] {
                    of[j as usize] = count;
                }
            }
            count += 1;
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
    /// a particle and its neighbours; 2: the same on the graph of those aggregates).
    pub fn new(
        n: usize,
        edges: impl Iterator<Item = (usize, usize)> + Clone,
        active: &[bool],
        passes: usize,
    ) -> Aggregates {
        let g = Graph::new(n, edges.clone());
        let (mut of, mut count) = greedy(&g, active);
        for _ in 1..passes {
            let coarse_edges = edges.clone().filter_map(|(a, b)| {
                let (x, y) = (of[a], of[b]);
                (x != NONE && y != NONE && x != y).then_some((x as usize, y as usize))
            });
            let gc = Graph::new(count, coarse_edges);
            let (up, c2) = greedy(&gc, &vec![true; count]);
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
        let agg = Aggregates::new(n, edges, &active, 1);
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
        let one = Aggregates::new(nx * ny, e.iter().copied(), &active, 1);
        let two = Aggregates::new(nx * ny, e.iter().copied(), &active, 2);
        assert!(two.len() * 3 <= one.len(), "{} vs {}", two.len(), one.len());
        for a in 0..one.len() {
            let m = one.members(a);
            assert!(m.iter().all(|&p| two.of[p as usize] == two.of[m[0] as usize]));
        }
    }
}
