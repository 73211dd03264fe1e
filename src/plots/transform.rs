//! The data-to-pixel mapping of a chart, kept pure so it can be unit-tested and reused to map
//! a pointer back to data (dragging a control point, zooming the time axis).

/// A closed interval of data values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Span {
    /// `lo..hi`; the ends are swapped if given in the wrong order.
    pub fn new(a: f64, b: f64) -> Self {
        if a <= b {
            Span { lo: a, hi: b }
        } else {
            Span { lo: b, hi: a }
        }
    }

    /// `hi - lo`.
    pub fn len(&self) -> f64 {
        self.hi - self.lo
    }

    /// Whether the span has (nearly) no length.
    pub fn is_empty(&self) -> bool {
        self.len().abs() < f64::EPSILON * self.hi.abs().max(self.lo.abs()).max(1.0)
    }

    /// The span scaled by `factor` about `about` (which keeps its place): below 1 zooms in.
    pub fn zoom(&self, factor: f64, about: f64) -> Span {
        Span::new(
            about - (about - self.lo) * factor,
            about + (self.hi - about) * factor,
        )
    }

    /// Middle value.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// The span grown by `fraction` of its length on each side; an empty span becomes
    /// `±unit` around its value so a flat series still gets a visible axis.
    pub fn padded(&self, fraction: f64, unit: f64) -> Span {
        if self.is_empty() || !self.len().is_finite() {
            let m = if self.mid().is_finite() {
                self.mid()
            } else {
                0.0
            };
            return Span::new(m - unit, m + unit);
        }
        let d = self.len() * fraction;
        Span::new(self.lo - d, self.hi + d)
    }
}

/// A rectangle in canvas CSS pixels (origin top-left, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRect {
    /// Left edge.
    pub left: f64,
    /// Top edge.
    pub top: f64,
    /// Width (> 0).
    pub width: f64,
    /// Height (> 0).
    pub height: f64,
}

impl PixelRect {
    /// Whether `(px, py)` lies inside (edges included).
    pub fn contains(&self, px: f64, py: f64) -> bool {
        px >= self.left
            && px <= self.left + self.width
            && py >= self.top
            && py <= self.top + self.height
    }
}

/// Linear map between data coordinates (x right, y up) and the plot area of a canvas in CSS
/// pixels (y down). Every chart draw returns the transform it used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotTransform {
    /// Data range on the horizontal axis.
    pub x: Span,
    /// Data range on the vertical axis.
    pub y: Span,
    /// Plot area in CSS pixels.
    pub area: PixelRect,
}

impl PlotTransform {
    /// Data → CSS pixel.
    pub fn to_pixel(&self, x: f64, y: f64) -> (f64, f64) {
        let a = &self.area;
        (
            a.left + (x - self.x.lo) / self.x.len() * a.width,
            a.top + (self.y.hi - y) / self.y.len() * a.height,
        )
    }

    /// CSS pixel → data (the inverse of [`PlotTransform::to_pixel`]).
    pub fn to_data(&self, px: f64, py: f64) -> (f64, f64) {
        let a = &self.area;
        (
            self.x.lo + (px - a.left) / a.width * self.x.len(),
            self.y.hi - (py - a.top) / a.height * self.y.len(),
        )
    }

    /// Data units per CSS pixel horizontally.
    pub fn x_per_pixel(&self) -> f64 {
        self.x.len() / self.area.width
    }

    /// Index and pixel distance of the point of `points` (data) nearest to `(px, py)`
    /// (CSS pixels), if any lies within `radius` pixels.
    pub fn hit(&self, points: &[(f64, f64)], px: f64, py: f64, radius: f64) -> Option<usize> {
        points
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let (qx, qy) = self.to_pixel(x, y);
                (i, (qx - px).hypot(qy - py))
            })
            .filter(|&(_, d)| d <= radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }
}

/// Plot-area margins of a chart, in CSS pixels (label areas included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Space left of the plot area (y labels).
    pub left: f64,
    /// Space right of the plot area.
    pub right: f64,
    /// Space above the plot area.
    pub top: f64,
    /// Space below the plot area (x labels).
    pub bottom: f64,
}

