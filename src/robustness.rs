//! The Tune tab's robustness study, as the page sets it: the plant's spread (mass, friction
//! and K_t as ± percent factors of the simulated plant over the controllers' model), N
//! samples and the controllers, on the current scenario's own contour. It is a
//! [`Study`] of `xytune_core::study` (so `xytune study run` makes the same runs from the
//! same file: [`RobustnessSettings::study`]), evaluated in the tuning pool; this module holds
//! what is pure: the settings, the study, the runs' results and their statistics.

use xytune_core::health::DIVERGED_ERROR;
use xytune_core::metrics::Metrics;
use xytune_core::scenario::{ControllerKind, Scenario};
use xytune_core::study::{self, percentile, Dist, Study, Uncertain};
use xytune_core::tune::{PlantSet, StopRule, TuneSpec};

use crate::fields::typed::parse_number;

/// Largest spread, per cent.
pub const MAX_SPREAD: f64 = 90.0;
/// Most samples the page runs.
pub const MAX_SAMPLES: u32 = 2000;

/// What the panel sets, as typed.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessSettings {
    /// ± per cent on the plant's mass (`plant.mismatch.mass`).
    pub mass: String,
    /// ± per cent on its friction (`plant.mismatch.friction`).
    pub friction: String,
    /// ± per cent on its force constant (`plant.mismatch.kt`).
    pub kt: String,
    /// Samples.
    pub samples: String,
    /// The controllers run, in [`ControllerKind::ALL`] order.
    pub controllers: [bool; 4],
}

impl Default for RobustnessSettings {
    fn default() -> Self {
        RobustnessSettings {
            mass: "30".into(),
            friction: "30".into(),
            kt: "0".into(),
            samples: "50".into(),
            controllers: [true; 4],
        }
    }
}

fn spread(name: &str, text: &str) -> Result<f64, String> {
    let v = parse_number(text).map_err(|e| format!("{name}: {e}"))?;
    if !(0.0..=MAX_SPREAD).contains(&v) {
        return Err(format!("{name} must be 0 to {MAX_SPREAD} %"));
    }
    Ok(v)
}

impl RobustnessSettings {
    /// The settings as the share link's `r=` entry: mass, friction and K_t spreads (%),
    /// samples and the controllers as 0/1 in [`ControllerKind::ALL`] order, comma-separated
    /// (`30,30,0,12,1100`); `None` for the defaults, which the link leaves out.
    pub fn to_param(&self) -> Option<String> {
        (*self != RobustnessSettings::default()).then(|| {
            let bits: String = self
                .controllers
                .iter()
                .map(|&on| if on { '1' } else { '0' })
                .collect();
            [
                self.mass.as_str(),
                &self.friction,
                &self.kt,
                &self.samples,
                &bits,
            ]
            .map(|v| v.trim().to_string())
            .join(",")
        })
    }

    /// The settings of a link's `r=` entry, or why it cannot be read (a study it would not
    /// start is refused here too, so a link never carries what the panel would refuse).
    pub fn from_param(text: &str) -> Result<RobustnessSettings, String> {
        let parts: Vec<&str> = text.split(',').collect();
        let [mass, friction, kt, samples, bits] = parts[..] else {
            return Err(format!(
                "give five comma-separated values (mass, friction and K_t in %, samples, controllers), not {}",
                parts.len()
            ));
        };
        let mut controllers = [false; 4];
        if bits.len() != 4 || !bits.chars().all(|c| c == '0' || c == '1') {
            return Err(format!("controllers '{bits}' must be four 0s and 1s"));
        }
        for (slot, c) in controllers.iter_mut().zip(bits.chars()) {
            *slot = c == '1';
        }
        let t = RobustnessSettings {
            mass: mass.into(),
            friction: friction.into(),
            kt: kt.into(),
            samples: samples.into(),
            controllers,
        };
        t.study(&xytune_core::presets::reproduction())?;
        Ok(t)
    }

