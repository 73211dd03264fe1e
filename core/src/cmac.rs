//! Cerebellar model articulation controllers (CMAC) as function approximators.
//!
//! "CMAC" here is the cerebellar network of Albus, not a cipher. Both networks share one
//! layered structure (paper eq. 5–12, Fig. 3–4): each of the two inputs is quantised into
//! `blocks` blocks; `layers` layers each shift the quantisation by `1/layers` of a block; a
//! state activates one block per input in each layer, and their pair is that layer's active
//! hypercube. The networks differ only in the receptive-field basis:
//!
//! * [`Basis::Binary`]: the conventional CMAC, association value 1 for each active
//!   hypercube (eq. 6–8);
//! * [`Basis::Gaussian`]: the fuzzy CMAC, each hypercube's strength is the product of the
//!   Gaussian memberships `exp(−(z − m)²/σ²)` of its blocks (eq. 10–12), `ξ = a ⊙ b`, where
//!   the association `a` covers the state's block and its neighbours (the Gaussians
//!   overlap), so the output is a smooth function of the input.
//!
//! Means and widths are in block units: `m = 0.5` centres each Gaussian in its block and
//! `σ = 1` makes it one block wide, which is how this crate reads the paper's m = 0.5, σ = 1.
//! The networks know nothing of sliding mode: they give `ξ`, predict `y = ξᵀθ` and apply
//! an update `θ += gain·ξ`.

use serde::{Deserialize, Serialize};

/// Which receptive-field basis a network uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// Conventional binary CMAC: active hypercubes have association 1.
    Binary,
    /// Fuzzy CMAC: active hypercubes have Gaussian strength.
    Gaussian,
}

/// Structure of a two-input CMAC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CmacLayout {
    /// Number of layers (each shifted by 1/layers of a block), 1..=16.
    pub layers: usize,
    /// Blocks per input per layer, 2..=64. The scaled input range [−1, 1] spans them.
    pub blocks: usize,
    /// Gaussian centre inside its block, in block units (paper m = 0.5).
    pub mean: f64,
    /// Gaussian width, in block units (paper σ = 1).
    pub sigma: f64,
}

impl Default for CmacLayout {
    fn default() -> Self {
        CmacLayout {
            layers: 4,
            blocks: 9,
            mean: 0.5,
            sigma: 1.0,
        }
    }
}

/// Largest number of layers accepted.
pub const MAX_LAYERS: usize = 16;
/// How many neighbouring blocks on each side a Gaussian receptive field reaches.
pub const GAUSSIAN_REACH: usize = 2;

/// Largest number of blocks per input accepted.
pub const MAX_BLOCKS: usize = 64;

/// A two-input, one-output CMAC with either basis.
#[derive(Debug, Clone)]
pub struct Cmac {
    layout: CmacLayout,
    basis: Basis,
    weights: Vec<f64>,
    /// The active hypercube of each layer for the last input, and its strength.
    active: Vec<(usize, f64)>,
}

impl Cmac {
    /// A network with all weights zero. Layout values are clamped into their valid ranges
    /// (validation with field-naming errors happens in the scenario loader).
    pub fn new(layout: CmacLayout, basis: Basis) -> Self {
        let layout = CmacLayout {
            layers: layout.layers.clamp(1, MAX_LAYERS),
            blocks: layout.blocks.clamp(2, MAX_BLOCKS),
            ..layout
        };
        // One extra block per input so that shifted layers still cover the whole range.
        let per_layer = (layout.blocks + 1) * (layout.blocks + 1);
        Cmac {
            layout,
            basis,
            weights: vec![0.0; per_layer * layout.layers],
            active: Vec::with_capacity(layout.layers),
        }
    }

    /// The network's layout.
    pub fn layout(&self) -> &CmacLayout {
        &self.layout
    }

    /// The basis in use.
    pub fn basis(&self) -> Basis {
        self.basis
    }

