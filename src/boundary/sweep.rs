//! Boundaries over a list of tasks (duty cycles, or duty cycles × friction cases), in parallel,
//! each handed to `on_done` as soon as it is computed (for streaming to disk and for a progress
//! bar); the results come back in the order of the list.
//!
//! **Load balance.** The tasks are taken from the list in its order by whichever worker is free
//! (a greedy queue on rayon's threads): a caller that lists the longest tasks first (the runs
//! with friction, three times longer) gets the longest-processing-time-first schedule, whose
//! finish is within 4/3 of the best possible. Each task is computed alone, so the results do not
//! depend on the thread count or on the schedule.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Run `task` for every entry of `items` on rayon's threads, taking them in list order as
/// workers come free; `on_done` sees each result as it finishes (from the worker thread, in
/// completion order). The results are in the order of `items`.
pub fn sweep_tasks<I, T, E, F, D>(items: &[I], task: F, on_done: D) -> Vec<Result<T, E>>
where
    I: Sync,
    T: Send,
    E: Send,
    F: Fn(&I) -> Result<T, E> + Sync,
    D: Fn(&Result<T, E>) + Sync,
{
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Result<T, E>>>> = items.iter().map(|_| Mutex::new(None)).collect();
    let workers = rayon::current_num_threads().clamp(1, items.len().max(1));
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let r = task(item);
                    on_done(&r);
                    *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every task ran (a panicking task ends the scope before this)")
        })
        .collect()
}

/// [`sweep_tasks`] over a list of duty cycles.
pub fn sweep_duty_cycles<T, E, F, D>(dcs: &[f64], boundary: F, on_done: D) -> Vec<Result<T, E>>
where
    T: Send,
    E: Send,
    F: Fn(f64) -> Result<T, E> + Sync,
    D: Fn(&Result<T, E>) + Sync,
{
    sweep_tasks(dcs, |&dc| boundary(dc), on_done)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_order_and_reports_every_result_once() {
        let seen = Mutex::new(Vec::new());
        let dcs: Vec<f64> = (0..20).map(|k| k as f64).collect();
        let out = sweep_duty_cycles(
            &dcs,
            |dc| {
                if dc == 7.0 {
                    Err("seven")
                } else {
                    Ok(2.0 * dc)
                }
            },
            |r| seen.lock().unwrap().push(*r),
        );
        assert_eq!(out.len(), 20);
        assert_eq!(out[3], Ok(6.0));
        assert_eq!(out[7], Err("seven"));
        assert_eq!(seen.lock().unwrap().len(), 20);
        assert!(sweep_duty_cycles(&[], Ok::<_, ()>, |_| {}).is_empty());
    }

    /// On one thread the queue takes the tasks in list order (the schedule a caller sets by
    /// ordering its list); on several every task still runs once.
    #[test]
    fn takes_the_tasks_in_list_order() {
        let order = Mutex::new(Vec::new());
        let items: Vec<usize> = (0..12).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let out = pool.install(|| {
            sweep_tasks(
                &items,
                |&i| {
                    order.lock().unwrap().push(i);
                    Ok::<_, ()>(i * i)
                },
                |_| {},
            )
        });
        assert_eq!(*order.lock().unwrap(), items);
        assert_eq!(out[11], Ok(121));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let out = pool.install(|| sweep_tasks(&items, |&i| Ok::<_, ()>(i + 1), |_| {}));
        assert_eq!(out, items.iter().map(|i| Ok(i + 1)).collect::<Vec<_>>());
    }
}
