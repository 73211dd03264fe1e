//! Tests of the CMAC networks.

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
    assert!(g.active().all(|(_, s)| s > 0.0 && s <= 1.0));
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

/// Every (layers, blocks) shape with every σ, other fields default.
fn layouts(shapes: &[(usize, usize)], sigmas: &[f64]) -> Vec<CmacLayout> {
    shapes
        .iter()
        .flat_map(|&(layers, blocks)| {
            sigmas.iter().map(move |&sigma| CmacLayout {
                layers,
                blocks,
                sigma,
                ..CmacLayout::default()
            })
        })
        .collect()
}

#[test]
fn recurrence_memberships_match_direct_exponentials() {
    // σ < 0.5 blocks uses direct exponentials, wider fields the recurrence: both must
    // give the same ξ as exp(−d²) computed directly.
    let shapes = [(4, 9), (1, 2), (3, 5), (16, 64), (16, 2)];
    let all = layouts(&shapes, &[0.3, 0.6, 1.0, 2.5]);
    let active = all.iter().map(|&l| CmacLayout {
        association: Association::Active,
        ..l
    });
    for layout in all.clone().into_iter().chain(active) {
        let mut c = Cmac::new(layout, Basis::Gaussian);
        for z in [[0.0, 0.0], [0.37, -0.81], [-1.0, 1.0], [0.99, 0.01]] {
            c.associate(z);
            let n = layout.blocks;
            let side = n + 1;
            for (k, s) in c.active() {
                let layer = k / (side * side);
                let (b0, b1) = ((k % (side * side)) / side, k % side);
                let shift = (layer as f64 + 0.5) / layout.layers as f64;
                let m = |zi: f64, b: usize| {
                    let q = (zi + 1.0) * 0.5 * n as f64 + shift;
                    let d = (q - (b as f64 + layout.mean)) / layout.sigma;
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

/// ξ as the network computed it before the recurrence wrote into the layers: every
/// layer's blocks by `floor`, the whole grid from its lowest step into a scratch
/// array, then each layer's memberships gathered from it, slot `top − L·k`.
fn associate_reference(c: &Cmac, z: [f64; 2]) -> Vec<(usize, f64)> {
    let CmacLayout {
        layers: l,
        blocks: n,
        mean,
        ..
    } = c.layout;
    let (side, lf, a) = (n + 1, l as f64, c.inv_sigma);
    let p = z.map(|zi| ((zi.clamp(-1.0, 1.0) + 1.0) * 0.5) * n as f64);
    let g_of = |layer: usize, block: usize| layer as i64 - (l * block) as i64;
    // Per input and layer: first block and memberships.
    let mut per_input = [vec![], vec![]];
    for (i, &pi) in p.iter().enumerate() {
        let blocks: Vec<(usize, usize)> = (0..l)
            .map(|layer| {
                let shift = (layer as f64 + 0.5) / lf;
                let b = ((pi + shift).floor().max(0.0) as usize).min(n);
                let first = b.saturating_sub(GAUSSIAN_REACH);
                (first, (b + GAUSSIAN_REACH).min(n) - first + 1)
            })
            .collect();
        let g_min = (0..l).map(|k| g_of(k, blocks[k].0 + blocks[k].1 - 1)).min();
        let g_max = (0..l).map(|k| g_of(k, blocks[k].0)).max();
        let (g_min, g_max) = (g_min.unwrap_or(0), g_max.unwrap_or(0));
        let delta = a / lf;
        let x0 = (pi + 0.5 / lf - mean) * a + g_min as f64 * delta;
        let (mut m, mut ratio) = (
            libm::exp(-x0 * x0),
            libm::exp(-2.0 * x0 * delta - delta * delta),
        );
        let mut grid = vec![];
        for _ in g_min..=g_max {
            grid.push(m);
            m *= ratio;
            ratio *= c.shrink;
        }
        for (layer, &(first, count)) in blocks.iter().enumerate() {
            let top = (g_of(layer, first) - g_min) as usize;
            let member: Vec<f64> = (0..count).map(|k| grid[top - k * l]).collect();
            per_input[i].push((first, member));
        }
    }
    let mut cells = vec![];
    for (layer, ((f0, m0), (f1, m1))) in per_input[0].iter().zip(&per_input[1]).enumerate() {
        for (k0, m0) in m0.iter().enumerate() {
            for (k1, m1) in m1.iter().enumerate() {
                let k = layer * side * side + (f0 + k0) * side + f1 + k1;
                cells.push((k, m0 * m1));
            }
        }
    }
    cells
}

/// The effective adaptation gain Σξ² at the origin that the module docs state: the
/// binary network's one cell of strength 1 per layer against the fuzzy network's 5 × 5
/// neighbourhood per layer, with the shipped layout.
#[test]
fn effective_adaptation_gain_at_the_origin_is_as_documented() {
    let sum_sq = |basis| {
        let mut c = Cmac::new(CmacLayout::default(), basis);
        c.associate([0.0, 0.0]);
        c.active().map(|(_, s)| s * s).sum::<f64>()
    };
    let binary = sum_sq(Basis::Binary);
    let gaussian = sum_sq(Basis::Gaussian);
    assert_eq!(binary, 4.0);
    assert!((gaussian - 6.284).abs() < 0.001, "Σξ² = {gaussian}");
    assert!((gaussian / binary - 1.57).abs() < 0.005);
}

/// Eq. 12 as written: one Gaussian-weighted hypercube per layer. At the origin the four
/// layers' cells lie 0.125, 0.375, 0.375 and 0.125 blocks from the input in each input
/// (position 4.5 blocks, shifts (l + ½)/4, centres mid-block), so each strength is
/// exp(−2d²) and Σξ² = 2·exp(−4·0.125²) + 2·exp(−4·0.375²).
#[test]
fn active_association_is_one_gaussian_cell_per_layer() {
    let layout = CmacLayout {
        association: Association::Active,
        ..CmacLayout::default()
    };
    let mut c = Cmac::new(layout, Basis::Gaussian);
    c.associate([0.0, 0.0]);
    assert_eq!(c.active_count(), 4);
    let want = 2.0 * (-4.0 * 0.125f64.powi(2)).exp() + 2.0 * (-4.0 * 0.375f64.powi(2)).exp();
    assert!(
        (c.strength_sq() - want).abs() < 1e-12,
        "{} vs {want}",
        c.strength_sq()
    );
    assert!((want - 3.0184).abs() < 1e-4);
    // The same cells as the binary network's, anywhere in the range.
    let mut b = Cmac::new(CmacLayout::default(), Basis::Binary);
    for k in 0..100 {
        let z = [1.2 * (k as f64 * 0.37).sin(), 1.1 * (k as f64 * 0.23).cos()];
        c.associate(z);
        b.associate(z);
        let cells = |n: &Cmac| n.active().map(|(k, _)| k).collect::<Vec<_>>();
        assert_eq!(cells(&c), cells(&b), "at {z:?}");
    }
    // The binary basis ignores the choice; the neighbourhood is today's 6.284.
    let mut b = Cmac::new(layout, Basis::Binary);
    b.associate([0.0, 0.0]);
    assert_eq!(b.strength_sq(), 4.0);
    let mut g = Cmac::new(CmacLayout::default(), Basis::Gaussian);
    g.associate([0.0, 0.0]);
    assert!((g.strength_sq() - 6.284).abs() < 0.001);
}

#[test]
fn active_association_adapts_and_learns() {
    let layout = CmacLayout {
        association: Association::Active,
        ..CmacLayout::default()
    };
    let mut fast = Cmac::new(layout, Basis::Gaussian);
    let mut slow = fast.clone();
    for k in 0..300 {
        let z = [
            1.3 * (k as f64 * 0.031).sin(),
            1.2 * (k as f64 * 0.017).cos(),
        ];
        fast.associate(z);
        slow.associate(z);
        let gain = 0.6 * (k as f64 * 0.011).sin();
        let yf = fast.adapt_and_output(gain, 0.8, 0.0);
        let ys = adapt_reference(&mut slow, gain, 0.8, 0.0);
        assert_eq!(fast.weights, slow.weights, "step {k}");
        assert!((yf - ys).abs() <= 1e-12 * ys.abs().max(1.0));
    }
    let mut c = Cmac::new(layout, Basis::Gaussian);
    for _ in 0..200 {
        c.train([0.2, -0.1], 1.0, 0.5);
    }
    assert!((c.predict([0.2, -0.1]) - 1.0).abs() < 1e-6);
}

#[test]
fn association_is_left_out_of_json_when_default_and_defaults_when_absent() {
    let old = r#"{"layers":4,"blocks":9,"mean":0.5,"sigma":1.0}"#;
    let l: CmacLayout = serde_json::from_str(old).unwrap();
    assert_eq!(l, CmacLayout::default());
    assert_eq!(serde_json::to_string(&l).unwrap(), old);
    let active = CmacLayout {
        association: Association::Active,
        ..l
    };
    let text = serde_json::to_string(&active).unwrap();
    assert!(text.contains(r#""association":"active""#), "{text}");
    assert_eq!(serde_json::from_str::<CmacLayout>(&text).unwrap(), active);
    assert!(serde_json::from_str::<CmacLayout>(
        r#"{"layers":4,"blocks":9,"mean":0.5,"sigma":1.0,"association":"all"}"#
    )
    .is_err());
}

#[test]
fn strength_by_layer_equals_the_sum_over_hypercubes() {
    let active = CmacLayout {
        association: Association::Active,
        ..CmacLayout::default()
    };
    for (layout, basis) in [
        (CmacLayout::default(), Basis::Binary),
        (CmacLayout::default(), Basis::Gaussian),
        (active, Basis::Gaussian),
    ] {
        let mut c = Cmac::new(layout, basis);
        for k in 0..100 {
            c.associate([1.2 * (k as f64 * 0.37).sin(), 1.1 * (k as f64 * 0.23).cos()]);
            let (a, b) = (c.strength_sq(), c.strength_sq_by_layer());
            assert!((a - b).abs() <= 1e-14 * a, "{a} vs {b}");
        }
    }
}

#[test]
fn recurrence_into_the_layers_equals_the_grid_and_gather_to_the_bit() {
    let shapes = [(4, 9), (1, 2), (3, 5), (16, 64), (16, 2), (7, 11)];
    for layout in layouts(&shapes, &[0.6, 1.0, 2.5]) {
        let mut c = Cmac::new(layout, Basis::Gaussian);
        for k in 0..200 {
            let z = [1.2 * (k as f64 * 0.37).sin(), 1.1 * (k as f64 * 0.23).cos()];
            c.associate(z);
            let got: Vec<(usize, u64)> = c.active().map(|(k, s)| (k, s.to_bits())).collect();
            let want: Vec<(usize, u64)> = associate_reference(&c, z)
                .into_iter()
                .map(|(k, s)| (k, s.to_bits()))
                .collect();
            assert_eq!(got, want, "{layout:?} at {z:?}");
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

/// θ ← clamp(θ + gain·ξ) and ξᵀθ, one hypercube at a time: what the fast paths of
/// `adapt_and_output` must equal.
fn adapt_reference(c: &mut Cmac, gain: f64, bound: f64, leak: f64) -> f64 {
    let cells: Vec<(usize, f64)> = c.active().collect();
    let mut y = 0.0;
    for (k, s) in cells {
        let w = &mut c.weights[k];
        *w = (*w * (1.0 - leak) + gain * s).clamp(-bound, bound);
        y += s * *w;
    }
    y
}

#[test]
fn adapt_and_output_equals_one_cell_at_a_time_inside_and_at_the_edges() {
    for leak in [0.0, 0.002] {
        let mut fast = Cmac::new(CmacLayout::default(), Basis::Gaussian);
        let mut slow = fast.clone();
        // Inputs over and beyond the whole range: full and clipped neighbourhoods.
        for k in 0..400 {
            let z = [
                1.3 * (k as f64 * 0.031).sin(),
                1.2 * (k as f64 * 0.017).cos(),
            ];
            fast.associate(z);
            slow.associate(z);
            let gain = 0.6 * (k as f64 * 0.011).sin();
            let yf = fast.adapt_and_output(gain, 0.8, leak);
            let ys = adapt_reference(&mut slow, gain, 0.8, leak);
            assert_eq!(fast.weights, slow.weights, "step {k}, leak {leak}");
            assert!((yf - ys).abs() <= 1e-12 * ys.abs().max(1.0), "{yf} vs {ys}");
        }
        assert!(
            fast.weights.iter().any(|w| w.abs() == 0.8),
            "the bound was reached"
        );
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