    /// The weight memory θ.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Zero all weights.
    pub fn reset(&mut self) {
        self.weights.iter_mut().for_each(|w| *w = 0.0);
        self.active.clear();
    }

    /// Compute the association/strength vector ξ for scaled inputs `z` (each nominally in
    /// [−1, 1]; values beyond are clamped to the edge blocks) and remember it for
    /// [`Cmac::adapt`]. Returns the prediction ξᵀθ.
    ///
    /// Layer `l` of `L` is shifted by `(l + ½)/L` of a block, so that no layer has a block
    /// boundary exactly at the origin (where a tracking controller spends its time).
    /// Binary basis: the one hypercube containing the state in each layer, strength 1.
    /// Gaussian basis: in each layer, the hypercube containing the state and its
    /// neighbours up to [`GAUSSIAN_REACH`] blocks away in each input (beyond which a
    /// σ = 1 Gaussian is below 0.2 %), each with the product of its Gaussian memberships —
    /// overlapping receptive fields, so the output is smooth in the input.
    pub fn predict(&mut self, z: [f64; 2]) -> f64 {
        self.associate(z);
        self.output()
    }

    /// Compute and remember ξ for scaled inputs `z` without forming the output (see
    /// [`Cmac::predict`]).
    pub fn associate(&mut self, z: [f64; 2]) {
        let n = self.layout.blocks;
        let side = n + 1;
        let per_layer = side * side;
        let l = self.layout.layers;
        self.active.clear();
        for layer in 0..l {
            let shift = (layer as f64 + 0.5) / l as f64;
            let base = layer * per_layer;
            // Position in block units of each input, and its block.
            let q = z.map(|zi| ((zi.clamp(-1.0, 1.0) + 1.0) * 0.5) * n as f64 + shift);
            let b = q.map(|qi| (qi.floor().max(0.0) as usize).min(n));
            match self.basis {
                Basis::Binary => self.active.push((base + b[0] * side + b[1], 1.0)),
                Basis::Gaussian => {
                    // Memberships of each input's neighbouring blocks, then their products.
                    let mut member = [[0.0; 2 * GAUSSIAN_REACH + 1]; 2];
                    let mut first = [0usize; 2];
                    let mut count = [0usize; 2];
                    for i in 0..2 {
                        first[i] = b[i].saturating_sub(GAUSSIAN_REACH);
                        let last = (b[i] + GAUSSIAN_REACH).min(n);
                        count[i] = last - first[i] + 1;
                        let a = 1.0 / self.layout.sigma;
                        let d0 = (q[i] - (first[i] as f64 + self.layout.mean)) * a;
                        if a <= 2.0 {
                            // exp(−d²) for d = d0, d0 − a, d0 − 2a, …: each is the previous
                            // times exp(2a·d − a²), a ratio that shrinks by exp(−2a²) per
                            // step — two exponentials per input instead of five.
                            let mut m = libm::exp(-d0 * d0);
                            let mut ratio = libm::exp(2.0 * a * d0 - a * a);
                            let shrink = libm::exp(-2.0 * a * a);
                            for slot in member[i][..count[i]].iter_mut() {
                                *slot = m;
                                m *= ratio;
                                ratio *= shrink;
                            }
                        } else {
                            for (k, slot) in member[i][..count[i]].iter_mut().enumerate() {
                                let d = d0 - k as f64 * a;
                                *slot = libm::exp(-d * d);
                            }
                        }
                    }
                    for (k0, m0) in member[0][..count[0]].iter().enumerate() {
                        let row = base + (first[0] + k0) * side + first[1];
                        for (k1, m1) in member[1][..count[1]].iter().enumerate() {
                            self.active.push((row + k1, m0 * m1));
                        }
                    }
                }
            }
        }
    }

    /// ξᵀθ for the ξ of the last [`Cmac::predict`] with the current weights.
    pub fn output(&self) -> f64 {
        self.active.iter().map(|&(k, s)| s * self.weights[k]).sum()
    }

