//! The contour editor's drawing: the contour plot (reference path, control polygon and
//! points, the actual path coloured by tracking error, overlays) whenever what it shows
//! changes, and the time cursor on the overlay canvas.

use leptos::html;
use leptos::prelude::*;

use crate::plots::canvas_size::{self, Surface};
use crate::plots::contour::{self, ContourScene};
use crate::plots::palette::{error_scale, Palette};
use crate::plots::transform::PlotTransform;
use crate::state::{AppState, ScaleLock};

/// The two canvases of the editor and what their last draw left: the data-to-pixel
/// transform (to map a pointer back to data) and the size drawn at.
#[derive(Debug, Clone, Copy)]
pub struct Canvases {
    /// The plot.
    pub canvas: NodeRef<html::Canvas>,
    /// The cursor, over the plot.
    pub overlay: NodeRef<html::Canvas>,
    /// The transform of the last draw.
    pub transform: StoredValue<Option<PlotTransform>>,
    /// The size of the last draw.
    pub surf: StoredValue<Option<Surface>>,
}

impl Canvases {
    /// Nothing drawn yet.
    pub(crate) fn new() -> Self {
        Canvases {
            canvas: NodeRef::new(),
            overlay: NodeRef::new(),
            transform: StoredValue::new(None),
            surf: StoredValue::new(None),
        }
    }
}

/// The 98th percentile of a trace's tracking error, m: the top of its colour scale.
pub fn trace_error_scale(trace: &xytune_core::sim::Trace) -> f64 {
    error_scale(
        trace.ex.iter().zip(&trace.ey).map(|(x, y)| x.hypot(*y)),
        0.98,
    )
}

/// The tracking error at the top of the colour scale (m), as [`ScaleLock`] says: the run's
/// 98th percentile, the locked value, or the baseline's; `None` when the run failed.
pub fn use_error_scale(st: AppState) -> Memo<Option<f64>> {
    let baseline = Memo::new(move |_| {
        st.overlays
            .baseline
            .with(|b| b.as_deref().map(|b| trace_error_scale(&b.trace)))
    });
    Memo::new(move |_| {
        let own = st
            .run
            .with(|r| r.as_ref().ok().map(|run| trace_error_scale(&run.trace)))?;
        Some(match st.view.error_scale.get() {
            ScaleLock::Run => own,
            ScaleLock::Locked(v) => v,
            ScaleLock::Baseline => baseline.get().unwrap_or(own),
        })
    })
}

/// Draw the time cursor (reference and actual position at the cursor's time) on the
/// overlay, with the last draw's transform.
fn draw_overlay(st: AppState, c: Canvases) {
    let (Some(el), Some(s), Some(t)) = (
        c.overlay.get_untracked(),
        c.surf.get_value(),
        c.transform.get_value(),
    ) else {
        return;
    };
    let pal = Palette::of(st.theme.current.get_untracked());
    let k = st.view.exaggeration.get_untracked();
    let marks = st.view.cursor.get_untracked().and_then(|c| {
        st.run.with_untracked(|r| {
            let run = r.as_ref().ok()?;
            let tr = &run.trace;
            if tr.is_empty() {
                return None;
            }
            let i =
                tr.t.partition_point(|&x| x <= c)
                    .saturating_sub(1)
                    .min(tr.len() - 1);
            Some((
                (tr.xd[i] * contour::PER_METRE, tr.yd[i] * contour::PER_METRE),
                contour::shown_point(tr, i, k),
            ))
        })
    });
    contour::draw_cursor(&el, &s, &t, marks, &pal);
}

/// The effects that draw the plot (on any change of what it shows) and the cursor (on a
/// move of the cursor).
pub fn draw_on_change(st: AppState, c: Canvases, scale: Memo<Option<f64>>) {
    Effect::new(move |_| {
        let Some(el) = c.canvas.get() else { return };
        st.view.layout_tick.track();
        let pal = Palette::of(st.theme.current.get());
        let Some(s) = canvas_size::fit(&el) else {
            return;
        };
        let run = st.run.get();
        let baseline = st.overlays.baseline.get();
        let log = st.overlays.imported.get();
        let selected = st.view.selected_point.get();
        let view = st.view.frozen_view.get().or(st.view.contour_view.get());
        let k = st.view.exaggeration.get();
        st.curve.with(|curve| {
            let trace = run.as_ref().ok().map(|r| &r.trace);
            let error_max = scale.get().unwrap_or(1e-9);
            let scene = ContourScene {
                curve,
                trace,
                error_max,
                baseline: baseline.as_deref().map(|b| &b.trace),
                log: log.as_deref().map(|l| &l.trace),
                exaggeration: k,
                selected,
                view,
                palette: &pal,
            };
            match contour::draw(&el, &s, &scene) {
                Ok(t) => {
                    let handles: Vec<String> = contour::points_shown(curve)
                        .iter()
                        .map(|&(x, y)| {
                            let (px, py) = t.to_pixel(x, y);
                            format!("{px:.1},{py:.1}")
                        })
                        .collect();
                    let _ = el.set_attribute("data-handles", &handles.join(";"));
                    // The view drawn (cm), for tests and scripts.
                    let _ = el.set_attribute(
                        "data-view",
                        &format!("{},{},{},{}", t.x.lo, t.x.hi, t.y.lo, t.y.hi),
                    );
                    c.transform.set_value(Some(t));
                    c.surf.set_value(Some(s));
                }
                Err(e) => leptos::logging::error!("contour plot failed: {e}"),
            }
        });
        draw_overlay(st, c);
        st.timer.mark_drawn();
    });
    Effect::new(move |_| {
        st.view.cursor.track();
        draw_overlay(st, c);
    });
}
