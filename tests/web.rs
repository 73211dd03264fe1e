//! Headless-browser tests of the dashboard (run with `wasm-pack test --headless --chrome`):
//! mount the app, act on the DOM, check the DOM; plus the pure state and geometry logic
//! compiled for wasm32.
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::any::Any;

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;
use wasm_bindgen_test::*;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_web::notice::NoticeKind;
use xytune_web::plots::transform::{PixelRect, PlotTransform, Span, TimeWindow};
use xytune_web::startup::{self, Startup};
use xytune_web::{bench_timing, run, state, storage};

wasm_bindgen_test_configure!(run_in_browser);

fn window() -> web_sys::Window {
    web_sys::window().expect("window")
}

fn document() -> web_sys::Document {
    window().document().expect("document")
}

/// Wait `ms` milliseconds (lets effects, memos and timers run).
async fn sleep(ms: i32) {
    let p = js_sys::Promise::new(&mut |resolve, _| {
        window()
            .set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms)
            .expect("setTimeout");
    });
    wasm_bindgen_futures::JsFuture::from(p)
        .await
        .expect("sleep");
}

/// Forget what earlier tests left in the page: storage, URL fragment, timings.
fn clean_environment(fragment: Option<&str>) {
    if let Some(s) = window().local_storage().ok().flatten() {
        s.clear().expect("clear storage");
    }
    let href = window().location().href().expect("href");
    let base = href.split('#').next().unwrap_or_default().to_string();
    let url = match fragment {
        Some(f) => format!("{base}{f}"),
        None => base,
    };
    window()
        .history()
        .expect("history")
        .replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&url))
        .expect("replaceState");
}

/// A mounted dashboard; unmounted and removed on drop.
struct Mounted {
    host: web_sys::HtmlElement,
    handle: Option<Box<dyn Any>>,
}

impl Drop for Mounted {
    fn drop(&mut self) {
        self.handle.take();
        self.host.remove();
    }
}

impl Mounted {
    fn find(&self, testid: &str) -> Option<web_sys::Element> {
        self.host
            .query_selector(&format!("[data-testid=\"{testid}\"]"))
            .expect("query")
    }

    fn get(&self, testid: &str) -> web_sys::Element {
        self.find(testid)
            .unwrap_or_else(|| panic!("[data-testid={testid}] is rendered"))
    }

    fn text(&self, testid: &str) -> String {
        self.get(testid).text_content().unwrap_or_default()
    }

    fn input(&self, testid: &str) -> web_sys::HtmlInputElement {
        self.get(testid).dyn_into().expect("an input")
    }

    fn click(&self, testid: &str) {
        let el: web_sys::HtmlElement = self.get(testid).dyn_into().expect("html element");
        el.click();
    }

    /// Type `value` into a text input or choose it in a select, then fire `change`.
    fn change(&self, testid: &str, value: &str) {
        let el = self.get(testid);
        if let Some(i) = el.dyn_ref::<web_sys::HtmlInputElement>() {
            i.set_value(value);
        } else if let Some(s) = el.dyn_ref::<web_sys::HtmlSelectElement>() {
            s.set_value(value);
        }
        let ev = web_sys::Event::new("change").expect("event");
        el.dispatch_event(&ev).expect("dispatch");
    }

    fn key(&self, testid: &str, key: &str) {
        let init = web_sys::KeyboardEventInit::new();
        init.set_key(key);
        init.set_bubbles(true);
        let ev = web_sys::KeyboardEvent::new_with_keyboard_event_init_dict("keydown", &init)
            .expect("keyboard event");
        self.get(testid).dispatch_event(&ev).expect("dispatch");
    }
}

fn host() -> web_sys::HtmlElement {
    let doc = document();
    let host = doc.create_element("div").expect("div");
    doc.body()
        .expect("body")
        .append_child(&host)
        .expect("append");
    host.dyn_into().expect("html element")
}

/// Mount the app as a visitor would open it (URL fragment / storage as set up).
async fn mount_app() -> Mounted {
    let host = host();
    let handle = leptos::mount::mount_to(host.clone(), xytune_web::App);
    sleep(60).await;
    Mounted {
        host,
        handle: Some(Box::new(handle)),
    }
}

/// Mount the dashboard with an explicit opening scenario.
async fn mount_with(startup: Startup) -> Mounted {
    let host = host();
    let handle = leptos::mount::mount_to(host.clone(), move || {
        view! { <xytune_web::Dashboard startup=startup /> }
    });
    sleep(60).await;
    Mounted {
        host,
        handle: Some(Box::new(handle)),
    }
}

fn is_micrometres(text: &str) -> bool {
    let Some(num) = text.strip_suffix(" µm") else {
        return false;
    };
    let decimals = num.split('.').nth(1).map(str::len);
    num.parse::<f64>().is_ok_and(f64::is_finite) && decimals == Some(2)
}

