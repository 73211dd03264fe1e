//! Gains of the selected controller: the CMAC sliding-mode gains (shared by DFCMACSMC and
//! the conventional CMAC SMC), PID + feed-forward per axis, or the classic SMC.

use leptos::prelude::*;
use xytune_core::control::{PidFf, Switching};
use xytune_core::scenario::ControllerKind;

use crate::components::ilc_panel::IlcPanel;
use crate::fields::{association_of, CCC, CMAC, CMAC_ASSOCIATIONS, CMAC_PHI, PID_X, PID_Y, SMC};
use crate::state::AppState;
use crate::widgets::number_field::NumberField;
use crate::widgets::pair_table::PairTable;

/// The controller tab.
#[component]
pub fn ControllerPanel() -> impl IntoView {
    let st = expect_context::<AppState>();
    let kind = Memo::new(move |_| st.scenario.with(|s| s.controller));
    let boundary = Memo::new(move |_| {
        st.scenario
            .with(|s| matches!(s.gains.cmac.switching, Switching::Boundary { .. }))
    });
    let is_cmac = move || {
        matches!(
            kind.get(),
            ControllerKind::Dfcmacsmc | ControllerKind::CmacSmc
        )
    };
    let on_switching = move |ev: leptos::ev::Event| {
        let v = event_target_value(&ev);
        st.edit(|s| {
            s.gains.cmac.switching = match (v.as_str(), s.gains.cmac.switching) {
                ("boundary", Switching::Sign) => Switching::Boundary { phi: 5e-3 },
                ("sign", _) => Switching::Sign,
                (_, other) => other,
            };
            Ok(())
        });
    };
    let association = Memo::new(move |_| st.scenario.with(|s| s.gains.cmac.layout.association));
    let on_association = move |ev: leptos::ev::Event| {
        if let Some(a) = association_of(&event_target_value(&ev)) {
            st.edit(|s| {
                s.gains.cmac.layout.association = a;
                Ok(())
            });
        }
    };
    let ff_from_model = move |_| {
        st.edit(|s| {
            for (g, a) in [
                (&mut s.gains.pid_x, s.plant.x),
                (&mut s.gains.pid_y, s.plant.y),
            ] {
                let (ff1, ff2, ff_friction, bias) = PidFf::feedforward_from(&a);
                g.ff1 = ff1;
                g.ff2 = ff2;
                g.ff_friction = ff_friction;
                g.bias = bias;
            }
            Ok(())
        });
    };

    view! {
        <div class="panel-body">
            <p class="lead" data-testid="controller-label">
                {move || kind.get().label()}
            </p>
            <fieldset hidden=move || !is_cmac()>
                <legend>"Sliding surface and CMAC network"</legend>
                <p class="hint">
                    {move || match kind.get() {
                        ControllerKind::Dfcmacsmc => "Gaussian (fuzzy) receptive fields; the same gains drive the conventional CMAC SMC.",
                        _ => "Binary receptive fields; the same gains drive DFCMACSMC.",
                    }}
                </p>
                <div class="field-grid">
                    {CMAC.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                    <div class="field">
                        <label for="switching-kind">"Switching term"</label>
                        <select id="switching-kind" data-testid="switching-kind" on:change=on_switching>
                            <option value="sign" prop:selected=move || !boundary.get()>"sgn(s) (paper)"</option>
                            <option value="boundary" prop:selected=move || boundary.get()>"boundary layer sat(s/Φ)"</option>
                        </select>
                    </div>
                    <NumberField field=CMAC_PHI hidden=Signal::derive(move || !boundary.get()) />
                    <div class="field" title="Which hypercubes the fuzzy network activates per layer; the binary network always activates one">
                        <label for="cmac-association">"Fuzzy association"</label>
                        <select id="cmac-association" data-testid="cmac-association" on:change=on_association>
                            {CMAC_ASSOCIATIONS
                                .into_iter()
                                .map(|(value, label, a)| view! {
                                    <option value=value prop:selected=move || association.get() == a>{label}</option>
                                })
                                .collect_view()}
                        </select>
                    </div>
                </div>
            </fieldset>
            <fieldset hidden=move || kind.get() != ControllerKind::PidFf>
                <legend>"PID + feed-forward"</legend>
                <PairTable x=&PID_X y=&PID_Y caption="PID gains per axis" />
                <button type="button" data-testid="ff-from-model" on:click=ff_from_model>
                    "Feed-forward from the nominal model"
                </button>
            </fieldset>
            <fieldset hidden=move || kind.get() != ControllerKind::Smc>
                <legend>"Sliding mode with boundary layer"</legend>
                <div class="field-grid">
                    {SMC.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                </div>
            </fieldset>
            <fieldset>
                <legend>"Cross-coupled contour control"</legend>
                <p class="hint">
                    "Feeds the contour error (the error across the path) back to both axes, for any controller: a = k_p·ε + k_d·ε̇ along the path's normal. 0 and 0 turn it off."
                </p>
                <div class="field-grid">
                    {CCC.into_iter().map(|f| view! { <NumberField field=f /> }).collect_view()}
                </div>
            </fieldset>
            <IlcPanel />
        </div>
    }
}
