//! Cerebellar model articulation controllers (CMAC) as function approximators.
//!
//! "CMAC" here is the cerebellar network of Albus, not a cipher. Both networks share one
//! layered structure (paper eq. 5–12, Fig. 3–4): each of the two inputs is quantised into
//! `blocks` blocks; `layers` layers each shift the quantisation by `1/layers` of a block; a
//! state lies in one block per input in each layer. The networks differ in two things, the
//! receptive-field basis *and* the association (which hypercubes are active):
//!
//! * [`Basis::Binary`]: the conventional CMAC. Each layer activates the one hypercube the
//!   state lies in, with association value 1 (eq. 6–8).
//! * [`Basis::Gaussian`]: the fuzzy CMAC. Each layer activates the state's hypercube *and*
//!   its neighbours, a 5 × 5 neighbourhood ([`GAUSSIAN_REACH`] = 2 blocks each side, cut at
//!   the grid's edges), each with the strength of the product of its blocks' Gaussian
//!   memberships `exp(−(z − m)²/σ²)` (eq. 10–12, `ξ = a ⊙ b`). The paper's eq. 12 weights
//!   only the binary network's one active cell per layer; the neighbourhood is this crate's
//!   departure, which makes the output smoother and raises the effective adaptation gain:
//!   at the origin, with the shipped layout (4 layers × 9 blocks, m = 0.5, σ = 1),
//!   Σξ² = 6.28 against the binary network's 4 (one cell of strength 1 per layer), so at the
//!   same learning rate r₁ the fuzzy network adapts about 1.57 times as fast.
//!
//! [`Association::Active`] is the paper's eq. 12 as written: the Gaussian basis over the
//! binary network's one active hypercube per layer, each weighted by its strength. At the
//! origin with the shipped layout the layers' cells lie 0.125 and 0.375 blocks from the
//! input in each input (two layers each), so Σξ² = 2·exp(−4·0.125²) + 2·exp(−4·0.375²)
//! ≈ 3.018, below the binary network's 4. [`Association::Neighbourhood`] (the default, and
//! what scenarios without the field get) is the 5 × 5 neighbourhood above. The binary basis
//! ignores the choice: it always activates one hypercube per layer.
//!
//! The neighbourhood's cut is not exactly smooth: the fields kept reach centres up to
//! 2.5 blocks from the input, and the first field left out has a membership of at most
//! exp(−2.5²) ≈ 0.19 % of its peak (σ = 1), so when the input crosses a block boundary a
//! field of that size enters or leaves `ξ`.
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

/// Which hypercubes of each layer a Gaussian network activates (see the module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Association {
    /// The state's hypercube and its neighbours up to [`GAUSSIAN_REACH`] blocks away in each
    /// input (this crate's departure from eq. 12; the default).
    #[default]
    Neighbourhood,
    /// Only the state's hypercube, one per layer as in the binary network (eq. 12 as
    /// written), weighted by its Gaussian strength.
    Active,
}

impl Association {
    /// Whether this is the default (left out of serialised scenarios, so that old files and
    /// share links keep their exact text).
    pub fn is_default(&self) -> bool {
        *self == Association::default()
    }
}

/// Structure of a two-input CMAC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CmacLayout {
    /// Number of layers (each shifted by 1/layers of a block), 1..=16.
    pub layers: usize,
    /// Blocks per input per layer, 2..=64. The scaled input range [−1, 1] spans them.
    pub blocks: usize,
    /// Gaussian centre inside its block, in block units (paper m = 0.5).
    pub mean: f64,
    /// Gaussian width, in block units (paper σ = 1).
    pub sigma: f64,
    /// Which hypercubes the Gaussian basis activates per layer; absent in a scenario means
    /// [`Association::Neighbourhood`]. The binary basis ignores it.
    #[serde(default, skip_serializing_if = "Association::is_default")]
    pub association: Association,
}

impl Default for CmacLayout {
    fn default() -> Self {
        CmacLayout {
            layers: 4,
            blocks: 9,
            mean: 0.5,
            sigma: 1.0,
            association: Association::Neighbourhood,
        }
    }
}

/// Largest number of layers accepted.
pub const MAX_LAYERS: usize = 16;
/// How many neighbouring blocks on each side a Gaussian receptive field reaches.
pub const GAUSSIAN_REACH: usize = 2;