impl Margins {
    /// The plot area of a `width × height` canvas (never smaller than 1 px).
    pub fn area(&self, width: f64, height: f64) -> PixelRect {
        PixelRect {
            left: self.left,
            top: self.top,
            width: (width - self.left - self.right).max(1.0),
            height: (height - self.top - self.bottom).max(1.0),
        }
    }
}

/// Ranges that show `x` × `y` in `area` with the same scale on both axes (a circle stays
/// round), centred on the data.
pub fn fit_equal_aspect(x: Span, y: Span, area: PixelRect) -> (Span, Span) {
    let sx = x.len() / area.width;
    let sy = y.len() / area.height;
    let s = sx.max(sy).max(f64::MIN_POSITIVE);
    let hw = 0.5 * s * area.width;
    let hh = 0.5 * s * area.height;
    (
        Span::new(x.mid() - hw, x.mid() + hw),
        Span::new(y.mid() - hh, y.mid() + hh),
    )
}

/// A view of the contour plot: the data ranges shown, with one scale on both axes.
pub type View = (Span, Span);

/// Limits of a zoomed contour view, in the plot's data units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewLimits {
    /// Shortest side of the view.
    pub min_side: f64,
    /// Longest side of the view.
    pub max_side: f64,
    /// Largest distance of the view's centre from the origin on either axis.
    pub reach: f64,
}

/// `view` zoomed by `factor` (< 1 zooms in) about the data point `about`, which stays at
/// the same place on screen. Both axes scale by one factor, so the aspect is kept; the
/// factor is limited so that the sides stay within `limits`, and the centre is kept within
/// its reach. A factor that is not finite and positive leaves the view as it is.
pub fn zoom_view(view: View, factor: f64, about: (f64, f64), limits: ViewLimits) -> View {
    let about = (
        about.0.clamp(view.0.lo, view.0.hi),
        about.1.clamp(view.1.lo, view.1.hi),
    );
    scale_view(view, factor, about, limits)
}

/// `view` scaled by `factor` about `about`, which may lie outside the view and still keeps
/// its place on screen; the factor and the centre are limited as in [`zoom_view`].
fn scale_view(view: View, factor: f64, about: (f64, f64), limits: ViewLimits) -> View {
    let (x, y) = view;
    if !(factor.is_finite() && factor > 0.0 && about.0.is_finite() && about.1.is_finite()) {
        return view;
    }
    let short = x.len().min(y.len());
    let long = x.len().max(y.len());
    let f = if factor < 1.0 {
        factor.max(limits.min_side / short).min(1.0)
    } else {
        factor.min(limits.max_side / long).max(1.0)
    };
    if !(f.is_finite() && f > 0.0) {
        return view;
    }
    let scale = |s: Span, a: f64| Span::new(a - (a - s.lo) * f, a + (s.hi - a) * f);
    pan_view((scale(x, about.0), scale(y, about.1)), 0.0, 0.0, limits)
}

/// `view` moved by `(dx, dy)` data units, its centre kept within `limits.reach`.
pub fn pan_view(view: View, dx: f64, dy: f64, limits: ViewLimits) -> View {
    let shift = |s: Span, d: f64| {
        let d = if d.is_finite() { d } else { 0.0 };
        let mid = (s.mid() + d).clamp(-limits.reach, limits.reach);
        let d = mid - s.mid();
        Span::new(s.lo + d, s.hi + d)
    };
    (shift(view.0, dx), shift(view.1, dy))
}

/// The point halfway between two fingers (pixels).
pub fn midpoint(p: [(f64, f64); 2]) -> (f64, f64) {
    (0.5 * (p[0].0 + p[1].0), 0.5 * (p[0].1 + p[1].1))
}

