//! Each particle's contacts: for every particle the indices of the contacts it takes part in,
//! ascending (a self-image contact, whose two ends are the same particle, is listed twice).
//! Piece-wise sums over a particle's contacts read them from here ([`Incidence::for_each`]).
//!
//! Two layouts of the same lists. The searches give the contacts sorted by `(a, b)` with
//! `a ≤ b`; then each particle's lower-end contacts are one run of the list, already in place,
//! and only the higher ends are listed apart: a counting sort (a transpose) in fixed pieces of
//! the list, with no atomic read-modify-write and no sort ([`Incidence::Runs`]). Its first
//! pass also copies each contact's higher end into a compact array, so that the transpose
//! reads 4 bytes a contact instead of the whole contact: the two passes over the 56-byte
//! contacts, and the second copy of every lower end, had made this index a fifth of the
//! piece-wise estimate's time at 10^6 spheres. Any other list (read from a contact dump, say)
//! is sorted by claiming each slot with an atomic counter and sorting each particle's segment
//! afterwards ([`Incidence::Listed`]). The lists are the same whichever way and whatever the
//! thread count.
//!
//! Indices are 32-bit (a contact list of 2^32 entries would take 256 GB).

use crate::contact::Contact;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// For each particle, the indices of its contacts in ascending order, a self-image twice.
pub enum Incidence {
    /// A list sorted by `(a, b)` with `a ≤ b`. Particle `p`'s contacts are those it is the
    /// higher end of (`a < p = b`, all before `p`'s own run in the list):
    /// `higher[offsets[p]..offsets[p + 1]]`; then its run `run[p]..run[p + 1]` of the list,
    /// whose self-image contacts (`b = p`, the least `b`) lead it and count twice.
    Runs {
        /// Where each particle's run of lower-end contacts starts (and, last, the list's end).
        run: Vec<u32>,
        /// Where each particle's higher-end contacts start in `higher`.
        offsets: Vec<u32>,
        /// The higher-end contacts, particle by particle.
        higher: Vec<u32>,
        /// Whether the list has self-image contacts at all (only cells narrower than a few
        /// diameters do): without them no run needs checking for one.
        selves: bool,
    },
    /// Any list, in CSR layout: `idx[offsets[p]..offsets[p + 1]]`.
    Listed {
        /// Where each particle's contacts start in `idx`.
        offsets: Vec<usize>,
        /// The contacts, particle by particle.
        idx: Vec<u32>,
    },
}

impl Incidence {
    /// The incidence of `contacts` among `n_particles` particles.
    pub fn new(n_particles: usize, contacts: &[Contact]) -> Incidence {
        runs(n_particles, contacts).unwrap_or_else(|| {
            let (offsets, idx) = claimed(n_particles, contacts);
            Incidence::Listed { offsets, idx }
        })
    }

    /// Call `f` with each of particle `p`'s contacts in ascending order, a self-image twice;
    /// `contacts` is the list the incidence was made of.
    #[inline(always)]
    pub fn for_each(&self, p: usize, contacts: &[Contact], mut f: impl FnMut(usize)) {
        let (listed, run) = self.parts(p);
        listed.iter().for_each(|&k| f(k as usize));
        if self.has_self_images() {
            for k in run {
                f(k);
                if contacts[k].b() == p {
                    f(k);
                }
            }
        } else {
            run.for_each(f);
        }
    }

    /// Particle `p`'s contacts in two parts, in ascending order: those listed apart, then a
    /// range of the list (empty for [`Incidence::Listed`]), whose self-images
    /// ([`Incidence::has_self_images`]) count twice. For loops that extend a buffer from
    /// each part at once rather than one call at a time.
    #[inline(always)]
    pub fn parts(&self, p: usize) -> (&[u32], std::ops::Range<usize>) {
        match self {
            Incidence::Runs {
                run,
                offsets,
                higher,
                ..
            } => (
                &higher[offsets[p] as usize..offsets[p + 1] as usize],
                run[p] as usize..run[p + 1] as usize,
            ),
            Incidence::Listed { offsets, idx } => (&idx[offsets[p]..offsets[p + 1]], 0..0),
        }
    }

