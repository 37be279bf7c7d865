//! The contact network as a graph: contacts per particle, rattlers, mean coordination.

use super::detect::Contacts;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicU32, Ordering};

/// How rattlers are identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RattlerCriterion {
    /// Remove, repeatedly, every particle with fewer than `k` contacts with the particles that
    /// remain, until none is left to remove. Without friction `k = d + 1` (4 in 3D, 3 in 2D):
    /// a particle held by fewer contacts cannot be in stable equilibrium under compressive
    /// normal forces alone. With friction (tangential springs) `k = 2`: two contacts can hold a
    /// particle, one cannot. (The frictionless criterion applied to a frictional packing at
    /// z ≈ 4.3 removes every particle in cascade, which is why the criterion follows the law.)
    Iterative(usize),
}

impl RattlerCriterion {
    /// The default: iterative removal below `d + 1` contacts without friction, below 2 with it.
    pub fn default_for(dim: crate::Dim, frictional: bool) -> RattlerCriterion {
        if frictional {
            RattlerCriterion::Iterative(2)
        } else {
            RattlerCriterion::Iterative(dim.n() + 1)
        }
    }
}

/// Coordination numbers and rattlers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coordination {
    /// Contacts per particle (a contact with an image of itself counts twice).
    pub per_particle: Vec<u32>,
    /// Whether each particle is a rattler.
    pub rattler: Vec<bool>,
    /// The criterion used.
    pub criterion: RattlerCriterion,
    /// Particles with no contact at all.
    pub zero_contacts: usize,
    /// Particles flagged as rattlers by the criterion (includes the zero-contact ones).
    pub rattlers: usize,
    /// `2 N_c / N` over all particles.
    pub mean: f64,
    /// `2 N_c' / N'` over the non-rattlers and the contacts between them (0 if none remain).
    pub mean_without_rattlers: f64,
    /// Contacts between non-rattlers.
    pub contacts_without_rattlers: usize,
    /// `histogram[k]` = particles with `k` contacts.
    pub histogram: Vec<usize>,
}

impl Coordination {
    /// Analyse `contacts` with the given criterion.
    pub fn new(contacts: &Contacts, criterion: RattlerCriterion) -> Coordination {
        let n = contacts.n_particles;
        let mut z = vec![0u32; n];
        for c in &contacts.list {
            z[c.a()] += 1;
            z[c.b()] += 1;
        }
        let RattlerCriterion::Iterative(k) = criterion;
        let rattler = remove_rattlers(contacts, &z, &[], k);
        let contacts_without_rattlers = contacts
            .list
            .par_iter()
            .filter(|c| !rattler[c.a()] && !rattler[c.b()])
            .count();
        let kept = rattler.iter().filter(|r| !**r).count();
        let zmax = z.iter().copied().max().unwrap_or(0) as usize;
        let mut histogram = vec![0; zmax + 1];
        for zi in &z {
            histogram[*zi as usize] += 1;
        }
        Coordination {
            zero_contacts: histogram.first().copied().unwrap_or(0),
            rattlers: n - kept,
            mean: if n > 0 {
                2.0 * contacts.len() as f64 / n as f64
            } else {
                0.0
            },
            mean_without_rattlers: if kept > 0 {
                2.0 * contacts_without_rattlers as f64 / kept as f64
            } else {
                0.0
            },
            contacts_without_rattlers,
            per_particle: z,
            rattler,
            criterion,
            histogram,
        }
    }
}

impl Coordination {
    /// The rattlers again with `walls[i]` more contacts of particle `i` with bodies that are
    /// never removed (walls as bodies): a particle held by one pair contact and a wall
    /// carries load and is no rattler. `per_particle`, `mean` and the histogram stay the
    /// pair counts.
    pub fn count_walls(&mut self, contacts: &Contacts, walls: &[u32]) {
        let RattlerCriterion::Iterative(k) = self.criterion;
        let n = contacts.n_particles;
        let rattler = remove_rattlers(contacts, &self.per_particle, walls, k);
        let kept = rattler.iter().filter(|r| !**r).count();
        self.contacts_without_rattlers = contacts
            .list
            .par_iter()
            .filter(|c| !rattler[c.a()] && !rattler[c.b()])
            .count();
        self.mean_without_rattlers = if kept > 0 {
            2.0 * self.contacts_without_rattlers as f64 / kept as f64
        } else {
            0.0
        };
        self.rattlers = n - kept;
        self.rattler = rattler;
    }
}