/// A two-finger pinch: `start` is the view when the second finger came down, `per_pixel`
/// its data units per CSS pixel and `anchor` the data point under the fingers' midpoint
/// then; `from` and `to` are the two fingers' pixel positions then and now. The scale
/// changes by the ratio of the fingers' distances (apart zooms in) about the anchor, and
/// the anchor follows the midpoint as it moves: what is under the fingers stays under
/// them, within `limits`. Fingers that started at one spot only pan; a position that is
/// not a number leaves the view as it started.
pub fn pinch_view(
    start: View,
    per_pixel: f64,
    anchor: (f64, f64),
    from: [(f64, f64); 2],
    to: [(f64, f64); 2],
    limits: ViewLimits,
) -> View {
    if !from
        .iter()
        .chain(&to)
        .all(|p| p.0.is_finite() && p.1.is_finite())
    {
        return start;
    }
    let dist = |p: [(f64, f64); 2]| (p[1].0 - p[0].0).hypot(p[1].1 - p[0].1);
    let (d0, d1) = (dist(from), dist(to));
    let zoomed = if d0 > 0.0 && d1 > 0.0 {
        // Not clamped into the view, unlike the wheel's anchor: fingers that came down in
        // the plot's margin keep what is under them there.
        scale_view(start, d0 / d1, anchor, limits)
    } else {
        start
    };
    // The factor the limits allowed, so the pan below is in the zoomed view's pixels.
    let f = zoomed.0.len() / start.0.len();
    let scale = if f.is_finite() {
        per_pixel * f
    } else {
        per_pixel
    };
    let ((x0, y0), (x1, y1)) = (midpoint(from), midpoint(to));
    // Screen y grows downwards, data y upwards.
    pan_view(zoomed, -(x1 - x0) * scale, (y1 - y0) * scale, limits)
}

/// The visible time window of the time plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    /// Start, s.
    pub t0: f64,
    /// End, s.
    pub t1: f64,
}

impl TimeWindow {
    /// Shortest window allowed, s.
    pub const MIN_SPAN: f64 = 1e-3;

    /// The window `[t0, t1]`, ordered.
    pub fn new(a: f64, b: f64) -> Self {
        let s = Span::new(a, b);
        TimeWindow { t0: s.lo, t1: s.hi }
    }

    /// Length, s.
    pub fn span(&self) -> f64 {
        self.t1 - self.t0
    }

    /// Zoom by `factor` (< 1 zooms in) keeping time `about` at the same place, then keep
    /// the result inside `full`.
    pub fn zoom(&self, factor: f64, about: f64, full: TimeWindow) -> TimeWindow {
        let about = about.clamp(self.t0, self.t1);
        let span = (self.span() * factor).clamp(Self::MIN_SPAN.min(full.span()), full.span());
        let left = if self.span() > 0.0 {
            (about - self.t0) / self.span()
        } else {
            0.5
        };
        TimeWindow::new(about - left * span, about - left * span + span).within(full)
    }

    /// Shift by `dt` seconds, staying inside `full`.
    pub fn pan(&self, dt: f64, full: TimeWindow) -> TimeWindow {
        TimeWindow::new(self.t0 + dt, self.t1 + dt).within(full)
    }

    /// The same length moved (and if needed shortened) to lie inside `full`.
    pub fn within(&self, full: TimeWindow) -> TimeWindow {
        let span = self.span().min(full.span());
        let t0 = self.t0.clamp(full.t0, full.t1 - span);
        TimeWindow { t0, t1: t0 + span }
    }