fn timings_len() -> u32 {
    js_sys::Reflect::get(&window(), &bench_timing::TIMINGS_GLOBAL.into())
        .ok()
        .and_then(|v| v.dyn_into::<js_sys::Array>().ok())
        .map(|a| a.length())
        .unwrap_or(0)
}

// ---- pure logic, compiled for the browser ------------------------------------------------

#[wasm_bindgen_test]
fn pointer_data_transform_round_trips() {
    let t = PlotTransform {
        x: Span::new(-31.25, 31.25),
        y: Span::new(-31.25, 31.25),
        area: PixelRect {
            left: 52.0,
            top: 12.0,
            width: 362.0,
            height: 362.0,
        },
    };
    for &(x, y) in &[(0.0, 0.0), (25.0, -25.0), (-31.25, 31.25), (3.3, 7.7)] {
        let (px, py) = t.to_pixel(x, y);
        let (bx, by) = t.to_data(px, py);
        assert!((bx - x).abs() < 1e-9 && (by - y).abs() < 1e-9, "({x}, {y})");
    }
    let (px, py) = t.to_pixel(-31.25, 31.25);
    assert_eq!((px, py), (52.0, 12.0), "top-left corner of the plot area");
    let pts = [(25.0, 0.0), (25.0, 25.0)];
    let (hx, hy) = t.to_pixel(25.0, 25.0);
    assert_eq!(t.hit(&pts, hx + 3.0, hy - 2.0, 10.0), Some(1));
}

#[wasm_bindgen_test]
fn time_window_zoom_and_pan_stay_in_the_run() {
    let full = TimeWindow::new(0.0, 10.0);
    let z = full.zoom(0.25, 5.0, full);
    assert!((z.span() - 2.5).abs() < 1e-12);
    assert!(z.t0 >= 0.0 && z.t1 <= 10.0);
    let p = z.pan(-100.0, full);
    assert_eq!(p.t0, 0.0);
    assert!(full.zoom(10.0, 1.0, full).covers(full));
}

/// The opening scenario, an unreadable saved one being "moved" to `aside`.
fn resolve(link: Option<&str>, stored: Option<&str>) -> Startup {
    startup::resolve_startup(link, stored, |_| storage::KeptAside::Moved("aside".into()))
}

#[wasm_bindgen_test]
fn startup_prefers_a_valid_link_then_storage_then_default() {
    let stored = presets::for_contour(ContourPreset::Heart);
    let linked = presets::for_contour(ContourPreset::Star);
    let json = stored.to_json();

    let s = resolve(Some(&linked.to_token()), Some(&json));
    assert_eq!(s.scenario, linked);
    assert!(s.notice.is_none());

    let s = resolve(Some("xy1.%%%not-base64"), Some(&json));
    assert_eq!(
        s.scenario, stored,
        "a bad link falls back to the saved scenario"
    );
    let n = s.notice.expect("the bad link is reported");
    assert_eq!(n.kind, NoticeKind::Link);
    assert!(n.text.contains("base64"), "{}", n.text);
    assert!(n.text.contains("last saved"), "{}", n.text);

    let s = resolve(Some("xy9.AAAA"), None);
    assert_eq!(s.scenario, startup::default_scenario());
    assert!(s.notice.expect("reported").text.contains("version"));

    let s = resolve(None, Some("{ not json"));
    assert_eq!(s.scenario, startup::default_scenario());
    let n = s.notice.expect("reported");
    assert_eq!(n.kind, NoticeKind::Storage);
    assert_eq!(n.kept_as.as_deref(), Some("aside"));
    assert!(n.text.contains("“aside”"), "{}", n.text);

    let s = resolve(None, None);
    assert_eq!(s.scenario, startup::default_scenario());
    assert!(s.notice.is_none());
}

#[wasm_bindgen_test]
fn hostile_tokens_name_their_problem() {
    let mut nan = presets::reproduction();
    nan.plant.x.mass = f64::NAN;
    let mut knots = presets::reproduction();
    knots.contour.knots[4] = 0.1;
    let mut huge = presets::reproduction();
    huge.contour.points = vec![[0.0, 0.0]; 5000];
    huge.contour.weights = vec![1.0; 5000];
    let cases = [
        (nan.to_token(), "plant.x.mass"),
        (knots.to_token(), "knots"),
        (huge.to_token(), "points"),
        ("xy1.".to_string() + "A".repeat(20).as_str(), "token"),
    ];
    for (token, needle) in cases {
        let s = resolve(Some(&token), None);
        assert_eq!(s.scenario, startup::default_scenario());
        let text = s.notice.expect("reported").text;
        assert!(text.contains(needle), "{needle:?} in {text:?}");
    }
}

