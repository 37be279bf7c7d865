//! Each particle's contacts: for every particle the indices of the contacts it takes part in,
//! ascending, in CSR layout (`offsets[p]..offsets[p + 1]` into one index array; a self-image
//! contact, whose two ends are the same particle, is listed twice). Piece-wise sums over a
//! particle's contacts read them from here.
//!
//! Two ways to build the same lists. The searches give the contacts sorted by `(a, b)` with
//! `a ≤ b`; then each particle's lower-end contacts are one run of the list, and only the
//! higher ends need sorting out: a counting sort (a transpose) in fixed pieces of the list,
//! with no atomic read-modify-write and no sort (`by_lower_end`). Any other list (read from
//! a contact dump, say) is sorted by claiming each slot with an atomic counter and sorting
//! each particle's segment afterwards (`claimed`). The lists are the same whichever way and
//! whatever the thread count.
//!
//! Indices are 32-bit (a contact list of 2^32 entries would take 256 GB).

use crate::contact::Contact;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU32, Ordering};

/// For each particle, the indices of its contacts in ascending order (CSR layout:
/// `offsets[a]..offsets[a+1]`; a self-image contact is listed twice).
pub fn incidence(n_particles: usize, contacts: &[Contact]) -> (Vec<usize>, Vec<u32>) {
    by_lower_end(n_particles, contacts).unwrap_or_else(|| claimed(n_particles, contacts))
}

/// The most pieces [`by_lower_end`] splits the list into: each holds a count per particle
/// (4 bytes), so more pieces than cores would cost memory for no speed.
const MAX_PIECES: usize = 4;

/// What one piece of a sorted list holds, from its first pass.
struct Piece {
    /// The piece's contacts, `range` of the whole list.
    range: std::ops::Range<usize>,
    /// Per particle, the piece's contacts with it as the higher end (`a < b`) or as both ends
    /// (`a = b`); after [`by_lower_end`]'s second step, where the next of them is written.
    higher: Vec<u32>,
    /// The particles with self-image contacts in the piece, each with their number.
    selves: Vec<(usize, u32)>,
    /// Whether the piece is sorted by `(a, b)` with `a ≤ b` throughout (and after the last
    /// contact of the piece before it).
    ordered: bool,
}

/// The incidence of a list sorted by `(a, b)` with `a ≤ b` in every contact, or `None` when
/// the list is not. Particle `p`'s segment is then its higher-end contacts (`a < p`, all
/// before `p`'s own run in the list), then its self-image contacts (each twice; they lead its
/// run, `b = p` being the least `b`), then the rest of its run: the ascending order.
fn by_lower_end(n: usize, contacts: &[Contact]) -> Option<(Vec<usize>, Vec<u32>)> {
    let m = contacts.len();
    if m >= u32::MAX as usize {
        return None;
    }
    let pieces_n = rayon::current_num_threads()
        .clamp(1, MAX_PIECES)
        .min(m.max(1));
    // `run[p]..run[p + 1]` is p's run of lower-end contacts.
    let run: Vec<AtomicU32> = (0..=n).into_par_iter().map(|_| AtomicU32::new(0)).collect();
    let mut pieces: Vec<Piece> = (0..pieces_n)
        .into_par_iter()
        .map(|t| first_pass(n, contacts, t * m / pieces_n..(t + 1) * m / pieces_n, &run))
        .collect();
    if !pieces.iter().all(|p| p.ordered) {
        return None;
    }
    let run: Vec<u32> = run.into_iter().map(AtomicU32::into_inner).collect();
    let offsets = segment_offsets(n, &run, &mut pieces);
    // Self-images of one particle may straddle two pieces: their counts add up.
    let mut selves: HashMap<usize, u32> = HashMap::new();
    for &(p, count) in pieces.iter().flat_map(|piece| &piece.selves) {
        *selves.entry(p).or_insert(0) += count;
    }
    let idx: Vec<AtomicU32> = (0..offsets[n])
        .into_par_iter()
        .map(|_| AtomicU32::new(0))
        .collect();
    pieces.into_par_iter().for_each(|mut piece| {
        for k in piece.range.clone() {
            let c = &contacts[k];
            let end = offsets[c.a() + 1];
            let from_end = (run[c.a() + 1] as usize) - k;
            if c.a() < c.b() {
                let at = &mut piece.higher[c.b()];
                idx[*at as usize].store(k as u32, Ordering::Relaxed);
                *at += 1;
                idx[end - from_end].store(k as u32, Ordering::Relaxed);
            } else {
                // The j-th self-image of `a` lands at 2j in the part of its segment after
                // its higher-end contacts: that part is `2 s + (length of its run - s)` long.
                let s = selves.get(&c.a()).copied().unwrap_or(0) as usize;
                let length = (run[c.a() + 1] - run[c.a()]) as usize;
                let j = k - run[c.a()] as usize;
                let at = end - length - s + 2 * j;
                idx[at].store(k as u32, Ordering::Relaxed);
                idx[at + 1].store(k as u32, Ordering::Relaxed);
            }
        }
    });
    Some((
        offsets,
        idx.into_iter().map(AtomicU32::into_inner).collect(),
    ))
}

