//! A feed-forward current added to a controller's command period by period: what
//! iterative learning control ([`crate::ilc`]) learns, and what the control loop adds.

use serde::{Deserialize, Serialize};

/// A learned feed-forward: one current per control period and axis, A (X first). Periods
/// past its end get none.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FeedForward {
    /// Per axis, one value per control period, A.
    pub u: [Vec<f64>; 2],
}

impl FeedForward {
    /// No feed-forward over `n` periods.
    pub fn zeros(n: usize) -> Self {
        FeedForward {
            u: [vec![0.0; n], vec![0.0; n]],
        }
    }

    /// The feed-forward of `axis` at period `k` (0 past the end).
    pub fn at(&self, axis: usize, k: usize) -> f64 {
        self.u[axis].get(k).copied().unwrap_or(0.0)
    }

    /// Largest |u_ff| over both axes, A.
    pub fn peak(&self) -> f64 {
        self.u
            .iter()
            .flatten()
            .fold(0.0, |m: f64, v| m.max(v.abs()))
    }
}