    /// Whether a run of [`Incidence::parts`] may hold self-image contacts.
    #[inline(always)]
    pub fn has_self_images(&self) -> bool {
        matches!(self, Incidence::Runs { selves: true, .. })
    }
}

/// The most pieces [`runs`] splits the list into: each holds a count per particle (4 bytes),
/// so more pieces than cores would cost memory for no speed.
const MAX_PIECES: usize = 4;

/// Marks a contact of the compact copy that is nobody's higher end (a self-image).
const NO_HIGHER_END: u32 = u32::MAX;

/// What one piece of a sorted list holds, from its first pass.
struct Piece {
    /// The piece's contacts, `range` of the whole list.
    range: std::ops::Range<usize>,
    /// Per particle, the piece's contacts with it as the higher end (`a < b`); after
    /// [`higher_offsets`], where the next of them is written.
    higher: Vec<u32>,
    /// Whether the piece is sorted by `(a, b)` with `a ≤ b` throughout (and after the last
    /// contact of the piece before it).
    ordered: bool,
    /// Whether the piece has a self-image contact.
    selves: bool,
}

/// The incidence of a list sorted by `(a, b)` with `a ≤ b` in every contact, or `None` when
/// the list is not.
fn runs(n: usize, contacts: &[Contact]) -> Option<Incidence> {
    let m = contacts.len();
    if m >= u32::MAX as usize || n >= u32::MAX as usize {
        return None;
    }
    let pieces_n = rayon::current_num_threads()
        .clamp(1, MAX_PIECES)
        .min(m.max(1));
    let bounds = |t: usize| t * m / pieces_n..(t + 1) * m / pieces_n;
    // `run[p]..run[p + 1]` is p's run of lower-end contacts.
    let run: Vec<AtomicU32> = (0..=n).into_par_iter().map(|_| AtomicU32::new(0)).collect();
    // Each contact's higher end, or `NO_HIGHER_END`: the transpose reads this, not the list.
    let mut ends = vec![0u32; m];
    let mut slices = Vec::with_capacity(pieces_n);
    let mut rest: &mut [u32] = &mut ends;
    for t in 0..pieces_n {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(bounds(t).len());
        slices.push((t, head));
        rest = tail;
    }
    let mut pieces: Vec<Piece> = slices
        .into_par_iter()
        .map(|(t, out)| first_pass(n, contacts, bounds(t), &run, out))
        .collect();
    if !pieces.iter().all(|p| p.ordered) {
        return None;
    }
    let run: Vec<u32> = run.into_iter().map(AtomicU32::into_inner).collect();
    let selves = pieces.iter().any(|p| p.selves);
    let offsets = higher_offsets(n, &mut pieces);
    let higher: Vec<AtomicU32> = (0..offsets[n])
        .into_par_iter()
        .map(|_| AtomicU32::new(0))
        .collect();
    pieces.into_par_iter().for_each(|mut piece| {
        for (k, &b) in piece.range.clone().zip(&ends[piece.range.clone()]) {
            if b != NO_HIGHER_END {
                let at = &mut piece.higher[b as usize];
                higher[*at as usize].store(k as u32, Ordering::Relaxed);
                *at += 1;
            }
        }
    });
    Some(Incidence::Runs {
        run,
        offsets,
        higher: higher.into_iter().map(AtomicU32::into_inner).collect(),
        selves,
    })
}

/// One piece's counts and order check; it writes each contact's higher end into `ends` (the
/// piece's part of the compact copy), and `run[p]` for the particles whose runs start in the
/// piece (each entry is written by exactly one piece: the one holding the first contact with
/// `a ≥ p`; the last piece writes the entries past the last contact's `a`).
fn first_pass(
    n: usize,
    contacts: &[Contact],
    range: std::ops::Range<usize>,
    run: &[AtomicU32],
    ends: &mut [u32],
) -> Piece {
    let mut higher = vec![0u32; n];
    let mut ordered = true;
    let mut selves = false;
    // The contact before the piece: the runs of particles up to its `a` started earlier.
    let mut prev: Option<(usize, usize)> = range.start.checked_sub(1).map(|k| {
        let c = &contacts[k];
        (c.a(), c.b())
    });
    for (k, end) in range.clone().zip(ends.iter_mut()) {
        let c = &contacts[k];
        let (a, b) = (c.a(), c.b());
        ordered &= a <= b && prev.is_none_or(|p| p <= (a, b));
        let first = prev.map_or(0, |(a, _)| a + 1);
        if first <= a {
            for r in &run[first..=a] {
                r.store(k as u32, Ordering::Relaxed);
            }
        }
        if a < b {
            higher[b] += 1;
            *end = b as u32;
        } else {
            *end = NO_HIGHER_END;
            selves = true;
        }
        prev = Some((a, b));
    }
    if range.end == contacts.len() {
        let first = prev.map_or(0, |(a, _)| a + 1);
        for r in &run[first.min(n)..] {
            r.store(range.end as u32, Ordering::Relaxed);
        }
    }
    Piece {
        range,
        higher,
        ordered,
        selves,
    }
}

