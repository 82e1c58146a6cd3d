//! The order in which a sweep's workers take their work: the granular beds first, then the
//! runs, longest expected first, each worker taking the next one it can start from one
//! shared queue.
//!
//! A granular replay can start only once its bed has settled. A worker that finds nothing
//! it can start (every task left waits for a bed still settling) does not sit idle: it
//! helps with the bed's parallel loops (`rayon::yield_now`). So while a bed settles the
//! other core runs rigid runs, and the long replays start as soon as their bed is ready.
//! When the sweep has runs that need no bed, each bed settles on a thread of its own
//! instead (`run_sweep`), and a worker that runs out of them before the bed has settled
//! waits.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// One unit of a sweep's work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Settle (or load) granular bed `k`.
    Bed(usize),
    /// Run `k` of the pending runs.
    Run(usize),
}

/// What a worker gets from the queue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// Do this.
    Task(Task),
    /// Everything left waits for a bed that is settling: help, then ask again.
    Wait,
    /// Nothing is left (or the sweep is stopping).
    Done,
}

/// The shared queue of one sweep.
pub struct WorkQueue {
    /// Tasks not yet taken, in the order they should start.
    waiting: Mutex<Vec<Task>>,
    /// Per run, the bed it needs (`None`: no bed).
    bed_of_run: Vec<Option<usize>>,
    /// Per bed, whether it has settled.
    bed_ready: Vec<AtomicBool>,
    /// Set when a task failed in a way that stops the sweep.
    stopping: AtomicBool,
}

impl WorkQueue {
    /// A queue of `beds` beds and of the runs whose needs are `bed_of_run`, the runs taken
    /// in the order `run_order` (indices into `bed_of_run`).
    pub fn new(beds: usize, bed_of_run: Vec<Option<usize>>, run_order: &[usize]) -> Self {
        let waiting = (0..beds)
            .map(Task::Bed)
            .chain(run_order.iter().map(|&k| Task::Run(k)))
            .collect();
        Self {
            waiting: Mutex::new(waiting),
            bed_of_run,
            bed_ready: (0..beds).map(|_| AtomicBool::new(false)).collect(),
            stopping: AtomicBool::new(false),
        }
    }

    /// The first waiting task that can start now.
    pub fn next(&self) -> Next {
        if self.stopping.load(Ordering::Acquire) {
            return Next::Done;
        }
        let Ok(mut waiting) = self.waiting.lock() else {
            return Next::Done;
        };
        if waiting.is_empty() {
            return Next::Done;
        }
        let startable = waiting.iter().position(|task| match *task {
            Task::Bed(_) => true,
            Task::Run(k) => {
                self.bed_of_run[k].is_none_or(|bed| self.bed_ready[bed].load(Ordering::Acquire))
            }
        });
        match startable {
            Some(at) => Next::Task(waiting.remove(at)),
            None => Next::Wait,
        }
    }

    /// Bed `k` has settled: its runs may start.
    pub fn bed_done(&self, k: usize) {
        self.bed_ready[k].store(true, Ordering::Release);
    }

    /// Stops handing out tasks (a bed could not be made: the sweep ends with its error).
    pub fn stop(&self) {
        self.stopping.store(true, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn take(queue: &WorkQueue) -> Next {
        queue.next()
    }

    #[test]
    fn beds_come_first_and_a_replay_waits_for_its_own_bed_only() {
        // Runs 0 and 2 need beds 0 and 1; run 1 needs none. Run order: 2, 0, 1.
        let queue = WorkQueue::new(2, vec![Some(0), None, Some(1)], &[2, 0, 1]);
        assert_eq!(take(&queue), Next::Task(Task::Bed(0)));
        assert_eq!(take(&queue), Next::Task(Task::Bed(1)));
        // Both beds settling: the run without a bed goes ahead of the two replays.
        assert_eq!(take(&queue), Next::Task(Task::Run(1)));
        assert_eq!(take(&queue), Next::Wait);
        queue.bed_done(0);
        assert_eq!(take(&queue), Next::Task(Task::Run(0)));
        assert_eq!(take(&queue), Next::Wait);
        queue.bed_done(1);
        assert_eq!(take(&queue), Next::Task(Task::Run(2)));
        assert_eq!(take(&queue), Next::Done);
    }

    #[test]
    fn a_stopped_queue_hands_out_nothing() {
        let queue = WorkQueue::new(1, vec![None, Some(0)], &[0, 1]);
        assert_eq!(take(&queue), Next::Task(Task::Bed(0)));
        queue.stop();
        assert_eq!(take(&queue), Next::Done);
    }
}
