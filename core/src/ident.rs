//! System identification of one axis from an excitation run: the excitation signals
//! ([`signal`]), the hold-plus-excitation command source the supervised loop runs
//! ([`excite`]), the output-error fit of the one-axis model ([`fit`]) and the frequency
//! response from current to velocity ([`frf`]). See docs/identification.md.

pub mod excite;
pub mod fit;
pub mod frf;
pub mod signal;
