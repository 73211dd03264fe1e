//! The deterministic simulation runner: scenario in, columnar trace out.

use crate::control_loop::{ControlLoop, CycleRecord};
use crate::feedforward::FeedForward;
use crate::hw::Stage as _;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim_stage::SimStage;
use crate::timelaw::ReferencePlan;

/// A run's samples, one entry per control period, in SI units (s, m, A, m/s).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time, s.
    pub t: Vec<f64>,
    /// Reference position X, m.
    pub xd: Vec<f64>,
    /// Reference position Y, m.
    pub yd: Vec<f64>,
    /// Measured position X, m.
    pub x: Vec<f64>,
    /// Measured position Y, m.
    pub y: Vec<f64>,
    /// Tracking error X = xd − x, m.
    pub ex: Vec<f64>,
    /// Tracking error Y, m.
    pub ey: Vec<f64>,
    /// Current command X, A.
    pub ux: Vec<f64>,
    /// Current command Y, A.
    pub uy: Vec<f64>,
    /// Equivalent / feed-forward term X, A.
    pub ux_eq: Vec<f64>,
    /// Switching term X, A.
    pub ux_sw: Vec<f64>,
    /// CMAC term X, A.
    pub ux_ad: Vec<f64>,
    /// Linear feedback term X, A.
    pub ux_fb: Vec<f64>,
    /// Equivalent / feed-forward term Y, A.
    pub uy_eq: Vec<f64>,
    /// Switching term Y, A.
    pub uy_sw: Vec<f64>,
    /// CMAC term Y, A.
    pub uy_ad: Vec<f64>,
    /// Linear feedback term Y, A.
    pub uy_fb: Vec<f64>,
    /// Sliding variable X, m/s.
    pub sx: Vec<f64>,
    /// Sliding variable Y, m/s.
    pub sy: Vec<f64>,
    /// Estimated velocity X, m/s.
    pub vx: Vec<f64>,
    /// Estimated velocity Y, m/s.
    pub vy: Vec<f64>,
    /// Curve parameter of the reference.
    pub param: Vec<f64>,
}

impl Trace {
    /// An empty trace with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        let mut t = Trace::default();
        for c in t.columns_mut() {
            c.reserve(n);
        }
        t
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Keep the first `n` samples.
    pub fn truncate(&mut self, n: usize) {
        for c in self.columns_mut() {
            c.truncate(n);
        }
    }

    /// Whether the trace has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Column names in CSV order; the first nine are `t,xd,yd,x,y,ex,ey,ux,uy`.
    pub const COLUMNS: [&'static str; 22] = [
        "t", "xd", "yd", "x", "y", "ex", "ey", "ux", "uy", "ux_eq", "ux_sw", "ux_ad", "ux_fb",
        "uy_eq", "uy_sw", "uy_ad", "uy_fb", "sx", "sy", "vx", "vy", "param",
    ];

    /// The columns in [`Trace::COLUMNS`] order.
    pub fn columns(&self) -> [&Vec<f64>; 22] {
        [
            &self.t,
            &self.xd,
            &self.yd,
            &self.x,
            &self.y,
            &self.ex,
            &self.ey,
            &self.ux,
            &self.uy,
            &self.ux_eq,
            &self.ux_sw,
            &self.ux_ad,
            &self.ux_fb,
            &self.uy_eq,
            &self.uy_sw,
            &self.uy_ad,
            &self.uy_fb,
            &self.sx,
            &self.sy,
            &self.vx,
            &self.vy,
            &self.param,
        ]
    }

    /// A trace from its columns in [`Trace::COLUMNS`] order (as [`Trace::columns`] gives
    /// them), for example after a trip through a Web Worker. All columns must have the same
    /// length and hold only finite numbers.
    pub fn from_columns(columns: Vec<Vec<f64>>) -> Result<Self, String> {
        if columns.len() != Self::COLUMNS.len() {
            return Err(format!(
                "a trace has {} columns, not {}",
                Self::COLUMNS.len(),
                columns.len()
            ));
        }
        let n = columns[0].len();
        let mut t = Trace::default();
        for ((slot, col), name) in t.columns_mut().into_iter().zip(columns).zip(Self::COLUMNS) {
            if col.len() != n {
                return Err(format!("column {name} has {} samples, not {n}", col.len()));
            }
            if col.iter().any(|v| !v.is_finite()) {
                return Err(format!("column {name} holds a non-finite value"));
            }
            *slot = col;
        }
        Ok(t)
    }

    fn columns_mut(&mut self) -> [&mut Vec<f64>; 22] {
        [
            &mut self.t,
            &mut self.xd,
            &mut self.yd,
            &mut self.x,
            &mut self.y,
            &mut self.ex,
            &mut self.ey,
            &mut self.ux,
            &mut self.uy,
            &mut self.ux_eq,
            &mut self.ux_sw,
            &mut self.ux_ad,
            &mut self.ux_fb,
            &mut self.uy_eq,
            &mut self.uy_sw,
            &mut self.uy_ad,
            &mut self.uy_fb,
            &mut self.sx,
            &mut self.sy,
            &mut self.vx,
            &mut self.vy,
            &mut self.param,
        ]
    }

    /// Append one control cycle.
    pub fn push(&mut self, r: &CycleRecord) {
        let row = Self::row_of(r);
        for (c, v) in self.columns_mut().into_iter().zip(row) {
            c.push(v);
        }
    }