    /// Number of active hypercubes (one per layer for the binary basis).
    pub fn active_count(&self) -> usize {
        self.active.len()
    }

    /// Σξ² of the last prediction (the effective adaptation gain factor).
    pub fn strength_sq(&self) -> f64 {
        self.active.iter().map(|(_, s)| s * s).sum()
    }

    /// θ ← θ + `gain`·ξ for the ξ of the last [`Cmac::predict`], then keep each weight
    /// within ±`bound` (projection; `f64::INFINITY` disables it) and shrink all active
    /// weights by the σ-modification `leak` (fraction per update, 0 disables it).
    pub fn adapt(&mut self, gain: f64, bound: f64, leak: f64) {
        if !gain.is_finite() {
            return;
        }
        for &(k, s) in &self.active {
            let w = &mut self.weights[k];
            *w = ((*w * (1.0 - leak)) + gain * s).clamp(-bound, bound);
        }
    }

    /// [`Cmac::adapt`] and [`Cmac::output`] in one pass over the active hypercubes.
    pub fn adapt_and_output(&mut self, gain: f64, bound: f64, leak: f64) -> f64 {
        if !gain.is_finite() {
            return self.output();
        }
        let keep = 1.0 - leak;
        let mut y = 0.0;
        for &(k, s) in &self.active {
            let w = &mut self.weights[k];
            *w = (*w * keep + gain * s).clamp(-bound, bound);
            y += s * *w;
        }
        y
    }