    /// Whether this window shows all of `full`.
    pub fn covers(&self, full: TimeWindow) -> bool {
        self.t0 <= full.t0 && self.t1 >= full.t1
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_span_zooms_about_a_value_that_keeps_its_place() {
        let s = Span::new(-2.0, 6.0);
        let z = s.zoom(0.5, 2.0);
        assert_eq!((z.lo, z.hi), (0.0, 4.0));
        let z = s.zoom(0.5, -2.0);
        assert_eq!((z.lo, z.hi), (-2.0, 2.0));
        let z = s.zoom(1.25, 6.0);
        assert_eq!((z.lo, z.hi), (-4.0, 6.0));
    }

    fn transform() -> PlotTransform {
        PlotTransform {
            x: Span::new(-30.0, 30.0),
            y: Span::new(-10.0, 50.0),
            area: PixelRect {
                left: 40.0,
                top: 10.0,
                width: 300.0,
                height: 300.0,
            },
        }
    }

    #[test]
    fn pixel_data_round_trip() {
        let t = transform();
        for &(x, y) in &[(0.0, 0.0), (-30.0, 50.0), (12.5, -3.25), (29.0, 49.0)] {
            let (px, py) = t.to_pixel(x, y);
            let (bx, by) = t.to_data(px, py);
            assert!((bx - x).abs() < 1e-9 && (by - y).abs() < 1e-9);
        }
        assert_eq!(t.to_pixel(-30.0, 50.0), (40.0, 10.0));
        assert_eq!(t.to_pixel(30.0, -10.0), (340.0, 310.0));
    }

    #[test]
    fn hit_finds_nearest_within_radius() {
        let t = transform();
        let pts = [(0.0, 0.0), (1.0, 0.0), (20.0, 20.0)];
        let (px, py) = t.to_pixel(0.9, 0.1);
        assert_eq!(t.hit(&pts, px, py, 8.0), Some(1));
        assert_eq!(t.hit(&pts, 0.0, 0.0, 8.0), None);
    }

    #[test]
    fn equal_aspect_keeps_scale() {
        let area = PixelRect {
            left: 0.0,
            top: 0.0,
            width: 400.0,
            height: 200.0,
        };
        let (x, y) = fit_equal_aspect(Span::new(-1.0, 1.0), Span::new(-1.0, 1.0), area);
        assert!((x.len() / area.width - y.len() / area.height).abs() < 1e-12);
        assert!(x.lo <= -1.0 && x.hi >= 1.0 && y.lo <= -1.0 && y.hi >= 1.0);
    }

    const LIMITS: ViewLimits = ViewLimits {
        min_side: 1e-4,
        max_side: 400.0,
        reach: 200.0,
    };

    #[test]
    fn view_zoom_keeps_its_anchor_and_aspect() {
        let v = (Span::new(-4.0, 4.0), Span::new(-3.0, 3.0));
        let about = (1.0, -2.0);
        let z = zoom_view(v, 0.25, about, LIMITS);
        assert!((z.0.len() - 2.0).abs() < 1e-12 && (z.1.len() - 1.5).abs() < 1e-12);
        // The anchor keeps its fraction of the width and height.
        let frac = |s: Span, a: f64| (a - s.lo) / s.len();
        assert!((frac(z.0, about.0) - frac(v.0, about.0)).abs() < 1e-12);
        assert!((frac(z.1, about.1) - frac(v.1, about.1)).abs() < 1e-12);
        // Zooming back out returns the view.
        let back = zoom_view(z, 4.0, about, LIMITS);
        assert!((back.0.lo - v.0.lo).abs() < 1e-12 && (back.1.hi - v.1.hi).abs() < 1e-12);
    }

    #[test]
    fn view_zoom_and_pan_stay_within_their_limits() {
        let v = (Span::new(-4.0, 4.0), Span::new(-3.0, 3.0));
        let tiny = zoom_view(v, 1e-9, (0.0, 0.0), LIMITS);
        assert!((tiny.1.len() - LIMITS.min_side).abs() < 1e-15, "{tiny:?}");
        assert!(
            (tiny.0.len() / tiny.1.len() - 8.0 / 6.0).abs() < 1e-9,
            "aspect kept"
        );
        // Already at the limit: zooming in further changes nothing, zooming out works.
        assert_eq!(zoom_view(tiny, 0.5, (0.0, 0.0), LIMITS), tiny);
        assert!(zoom_view(tiny, 2.0, (0.0, 0.0), LIMITS).1.len() > tiny.1.len());
        let huge = zoom_view(v, 1e9, (0.0, 0.0), LIMITS);
        assert!((huge.0.len() - LIMITS.max_side).abs() < 1e-9, "{huge:?}");
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(zoom_view(v, bad, (0.0, 0.0), LIMITS), v);
        }
        let far = pan_view(v, 1e6, -1e6, LIMITS);
        assert_eq!((far.0.mid(), far.1.mid()), (LIMITS.reach, -LIMITS.reach));
        assert!((far.0.len() - 8.0).abs() < 1e-9, "panning keeps the size");
        assert_eq!(pan_view(v, f64::NAN, 0.0, LIMITS), v);
    }