/// The messages of the worker's answer to `request`, in order, with their transfer lists.
fn answered(request: &wasm_bindgen::JsValue) -> Vec<(wasm_bindgen::JsValue, js_sys::Array)> {
    let mut out = Vec::new();
    xytune_worker::answer(request, |msg, transfer| out.push((msg.into(), transfer)));
    out
}

#[wasm_bindgen_test]
fn a_worker_request_answered_and_unpacked_is_the_run_itself() {
    // The page and the worker speak through `request`, `answer`, `read` and `unpack`; here
    // all of them run in this thread, so the round trip itself is what is checked.
    let mut s = presets::reproduction();
    s.duration = 0.5;
    let msgs = answered(&xytune_worker::request(7, &s).into());
    assert_eq!(msgs.len(), 2, "the run, then its scores");
    let (run, transfer) = &msgs[0];
    assert!(transfer.length() > 0, "the trace's buffers are transferred");
    let r = xytune_worker::unpack(run).expect("a reply");
    assert_eq!(r.id, 7);
    let got = r.outcome.expect("a run");
    let want = xytune_core::sim::run(&s).expect("valid");
    assert_eq!(got.trace, want);
    let curve = s.contour.build().expect("contour");
    let metrics = xytune_core::metrics::Metrics::of(&want, &curve);
    assert!(
        xytune_worker::unpack(&msgs[1].0).is_none(),
        "the scores are not a run"
    );
    match xytune_worker::read(&msgs[1].0) {
        Some(xytune_worker::Message::Scores(7, scores)) if scores.is_ok() => {
            let scores = scores.expect("ok");
            assert_eq!(scores.metrics, metrics);
            let d = xytune_core::diagnostics::Diagnostics::of(&s, &want).expect("valid");
            assert_eq!(scores.diagnostics, Some(d), "the diagnostics, to the bit");
            assert!(scores.trials.is_empty(), "no ILC, no trials");
        }
        other => panic!("the scores of run 7, not {other:?}"),
    }

    // The same reply copied a column at a time (as the page does for a long run).
    let msgs = answered(&xytune_worker::request(8, &s).into());
    let mut u = xytune_worker::Unpacking::of(&msgs[0].0).expect("a reply");
    let total = u.samples_left();
    assert_eq!(total, want.len() * want.columns().len());
    u.step(1);
    assert_eq!(
        u.samples_left(),
        total - want.len(),
        "one column per step of 1"
    );
    u.step(3 * want.len());
    assert_eq!(u.samples_left(), total - 4 * want.len());
    let stepped = u.finish().outcome.expect("a run");
    assert_eq!(stepped.trace, want);

    // Scores that cannot be read name the problem.
    let bad = js_sys::Object::new();
    for (k, v) in [("kind", "scores"), ("metrics", "{\"ate\": null}")] {
        js_sys::Reflect::set(&bad, &k.into(), &v.into()).expect("set");
    }
    js_sys::Reflect::set(&bad, &"id".into(), &9.into()).expect("set");
    match xytune_worker::read(&bad.into()) {
        Some(xytune_worker::Message::Scores(9, scores)) if scores.is_err() => {
            let e = scores.expect_err("an error");
            assert!(e.contains("bad metrics"), "{e}")
        }
        other => panic!("an error for run 9, not {other:?}"),
    }
}

#[wasm_bindgen_test]
fn an_ilc_run_through_the_worker_is_the_last_trial_with_every_trials_indices() {
    let mut s = xytune_core::presets::robustness_ilc();
    s.duration = 1.0;
    s.ilc = s.ilc.map(|i| xytune_core::ilc::IlcSpec { trials: 3, ..i });
    let msgs = answered(&xytune_worker::request(11, &s).into());
    let got = xytune_worker::unpack(&msgs[0].0)
        .expect("a reply")
        .outcome
        .expect("a run");
    let want = xytune_core::ilc::trials::run(&s).expect("valid");
    assert_eq!(got.trace, want.last, "the last trial, to the bit in wasm");
    match xytune_worker::read(&msgs[1].0) {
        Some(xytune_worker::Message::Scores(11, scores)) if scores.is_ok() => {
            let scores = scores.expect("ok");
            assert_eq!(scores.trials, want.metrics, "every trial's indices");
            assert_eq!(scores.metrics, want.metrics[2]);
        }
        other => panic!("the scores of run 11, not {other:?}"),
    }
}

