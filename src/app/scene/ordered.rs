//! Work on a stream of items in parallel with the results kept in order: at most `window`
//! items are out at a time on the rayon pool (bounding the frames held in memory), and each
//! result is handed on as soon as it and every result before it are done, through a small
//! reorder buffer. The items are taken on the calling thread, one at a time, while the earlier
//! ones are being worked on (reading the next frame overlaps the analysis of the others).

use std::collections::BTreeMap;
use std::sync::mpsc;
use std::time::Duration;

/// Why [`ordered`] stopped taking items.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// The items ran out.
    Exhausted,
    /// `stop` said so, or `emit` did: the items already out were finished and handed on.
    Stopped,
}

/// The next finished result. Outside the pool this blocks on the channel; on a worker thread
/// (a caller inside `ThreadPool::install`) it runs the pool's pending jobs meanwhile, since
/// the jobs it waits for may be queued behind it on this very thread (a pool of one thread
/// would otherwise wait for ever). `None` only if a job panicked (its sender is gone), which
/// the scope re-raises when it ends.
fn next_result<R>(rx: &mpsc::Receiver<(usize, R)>) -> Option<(usize, R)> {
    loop {
        match rx.try_recv() {
            Ok(r) => return Some(r),
            Err(mpsc::TryRecvError::Disconnected) => return None,
            Err(mpsc::TryRecvError::Empty) => {}
        }
        match rayon::yield_now() {
            None => return rx.recv().ok(),
            Some(rayon::Yield::Executed) => {}
            Some(rayon::Yield::Idle) => match rx.recv_timeout(Duration::from_millis(1)) {
                Ok(r) => return Some(r),
                Err(mpsc::RecvTimeoutError::Disconnected) => return None,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            },
        }
    }
}

/// Run `work` on every item, in parallel, and give the results to `emit` in item order.
/// Before taking each item, `stop()` is asked; `emit` returning `false` stops the taking too.
/// Items already out are always finished and handed on (in order) before this returns.
pub fn ordered<T: Send, R: Send>(
    items: &mut dyn Iterator<Item = T>,
    window: usize,
    stop: &dyn Fn() -> bool,
    work: &(dyn Fn(T) -> R + Sync),
    emit: &mut dyn FnMut(R) -> bool,
) -> Ended {
    let window = window.max(1);
    let (tx, rx) = mpsc::channel::<(usize, R)>();
    // Outside a pool, `in_place_scope` keeps this thread outside it (the jobs go to the global
    // pool); inside one, the jobs go to that pool and `next_result` helps run them.
    rayon::in_place_scope(|s| {
        let (mut taken, mut handed) = (0usize, 0usize);
        let mut pending = BTreeMap::new();
        let mut ended = None;
        loop {
            while ended.is_none() && taken - handed < window {
                if stop() {
                    ended = Some(Ended::Stopped);
                    break;
                }
                let Some(item) = items.next() else {
                    ended = Some(Ended::Exhausted);
                    break;
                };
                let (tx, k) = (tx.clone(), taken);
                s.spawn(move |_| {
                    let _ = tx.send((k, work(item)));
                });
                taken += 1;
            }
            if handed == taken {
                return ended.unwrap_or(Ended::Exhausted);
            }
            let Some((k, r)) = next_result(&rx) else {
                return Ended::Stopped;
            };
            pending.insert(k, r);
            while let Some(r) = pending.remove(&handed) {
                handed += 1;
                if !emit(r) && ended.is_none() {
                    ended = Some(Ended::Stopped);
                }
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caller_inside_a_pool_of_one_thread_does_not_wait_for_ever() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let got = pool.install(|| {
            let mut items = 0..10u32;
            let mut got = Vec::new();
            ordered(&mut items, 3, &|| false, &|k: u32| k + 1, &mut |r| {
                got.push(r);
                true
            });
            got
        });
        assert_eq!(got, (1..=10).collect::<Vec<_>>());
    }

    #[test]
    fn results_come_in_item_order_whatever_order_they_finish_in() {
        let mut items = (0..40u64).collect::<Vec<_>>().into_iter();
        let mut got = Vec::new();
        // Early items take longest, so they finish after later ones.
        let work = |k: u64| {
            std::thread::sleep(Duration::from_millis((40 - k) % 7));
            k * k
        };
        let ended = ordered(&mut items, 4, &|| false, &work, &mut |r| {
            got.push(r);
            true
        });
        assert_eq!(ended, Ended::Exhausted);
        assert_eq!(got, (0..40u64).map(|k| k * k).collect::<Vec<_>>());
    }

    #[test]
    fn a_stop_finishes_what_is_out_and_takes_no_more() {
        let taken = std::sync::atomic::AtomicUsize::new(0);
        let mut items = (0..100usize).inspect(|_| {
            taken.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        });
        let mut got = Vec::new();
        let ended = ordered(&mut items, 3, &|| false, &|k: usize| k, &mut |r| {
            got.push(r);
            r < 5
        });
        assert_eq!(ended, Ended::Stopped);
        // Emitting 5 said stop; the items out at that moment (at most 3) still came, in order.
        let n = taken.load(std::sync::atomic::Ordering::Relaxed);
        assert!(got.len() == n && (6..=8).contains(&n), "{got:?}");
        assert_eq!(got, (0..n).collect::<Vec<_>>());
    }
}
