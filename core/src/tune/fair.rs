//! The fair comparison (issue #16, item 6): every contender is tuned by the same
//! optimiser with the same budget, seed, objective, training contours and plants, from the
//! same base scenario; the three CMAC contenders (conventional, DFCMACSMC, and DFCMACSMC
//! with the paper's association as written) over the identical free gains with identical
//! bounds (they read the same `gains.cmac`, so they also start from the same point). Then
//! each tuned scenario is scored on all four contours, those it was not trained on marked
//! held-out.
//!
//! The ablation contender answers "is it the basis or the gain?": the conventional CMAC
//! controller with *DFCMACSMC's tuned gains*, its learning rate r₁ scaled by the ratio of
//! the effective adaptation gains Σξ² of the two networks, so both adapt equally fast and
//! only the basis differs.
//!
//! `spec` holds the contenders and what their tunes share; [`FairRun`] runs the whole
//! comparison ask/tell, for the command line and the dashboard alike.

mod run;
mod spec;

pub use run::{
    adaptation_gain_ratio, contour_scores, scoring_spec, ContourScore, FairRun, FairTable,
    GainChange, Job, Phase, Row, ABLATION,
};
pub use spec::{ablation, Contender, FairSpec, CMAC_FREE, PID_FREE};