#[wasm_bindgen_test]
fn cmac_weight_update_equals_one_cell_at_a_time_in_wasm() {
    // The wasm build updates full rows of the neighbourhood with SIMD (core's `full_row`):
    // it must give exactly the weights of the cell-by-cell rule, inside the range and at
    // its edges, with the bound reached.
    use xytune_core::cmac::{Basis, Cmac, CmacLayout};
    let mut c = Cmac::new(CmacLayout::default(), Basis::Gaussian);
    for k in 0..400 {
        let z = [
            1.3 * (k as f64 * 0.031).sin(),
            1.2 * (k as f64 * 0.017).cos(),
        ];
        c.associate(z);
        let gain = 0.6 * (k as f64 * 0.011).sin();
        let mut want = c.weights().to_vec();
        let mut y = 0.0;
        for (i, s) in c.active().collect::<Vec<_>>() {
            want[i] = (want[i] + gain * s).clamp(-0.8, 0.8);
            y += s * want[i];
        }
        let got = c.adapt_and_output(gain, 0.8, 0.0);
        assert_eq!(c.weights(), &want[..], "step {k}");
        assert!((got - y).abs() <= 1e-12 * y.abs().max(1.0), "{got} vs {y}");
    }
    assert!(
        c.weights().iter().any(|w| w.abs() == 0.8),
        "the bound was reached"
    );
}

#[wasm_bindgen_test]
fn a_bad_worker_request_gets_an_error_reply_naming_the_problem() {
    let set = |msg: &js_sys::Object, k: &str, v: &wasm_bindgen::JsValue| {
        js_sys::Reflect::set(msg, &k.into(), v).unwrap();
    };
    let mut nan = presets::reproduction();
    nan.plant.x.mass = f64::NAN;
    let cases = [
        (None, "no scenario"),
        (Some("{\"version\": 1".to_string()), "EOF while parsing"),
        (Some(serde_json::to_string(&nan).unwrap()), "plant.x.mass"),
    ];
    for (scenario, needle) in cases {
        let msg = js_sys::Object::new();
        set(&msg, "id", &3.into());
        if let Some(text) = scenario {
            set(&msg, "scenario", &text.into());
        }
        let msgs = answered(&msg.into());
        assert_eq!(msgs.len(), 1, "an error and no scores");
        let r = xytune_worker::unpack(&msgs[0].0).expect("a reply");
        assert_eq!(r.id, 3);
        let e = r.outcome.expect_err("refused");
        assert!(e.contains(needle), "{needle:?} in {e:?}");
    }
}

// ---- mounted components -------------------------------------------------------------------

#[wasm_bindgen_test]
async fn app_mounts_lists_presets_and_shows_metrics() {
    clean_environment(None);
    let app = mount_app().await;
    let select = app.get("preset-select");
    let shown: Vec<String> =
        std::iter::successors(select.first_element_child(), |e| e.next_element_sibling())
            .filter(|o| !o.has_attribute("hidden"))
            .filter_map(|o| o.get_attribute("value"))
            .collect();
    assert_eq!(
        shown,
        ["circle", "bowknot", "heart", "star"],
        "four presets; the custom entry is hidden while a preset is shown"
    );
    assert_eq!(app.text("point-count"), "7 control points");
    for id in [
        "metric-ate",
        "metric-tesd",
        "metric-max",
        "metric-contour-mean",
    ] {
        let t = app.text(id);
        assert!(is_micrometres(&t), "{id} = {t:?}");
    }
    assert!(app.text("metric-effort").ends_with(" A"));
    assert!(
        app.find("error-banner").is_none(),
        "no error on a clean start"
    );
    let canvas: web_sys::HtmlCanvasElement = app.get("contour-canvas").dyn_into().unwrap();
    assert!(canvas.width() > 0 && canvas.get_attribute("data-handles").is_some());
    let fragment = window().location().hash().unwrap();
    assert!(fragment.starts_with("#s=xy1."), "{fragment}");
}

#[wasm_bindgen_test]
async fn the_metrics_panel_keeps_the_last_indices_until_a_run_is_scored() {
    // A run from the worker reaches the page before its scores: until they come, the panel
    // shows the indices it showed (no blink on every drag step), then the new run's.
    clean_environment(None);
    let host = host();
    let shared: std::rc::Rc<std::cell::Cell<Option<state::AppState>>> = Default::default();
    let out = shared.clone();
    let handle = leptos::mount::mount_to(host.clone(), move || {
        let st = state::AppState::new(resolve(None, None));
        provide_context(st);
        out.set(Some(st));
        view! {
            <xytune_web::components::metrics_panel::MetricsPanel />
            <xytune_web::components::metrics_panel::ControllerDiagnostics />
        }
    });
    sleep(60).await;
    let panel = Mounted {
        host,
        handle: Some(Box::new(handle)),
    };
    let st = shared.get().expect("the state");
    let before = panel.text("metric-ate");
    assert!(is_micrometres(&before), "{before}");

    let mut s = presets::reproduction();
    s.duration = 2.0;
    let scored = run::simulate(&s).expect("a run");
    let metrics = scored.metrics_untracked().expect("scored here");
    let all_scores = scored.scores.get_untracked().expect("scored here");
    assert!(
        all_scores.diagnostics.is_some(),
        "diagnostics with the scores"
    );
    let pending = run::Run {
        scenario: scored.scenario.clone(),
        trace: scored.trace.clone(),
        scores: ArcRwSignal::new(None),
        curve: scored.curve.clone(),
        in_worker: true,
        pid: Default::default(),
    };
    let scores = pending.scores.clone();
    st.run.set(Ok(std::sync::Arc::new(pending)));
    sleep(20).await;
    assert!(
        panel.text("run-summary").contains("2000 samples"),
        "the new run is shown"
    );
    assert_eq!(panel.text("metric-ate"), before, "the last indices stay");

    scores.set(Some(all_scores));
    sleep(20).await;
    let diag = panel.text("diagnostics-x");
    assert!(
        diag.contains("network visited")
            && diag.contains("mean Σξ² 6.284")
            && diag.contains("terms adaptive"),
        "the controller block of a DFCMACSMC run: {diag}"
    );
    let after = panel.text("metric-ate");
    assert_ne!(after, before, "the new run's indices");
    let exact: f64 = panel
        .get("metric-ate")
        .get_attribute("data-value")
        .expect("data-value")
        .parse()
        .expect("a number");
    assert_eq!(exact, metrics.ate * 1e6, "its ATE in µm, to the bit");
}