/// Largest number of blocks per input accepted.
pub const MAX_BLOCKS: usize = 64;

/// Width of one input's neighbourhood of blocks in a layer.
const NEIGHBOURS: usize = 2 * GAUSSIAN_REACH + 1;
/// Blocks per input that the neighbourhoods of all layers span together: the layers' shifts
/// differ by less than a block, so their blocks containing the input differ by at most one.
const SPAN: usize = NEIGHBOURS + 1;

/// The association of one layer for the last input: the active hypercubes are the
/// `count[0] × count[1]` blocks starting at weight `first`, and each one's strength is the
/// product of its two blocks' memberships.
#[derive(Debug, Clone, Copy)]
struct LayerAssociation {
    /// Weight index of the first active hypercube (lowest block in both inputs).
    first: usize,
    /// First active block per input.
    block: [usize; 2],
    /// Active blocks per input.
    count: [usize; 2],
    /// Per input, where the memberships of the active blocks start in `member`.
    offset: [usize; 2],
    /// Per input, the memberships of the active blocks from `offset` on. The Gaussian
    /// recurrence fills them for the blocks of all layers at once (see
    /// [`Cmac::associate`]): one more than a layer's neighbourhood, the same blocks in
    /// every layer.
    member: [[f64; SPAN]; 2],
}

impl LayerAssociation {
    /// A layer before any input. Its memberships of 1 are those of the binary basis, which
    /// [`Cmac::associate`] therefore never writes.
    const EMPTY: LayerAssociation = LayerAssociation {
        first: 0,
        block: [0; 2],
        count: [0; 2],
        offset: [0; 2],
        member: [[1.0; SPAN]; 2],
    };

    /// The memberships of the active blocks of each input.
    fn members(&self) -> [&[f64]; 2] {
        let m = |i: usize| &self.member[i][self.offset[i]..self.offset[i] + self.count[i]];
        [m(0), m(1)]
    }

    /// The active hypercubes as (weight index, strength), row by row.
    fn cells(&self, side: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let [m0, m1] = self.members();
        m0.iter().enumerate().flat_map(move |(k0, m0)| {
            let row = self.first + k0 * side;
            m1.iter()
                .enumerate()
                .map(move |(k1, m1)| (row + k1, m0 * m1))
        })
    }
}