/// Rounds of removal over the contact pairs before the work list takes over (see
/// [`remove_rattlers`]): a pass over the pairs is cheap, and the cascades of real packings end
/// within a few rounds.
const ROUNDS: usize = 8;

/// A particle's state during the removal.
const LIVE: u8 = 0;
/// Removed, its neighbours' counts not yet lowered.
const FRESH: u8 = 1;
/// Removed and accounted for.
const GONE: u8 = 2;

/// Iterative removal, O(N + N_c) a round: every particle below `k` live contacts is removed,
/// and each removal lowers its neighbours' counts, which may push them below `k`. The set
/// removed in the end does not depend on the order of the removals (what remains is the
/// largest set in which every particle keeps `k` contacts), so the removals are made in
/// rounds: all particles below `k` at once, then one pass over the contact pairs (32-bit,
/// 8 bytes a contact) lowers the counts of their live neighbours. No neighbour lists are
/// built unless a cascade outlasts [`ROUNDS`] rounds; then the rest runs on a work list over
/// a CSR array of neighbours. Packings without rattlers cost one pass over the counts.
/// `fixed[i]` more contacts of particle `i` are with bodies that are never removed (walls).
fn remove_rattlers(contacts: &Contacts, z: &[u32], fixed: &[u32], k: usize) -> Vec<bool> {
    let n = z.len();
    let mut live: Vec<AtomicU32> = z
        .iter()
        .enumerate()
        .map(|(i, zi)| AtomicU32::new(zi + fixed.get(i).copied().unwrap_or(0)))
        .collect();
    let mut state = vec![LIVE; n];
    let mut fresh: Vec<u32> = (0..n as u32)
        .filter(|&i| (*live[i as usize].get_mut() as usize) < k)
        .collect();
    if !fresh.is_empty() {
        // The detector refuses more than u32::MAX - 1 particles, so every index fits.
        let pairs: Vec<[u32; 2]> = contacts.list.par_iter().map(|c| c.ends()).collect();
        for _ in 0..ROUNDS {
            if fresh.is_empty() {
                break;
            }
            fresh = removal_round(&pairs, &mut state, &live, &fresh, k);
        }
        if !fresh.is_empty() {
            work_list(&pairs, &mut state, &mut live, fresh, k);
        }
    }
    state.into_iter().map(|s| s != LIVE).collect()
}

/// Pairs scanned per parallel task of a removal round.
const ROUND_CHUNK: usize = 1 << 16;

/// Remove the particles `fresh` (live, below `k`) and lower their live neighbours' counts:
/// the particles that fall below `k` by it, to be removed next. The pass over the pairs runs
/// on every core; a count is lowered atomically, and the particle is listed by the one
/// decrement that takes it below `k`, so each is listed once (in an order that may vary: the
/// list is a set, and the set removed in the end does not depend on it).
fn removal_round(
    pairs: &[[u32; 2]],
    state: &mut [u8],
    live: &[AtomicU32],
    fresh: &[u32],
    k: usize,
) -> Vec<u32> {
    for &i in fresh {
        state[i as usize] = FRESH;
    }
    let seen: &[u8] = state;
    let next = pairs
        .par_chunks(ROUND_CHUNK)
        .flat_map_iter(|chunk| {
            let mut out = Vec::new();
            for &[a, b] in chunk {
                let (a, b) = (a as usize, b as usize);
                for (x, y) in [(a, b), (b, a)] {
                    if seen[x] == FRESH
                        && seen[y] == LIVE
                        && live[y].fetch_sub(1, Ordering::Relaxed) as usize == k
                    {
                        out.push(y as u32);
                    }
                }
            }
            out
        })
        .collect();
    for &i in fresh {
        state[i as usize] = GONE;
    }
    next
}