#[wasm_bindgen_test]
async fn changing_preset_updates_point_count_and_metrics() {
    clean_environment(None);
    let app = mount_app().await;
    let ate_circle = app.text("metric-ate");
    app.change("preset-select", "star");
    sleep(60).await;
    assert_eq!(app.text("point-count"), "13 control points");
    let ate_star = app.text("metric-ate");
    assert!(is_micrometres(&ate_star));
    assert_ne!(ate_circle, ate_star, "a new contour gives a new run");
    app.change("preset-select", "heart");
    sleep(60).await;
    assert_eq!(app.text("point-count"), "7 control points");
    assert!(timings_len() >= 2, "edit-to-redraw timings are recorded");
}

#[wasm_bindgen_test]
async fn bad_token_shows_the_banner_and_keeps_the_default() {
    clean_environment(Some("#s=xy1.!!!definitely-not-base64"));
    let app = mount_app().await;
    let banner = app.text("error-banner");
    assert!(banner.contains("could not be opened"), "{banner}");
    assert!(banner.contains("base64"), "{banner}");
    assert!(banner.contains("default"), "{banner}");
    assert_eq!(app.text("point-count"), "7 control points");
    assert!(
        is_micrometres(&app.text("metric-ate")),
        "the page still works"
    );
    let fragment = window().location().hash().unwrap();
    let token = xytune_web::url::token_from_fragment(&fragment).unwrap();
    assert_eq!(
        xytune_core::scenario::Scenario::from_token(&token).unwrap(),
        startup::default_scenario(),
        "the URL now carries the scenario shown"
    );
    app.click("dismiss-error");
    sleep(20).await;
    assert!(app.find("error-banner").is_none());
}

#[wasm_bindgen_test]
async fn invalid_edit_is_refused_under_its_field_and_keeps_the_last_good_scenario() {
    clean_environment(None);
    let app = mount_app().await;
    let before = app.text("metric-ate");
    let c1 = app.input("field-gains.cmac.c1").value();
    app.change("field-gains.cmac.c1", "NaN");
    sleep(40).await;
    let msg = app.text("msg-gains.cmac.c1");
    assert!(msg.contains("Surface slope c₁"), "{msg}");
    assert!(msg.contains("not a finite number"), "{msg}");
    assert_eq!(
        app.input("field-gains.cmac.c1").value(),
        "NaN",
        "what was typed stays"
    );
    assert_eq!(
        app.input("field-gains.cmac.c1")
            .get_attribute("aria-invalid")
            .as_deref(),
        Some("true")
    );
    assert!(
        app.find("error-banner").is_none(),
        "no banner: the message is at the field"
    );
    assert_eq!(app.text("metric-ate"), before, "the run did not change");
    // A relation only the core checks: stiction below Coulomb friction, in the row's words.
    app.change("field-plant.x.stiction", "0.01");
    sleep(40).await;
    let msg = app.text("msg-plant.x.stiction");
    assert!(msg.contains("X axis: Static friction F_s"), "{msg}");
    // A valid edit clears the message and re-runs.
    app.change("field-gains.cmac.c1", "150");
    sleep(60).await;
    assert!(app.text("msg-gains.cmac.c1").starts_with("valid: "));
    assert_eq!(
        app.input("field-gains.cmac.c1")
            .get_attribute("aria-invalid")
            .as_deref(),
        Some("false")
    );
    assert_ne!(app.input("field-gains.cmac.c1").value(), c1);
    assert_ne!(app.text("metric-ate"), before);
}

#[wasm_bindgen_test]
async fn out_of_range_values_are_refused_not_clamped() {
    clean_environment(None);
    let app = mount_app().await;
    let before = app.text("metric-ate");
    app.change("field-plant.mismatch.mass", "50");
    sleep(40).await;
    assert_eq!(app.input("field-plant.mismatch.mass").value(), "50");
    let msg = app.text("msg-plant.mismatch.mass");
    assert!(msg.starts_with("Mass mismatch must be at most"), "{msg}");
    assert!(!app.text("status").contains("clamped"));
    assert_eq!(app.text("metric-ate"), before);
}

