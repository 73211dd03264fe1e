//! Edits of the scenario's contour, as [`AppState`] methods: move, insert and remove a
//! control point, set its weight. They go through [`AppState::edit_curve`] (the core's
//! editing methods keep the knot vector valid) and keep the selected point in step.
//! Coordinates are in [`contour::UNIT`], as the editors show them.

use leptos::prelude::*;
use xytune_core::Vec2;

use crate::plots::contour;
use crate::state::AppState;

/// One nudge of a point (arrow key, nudge button): 0.5 mm, in [`contour::UNIT`].
pub const NUDGE: f64 = 5e-4 * contour::PER_METRE;

/// Largest coordinate a point can be dragged to, in [`contour::UNIT`] (1 m).
pub const LIMIT: f64 = contour::PER_METRE;

/// Largest weight the editor accepts.
pub const MAX_WEIGHT: f64 = 100.0;

impl AppState {
    /// Move point `i` of the scenario's contour to `(x, y)` in [`contour::UNIT`]. A
    /// position beyond ±[`LIMIT`] is refused (the status line says so), not clamped.
    pub fn move_point(&self, i: usize, x: f64, y: f64) -> bool {
        if x.abs() > LIMIT || y.abs() > LIMIT {
            self.say(format!(
                "A control point must stay within ±{LIMIT} {}; it was not moved there.",
                contour::UNIT
            ));
            return false;
        }
        let (x, y) = (x / contour::PER_METRE, y / contour::PER_METRE);
        self.edit_curve(|c| c.with_point_moved(i, Vec2::new(x, y)))
    }

    /// Insert a point on the polygon edge after `i` by knot insertion (the curve does not
    /// change); it becomes the selection.
    pub fn insert_point_after(&self, i: usize) -> bool {
        let ok = self.edit_curve(|c| c.with_point_inserted(i));
        if ok {
            self.view.selected_point.set(Some(i + 1));
        }
        ok
    }

    /// Insert a point on the polygon edge from point `i` to point `i + 1`, at `fraction` of
    /// its length, by knot insertion (the curve does not change); it becomes the selection.
    pub fn insert_point_on_edge(&self, i: usize, fraction: f64) -> bool {
        let ok = self.edit_curve(|c| c.with_point_inserted_on_edge(i, fraction));
        if ok {
            self.view.selected_point.set(Some(i + 1));
        }
        ok
    }

    /// Remove point `i`; the selection moves to its predecessor.
    pub fn remove_point(&self, i: usize) -> bool {
        let ok = self.edit_curve(|c| c.with_point_removed(i));
        if ok {
            self.view.selected_point.set(Some(i.saturating_sub(1)));
        }
        ok
    }

    /// Give point `i` the weight `w`.
    pub fn set_point_weight(&self, i: usize, w: f64) -> bool {
        self.edit_curve(|c| c.with_weight(i, w))
    }
}