/// A two-input, one-output CMAC with either basis.
#[derive(Debug, Clone)]
pub struct Cmac {
    layout: CmacLayout,
    basis: Basis,
    weights: Vec<f64>,
    /// The association of each layer for the last input, in the first `associated`
    /// entries: a fixed array rather than a `Vec`, so that an update neither checks a
    /// capacity per layer nor re-initialises the memberships it is about to overwrite.
    active: [LayerAssociation; MAX_LAYERS],
    /// How many layers `active` holds: the layer count once [`Cmac::associate`] has run,
    /// 0 before that and after [`Cmac::reset`].
    associated: usize,
    /// The shift of each layer, `(l + ½)/L` of a block (see [`Cmac::predict`]), divided
    /// out once here rather than on every update.
    shift: [f64; MAX_LAYERS],
    /// 1/σ, per block.
    inv_sigma: f64,
    /// δ = 1/(Lσ): the step of the grid of all layers' memberships (see
    /// [`Cmac::associate`]).
    delta: f64,
    /// exp(−2δ²): how much the ratio of neighbouring memberships on that grid shrinks per
    /// step.
    shrink: f64,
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
        let lf = layout.layers as f64;
        let a = 1.0 / layout.sigma;
        let delta = a / lf;
        Cmac {
            layout,
            basis,
            weights: vec![0.0; per_layer * layout.layers],
            active: [LayerAssociation::EMPTY; MAX_LAYERS],
            associated: 0,
            shift: std::array::from_fn(|layer| (layer as f64 + 0.5) / lf),
            inv_sigma: a,
            delta,
            shrink: libm::exp(-2.0 * delta * delta),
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
        self.associated = 0;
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
    /// overlapping receptive fields, so the output is smooth in the input; with
    /// [`Association::Active`], only the hypercube containing the state, with its strength.
    pub fn predict(&mut self, z: [f64; 2]) -> f64 {
        self.associate(z);
        self.output()
    }

    /// Compute and remember ξ for scaled inputs `z` without forming the output (see
    /// [`Cmac::predict`]).
    ///
    /// The Gaussian memberships of all layers lie on one grid: the distance of an input to
    /// the centre of block `c` of layer `l` is `D + g·δ`, with `g = l − L·c`, `δ = 1/(Lσ)`
    /// and `D` the same for every layer. For σ ≥ ½ block they are computed along that grid
    /// by the recurrence `exp(−(x + δ)²) = exp(−x²)·exp(−2xδ − δ²)`, whose ratio shrinks
    /// by the constant `exp(−2δ²)` per step: two exponentials per input for the whole
    /// network instead of two per input and layer. Going up the grid, `g` runs down the
    /// blocks and, within each block, up the layers, so the recurrence writes each
    /// membership straight into its layer's association.
    pub fn associate(&mut self, z: [f64; 2]) {
        let n = self.layout.blocks;
        let side = n + 1;
        let l = self.layout.layers;
        let reach = match (self.basis, self.layout.association) {
            (Basis::Gaussian, Association::Neighbourhood) => GAUSSIAN_REACH,
            (Basis::Gaussian, Association::Active) | (Basis::Binary, _) => 0,
        };
        // Position of each input in block units, before the layer shift.
        let p = z.map(|zi| ((zi.clamp(-1.0, 1.0) + 1.0) * 0.5) * n as f64);
        self.associated = l;
        for (layer, assoc) in self.active[..l].iter_mut().enumerate() {
            assoc.first = layer * side * side;
        }
        for (i, &pi) in p.iter().enumerate() {
            let stride = if i == 0 { side } else { 1 };
            // The ends of the grid the active blocks span, as (block, layer): g = l − L·c
            // with 0 ≤ l < L orders the steps by block downwards, then by layer upwards.
            // Its lowest step is the highest last active block in the first layer to
            // reach it, its highest the lowest first block in the last layer to have it.
            let (mut lowest, mut highest) = ((0, 0), (usize::MAX, 0));
            let layers = self.active[..l].iter_mut().enumerate();
            for ((layer, assoc), &shift) in layers.zip(&self.shift) {
                let b = block_at(pi + shift, n);
                let first = b.saturating_sub(reach);
                let count = (b + reach).min(n) - first + 1;
                assoc.first += first * stride;
                assoc.block[i] = first;
                assoc.count[i] = count;
                if first + count - 1 > lowest.0 {
                    lowest = (first + count - 1, layer);
                }
                if first <= highest.0 {
                    highest = (first, layer);
                }
            }
            if self.basis == Basis::Gaussian {
                self.memberships(i, pi, lowest, highest);
            }
        }
    }

    /// The Gaussian memberships of input `i`, at `pi` blocks before the layer shift, of
    /// every layer's active blocks, which span the grid (see [`Cmac::associate`]) from
    /// (block, layer) `lowest` to `highest`.
    fn memberships(&mut self, i: usize, pi: f64, lowest: (usize, usize), highest: (usize, usize)) {
        if self.inv_sigma <= 2.0 {
            self.memberships_along_grid(i, pi, lowest, highest);
        } else {
            self.memberships_one_by_one(i, pi);
        }
    }

    /// [`Cmac::memberships`] by the recurrence along the grid.
    fn memberships_along_grid(
        &mut self,
        i: usize,
        pi: f64,
        (top, first_layer): (usize, usize),
        (bottom, last_layer): (usize, usize),
    ) {
        let l = self.layout.layers;
        let (a, delta, shrink) = (self.inv_sigma, self.delta, self.shrink);
        // D + g·δ at the lowest step g, D the distance to block 0 of layer 0 (whose shift
        // is ½/L).
        let g_min = first_layer as i64 - (l * top) as i64;
        let x0 = (pi + self.shift[0] - self.layout.mean) * a + g_min as f64 * delta;
        let mut m = libm::exp(-x0 * x0);
        let mut ratio = libm::exp(-2.0 * x0 * delta - delta * delta);
        // Up the grid: down the blocks from `top`, within each up the layers.
        let mut from = first_layer;
        for k in (0..=top - bottom).rev() {
            let to = if k == 0 { last_layer + 1 } else { l };
            for assoc in &mut self.active[from..to] {
                assoc.member[i][k] = m;
                m *= ratio;
                ratio *= shrink;
            }
            from = 0;
        }
        for assoc in &mut self.active[..l] {
            assoc.offset[i] = assoc.block[i] - bottom;
        }
    }

    /// [`Cmac::memberships`] with one exponential each (σ < ½ block, see
    /// [`Cmac::associate`]).
    fn memberships_one_by_one(&mut self, i: usize, pi: f64) {
        let (a, mean) = (self.inv_sigma, self.layout.mean);
        let l = self.layout.layers;
        for (assoc, &shift) in self.active[..l].iter_mut().zip(&self.shift) {
            let first = assoc.block[i];
            let q = pi + shift;
            assoc.offset[i] = 0;
            for (k, m) in assoc.member[i][..assoc.count[i]].iter_mut().enumerate() {
                let d = (q - ((first + k) as f64 + mean)) * a;
                *m = libm::exp(-d * d);
            }
        }
    }

    /// The layers' associations for the last [`Cmac::associate`].
    fn layers(&self) -> &[LayerAssociation] {
        &self.active[..self.associated]
    }

    /// The active hypercubes of the last [`Cmac::associate`] as (weight index, strength ξ),
    /// layer by layer.
    pub fn active(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        let side = self.layout.blocks + 1;
        self.layers().iter().flat_map(move |l| l.cells(side))
    }

    /// ξᵀθ for the ξ of the last [`Cmac::predict`] with the current weights.
    pub fn output(&self) -> f64 {
        self.active().map(|(k, s)| s * self.weights[k]).sum()
    }

    /// Number of active hypercubes (one per layer for the binary basis).
    pub fn active_count(&self) -> usize {
        self.layers().iter().map(|l| l.count[0] * l.count[1]).sum()
    }

    /// Σξ² of the last prediction (the effective adaptation gain factor).
    pub fn strength_sq(&self) -> f64 {
        self.active().map(|(_, s)| s * s).sum()
    }

    /// [`Cmac::strength_sq`] summed layer by layer as (Σ m₀²)·(Σ m₁²) over the memberships of
    /// each input's active blocks: the same sum up to rounding, in a few products per layer
    /// instead of one per hypercube (for diagnostics, which take it every sample).
    pub fn strength_sq_by_layer(&self) -> f64 {
        self.layers()
            .iter()
            .map(|l| {
                let [m0, m1] = l.members();
                let sq = |m: &[f64]| m.iter().map(|v| v * v).sum::<f64>();
                sq(m0) * sq(m1)
            })
            .sum()
    }

    /// θ ← θ + `gain`·ξ for the ξ of the last [`Cmac::predict`], then keep each weight
    /// within ±`bound` (projection; `f64::INFINITY` disables it) and shrink all active
    /// weights by the σ-modification `leak` (fraction per update, 0 disables it).
    pub fn adapt(&mut self, gain: f64, bound: f64, leak: f64) {
        if gain.is_finite() {
            self.adapt_and_output(gain, bound, leak);
        }
    }

    /// [`Cmac::adapt`] and [`Cmac::output`] in one pass over the active hypercubes.
    ///
    /// The output is summed per column of the neighbourhood (one partial sum per block of
    /// the second input) and the partial sums added at the end: five short dependency
    /// chains instead of one through every hypercube, which is what bounds the speed of
    /// this loop.
    pub fn adapt_and_output(&mut self, gain: f64, bound: f64, leak: f64) -> f64 {
        if !gain.is_finite() {
            return self.output();
        }
        let side = self.layout.blocks + 1;
        let keep = 1.0 - leak;
        let mut acc = [0.0; NEIGHBOURS];
        for assoc in &self.active[..self.associated] {
            let [c0, c1] = assoc.count;
            let [m0, m1] = assoc.members();
            // The layer's active weights, one bounds check for all its rows: row `k0`
            // starts `k0·side` in.
            let span = &mut self.weights[assoc.first..assoc.first + (c0 - 1) * side + c1];
            let full_rows = if leak == 0.0 {
                <&[f64; NEIGHBOURS]>::try_from(m1).ok()
            } else {
                None
            };
            if let Some(m1) = full_rows {
                // The whole neighbourhood in the second input (every layer of an input away
                // from the range's edges): fixed-length rows, as arrays unrolled without
                // bounds checks.
                for (k0, &m0) in m0.iter().enumerate() {
                    if let Some(w) = span[k0 * side..].first_chunk_mut::<NEIGHBOURS>() {
                        full_row(w, m0, m1, gain, bound, &mut acc);
                    }
                }
                continue;
            }
            for (k0, &m0) in m0.iter().enumerate() {
                let cells = span[k0 * side..].iter_mut().zip(m1).zip(acc.iter_mut());
                if leak == 0.0 {
                    // w·1 = w exactly: the same result without the multiplication.
                    for ((w, m1), y) in cells {
                        let s = m0 * m1;
                        *w = project(*w + gain * s, bound);
                        *y += s * *w;
                    }
                } else {
                    for ((w, m1), y) in cells {
                        let s = m0 * m1;
                        *w = project(*w * keep + gain * s, bound);
                        *y += s * *w;
                    }
                }
            }
        }
        acc.iter().sum()
    }

    /// Classic supervised CMAC training (paper eq. 9): move the output towards `target`
    /// with learning rate `alpha`, spread over the active hypercubes.
    pub fn train(&mut self, z: [f64; 2], target: f64, alpha: f64) {
        let y = self.predict(z);
        let norm = self.strength_sq().max(1e-12);
        self.adapt(alpha * (target - y) / norm, f64::INFINITY, 0.0);
    }
}

/// The block of a layer that a position `x` (in block units, shifted) falls in, clamped to
/// the last block `n`. `x` is never negative, so truncation is `floor` without its libm
/// call (there is no SSE4.1 `roundsd` in the x86-64 baseline); NaN gives block 0, as
/// `floor().max(0.0)` would.
#[inline(always)]
fn block_at(x: f64, n: usize) -> usize {
    // Through u32 (which holds any block): a shorter conversion than to u64 on x86-64.
    (x as u32 as usize).min(n)
}

/// `x.clamp(-bound, bound)`, the same comparisons in the same order, without the clamp's
/// check that −bound ≤ bound (the bound is validated positive), which the compiler keeps
/// in every cell's update.
#[inline(always)]
fn project(x: f64, bound: f64) -> f64 {
    let x = if x < -bound { -bound } else { x };
    if x > bound {
        bound
    } else {
        x
    }
}

/// One row of a full neighbourhood: `w ← clamp(w + gain·m0·m1, ±bound)` and
/// `acc += m0·m1·w`, cell by cell, in this order of operations.
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
#[inline(always)]
fn full_row(
    w: &mut [f64; NEIGHBOURS],
    m0: f64,
    m1: &[f64; NEIGHBOURS],
    gain: f64,
    bound: f64,
    acc: &mut [f64; NEIGHBOURS],
) {
    for k in 0..NEIGHBOURS {
        let s = m0 * m1[k];
        w[k] = project(w[k] + gain * s, bound);
        acc[k] += s * w[k];
    }
}

/// [`full_row`] with wasm SIMD: two cells per instruction for the first four, the fifth
/// alone. Every lane does the scalar code's operations in the same order (IEEE products
/// and sums, the clamp as its two comparisons), so the result is the same to the bit.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
#[inline(always)]
fn full_row(
    w: &mut [f64; NEIGHBOURS],
    m0: f64,
    m1: &[f64; NEIGHBOURS],
    gain: f64,
    bound: f64,
    acc: &mut [f64; NEIGHBOURS],
) {
    use core::arch::wasm32::*;
    let (lo, hi) = (f64x2_splat(-bound), f64x2_splat(bound));
    let (m0v, gv) = (f64x2_splat(m0), f64x2_splat(gain));
    for p in [0, 2] {
        let s = f64x2_mul(m0v, f64x2(m1[p], m1[p + 1]));
        let x = f64x2_add(f64x2(w[p], w[p + 1]), f64x2_mul(gv, s));
        let x = v128_bitselect(lo, x, f64x2_lt(x, lo));
        let x = v128_bitselect(hi, x, f64x2_gt(x, hi));
        let y = f64x2_add(f64x2(acc[p], acc[p + 1]), f64x2_mul(s, x));
        w[p] = f64x2_extract_lane::<0>(x);
        w[p + 1] = f64x2_extract_lane::<1>(x);
        acc[p] = f64x2_extract_lane::<0>(y);
        acc[p + 1] = f64x2_extract_lane::<1>(y);
    }
    let s = m0 * m1[4];
    w[4] = project(w[4] + gain * s, bound);
    acc[4] += s * w[4];
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
