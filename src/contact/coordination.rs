//! The contact network as a graph: contacts per particle, rattlers, mean coordination.

use super::detect::Contacts;
use serde::Serialize;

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
            z[c.a] += 1;
            z[c.b] += 1;
        }
        let RattlerCriterion::Iterative(k) = criterion;
        let rattler = remove_rattlers(contacts, &z, &[], k);
        let contacts_without_rattlers = contacts
            .list
            .iter()
            .filter(|c| !rattler[c.a] && !rattler[c.b])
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
            .iter()
            .filter(|c| !rattler[c.a] && !rattler[c.b])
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

/// Iterative removal with a work list, O(N + N_c): every particle below `k` live contacts is
/// removed, and each removal lowers its neighbours' counts, which may push them below `k`.
/// The neighbours are held in one CSR array of 32-bit indices (a vector per particle cost
/// 10^6 allocations at 10^6 spheres, and most of the time of this pass). `fixed[i]` more
/// contacts of particle `i` are with bodies that are never removed (walls).
fn remove_rattlers(contacts: &Contacts, z: &[u32], fixed: &[u32], k: usize) -> Vec<bool> {
    let n = z.len();
    let mut offsets = Vec::with_capacity(n + 1);
    let mut total = 0usize;
    offsets.push(0);
    for zi in z {
        total += *zi as usize;
        offsets.push(total);
    }
    let mut fill = offsets[..n].to_vec();
    let mut neighbours = vec![0u32; total];
    // The detector refuses more than u32::MAX - 1 particles, so every index fits.
    for c in &contacts.list {
        neighbours[fill[c.a]] = c.b as u32;
        fill[c.a] += 1;
        neighbours[fill[c.b]] = c.a as u32;
        fill[c.b] += 1;
    }
    drop(fill);
    let mut live: Vec<u32> = z
        .iter()
        .enumerate()
        .map(|(i, zi)| zi + fixed.get(i).copied().unwrap_or(0))
        .collect();
    let mut rattler = vec![false; n];
    let mut stack: Vec<u32> = (0..n as u32)
        .filter(|&i| (live[i as usize] as usize) < k)
        .collect();
    while let Some(i) = stack.pop() {
        let i = i as usize;
        if rattler[i] {
            continue;
        }
        rattler[i] = true;
        for &j in &neighbours[offsets[i]..offsets[i + 1]] {
            let j = j as usize;
            if !rattler[j] {
                live[j] -= 1;
                if (live[j] as usize) < k {
                    stack.push(j as u32);
                }
            }
        }
    }
    rattler
}
