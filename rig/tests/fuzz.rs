//! Long randomized tests of the packet decoders, the emulated drive's datagram handling and
//! the scenario loader — a stand-in for cargo-fuzz, which needs nightly. Not part of the
//! default run:
//!
//! ```text
//! cargo test --release -p xytune-rig --test fuzz -- --ignored --nocapture
//! XYTUNE_FUZZ_INPUTS=10000000 cargo test --release -p xytune-rig --test fuzz -- --ignored
//! ```
//!
//! Each test prints how many inputs it tried. Inputs are random bytes, valid frames with
//! random mutations (bit flips, byte overwrites, truncation, extension, with and without a
//! recomputed CRC), and, for the scenario loader, mutated JSON and tokens of the presets.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::time::Duration;

use xytune_core::noise::NoiseSource;
use xytune_core::scenario::Scenario;
use xytune_rig::emulator::{Drive, DriveConfig};
use xytune_rig::wire::{self, CommandFrame, FeedbackFrame, CRC32C};

fn inputs(default: u64) -> u64 {
    std::env::var("XYTUNE_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

struct Gen(NoiseSource);

impl Gen {
    fn below(&mut self, n: usize) -> usize {
        ((self.0.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
    fn byte(&mut self) -> u8 {
        self.below(256) as u8
    }
    fn u32(&mut self) -> u32 {
        (self.0.uniform() * 4_294_967_296.0) as u32
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.byte()).collect()
    }
    /// A valid frame of either kind, or random bytes, then mutated.
    fn datagram(&mut self) -> Vec<u8> {
        let mut f = match self.below(4) {
            0 => CommandFrame {
                seq: self.u32(),
                current_ua: [self.u32() as i32, self.u32() as i32],
                flags: self.below(16) as u16,
            }
            .encode()
            .to_vec(),
            1 => FeedbackFrame {
                seq: self.u32(),
                echo: self.u32(),
                position_nm: [i64::from(self.u32() as i32), i64::from(self.u32() as i32)],
                status: self.below(64) as u16,
                tick: self.u32(),
            }
            .encode()
            .to_vec(),
            2 => {
                let n = self.below(64);
                self.bytes(n)
            }
            _ => {
                let n = self.below(2) * 16 + 24;
                self.bytes(n)
            }
        };
        for _ in 0..self.below(4) {
            match self.below(5) {
                0 if !f.is_empty() => {
                    let i = self.below(f.len() * 8);
                    f[i / 8] ^= 1 << (i % 8);
                }
                1 if !f.is_empty() => {
                    let i = self.below(f.len());
                    f[i] = self.byte();
                }
                2 => {
                    let n = self.below(f.len() + 1);
                    f.truncate(n);
                }
                3 => f.push(self.byte()),
                _ => {}
            }
        }
        if self.below(2) == 0 && f.len() >= 4 {
            // Re-seal: the CRC passes, the fields are garbage — the decoder's field checks
            // and the drive's handling must cope.
            let n = f.len() - 4;
            let crc = CRC32C.checksum(&f[..n]);
            f[n..].copy_from_slice(&crc.to_le_bytes());
        }
        f
    }
}

#[test]
#[ignore = "long: run with --ignored (see the module docs)"]
fn packet_decoders_never_panic_and_round_trip_what_they_accept() {
    let n = inputs(10_000_000);
    let mut g = Gen(NoiseSource::new(0xF022, 1));
    let mut accepted = [0u64; 2];
    for _ in 0..n {
        let d = g.datagram();
        if let Ok(c) = CommandFrame::decode(&d) {
            assert_eq!(c.encode().as_slice(), d.as_slice());
            accepted[0] += 1;
        }
        if let Ok(f) = FeedbackFrame::decode(&d) {
            assert_eq!(f.encode().as_slice(), d.as_slice());
            accepted[1] += 1;
        }
    }
    println!(
        "packet decoders: {n} inputs, {} accepted as commands, {} as feedback",
        accepted[0], accepted[1]
    );
}

#[test]
#[ignore = "long: run with --ignored (see the module docs)"]
fn the_drive_survives_any_datagram_and_never_exceeds_its_limit() {
    let n = inputs(2_000_000);
    let s = common::scenario(3.0, 3.0);
    let period = Duration::from_millis(1);
    let mut drive = Drive::new(
        xytune_rig::simulated_stage(&s).unwrap(),
        DriveConfig::new(period, s.plant.current_limit),
        Duration::ZERO,
    );
    let mut g = Gen(NoiseSource::new(0xD21E, 2));
    let mut now = Duration::ZERO;
    let mut replies = 0u64;
    for i in 0..n {
        now += Duration::from_micros(g.below(3000) as u64);
        let d = g.datagram();
        if let Some(r) = drive.on_datagram(&d, now) {
            let f = FeedbackFrame::decode(&r).unwrap();
            assert!(f.position_nm.iter().all(|p| p.unsigned_abs() < 1 << 62));
            replies += 1;
        }
        let a = drive.applied_current();
        assert!(a
            .iter()
            .all(|c| c.is_finite() && c.abs() <= s.plant.current_limit));
        if i % 50_000 == 0 {
            // Keep the plant in a sane place: a fresh drive now and then.
            drive = Drive::new(
                xytune_rig::simulated_stage(&s).unwrap(),
                DriveConfig::new(period, s.plant.current_limit),
                now,
            );
        }
    }
    println!("drive: {n} datagrams, {replies} replies");
}

fn mutate_text(g: &mut Gen, text: &str) -> String {
    let mut b = text.as_bytes().to_vec();
    for _ in 0..1 + g.below(8) {
        if b.is_empty() {
            break;
        }
        let i = g.below(b.len());
        match g.below(6) {
            0 => b[i] = g.byte(),
            1 => {
                b.remove(i);
            }
            2 => b.insert(i, b"0123456789.-e,:{}[]\"nul"[g.below(23)]),
            3 => {
                let j = (i + g.below(40)).min(b.len());
                b.drain(i..j);
            }
            4 => {
                // Replace a number-ish run with an extreme value.
                let v: &[u8] = [
                    &b"1e308"[..],
                    b"-1e308",
                    b"0",
                    b"-0",
                    b"1e-320",
                    b"NaN",
                    b"99999999999999999999",
                ][g.below(7)];
                b.splice(i..i, v.iter().copied());
            }
            _ => {
                let j = g.below(b.len());
                b.swap(i, j);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[test]
#[ignore = "long: run with --ignored (see the module docs)"]
fn the_scenario_loader_never_panics_and_what_it_accepts_is_valid() {
    let n = inputs(1_000_000);
    let presets: Vec<Scenario> = xytune_core::nurbs::ContourPreset::ALL
        .into_iter()
        .map(xytune_core::presets::for_contour)
        .chain([xytune_core::presets::reproduction()])
        .collect();
    let jsons: Vec<String> = presets.iter().map(Scenario::to_json).collect();
    let tokens: Vec<String> = presets.iter().map(Scenario::to_token).collect();
    let mut g = Gen(NoiseSource::new(0x5CE7, 3));
    let mut accepted = 0u64;
    for _ in 0..n {
        let input = match g.below(4) {
            0 => {
                let i = g.below(jsons.len());
                mutate_text(&mut g, &jsons[i])
            }
            1 => {
                let i = g.below(tokens.len());
                mutate_text(&mut g, &tokens[i])
            }
            2 => {
                let len = g.below(200);
                String::from_utf8_lossy(&g.bytes(len)).into_owned()
            }
            _ => format!("xy1.{}", mutate_text(&mut g, &tokens[0][4..])),
        };
        if let Ok(s) = Scenario::from_token_or_json(&input) {
            accepted += 1;
            s.validate().unwrap();
            assert_eq!(Scenario::from_token(&s.to_token()).unwrap(), s);
            // A scenario the loader accepts must also set up a supervised loop.
            xytune_core::supervised::SupervisedLoop::with_default_limits(&s).unwrap();
        }
    }
    println!("scenario loader: {n} inputs, {accepted} accepted");
}

#[test]
fn a_short_smoke_run_of_the_fuzzers_in_the_default_suite() {
    let mut g = Gen(NoiseSource::new(1, 1));
    for _ in 0..20_000 {
        let d = g.datagram();
        let _ = CommandFrame::decode(&d);
        let _ = FeedbackFrame::decode(&d);
    }
    assert!(wire::seq_newer(2, 1));
}