    /// The study of these settings on `base`: its own contour, the chosen controllers, each
    /// non-zero spread a uniform factor of `plant.mismatch.*` on [1 − p, 1 + p], seed 0.
    pub fn study(&self, base: &Scenario) -> Result<Study, String> {
        let samples = parse_number(&self.samples).map_err(|e| format!("samples: {e}"))?;
        if samples.fract() != 0.0 || !(1.0..=f64::from(MAX_SAMPLES)).contains(&samples) {
            return Err(format!(
                "samples must be a whole number, 1 to {MAX_SAMPLES}"
            ));
        }
        let controllers: Vec<ControllerKind> = ControllerKind::ALL
            .iter()
            .zip(self.controllers)
            .filter_map(|(c, on)| on.then_some(*c))
            .collect();
        if controllers.is_empty() {
            return Err("choose at least one controller".into());
        }
        let mut vary = Vec::new();
        for (name, text, path) in [
            ("mass", &self.mass, "plant.mismatch.mass"),
            ("friction", &self.friction, "plant.mismatch.friction"),
            ("K_t", &self.kt, "plant.mismatch.kt"),
        ] {
            let p = spread(name, text)? / 100.0;
            if p > 0.0 {
                vary.push(Uncertain {
                    path: path.into(),
                    relative: true,
                    dist: Dist::Uniform {
                        lo: 1.0 - p,
                        hi: 1.0 + p,
                    },
                });
            }
        }
        if vary.is_empty() {
            return Err("give a spread to at least one of mass, friction and K_t".into());
        }
        let s = Study {
            version: study::VERSION,
            name: format!("{}: robustness", base.name),
            base: base.clone(),
            vary,
            sweep: Vec::new(),
            contours: Vec::new(),
            controllers,
            samples: samples as u32,
            seed: 0,
        };
        s.validate().map_err(|e| e.to_string())?;
        Ok(s)
    }
}

/// The spec the pool evaluates each run under: the run's own contour and plant, never
/// stopped early, scored in the base scenario's window (the same for every run: only the
/// plant varies).
pub fn scoring_spec(study: &Study) -> Result<TuneSpec, String> {
    let mut spec = TuneSpec::new(study.base.clone(), Vec::new());
    spec.contours = Vec::new();
    spec.plants = PlantSet::Nominal;
    spec.stop = StopRule {
        contour_limit: f64::MAX,
        saturation_cycles: u32::MAX,
    };
    spec.window = study.base.scoring_window().map_err(|e| e.to_string())?;
    Ok(spec)
}

/// One run's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The run's index in the study.
    pub run: u64,
    /// Its controller.
    pub controller: ControllerKind,
    /// ATE, µm (NaN when the run could not be made).
    pub ate_um: f64,
    /// Largest contour error, µm.
    pub contour_max_um: f64,
    /// The tracking error went over 1 mm.
    pub diverged: bool,
}

impl Sample {
    /// Of run `run` of `study`, which scored `m` (`None`: it could not be made).
    pub fn of(study: &Study, run: u64, m: Option<&Metrics>) -> Sample {
        let controller = study.run_id(run).controller;
        match m {
            Some(m) => Sample {
                run,
                controller,
                ate_um: m.ate * 1e6,
                contour_max_um: m.contour_max * 1e6,
                diverged: m.max > DIVERGED_ERROR,
            },
            None => Sample {
                run,
                controller,
                ate_um: f64::NAN,
                contour_max_um: f64::NAN,
                diverged: false,
            },
        }
    }
}

/// One controller's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// The controller.
    pub controller: ControllerKind,
    /// Runs made.
    pub runs: usize,
    /// Runs that could not be made.
    pub failed: usize,
    /// Runs whose error went over 1 mm.
    pub diverged: usize,
    /// Median, 95th percentile and worst ATE, µm.
    pub ate: [f64; 3],
    /// Median, 95th percentile and worst of the largest contour error, µm.
    pub contour_max: [f64; 3],
    /// The run of the largest ATE.
    pub worst_run: Option<u64>,
    /// The ATEs, ascending (for the distribution's plot).
    pub ate_sorted: Vec<f64>,
    /// The largest contour errors, ascending.
    pub contour_max_sorted: Vec<f64>,
}

