//! Independent runs in parallel: the one place the crate uses threads. Each item runs
//! single-threaded and deterministically, so results do not depend on `jobs`; they are
//! returned in item order, never in finish order. The calibration ([`map`]) and the
//! local study ([`map_ticking`], with its status lines) both run here.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// Run `f` over `items` on up to `jobs` threads (at least one); results in item order.
pub fn map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    map_indexed(items, jobs, |_, x| f(x))
}

/// [`map`] with each item's index passed to `f` beside it. Items are taken in order, one
/// at a time, by whichever thread is free.
pub fn map_indexed<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(usize, &T) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= items.len() {
                        break;
                    }
                    let r = f(k, &items[k]);
                    slots.lock().expect("no thread panicked")[k] = Some(r);
                }
            });
        }
    });
    slots
        .into_inner()
        .expect("no thread panicked")
        .into_iter()
        .map(|r| r.expect("every item ran"))
        .collect()
}

/// [`map_indexed`], and meanwhile (if `every` is given) `tick` every `every` of wall time
/// on a thread of its own, until the last item has finished (the status lines of a long
/// run).
pub fn map_ticking<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(usize, &T) -> R + Sync,
    every: Option<Duration>,
    tick: impl Fn() + Sync,
) -> Vec<R> {
    let Some(every) = every else {
        return map_indexed(items, jobs, f);
    };
    std::thread::scope(|s| {
        // The ticking thread wakes every `every` and ends when the sender is dropped,
        // that is once every item has run.
        let (alive, ticks) = mpsc::channel::<()>();
        let tick = &tick;
        s.spawn(move || {
            while let Err(mpsc::RecvTimeoutError::Timeout) = ticks.recv_timeout(every) {
                tick();
            }
        });
        let results = map_indexed(items, jobs, f);
        drop(alive);
        results
    })
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    #[test]
    fn results_keep_item_order_whatever_the_jobs() {
        let items: Vec<u64> = (0..50).collect();
        for jobs in [1, 2, 7] {
            let r = super::map(&items, jobs, |x| x * x);
            assert_eq!(r, items.iter().map(|x| x * x).collect::<Vec<_>>());
        }
    }

    #[test]
    fn ticking_keeps_item_order_and_ticks_while_items_run() {
        let items: Vec<u64> = (0..6).collect();
        let ticks = AtomicUsize::new(0);
        let r = super::map_ticking(
            &items,
            2,
            |k, x| {
                std::thread::sleep(Duration::from_millis(20));
                (k, x * 2)
            },
            Some(Duration::from_millis(5)),
            || {
                ticks.fetch_add(1, Ordering::SeqCst);
            },
        );
        assert_eq!(r, (0..6).map(|k| (k, 2 * k as u64)).collect::<Vec<_>>());
        assert!(ticks.load(Ordering::SeqCst) > 0);
    }
}