#[wasm_bindgen_test]
async fn keyboard_moves_inserts_and_removes_points() {
    clean_environment(None);
    let app = mount_app().await;
    app.key("contour-canvas", "]");
    sleep(30).await;
    assert_eq!(
        app.input("point-x").value(),
        "2.5",
        "point #0 of the circle, cm"
    );
    app.key("contour-canvas", "ArrowRight");
    sleep(60).await;
    assert_eq!(app.input("point-x").value(), "2.55", "moved by 0.5 mm");
    assert_eq!(
        app.get("preset-select")
            .dyn_into::<web_sys::HtmlSelectElement>()
            .unwrap()
            .value(),
        "custom"
    );
    app.click("point-insert");
    sleep(60).await;
    assert_eq!(app.text("point-count"), "8 control points");
    app.click("point-remove");
    app.click("point-remove");
    sleep(60).await;
    assert_eq!(app.text("point-count"), "6 control points");
    app.change("point-weight", "-1");
    sleep(30).await;
    assert_eq!(app.text("point-msg"), "weight must be greater than 0");
    assert_eq!(app.input("point-weight").value(), "-1");
}

#[wasm_bindgen_test]
async fn contour_zoom_keys_change_the_view_and_keep_the_scenario() {
    clean_environment(None);
    let app = mount_app().await;
    let view = |app: &Mounted| {
        app.get("contour-canvas")
            .get_attribute("data-view")
            .expect("data-view")
            .split(',')
            .map(|v| v.parse::<f64>().expect("number"))
            .collect::<Vec<f64>>()
    };
    let fitted = view(&app);
    let width = |v: &[f64]| v[1] - v[0];
    let link = app.input("share-url").value();
    let runs = timings_len();
    assert_eq!(app.text("contour-view"), "whole contour");
    app.key("contour-canvas", "i");
    sleep(60).await;
    let zoomed = view(&app);
    assert!(
        (width(&zoomed) / width(&fitted) - 0.5).abs() < 1e-9,
        "i halves the view: {zoomed:?} from {fitted:?}"
    );
    assert!(
        ((zoomed[0] + zoomed[1]) - (fitted[0] + fitted[1])).abs() < 1e-9,
        "about the centre"
    );
    assert!(app.text("contour-view").ends_with("cm wide"));
    for _ in 0..8 {
        app.key("contour-canvas", "i");
    }
    sleep(60).await;
    assert!(
        app.text("contour-view").ends_with("µm wide"),
        "{}",
        app.text("contour-view")
    );
    app.key("contour-canvas", "o");
    app.key("contour-canvas", "0");
    sleep(60).await;
    assert_eq!(view(&app), fitted, "0 fits the contour again");
    assert_eq!(
        app.input("share-url").value(),
        link,
        "the view is not in the scenario"
    );
    assert_eq!(timings_len(), runs, "and zooming runs nothing");
    app.key("contour-canvas", "i");
    app.change("preset-select", "heart");
    sleep(60).await;
    assert_eq!(app.text("contour-view"), "whole contour", "a preset fits");
}

/// Press Ctrl+`key` (with Shift if `shift`) on the element `el`; the event bubbles.
fn ctrl_key_on(el: &web_sys::Element, key: &str, shift: bool) {
    let init = web_sys::KeyboardEventInit::new();
    init.set_key(key);
    init.set_ctrl_key(true);
    init.set_shift_key(shift);
    init.set_bubbles(true);
    init.set_cancelable(true);
    let ev = web_sys::KeyboardEvent::new_with_keyboard_event_init_dict("keydown", &init)
        .expect("keyboard event");
    el.dispatch_event(&ev).expect("dispatch");
}

