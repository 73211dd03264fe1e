//! Input widgets that several components share; they write the scenario through
//! [`crate::state::AppState`] and know no component.

pub mod number_field;
pub mod pair_table;
