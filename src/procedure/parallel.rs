//! Independent runs in parallel: the one place the crate uses threads. Each item runs
//! single-threaded and deterministically, so results do not depend on `jobs`; they are
//! returned in item order, never in finish order.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Run `f` over `items` on up to `jobs` threads (at least one); results in item order.
pub fn map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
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
                    let r = f(&items[k]);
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

#[cfg(test)]
mod tests {
    #[test]
    fn results_keep_item_order_whatever_the_jobs() {
        let items: Vec<u64> = (0..50).collect();
        for jobs in [1, 2, 7] {
            let r = super::map(&items, jobs, |x| x * x);
            assert_eq!(r, items.iter().map(|x| x * x).collect::<Vec<_>>());
        }
    }
}
