//! What Mao et al. 2021 report, for printing beside the reproduction (SPEC §5).

/// The paper's Table 2 (simulation), ATE and TESD in µm: contour, conventional CMAC,
/// DFCMACSMC.
pub const TABLE2: [(&str, [f64; 2], [f64; 2]); 4] = [
    ("circle", [50.04, 17.53], [22.51, 7.92]),
    ("bowknot", [32.89, 11.48], [21.79, 7.62]),
    ("heart", [48.67, 17.04], [27.22, 9.52]),
    ("star", [32.79, 11.48], [21.88, 7.66]),
];

/// The average row of the paper's Table 2, ATE and TESD in µm: conventional CMAC,
/// DFCMACSMC.
pub const TABLE2_AVERAGE: ([f64; 2], [f64; 2]) = ([41.09, 14.38], [23.35, 8.18]);