fn three(sorted: &[f64]) -> [f64; 3] {
    if sorted.is_empty() {
        return [f64::NAN; 3];
    }
    [
        percentile(sorted, 0.5),
        percentile(sorted, 0.95),
        sorted[sorted.len() - 1],
    ]
}

/// Each controller of `study`'s statistics over `samples` (any order), in the study's order.
pub fn spreads(study: &Study, samples: &[Sample]) -> Vec<Spread> {
    study
        .controllers
        .iter()
        .map(|&c| {
            let mut mine: Vec<&Sample> = samples.iter().filter(|s| s.controller == c).collect();
            mine.sort_by_key(|s| s.run);
            let made: Vec<&&Sample> = mine.iter().filter(|s| s.ate_um.is_finite()).collect();
            let mut ate: Vec<f64> = made.iter().map(|s| s.ate_um).collect();
            let mut cmax: Vec<f64> = made.iter().map(|s| s.contour_max_um).collect();
            ate.sort_by(f64::total_cmp);
            cmax.sort_by(f64::total_cmp);
            let worst_run = made
                .iter()
                .fold(None::<&&&Sample>, |w, s| match w {
                    Some(w) if w.ate_um >= s.ate_um => Some(w),
                    _ => Some(s),
                })
                .map(|s| s.run);
            Spread {
                controller: c,
                runs: made.len(),
                failed: mine.len() - made.len(),
                diverged: made.iter().filter(|s| s.diverged).count(),
                ate: three(&ate),
                contour_max: three(&cmax),
                worst_run,
                ate_sorted: ate,
                contour_max_sorted: cmax,
            }
        })
        .collect()
}

/// The results as CSV: one row per run with the values its varied fields took.
pub fn csv(study: &Study, samples: &[Sample]) -> String {
    let mut sorted: Vec<&Sample> = samples.iter().collect();
    sorted.sort_by_key(|s| s.run);
    let mut out = String::from("run,sample,controller");
    for u in &study.vary {
        out.push(',');
        out.push_str(&u.path);
    }
    out.push_str(",ate_um,contour_max_um,diverged\n");
    for s in sorted {
        let id = study.run_id(s.run);
        out.push_str(&format!("{},{},{}", s.run, id.sample, s.controller.id()));
        let values = study.scenario_of(&id).map(|(_, v)| v).unwrap_or_default();
        for u in &study.vary {
            match values.iter().find(|(p, _)| *p == u.path) {
                Some((_, v)) => out.push_str(&format!(",{v}")),
                None => out.push(','),
            }
        }
        out.push_str(&format!(
            ",{},{},{}\n",
            s.ate_um, s.contour_max_um, s.diverged
        ));
    }
    out
}