#[wasm_bindgen_test]
async fn undo_and_redo_step_back_and_forth_except_in_a_text_field() {
    clean_environment(None);
    let app = mount_app().await;
    let disabled = |id: &str| app.get(id).has_attribute("disabled");
    assert!(
        disabled("undo") && disabled("redo"),
        "nothing to undo at first"
    );
    let circle = app.input("share-url").value();
    let preset = || {
        app.get("preset-select")
            .dyn_into::<web_sys::HtmlSelectElement>()
            .expect("select")
            .value()
    };
    app.change("preset-select", "star");
    sleep(60).await;
    app.change("preset-select", "heart");
    sleep(60).await;
    assert!(!disabled("undo"));
    app.click("undo");
    sleep(60).await;
    assert_eq!(
        app.text("point-count"),
        "13 control points",
        "back to the star"
    );
    assert!(!disabled("redo"));
    // In a text field Ctrl+Z is the field's: the scenario stays.
    let name = app.get("scenario-name");
    ctrl_key_on(&name, "z", false);
    sleep(60).await;
    assert_eq!(app.text("point-count"), "13 control points");
    // On the page it undoes.
    ctrl_key_on(&app.get("contour-canvas"), "z", false);
    sleep(400).await; // the link follows after its debounce
    assert_eq!(preset(), "circle");
    assert_eq!(
        app.input("share-url").value(),
        circle,
        "the opening scenario exactly"
    );
    assert!(disabled("undo"));
    ctrl_key_on(&app.get("contour-canvas"), "z", true);
    sleep(60).await;
    assert_eq!(
        app.text("point-count"),
        "13 control points",
        "Ctrl+Shift+Z redoes"
    );
    ctrl_key_on(&app.get("contour-canvas"), "y", false);
    sleep(60).await;
    assert_eq!(preset(), "heart", "Ctrl+Y redoes");
    assert!(disabled("redo"));
}

#[wasm_bindgen_test]
async fn controller_kind_shows_its_gains() {
    clean_environment(None);
    let app = mount_app().await;
    let pid = app.get("field-gains.pid_x.kp");
    assert!(
        pid.closest("[hidden]").unwrap().is_some(),
        "PID gains hidden for DFCMACSMC"
    );
    app.change("controller-kind", "pid_ff");
    sleep(60).await;
    assert!(app
        .get("field-gains.pid_x.kp")
        .closest("[hidden]")
        .unwrap()
        .is_none());
    assert!(app
        .get("field-gains.cmac.c1")
        .closest("[hidden]")
        .unwrap()
        .is_some());
    assert_eq!(app.text("controller-label"), "PID + feed-forward");
}

#[wasm_bindgen_test]
async fn baseline_and_paper_comparison() {
    clean_environment(None);
    let app = mount_app().await;
    app.click("pin-baseline");
    sleep(30).await;
    assert!(app.find("baseline-table").is_some());
    app.change("field-gains.cmac.c1", "120");
    sleep(60).await;
    let delta = app.text("delta-ate");
    assert!(
        delta.contains("µm") && delta.contains("vs baseline"),
        "{delta}"
    );
    app.click("paper-compare");
    sleep(120).await;
    let imp = app.text("improve-ate");
    assert!(imp.ends_with('%'), "{imp}");
    assert!(app.find("paper-table").is_some());
}

#[wasm_bindgen_test]
async fn zoom_cursor_and_theme() {
    clean_environment(None);
    let app = mount_app().await;
    let whole = app.text("time-window");
    app.click("zoom-in");
    sleep(60).await;
    assert_ne!(app.text("time-window"), whole);
    app.click("zoom-reset");
    sleep(60).await;
    assert_eq!(app.text("time-window"), whole);
    app.change("time-cursor", "2.5");
    let cursor = app.input("time-cursor");
    let ev = web_sys::Event::new("input").unwrap();
    cursor.dispatch_event(&ev).unwrap();
    sleep(30).await;
    assert_eq!(app.text("cursor-readout"), "2.500 s");
    let root = document().document_element().unwrap();
    let before = root.get_attribute("data-theme").unwrap();
    app.click("theme-toggle");
    sleep(30).await;
    assert_ne!(root.get_attribute("data-theme").unwrap(), before);
    app.click("theme-toggle");
    sleep(30).await;
}

#[wasm_bindgen_test]
async fn a_given_startup_is_shown_and_saved() {
    clean_environment(None);
    let scenario = presets::for_contour(ContourPreset::Bowknot);
    let app = mount_with(Startup {
        scenario: scenario.clone(),
        notice: None,
    })
    .await;
    assert_eq!(
        app.get("preset-select")
            .dyn_into::<web_sys::HtmlSelectElement>()
            .unwrap()
            .value(),
        "bowknot"
    );
    let saved = window()
        .local_storage()
        .unwrap()
        .unwrap()
        .get_item(storage::STORAGE_KEY)
        .unwrap()
        .expect("saved");
    assert_eq!(
        xytune_core::scenario::Scenario::from_json(&saved).unwrap(),
        scenario
    );
}