/// Where each particle's higher-end contacts start (the counts of every piece added in piece
/// order), and each piece's `higher` turned into where its next entry of each particle goes:
/// after those of the pieces before it.
fn higher_offsets(n: usize, pieces: &mut [Piece]) -> Vec<u32> {
    let mut offsets = Vec::with_capacity(n + 1);
    let mut total = 0u32;
    offsets.push(0);
    for p in 0..n {
        for piece in pieces.iter_mut() {
            let count = piece.higher[p];
            piece.higher[p] = total;
            total += count;
        }
        offsets.push(total);
    }
    offsets
}

/// The incidence of any list: the degrees and the slots are claimed with atomic counters, so
/// the contacts land in each particle's segment in no fixed order, and each segment (about
/// four entries) is then sorted, which gives the one ascending order whatever the thread
/// count.
fn claimed(n_particles: usize, contacts: &[Contact]) -> (Vec<usize>, Vec<u32>) {
    let degree: Vec<AtomicU32> = (0..n_particles)
        .into_par_iter()
        .map(|_| AtomicU32::new(0))
        .collect();
    contacts.par_iter().for_each(|c| {
        degree[c.a()].fetch_add(1, Ordering::Relaxed);
        degree[c.b()].fetch_add(1, Ordering::Relaxed);
    });
    let mut offsets = Vec::with_capacity(n_particles + 1);
    let mut total = 0usize;
    offsets.push(0);
    for d in &degree {
        total += d.swap(0, Ordering::Relaxed) as usize;
        offsets.push(total);
    }
    let slots: Vec<AtomicU32> = (0..total)
        .into_par_iter()
        .map(|_| AtomicU32::new(0))
        .collect();
    contacts.par_iter().enumerate().for_each(|(k, c)| {
        for p in [c.a(), c.b()] {
            let at = offsets[p] + degree[p].fetch_add(1, Ordering::Relaxed) as usize;
            slots[at].store(k as u32, Ordering::Relaxed);
        }
    });
    drop(degree);
    // The same layout: collected in place, without a second array.
    let mut idx: Vec<u32> = slots.into_iter().map(AtomicU32::into_inner).collect();
    // Sort each particle's segment, in blocks of particles split off the array in order.
    const SORT_BLOCK: usize = 4096;
    let mut pieces = Vec::with_capacity(n_particles.div_ceil(SORT_BLOCK));
    let mut rest: &mut [u32] = &mut idx;
    let mut p0 = 0;
    while p0 < n_particles {
        let p1 = (p0 + SORT_BLOCK).min(n_particles);
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(offsets[p1] - offsets[p0]);
        pieces.push((p0, p1, head));
        rest = tail;
        p0 = p1;
    }
    pieces.into_par_iter().for_each(|(p0, p1, seg)| {
        let base = offsets[p0];
        for p in p0..p1 {
            seg[offsets[p] - base..offsets[p + 1] - base].sort_unstable();
        }
    });
    (offsets, idx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    fn contact(a: usize, b: usize, image: [i32; 3]) -> Contact {
        Contact::new(a, b, [1.0, 0.0, 0.0], 0.0, image)
    }

    /// The definition: each contact's index appended to both ends' lists, in list order.
    fn by_definition(n: usize, contacts: &[Contact]) -> Vec<Vec<u32>> {
        let mut want: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (k, c) in contacts.iter().enumerate() {
            want[c.a()].push(k as u32);
            want[c.b()].push(k as u32);
        }
        want
    }

    fn assert_meets(n: usize, contacts: &[Contact], got: &Incidence) {
        for (p, w) in by_definition(n, contacts).iter().enumerate() {
            let mut listed = Vec::new();
            got.for_each(p, contacts, |k| listed.push(k as u32));
            assert_eq!(listed, *w, "particle {p}");
        }
    }

    /// A list in the searches' order, `(a, b, image)` ascending with `a ≤ b`: random pairs,
    /// particles without contacts (every third index is never drawn), and self-images, up to
    /// three of one particle, which lead that particle's run.
    fn sorted_list(n: usize, m: usize, seed: u64) -> Vec<Contact> {
        let mut rng = Lcg::new(seed);
        let mut next = || rng.index();
        let mut contacts: Vec<Contact> = (0..m)
            .map(|k| {
                let draw = |x: usize| x % (n / 3) * 3 + 1;
                let (p, q) = (draw(next()), draw(next()));
                if k % 31 == 0 {
                    let image = [1 + (k % 3) as i32, 0, 0];
                    contact(p, p, image)
                } else {
                    contact(p.min(q), p.max(q), [0, (k % 2) as i32, 0])
                }
            })
            .collect();
        contacts.sort_by_key(|c| (c.a(), c.b(), c.image));
        contacts
    }

    /// On lists in the searches' order, the transpose gives the definition's lists (the
    /// ascending order, self-images twice) for thread counts that cut the list into one to
    /// four pieces, and for lists shorter than the pieces.
    #[test]
    fn the_transpose_of_a_sorted_list_is_the_definition_s() {
        for (n, m, seed) in [(10_000, 40_000, 3), (50, 400, 4), (7, 3, 5), (5, 0, 6)] {
            let contacts = sorted_list(n, m, seed);
            for threads in [1, 2, 3, 5] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let got = pool.install(|| runs(n, &contacts));
                let got = got.expect("a sorted list takes the transpose");
                assert!(matches!(got, Incidence::Runs { .. }));
                assert_meets(n, &contacts, &got);
            }
        }
    }

    /// A list out of the searches' order takes the claimed slots, and still meets the
    /// definition: a pair with `a > b` (the list sorted again, so that only `a ≤ b` fails),
    /// and two runs out of order.
    #[test]
    fn a_list_out_of_order_is_claimed() {
        let mut swapped = sorted_list(100, 500, 8);
        let c = swapped[200];
        assert!(c.a() < c.b());
        swapped[200] = contact(c.b(), c.a(), c.image);
        swapped.sort_by_key(|c| (c.a(), c.b(), c.image));
        let mut reordered = sorted_list(100, 500, 9);
        reordered.swap(10, 400);
        for list in [swapped, reordered] {
            assert!(runs(100, &list).is_none());
            let got = Incidence::new(100, &list);
            assert!(matches!(got, Incidence::Listed { .. }));
            assert_meets(100, &list, &got);
        }
    }

    /// The parallel incidence lists each particle's contacts in ascending index order (a
    /// self-image twice), as the serial counting pass of the definition does, on a list that
    /// is not sorted and spans many blocks of particles.
    #[test]
    fn incidence_matches_the_serial_definition() {
        let n = 10_000;
        let mut rng = Lcg::new(7);
        let mut next = || rng.index();
        let contacts: Vec<Contact> = (0..40_000)
            .map(|k| {
                let (p, q) = (next() % n, next() % n);
                let (a, b) = if k % 97 == 0 {
                    (p, p)
                } else {
                    (p.min(q), p.max(q))
                };
                Contact::new(a, b, [1.0, 0.0, 0.0], 0.0, [0, 0, 0])
            })
            .collect();
        let mut want: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (k, c) in contacts.iter().enumerate() {
            want[c.a()].push(k as u32);
            want[c.b()].push(k as u32);
        }
        let (offsets, idx) = claimed(n, &contacts);
        assert_eq!(offsets.len(), n + 1);
        for (p, w) in want.iter().enumerate() {
            assert_eq!(&idx[offsets[p]..offsets[p + 1]], &w[..], "particle {p}");
        }
    }
}