/// One piece's counts and order check; it also writes `run[p]` for the particles whose runs
/// start in the piece (each entry is written by exactly one piece: the one holding the first
/// contact with `a ≥ p`; the last piece writes the entries past the last contact's `a`).
fn first_pass(
    n: usize,
    contacts: &[Contact],
    range: std::ops::Range<usize>,
    run: &[AtomicU32],
) -> Piece {
    let mut higher = vec![0u32; n];
    let mut selves: Vec<(usize, u32)> = Vec::new();
    let mut ordered = true;
    // The contact before the piece: the runs of particles up to its `a` started earlier.
    let mut prev: Option<(usize, usize)> = range.start.checked_sub(1).map(|k| {
        let c = &contacts[k];
        (c.a(), c.b())
    });
    for k in range.clone() {
        let c = &contacts[k];
        ordered &= c.a() <= c.b() && prev.is_none_or(|p| p <= (c.a(), c.b()));
        let first = prev.map_or(0, |(a, _)| a + 1);
        if first <= c.a() {
            for r in &run[first..=c.a()] {
                r.store(k as u32, Ordering::Relaxed);
            }
        }
        higher[c.b()] += 1;
        if c.a() == c.b() {
            match selves.last_mut() {
                Some((p, s)) if *p == c.a() => *s += 1,
                _ => selves.push((c.a(), 1)),
            }
        }
        prev = Some((c.a(), c.b()));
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
        selves,
        ordered,
    }
}

/// The segments' offsets (each particle's count: its higher-end entries in every piece and
/// its run, whose self-images count twice, being also among the higher ends), and each
/// piece's `higher` turned into where its next higher-end entry of each particle goes: after
/// those of the pieces before it, from the start of the particle's segment.
fn segment_offsets(n: usize, run: &[u32], pieces: &mut [Piece]) -> Vec<usize> {
    let mut offsets = Vec::with_capacity(n + 1);
    let mut total = 0usize;
    offsets.push(0);
    for p in 0..n {
        let mut at = total;
        total += (run[p + 1] - run[p]) as usize;
        for piece in pieces.iter_mut() {
            let count = piece.higher[p] as usize;
            piece.higher[p] = at as u32;
            // Self-images are written by the lower-end branch, both copies there.
            total += count;
            at += count;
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

    fn assert_meets(n: usize, contacts: &[Contact], got: &(Vec<usize>, Vec<u32>)) {
        let (offsets, idx) = got;
        assert_eq!(offsets.len(), n + 1);
        assert_eq!(offsets[n], idx.len());
        for (p, w) in by_definition(n, contacts).iter().enumerate() {
            assert_eq!(&idx[offsets[p]..offsets[p + 1]], &w[..], "particle {p}");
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
                let got = pool.install(|| by_lower_end(n, &contacts));
                let got = got.expect("a sorted list takes the transpose");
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
            assert!(by_lower_end(100, &list).is_none());
            assert_meets(100, &list, &incidence(100, &list));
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
