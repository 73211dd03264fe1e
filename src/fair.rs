//! The "Fair comparison" of the Tune tab, pure and browser-free: [`FairDriver`] runs the
//! core's [`FairRun`] (the steps of `xytune reproduce --fair`) over evaluations that come
//! back from the tuning pool in any order, and tells each batch whole, in job order, so
//! the table does not depend on how many workers there are.

use xytune_core::scenario::Scenario;
use xytune_core::tune::fair::{FairRun, FairSpec, FairTable, Job, Phase, Row};
use xytune_core::tune::{Evaluation, Progress, TuneSpec};

/// What the driver wants after an evaluation came back.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Keep waiting for the evaluations out.
    Wait,
    /// Evaluate these (the next batch: a generation, or the scoring of every row), under
    /// [`FairDriver::spec`], which may have changed.
    Evaluate(Vec<Job>),
    /// The table is ready.
    Done,
}

/// A fair comparison in progress.
#[derive(Debug, Clone)]
pub struct FairDriver {
    run: FairRun,
    told: Vec<Option<Evaluation>>,
}

impl FairDriver {
    /// Start the fair comparison of `base`: the driver and the first batch.
    pub fn start(spec: FairSpec, base: &Scenario) -> Result<(Self, Vec<Job>), String> {
        let run = FairRun::new(spec, base).map_err(|e| e.to_string())?;
        let mut d = FairDriver {
            run,
            told: Vec::new(),
        };
        let jobs = d.ask();
        Ok((d, jobs))
    }

    fn ask(&mut self) -> Vec<Job> {
        let jobs = self.run.ask();
        self.told = vec![None; jobs.len()];
        jobs
    }

    /// The spec of the batch out.
    pub fn spec(&self) -> &TuneSpec {
        self.run.spec()
    }

    /// Job `index` of the batch out gave `e` (in any order).
    pub fn record(&mut self, index: usize, e: Evaluation) -> Result<Next, String> {
        let slot = self
            .told
            .get_mut(index)
            .ok_or_else(|| format!("evaluation {index} is not of the batch out"))?;
        *slot = Some(e);
        if !self.told.iter().all(Option::is_some) {
            return Ok(Next::Wait);
        }
        let batch: Vec<Evaluation> = self.told.drain(..).flatten().collect();
        self.run.tell(&batch).map_err(|e| e.to_string())?;
        if self.run.is_done() {
            return Ok(Next::Done);
        }
        Ok(Next::Evaluate(self.ask()))
    }

    /// Where it is.
    pub fn phase(&self) -> Phase {
        self.run.phase()
    }

    /// Evaluations told, and in all.
    pub fn evaluations(&self) -> (usize, usize) {
        self.run.evaluations()
    }

    /// The best-so-far history of the contender being tuned.
    pub fn history(&self) -> &[Progress] {
        self.run.tuner().map_or(&[], |t| t.history())
    }

    /// The rows tuned so far.
    pub fn rows(&self) -> &[Row] {
        self.run.rows()
    }

    /// The table, once done.
    pub fn outcome(&self) -> Option<FairTable> {
        self.run.outcome()
    }
}

/// The name of a fair-comparison row's scenario: `base` with the row's label, within the
/// 200 characters a scenario name may have.
pub fn fair_name(base: &str, label: &str) -> String {
    let suffix = format!(" — {label}, fair tune");
    let mut head = base.to_string();
    while head.len() + suffix.len() > 200 {
        head.pop();
    }
    format!("{head}{suffix}")
}

/// What the progress line says the run is doing.
pub fn phase_text(phase: Phase) -> String {
    use xytune_core::tune::fair::Contender;
    match phase {
        Phase::Tune(c) => {
            let k = Contender::ALL.iter().position(|&x| x == c).unwrap_or(0) + 1;
            format!("tuning {} ({k} of {})", c.label(), Contender::ALL.len())
        }
        Phase::Score => "scoring every controller on the four contours".into(),
        Phase::Done => "done".into(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use xytune_core::presets;
    use xytune_core::tune::evaluate;

    fn base() -> Scenario {
        let mut s = presets::reproduction();
        s.duration = 0.03;
        s
    }

    /// Run to the end, each batch's evaluations handed back in the order `order` makes of
    /// the job indices.
    fn finish(order: fn(&mut Vec<usize>)) -> FairTable {
        let spec = FairSpec {
            budget: 3,
            ..FairSpec::default()
        };
        let (mut d, mut jobs) = FairDriver::start(spec, &base()).unwrap();
        loop {
            let evals: Vec<Evaluation> = jobs
                .iter()
                .map(|j| evaluate(d.spec(), &j.scenario))
                .collect();
            let mut idx: Vec<usize> = (0..jobs.len()).collect();
            order(&mut idx);
            let mut next = Next::Wait;
            for i in idx {
                assert_eq!(next, Next::Wait);
                next = d.record(i, evals[i].clone()).unwrap();
            }
            match next {
                Next::Evaluate(j) => jobs = j,
                Next::Done => return d.outcome().unwrap(),
                Next::Wait => panic!("a whole batch back and still waiting"),
            }
        }
    }

    #[test]
    fn the_order_evaluations_come_back_in_does_not_change_the_table() {
        let a = finish(|_| {});
        let b = finish(|v| v.reverse());
        assert_eq!(a, b);
        assert_eq!(a.rows.len(), 5);
    }

    #[test]
    fn the_table_is_the_core_runs_own() {
        let spec = FairSpec {
            budget: 3,
            ..FairSpec::default()
        };
        let mut run = FairRun::new(spec, &base()).unwrap();
        while !run.is_done() {
            let jobs = run.ask();
            let e: Vec<_> = jobs
                .iter()
                .map(|j| evaluate(run.spec(), &j.scenario))
                .collect();
            run.tell(&e).unwrap();
        }
        assert_eq!(run.outcome().unwrap(), finish(|_| {}));
    }

    #[test]
    fn a_result_that_is_not_of_the_batch_is_an_error() {
        let spec = FairSpec {
            budget: 3,
            ..FairSpec::default()
        };
        let (mut d, jobs) = FairDriver::start(spec, &base()).unwrap();
        let e = evaluate(d.spec(), &jobs[0].scenario);
        assert!(d.record(jobs.len() + 3, e).is_err());
    }

    #[test]
    fn a_base_without_a_boundary_layer_is_refused_with_the_path() {
        let mut s = base();
        s.gains.cmac.switching = xytune_core::control::Switching::Sign;
        let err = FairDriver::start(FairSpec::default(), &s).unwrap_err();
        assert!(err.contains("gains.cmac.switching.phi"), "{err}");
    }

    #[test]
    fn a_row_is_named_for_its_controller_and_fits_the_name_limit() {
        assert_eq!(fair_name("circle", "PID+FF"), "circle — PID+FF, fair tune");
        let long = fair_name(&"é".repeat(150), "DFCMACSMC, association as written");
        assert!(long.len() <= 200, "{}", long.len());
        assert!(long.ends_with("association as written, fair tune"));
        let mut s = base();
        s.name = long;
        s.validate().unwrap();
    }

    #[test]
    fn phases_read_as_words() {
        use xytune_core::tune::fair::Contender;
        assert_eq!(
            phase_text(Phase::Tune(Contender::Dfcmacsmc)),
            "tuning DFCMACSMC (2 of 4)"
        );
    }
}