/// The removal finished on a work list, from the particles `stack` (live, below `k`), with
/// the neighbours in one CSR array of 32-bit indices (a vector per particle cost 10^6
/// allocations at 10^6 spheres).
fn work_list(
    pairs: &[[u32; 2]],
    state: &mut [u8],
    live: &mut [AtomicU32],
    stack: Vec<u32>,
    k: usize,
) {
    let n = state.len();
    let mut offsets = vec![0usize; n + 1];
    for &[a, b] in pairs {
        offsets[a as usize + 1] += 1;
        offsets[b as usize + 1] += 1;
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets[..n].to_vec();
    let mut neighbours = vec![0u32; offsets[n]];
    for &[a, b] in pairs {
        neighbours[fill[a as usize]] = b;
        fill[a as usize] += 1;
        neighbours[fill[b as usize]] = a;
        fill[b as usize] += 1;
    }
    drop(fill);
    let mut stack = stack;
    for &i in &stack {
        state[i as usize] = FRESH;
    }
    while let Some(i) = stack.pop() {
        let i = i as usize;
        state[i] = GONE;
        for &j in &neighbours[offsets[i]..offsets[i + 1]] {
            let j = j as usize;
            if state[j] == LIVE {
                let count = live[j].get_mut();
                *count -= 1;
                if (*count as usize) < k {
                    state[j] = FRESH;
                    stack.push(j as u32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dim;
    use crate::contact::Contact;

    /// The definition: remove every particle below `k` live contacts, recount from scratch,
    /// until nothing changes.
    fn naive(n: usize, pairs: &[(usize, usize)], k: usize) -> Vec<bool> {
        let mut gone = vec![false; n];
        loop {
            let mut z = vec![0usize; n];
            for &(a, b) in pairs {
                if !gone[a] && !gone[b] {
                    z[a] += 1;
                    z[b] += 1;
                }
            }
            let drop: Vec<usize> = (0..n).filter(|&i| !gone[i] && z[i] < k).collect();
            if drop.is_empty() {
                return gone;
            }
            drop.into_iter().for_each(|i| gone[i] = true);
        }
    }

    /// The rounds on every core and the work list remove what the definition removes: on
    /// random graphs with chains (cascades longer than [`ROUNDS`], which the work list
    /// finishes), dense cores that survive, and self-images (a contact of a particle with itself), for
    /// `k` = 2, 3 and 4, over pair lists of several parallel chunks.
    #[test]
    fn the_removal_is_the_definition_s() {
        let mut rng = crate::test_rng::Lcg::new(99);
        let mut rnd = |m: usize| rng.index() % m;
        for (n, extra, chain) in [(2_000, 3_000, 300), (200_000, 330_000, 700), (50, 0, 49)] {
            let mut pairs: Vec<(usize, usize)> = (0..extra)
                .map(|_| {
                    let a = rnd(n);
                    (a, if rnd(50) == 0 { a } else { rnd(n) })
                })
                .collect();
            // A chain through the last particles: it unravels one link a round from each end.
            pairs.extend((0..chain).map(|i| (n - 1 - i, n - 2 - i)));
            let list: Vec<Contact> = pairs
                .iter()
                .map(|&(a, b)| {
                    Contact::new(
                        a,
                        b,
                        [1.0, 0.0, 0.0],
                        0.0,
                        [0, 0, if a == b { 1 } else { 0 }],
                    )
                })
                .collect();
            let contacts = Contacts::from_contacts(Dim::Three, n, list);
            for k in [2, 3, 4] {
                let c = Coordination::new(&contacts, RattlerCriterion::Iterative(k));
                assert_eq!(c.rattler, naive(n, &pairs, k), "n {n}, k {k}");
            }
        }
    }
}
