//! Long independent cases run at once, each on its own thread.
//!
//! Why not `par_iter`: inside `regenerate`'s pool (one thread per job) the second case of a
//! `par_iter` waits in its thread's queue until a thread is free. Its own thread takes it only
//! after the first case, so the cases run one after the other. Worse, another job's thread can
//! steal it while that job waits on its own parallel assembly, and that job then stops until
//! the stolen case has finished. The first was seen with the two rolls of the steering test on
//! soil (an hour each): the second roll had not started after 13 min beside the traction test.
//! Each case here gets its own OS thread with a one-thread rayon pool, so its nested parallel
//! loops stay on that thread and it never takes another job's work. The operating system
//! shares the cores among the runnable threads.

use crate::error::{FeError, Result};

/// `f` applied to each item, every item on its own thread at once; the results in the items'
/// order. A thread that panics gives an error naming the item's index (no panic escapes).
pub fn each_on_its_own_thread<T, R, F>(items: &[T], f: F) -> Vec<Result<R>>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> Result<R> + Sync,
{
    std::thread::scope(|s| {
        let handles: Vec<_> = items
            .iter()
            .map(|item| {
                let f = &f;
                s.spawn(move || {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(1)
                        .build()
                        .map_err(|e| FeError::InvalidModel(format!("cannot start a thread pool: {e}")))?;
                    pool.install(|| f(item))
                })
            })
            .collect();
        handles
            .into_iter()
            .enumerate()
            .map(|(i, h)| {
                h.join()
                    .unwrap_or_else(|_| Err(FeError::InvalidModel(format!("case {i} of a concurrent run panicked"))))
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::{Duration, Instant};

    /// Inside a one-thread pool whose only thread runs the caller, three cases still run at
    /// once: each waits until all three have started. Run one after the other (as `par_iter`
    /// there does) the first would wait in vain and report it.
    #[test]
    fn cases_run_at_once_even_inside_a_busy_pool() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let n = 3;
        let started = AtomicUsize::new(0);
        let out = pool.install(|| {
            each_on_its_own_thread(&(0..n).collect::<Vec<_>>(), |&i| {
                started.fetch_add(1, Ordering::SeqCst);
                let t0 = Instant::now();
                while started.load(Ordering::SeqCst) < n {
                    if t0.elapsed() > Duration::from_secs(30) {
                        return Err(FeError::InvalidModel(format!(
                            "case {i}: the cases did not run at once"
                        )));
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                // each case's nested parallel loops see its own one-thread pool
                Ok((i, rayon::current_num_threads()))
            })
        });
        let out: Vec<(usize, usize)> = out.into_iter().collect::<Result<_>>().unwrap();
        assert_eq!(out, vec![(0, 1), (1, 1), (2, 1)]);
    }

    #[test]
    fn a_panicking_case_is_an_error_of_that_case() {
        let out = each_on_its_own_thread(&[1, 2], |&i| if i == 2 { panic!("boom") } else { Ok(i) });
        assert_eq!(out[0].as_ref().ok(), Some(&1));
        assert!(out[1].as_ref().unwrap_err().to_string().contains("case 1"));
    }
}
