//! The run-coalescing queue: one run at a time; edits made while a run is on are coalesced
//! into one next run, of the newest scenario only. Pure bookkeeping (no signals, no
//! browser), so it is tested natively; [`crate::state::AppState`] drives it.
//!
//! Every run asked for has a generation, counting up. A run shown before its scores have
//! come is "unscored": the page stays busy until they come or a newer run is shown.

/// What to do once a run has been shown.
#[derive(Debug, Clone, PartialEq)]
pub enum AfterRun<S> {
    /// Start the run waiting: generation and scenario.
    Send(u64, S),
    /// Nothing is on and the run shown is scored: the page is idle.
    Idle,
    /// Nothing is on; the page is idle once the run shown is scored.
    AwaitScores,
}

/// What the arrival of a run's scores means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScoresArrived {
    /// Whether they are the scores of the run shown (not of one replaced since).
    pub shown: bool,
    /// Whether the page is idle now: they are the shown run's and no run is on.
    pub idle: bool,
}

/// The runs of the scenario: the newest asked for, whether one is on, and the one waiting.
#[derive(Debug, Clone, PartialEq)]
pub struct RunQueue<S> {
    latest: u64,
    in_flight: bool,
    waiting: Option<(u64, S)>,
    /// The generation of the run shown while its scores are still to come.
    unscored: Option<u64>,
}

impl<S> Default for RunQueue<S> {
    fn default() -> Self {
        RunQueue {
            latest: 0,
            in_flight: false,
            waiting: None,
            unscored: None,
        }
    }
}

impl<S> RunQueue<S> {
    /// The generation for the next run to ask for.
    pub fn next_generation(&self) -> u64 {
        self.latest + 1
    }

    /// The newest generation asked for.
    pub fn latest(&self) -> u64 {
        self.latest
    }

    /// Whether a run is on.
    pub fn in_flight(&self) -> bool {
        self.in_flight
    }

    /// Ask for run `generation` of `s`. Returns it back when it is to be started now (no
    /// run is on; it is on from now); else it waits for the one on, replacing any run
    /// that was waiting (only the newest scenario matters).
    pub fn request(&mut self, generation: u64, s: S) -> Option<(u64, S)> {
        self.latest = generation;
        if self.in_flight {
            self.waiting = Some((generation, s));
            None
        } else {
            self.in_flight = true;
            Some((generation, s))
        }
    }

    /// Run `generation` has come (`scored`: with its scores already, or failed) and is
    /// shown. The run waiting, if any, is on from now.
    pub fn finish_run(&mut self, generation: u64, scored: bool) -> AfterRun<S> {
        self.unscored = (!scored).then_some(generation);
        match self.waiting.take() {
            Some((g, s)) => {
                self.in_flight = true;
                AfterRun::Send(g, s)
            }
            None => {
                self.in_flight = false;
                if scored {
                    AfterRun::Idle
                } else {
                    AfterRun::AwaitScores
                }
            }
        }
    }

    /// The scores of run `generation` have come (or could not be read).
    pub fn finish_scores(&mut self, generation: u64) -> ScoresArrived {
        let shown = self.unscored == Some(generation);
        if shown {
            self.unscored = None;
        }
        ScoresArrived {
            shown,
            idle: shown && !self.in_flight,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_with_none_on_starts_at_once() {
        let mut q = RunQueue::default();
        assert_eq!(q.next_generation(), 1);
        assert_eq!(q.request(1, "a"), Some((1, "a")));
        assert!(q.in_flight());
        assert_eq!(q.latest(), 1);
        assert_eq!(q.next_generation(), 2);
    }

    #[test]
    fn edits_during_a_run_coalesce_into_one_run_of_the_newest() {
        let mut q = RunQueue::default();
        assert_eq!(q.request(1, "a"), Some((1, "a")));
        assert_eq!(q.request(2, "b"), None);
        assert_eq!(q.request(3, "c"), None);
        assert_eq!(q.request(4, "d"), None);
        assert_eq!(q.latest(), 4);
        // The first run is shown; only the newest of the three edits runs next.
        assert_eq!(q.finish_run(1, true), AfterRun::Send(4, "d"));
        assert!(q.in_flight());
        assert_eq!(q.finish_run(4, true), AfterRun::Idle);
        assert!(!q.in_flight());
        // A new edit starts at once again.
        assert_eq!(q.request(5, "e"), Some((5, "e")));
    }

    #[test]
    fn a_run_shown_before_its_scores_keeps_the_page_busy_until_they_come() {
        let mut q = RunQueue::default();
        q.request(1, "a");
        assert_eq!(q.finish_run(1, false), AfterRun::AwaitScores);
        assert!(!q.in_flight());
        assert_eq!(
            q.finish_scores(1),
            ScoresArrived {
                shown: true,
                idle: true
            }
        );
        // Twice is once.
        assert_eq!(
            q.finish_scores(1),
            ScoresArrived {
                shown: false,
                idle: false
            }
        );
    }

    #[test]
    fn scores_of_a_run_while_the_next_is_on_do_not_idle() {
        let mut q = RunQueue::default();
        q.request(1, "a");
        q.request(2, "b");
        assert_eq!(q.finish_run(1, false), AfterRun::Send(2, "b"));
        assert_eq!(
            q.finish_scores(1),
            ScoresArrived {
                shown: true,
                idle: false
            }
        );
        assert_eq!(q.finish_run(2, false), AfterRun::AwaitScores);
        assert_eq!(
            q.finish_scores(2),
            ScoresArrived {
                shown: true,
                idle: true
            }
        );
    }

    #[test]
    fn scores_of_a_replaced_run_are_not_the_shown_ones() {
        let mut q = RunQueue::default();
        q.request(1, "a");
        assert_eq!(q.finish_run(1, false), AfterRun::AwaitScores);
        q.request(2, "b");
        // Run 2 replaces run 1 before run 1's scores come.
        assert_eq!(q.finish_run(2, false), AfterRun::AwaitScores);
        assert_eq!(
            q.finish_scores(1),
            ScoresArrived {
                shown: false,
                idle: false
            }
        );
        assert_eq!(
            q.finish_scores(2),
            ScoresArrived {
                shown: true,
                idle: true
            }
        );
    }

    #[test]
    fn a_run_scored_or_failed_on_arrival_idles_at_once() {
        let mut q = RunQueue::default();
        q.request(1, "a");
        assert_eq!(q.finish_run(1, true), AfterRun::Idle);
        assert_eq!(
            q.finish_scores(1),
            ScoresArrived {
                shown: false,
                idle: false
            }
        );
    }
}