    /// The row one control cycle adds, in [`Trace::COLUMNS`] order.
    pub fn row_of(r: &CycleRecord) -> [f64; 22] {
        let [ox, oy] = &r.output;
        [
            r.t,
            r.reference.pos[0],
            r.reference.pos[1],
            r.feedback.pos[0],
            r.feedback.pos[1],
            r.reference.pos[0] - r.feedback.pos[0],
            r.reference.pos[1] - r.feedback.pos[1],
            r.command.current[0],
            r.command.current[1],
            ox.equivalent,
            ox.switching,
            ox.adaptive,
            ox.feedback,
            oy.equivalent,
            oy.switching,
            oy.adaptive,
            oy.feedback,
            ox.s,
            oy.s,
            r.velocity[0],
            r.velocity[1],
            r.param,
        ]
    }

    /// Parse a trace from CSV text with a header row naming at least the first nine
    /// columns (extra or missing optional columns are tolerated). Used to import run logs.
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<&str> = lines
            .next()
            .ok_or("empty CSV")?
            .split(',')
            .map(str::trim)
            .collect();
        let index: Vec<Option<usize>> = Self::COLUMNS
            .iter()
            .map(|c| header.iter().position(|h| h == c))
            .collect();
        if let Some(missing) = Self::COLUMNS[..9]
            .iter()
            .zip(&index)
            .find(|(_, i)| i.is_none())
        {
            return Err(format!("CSV header lacks the column {:?}", missing.0));
        }
        let mut t = Trace::default();
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            for ((col, idx), name) in t.columns_mut().into_iter().zip(&index).zip(Self::COLUMNS) {
                let v = match idx {
                    Some(i) => {
                        let cell = cells
                            .get(*i)
                            .ok_or_else(|| format!("row {}: too few cells", n + 2))?;
                        cell.parse::<f64>()
                            .map_err(|_| format!("row {}: {cell:?} is not a number", n + 2))?
                    }
                    None => 0.0,
                };
                if !v.is_finite() {
                    return Err(format!("row {}: column {name:?}: non-finite value", n + 2));
                }
                col.push(v);
            }
        }
        Ok(t)
    }
}

/// A simulation in progress.
#[derive(Debug, Clone)]
pub struct Simulation {
    stage: SimStage,
    control: ControlLoop,
    steps: usize,
}

impl Simulation {
    /// Validate `scenario` and set up its run; the stage starts at rest on the reference.
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        let control = ControlLoop::new(scenario)?;
        let stage = stage_at_start(scenario, control.plan());
        Ok(Simulation {
            stage,
            control,
            steps: scenario.steps(),
        })
    }

    /// Add the learned feed-forward `ff` to every command ([`crate::ilc`]).
    pub fn with_feedforward(mut self, ff: FeedForward) -> Self {
        self.control.set_feedforward(ff);
        self
    }

    /// One control period.
    pub fn step(&mut self) -> CycleRecord {
        let fb = self.stage.read_feedback().unwrap_or_default();
        let rec = self.control.compute(fb);
        // The simulated stage only errs on a non-finite command, which it already turned
        // into a latched zero-force stop; the record keeps what the controller asked for.
        let _ = self.stage.write_command(&rec.command);
        rec
    }

    /// Run to the end and return the trace.
    pub fn run(mut self) -> Trace {
        let mut trace = Trace::with_capacity(self.steps);
        for _ in 0..self.steps {
            let rec = self.step();
            trace.push(&rec);
        }
        trace
    }

    /// This simulation's state with the reference plan of `other` (see [`crate::resume`]:
    /// valid when both come from scenarios that differ only in the reference, and the
    /// references agree on every period this one has run).
    pub(crate) fn with_plan_of(mut self, other: Simulation) -> Self {
        self.control.set_plan(other.control.into_plan());
        self.steps = other.steps;
        self
    }

    /// The simulated stage.
    pub fn stage(&self) -> &SimStage {
        &self.stage
    }

    /// The control loop.
    pub fn control(&self) -> &ControlLoop {
        &self.control
    }
}

/// The simulated stage of `scenario`, at rest at the start of `plan` (its reference).
pub fn stage_at_start(scenario: &Scenario, plan: &ReferencePlan) -> SimStage {
    let start = plan.sample(0.0).pos;
    stage_at(scenario, [start[0], start[1]])
}

/// The simulated stage of `scenario` (its true plant: the nominal one with the mismatch
/// applied, its disturbances, encoder, integrator and loop delay), at rest at `pos`, m.
pub fn stage_at(scenario: &Scenario, pos: [f64; 2]) -> SimStage {
    SimStage::new(
        &scenario.plant,
        scenario.disturbance,
        scenario.sensing,
        scenario.control_period,
        scenario.substep,
        scenario.seed,
        pos,
    )
    .with_integrator(scenario.integrator)
    .with_loop_delay(scenario.loop_delay)
}

/// The simulated stage of `scenario` at rest at the start of its reference, as
/// [`Simulation::new`] starts it (validates the scenario).
pub fn simulated_stage(scenario: &Scenario) -> Result<SimStage, ScenarioError> {
    Ok(stage_at_start(scenario, ControlLoop::new(scenario)?.plan()))
}

/// Validate and run `scenario`.
pub fn run(scenario: &Scenario) -> Result<Trace, ScenarioError> {
    Ok(Simulation::new(scenario)?.run())
}