/// Points of an empirical CDF of `sorted` (ascending): (value, fraction ≤ it), as steps.
pub fn cdf_points(sorted: &[f64]) -> Vec<(f64, f64)> {
    let n = sorted.len() as f64;
    let mut out = Vec::with_capacity(2 * sorted.len());
    for (i, &v) in sorted.iter().enumerate() {
        out.push((v, i as f64 / n));
        out.push((v, (i + 1) as f64 / n));
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use crate::robustness::{cdf_points, csv, spreads, RobustnessSettings, Sample};
    use xytune_core::presets;
    use xytune_core::scenario::ControllerKind;

    #[test]
    fn the_settings_make_the_study_and_refuse_what_is_not_one() {
        let base = presets::robustness();
        let s = RobustnessSettings::default().study(&base).unwrap();
        assert_eq!(s.runs(), 50 * 4);
        assert_eq!(s.vary.len(), 2, "K_t at 0 % is not varied");
        assert!(s.contours.is_empty(), "the scenario's own contour");
        for (change, says) in [
            (
                RobustnessSettings {
                    mass: "95".into(),
                    ..Default::default()
                },
                "mass must be 0 to 90 %",
            ),
            (
                RobustnessSettings {
                    samples: "0".into(),
                    ..Default::default()
                },
                "samples must be",
            ),
            (
                RobustnessSettings {
                    samples: "2.5".into(),
                    ..Default::default()
                },
                "samples must be",
            ),
            (
                RobustnessSettings {
                    controllers: [false; 4],
                    ..Default::default()
                },
                "at least one controller",
            ),
            (
                RobustnessSettings {
                    mass: "0".into(),
                    friction: "0".into(),
                    ..Default::default()
                },
                "give a spread",
            ),
            (
                RobustnessSettings {
                    friction: "1,5".into(),
                    ..Default::default()
                },
                "friction",
            ),
        ] {
            let e = change.study(&base).unwrap_err();
            assert!(e.contains(says), "{says}: {e}");
        }
    }

    #[test]
    fn the_settings_round_trip_through_the_link_and_a_bad_entry_is_refused() {
        assert_eq!(RobustnessSettings::default().to_param(), None);
        let t = RobustnessSettings {
            samples: "12".into(),
            controllers: [true, true, false, false],
            ..Default::default()
        };
        let p = t.to_param().unwrap();
        assert_eq!(p, "30,30,0,12,1100");
        assert_eq!(RobustnessSettings::from_param(&p).unwrap(), t);
        for (bad, says) in [
            ("30,30,0,12", "five comma-separated values"),
            ("30,30,0,12,11x0", "four 0s and 1s"),
            ("95,30,0,12,1100", "mass must be 0 to 90 %"),
            ("30,30,0,12,0000", "at least one controller"),
            ("30,30,0,1e9,1111", "samples must be"),
        ] {
            let e = RobustnessSettings::from_param(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn the_spreads_are_each_controllers_statistics() {
        let base = presets::robustness();
        let s = RobustnessSettings {
            samples: "4".into(),
            controllers: [true, true, false, false],
            ..Default::default()
        }
        .study(&base)
        .unwrap();
        // ATE k µm for run k; run 6 diverged; run 7 not made.
        let samples: Vec<Sample> = (0..8u64)
            .rev()
            .map(|k| Sample {
                run: k,
                controller: s.run_id(k).controller,
                ate_um: if k == 7 { f64::NAN } else { k as f64 },
                contour_max_um: 10.0 * k as f64,
                diverged: k == 6,
            })
            .collect();
        let sp = spreads(&s, &samples);
        assert_eq!(sp[0].controller, ControllerKind::Dfcmacsmc);
        // Runs 0, 2, 4, 6 are the first controller's.
        assert_eq!(sp[0].ate_sorted, vec![0.0, 2.0, 4.0, 6.0]);
        assert_eq!(sp[0].ate[0], 3.0);
        assert!((sp[0].ate[1] - 5.7).abs() < 1e-12, "{}", sp[0].ate[1]);
        assert_eq!(sp[0].ate[2], 6.0);
        assert_eq!(
            (sp[0].diverged, sp[0].failed, sp[0].worst_run),
            (1, 0, Some(6))
        );
        assert_eq!((sp[1].runs, sp[1].failed, sp[1].worst_run), (3, 1, Some(5)));
        assert_eq!(
            cdf_points(&[1.0, 2.0]),
            vec![(1.0, 0.0), (1.0, 0.5), (2.0, 0.5), (2.0, 1.0)]
        );
        let text = csv(&s, &samples);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "run,sample,controller,plant.mismatch.mass,plant.mismatch.friction,ate_um,contour_max_um,diverged");
        assert_eq!(lines.len(), 9);
        assert!(lines[1].starts_with("0,0,dfcmacsmc,"), "{}", lines[1]);
    }
}