    #[test]
    fn a_pinch_keeps_what_is_under_the_fingers_under_them() {
        // 10 cm by 5 cm on 1000 × 500 px: 1e-4 m per pixel, data y = 0.05 − 1e-4·py.
        let v = (Span::new(0.0, 0.1), Span::new(0.0, 0.05));
        let per_px = 1e-4;
        let to_data = |view: View, (px, py): (f64, f64)| {
            let s = view.0.len() / 1000.0;
            (view.0.lo + px * s, view.1.hi - py * s)
        };
        let from = [(400.0, 200.0), (600.0, 200.0)];
        let anchor = to_data(v, (500.0, 200.0));
        // Apart to twice the distance about a fixed midpoint: twice the zoom, same anchor.
        let z = pinch_view(
            v,
            per_px,
            anchor,
            from,
            [(300.0, 200.0), (700.0, 200.0)],
            LIMITS,
        );
        assert!(
            (z.0.len() - 0.05).abs() < 1e-15 && (z.1.len() - 0.025).abs() < 1e-15,
            "{z:?}"
        );
        let (ax, ay) = to_data(z, (500.0, 200.0));
        assert!((ax - anchor.0).abs() < 1e-15 && (ay - anchor.1).abs() < 1e-15);
        // Together and moved: the anchor follows the midpoint to (250, 300) px.
        let to = [(200.0, 300.0), (300.0, 300.0)];
        let m = pinch_view(v, per_px, anchor, from, to, LIMITS);
        assert!((m.0.len() - 0.2).abs() < 1e-15, "{m:?}");
        let (ax, ay) = to_data(m, (250.0, 300.0));
        assert!(
            (ax - anchor.0).abs() < 1e-12 && (ay - anchor.1).abs() < 1e-12,
            "{ax} {ay}"
        );
        // Fingers that started at one spot pan only; no spread keeps the scale exactly.
        let p = pinch_view(v, per_px, anchor, [(5.0, 5.0); 2], [(15.0, 5.0); 2], LIMITS);
        assert_eq!(p.0.len(), v.0.len());
        assert!((p.0.lo + 1e-3).abs() < 1e-15, "{p:?}");
        // A spread beyond the limits is held at them, and the pan uses the scale allowed.
        let deep = pinch_view(
            v,
            per_px,
            anchor,
            from,
            [(-1e9, 200.0), (1e9, 200.0)],
            LIMITS,
        );
        assert!((deep.1.len() - LIMITS.min_side).abs() < 1e-15, "{deep:?}");
        // Fingers whose midpoint is in the plot's margin, left of the view (px −50): what
        // is under it stays there, where the wheel's zoom would clamp it to the edge.
        let edge = [(-100.0, 200.0), (0.0, 200.0)];
        let outside = to_data(v, (-50.0, 200.0));
        assert!(outside.0 < v.0.lo);
        let o = pinch_view(
            v,
            per_px,
            outside,
            edge,
            [(-150.0, 200.0), (50.0, 200.0)],
            LIMITS,
        );
        assert!((o.0.len() - 0.05).abs() < 1e-15, "{o:?}");
        let (ox, oy) = to_data(o, (-50.0, 200.0));
        assert!(
            (ox - outside.0).abs() < 1e-15 && (oy - outside.1).abs() < 1e-15,
            "{ox} {oy}"
        );
        assert_eq!(zoom_view(v, 0.5, outside, LIMITS).0.lo, v.0.lo);
        assert_eq!(zoom_view(v, 0.5, (f64::NAN, 0.0), LIMITS), v);
        let nan = pinch_view(
            v,
            per_px,
            anchor,
            from,
            [(f64::NAN, 0.0), (1.0, 1.0)],
            LIMITS,
        );
        assert_eq!(nan, v);
    }

    #[test]
    fn zoom_keeps_anchor_and_stays_inside() {
        let full = TimeWindow::new(0.0, 10.0);
        let z = full.zoom(0.5, 2.0, full);
        assert!((z.span() - 5.0).abs() < 1e-12);
        assert!(
            (z.t0 - 1.0).abs() < 1e-12,
            "anchor 2 s stays at 20 % of the width"
        );
        let out = z.zoom(4.0, 5.0, full);
        assert_eq!(out, full);
        let p = z.pan(100.0, full);
        assert!((p.t1 - 10.0).abs() < 1e-12 && (p.span() - 5.0).abs() < 1e-12);
    }
}