    /// Classic supervised CMAC training (paper eq. 9): move the output towards `target`
    /// with learning rate `alpha`, spread over the active hypercubes.
    pub fn train(&mut self, z: [f64; 2], target: f64, alpha: f64) {
        let y = self.predict(z);
        let norm = self.strength_sq().max(1e-12);
        self.adapt(alpha * (target - y) / norm, f64::INFINITY, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_hypercube_per_layer_binary_a_neighbourhood_gaussian() {
        let mut c = Cmac::new(CmacLayout::default(), Basis::Binary);
        c.predict([0.3, -0.7]);
        assert_eq!(c.active_count(), 4);
        let mut g = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        g.predict([0.0, 0.0]);
        let side = 2 * GAUSSIAN_REACH + 1;
        assert_eq!(g.active_count(), 4 * side * side);
    }

    #[test]
    fn gaussian_output_is_smooth_binary_is_not() {
        // Train both on a step-free target, then scan across a block boundary: the binary
        // output jumps, the Gaussian one moves by much less.
        let mut jumps = [0.0f64; 2];
        for (n, basis) in [Basis::Binary, Basis::Gaussian].into_iter().enumerate() {
            let mut c = Cmac::new(CmacLayout::default(), basis);
            for k in 0..2000 {
                let z = [((k * 37) % 200) as f64 / 100.0 - 1.0, 0.0];
                c.train(z, z[0], 0.2);
            }
            let mut prev = c.predict([-0.5, 0.0]);
            for i in 1..=1000 {
                let y = c.predict([-0.5 + i as f64 * 1e-3, 0.0]);
                jumps[n] = jumps[n].max((y - prev).abs());
                prev = y;
            }
        }
        assert!(
            jumps[1] < 0.25 * jumps[0],
            "binary {} gaussian {}",
            jumps[0],
            jumps[1]
        );
    }

    #[test]
    fn binary_strengths_are_one_gaussian_in_range() {
        let mut b = Cmac::new(CmacLayout::default(), Basis::Binary);
        b.predict([0.1, 0.2]);
        assert_eq!(b.strength_sq(), 4.0);
        let mut g = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        g.predict([0.1, 0.2]);
        assert!(g.active.iter().all(|&(_, s)| s > 0.0 && s <= 1.0));
    }

    #[test]
    fn nearby_inputs_share_weights_generalisation() {
        let mut c = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        for _ in 0..200 {
            c.train([0.0, 0.0], 1.0, 0.5);
        }
        assert!((c.predict([0.0, 0.0]) - 1.0).abs() < 1e-6);
        let near = c.predict([0.05, 0.0]);
        let far = c.predict([0.9, -0.9]);
        assert!(near > 0.3, "near {near}");
        assert!(far.abs() < 0.05, "far {far}");
    }

    #[test]
    fn learns_a_smooth_function_by_eq9() {
        for basis in [Basis::Binary, Basis::Gaussian] {
            let layout = CmacLayout {
                layers: 8,
                blocks: 16,
                ..Default::default()
            };
            let mut c = Cmac::new(layout, basis);
            let f = |z: [f64; 2]| (z[0] * 2.0).sin() + 0.5 * z[1];
            let grid: Vec<[f64; 2]> = (0..21)
                .flat_map(|i| (0..21).map(move |j| [i as f64 / 10.0 - 1.0, j as f64 / 10.0 - 1.0]))
                .collect();
            for _ in 0..100 {
                for &z in &grid {
                    c.train(z, f(z), 0.3);
                }
            }
            let rms = (grid
                .iter()
                .map(|&z| (c.predict(z) - f(z)).powi(2))
                .sum::<f64>()
                / grid.len() as f64)
                .sqrt();
            assert!(rms < 0.08, "{basis:?} rms {rms}");
        }
    }

    #[test]
    fn projection_bounds_weights_and_nan_gain_is_ignored() {
        let mut c = Cmac::new(CmacLayout::default(), Basis::Binary);
        c.predict([0.0, 0.0]);
        c.adapt(10.0, 1.5, 0.0);
        assert!(c.weights().iter().all(|w| w.abs() <= 1.5));
        c.adapt(f64::NAN, 1.5, 0.0);
        assert!(c.weights().iter().all(|w| w.is_finite()));
    }

    #[test]
    fn recurrence_memberships_match_direct_exponentials() {
        // σ ≤ 0.5 blocks uses direct exponentials, wider fields the recurrence: both must
        // give the same ξ as exp(−d²) computed directly.
        for sigma in [0.6, 1.0, 2.5] {
            let layout = CmacLayout {
                sigma,
                ..CmacLayout::default()
            };
            let mut c = Cmac::new(layout, Basis::Gaussian);
            for z in [[0.0, 0.0], [0.37, -0.81], [-1.0, 1.0], [0.99, 0.01]] {
                c.associate(z);
                let n = layout.blocks;
                let side = n + 1;
                for &(k, s) in &c.active {
                    let layer = k / (side * side);
                    let (b0, b1) = ((k % (side * side)) / side, k % side);
                    let shift = (layer as f64 + 0.5) / layout.layers as f64;
                    let m = |zi: f64, b: usize| {
                        let q = (zi + 1.0) * 0.5 * n as f64 + shift;
                        let d = (q - (b as f64 + layout.mean)) / sigma;
                        (-d * d).exp()
                    };
                    let want = m(z[0], b0) * m(z[1], b1);
                    assert!(
                        (s - want).abs() < 1e-12 * want.max(1e-300) + 1e-15,
                        "{s} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn adapt_and_output_equals_adapt_then_output() {
        let mut a = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        let mut b = a.clone();
        for k in 0..50 {
            let z = [(k as f64 * 0.13).sin(), (k as f64 * 0.07).cos()];
            a.associate(z);
            b.associate(z);
            let ya = a.adapt_and_output(0.01 * k as f64, 1.0, 0.001);
            b.adapt(0.01 * k as f64, 1.0, 0.001);
            assert!((ya - b.output()).abs() < 1e-12);
        }
    }

    #[test]
    fn out_of_range_inputs_clamp_to_edge_blocks() {
        let mut c = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        let y = c.predict([1e9, -1e9]);
        assert!(y.is_finite());
        let mut b = Cmac::new(CmacLayout::default(), Basis::Binary);
        b.predict([f64::NAN, 0.0]);
        assert_eq!(b.active_count(), 4);
    }
}