#[wasm_bindgen_test]
async fn feedrate_time_law_replans_the_run() {
    clean_environment(None);
    let app = mount_app().await;
    let ate = app.text("metric-ate");
    let hidden = |id: &str| app.get(id).closest("[hidden]").unwrap().is_some();
    assert!(hidden("field-time_law.feed"));
    app.change("time-law-kind", "feedrate");
    sleep(80).await;
    assert!(!hidden("field-time_law.feed") && !hidden("field-time_law.jerk"));
    assert!(hidden("field-time_law.period"));
    assert!(app.text("traversal").contains("traversed in"));
    assert_ne!(app.text("metric-ate"), ate);
    app.change("field-time_law.feed", "20");
    sleep(80).await;
    assert_eq!(app.input("field-time_law.feed").value(), "20");
    app.click("match-duration");
    sleep(80).await;
    let t = app.text("traversal");
    let traversal = t
        .split("traversed in ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .unwrap();
    let lasts = t
        .split("lasts ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .unwrap();
    assert_eq!(traversal, lasts, "{t}");
    app.change("exaggeration", "1000");
    sleep(60).await;
    assert!(is_micrometres(&app.text("metric-ate")));
}

// ---- the Tune tab ------------------------------------------------------------------------

#[wasm_bindgen_test]
fn an_evaluate_request_answered_in_wasm_is_the_core_evaluation() {
    use xytune_core::tune::{evaluate, FreeParam, Scale, TuneSpec};
    let mut base = presets::reproduction();
    base.duration = 0.3;
    let spec = TuneSpec::new(
        base.clone(),
        vec![FreeParam::bounded(
            "gains.cmac.c1",
            Scale::Log,
            30.0,
            3000.0,
        )],
    );
    let mut candidate = base;
    candidate.gains.cmac.c1 = 77.7;
    let request = xytune_worker::evaluate_request(
        3,
        &serde_json::to_string(&spec).unwrap(),
        &serde_json::to_string(&candidate).unwrap(),
    );
    let msgs = answered(&request.into());
    assert_eq!(msgs.len(), 1, "one reply");
    match xytune_worker::read(&msgs[0].0) {
        Some(xytune_worker::Message::Evaluation(3, Ok(e))) => {
            let here = evaluate(&spec, &candidate);
            assert_eq!(e, here);
            assert_eq!(e.objective.to_bits(), here.objective.to_bits());
        }
        other => panic!("not an evaluation: {other:?}"),
    }
}

#[wasm_bindgen_test]
async fn a_tune_without_workers_runs_on_the_page_and_is_one_undo_step() {
    clean_environment(None);
    let mut s = presets::reproduction();
    s.duration = 0.2;
    s.gains.cmac.c1 /= 8.0; // de-tuned, so that a short tune improves it
    let app = mount_with(Startup {
        scenario: s,
        notice: None,
    })
    .await;
    let before = app.input("share-url").value();
    app.click("tab-tune");
    let paths = xytune_web::tuning::free_paths(&presets::reproduction());
    assert_eq!(paths.len(), 6);
    for p in paths.iter().filter(|p| **p != "gains.cmac.c1") {
        let i = app.input(&format!("tune-free-{p}"));
        assert!(i.checked(), "{p} free by default");
        i.set_checked(false);
        i.dispatch_event(&web_sys::Event::new("change").unwrap())
            .unwrap();
    }
    app.change("tune-budget", "12");
    sleep(60).await;
    app.click("tune-start");
    sleep(60).await;
    let state = || app.get("tune-status").get_attribute("data-state").unwrap();
    for _ in 0..200 {
        if state() != "running" {
            break;
        }
        sleep(100).await;
    }
    assert_eq!(state(), "done", "{}", app.text("tune-status"));
    assert!(
        app.text("tune-progress-text").contains("on the page"),
        "{}",
        app.text("tune-progress-text")
    );
    assert!(app
        .text("tune-progress-text")
        .starts_with("12 / 12 evaluations"));
    assert!(
        app.text("tune-verdict").starts_with("Applied as one step"),
        "{}",
        app.text("tune-verdict")
    );
    sleep(400).await; // the link follows after its debounce
    assert_ne!(
        app.input("share-url").value(),
        before,
        "the link holds the tune"
    );
    app.click("undo");
    sleep(400).await;
    assert_eq!(
        app.input("share-url").value(),
        before,
        "one undo restores it"
    );
}

#[wasm_bindgen_test]
fn a_fair_scoring_request_answered_in_wasm_is_the_core_evaluation() {
    // The scoring spec never stops a run: its stop rule holds f64::MAX and u32::MAX, which
    // must survive the JSON to the worker.
    use xytune_core::tune::evaluate;
    use xytune_core::tune::fair::{contour_scores, scoring_spec, FairSpec};
    let mut base = presets::reproduction();
    base.duration = 0.2;
    let fair = FairSpec::default();
    let spec = scoring_spec(&fair, &base);
    let request = xytune_worker::evaluate_request(
        4,
        &serde_json::to_string(&spec).unwrap(),
        &serde_json::to_string(&base).unwrap(),
    );
    let msgs = answered(&request.into());
    match xytune_worker::read(&msgs[0].0) {
        Some(xytune_worker::Message::Evaluation(4, Ok(e))) => {
            let here = evaluate(&spec, &base);
            assert_eq!(e, here);
            let scores = contour_scores(&fair, &e);
            assert_eq!(scores.len(), 4);
            assert!(scores.iter().all(|c| c.ate.is_finite()));
        }
        other => panic!("not an evaluation: {other:?}"),
    }
}
