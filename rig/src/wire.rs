//! The cyclic drive protocol's frames (docs/wire-protocol.md), modelled on LinuxCNC's
//! hm2_eth with Mesa Ethernet cards: fixed-size little-endian frames in integer units
//! (currents in µA as `i32`, positions in nm as `i64`, so a NaN cannot travel), sequence
//! numbers, the echo of the last applied command, and a CRC-32C over every frame.

use crc::{Crc, CRC_32_ISCSI};

/// First two bytes of every frame.
pub const MAGIC: [u8; 2] = *b"XY";
/// Protocol version.
pub const VERSION: u8 = 1;
/// Frame kind of a host → drive command.
pub const KIND_COMMAND: u8 = 0x01;
/// Frame kind of a drive → host feedback.
pub const KIND_FEEDBACK: u8 = 0x02;
/// Length of a command frame, bytes.
pub const COMMAND_LEN: usize = 24;
/// Length of a feedback frame, bytes.
pub const FEEDBACK_LEN: usize = 40;
/// The largest frame, bytes (receive buffers are at least this long plus one, so an
/// over-long datagram is seen as such).
pub const MAX_FRAME: usize = FEEDBACK_LEN;

/// CRC-32C (Castagnoli, the iSCSI polynomial 0x1EDC6F41, reflected, init and xor-out
/// 0xFFFFFFFF); check value of "123456789" is 0xE3069283.
pub const CRC32C: Crc<u32> = Crc::<u32>::new(&CRC_32_ISCSI);

/// Command flag: enable axis X.
pub const CMD_ENABLE_X: u16 = 1 << 0;
/// Command flag: enable axis Y.
pub const CMD_ENABLE_Y: u16 = 1 << 1;
/// Command flag: clear latched faults and stops (honoured only with both enables clear).
pub const CMD_RESET: u16 = 1 << 2;
/// Command flag: latch a stop (zero force until a reset).
pub const CMD_STOP: u16 = 1 << 3;
const CMD_KNOWN: u16 = CMD_ENABLE_X | CMD_ENABLE_Y | CMD_RESET | CMD_STOP;

/// Status flag: axis X enabled (applying current).
pub const ST_ENABLED_X: u16 = 1 << 0;
/// Status flag: axis Y enabled.
pub const ST_ENABLED_Y: u16 = 1 << 1;
/// Status flag: a fault is latched.
pub const ST_FAULT: u16 = 1 << 2;
/// Status flag: the latched fault is the command watchdog.
pub const ST_WATCHDOG: u16 = 1 << 3;
/// Status flag: a host-requested stop is latched.
pub const ST_STOPPED: u16 = 1 << 4;
/// Status flag: the latched fault is the encoder.
pub const ST_ENCODER_FAULT: u16 = 1 << 5;
const ST_KNOWN: u16 =
    ST_ENABLED_X | ST_ENABLED_Y | ST_FAULT | ST_WATCHDOG | ST_STOPPED | ST_ENCODER_FAULT;

/// A host → drive frame: the current to apply until the next one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandFrame {
    /// Host sequence number, +1 per frame (wrapping).
    pub seq: u32,
    /// Current per axis, µA.
    pub current_ua: [i32; 2],
    /// `CMD_*` flags.
    pub flags: u16,
}

/// A drive → host frame: the sampled position and the drive's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FeedbackFrame {
    /// Drive sequence number, +1 per frame (wrapping).
    pub seq: u32,
    /// Sequence number of the command this frame answers (the last one applied).
    pub echo: u32,
    /// Position per axis, nm.
    pub position_nm: [i64; 2],
    /// `ST_*` flags.
    pub status: u16,
    /// Servo periods the drive has run (wrapping).
    pub tick: u32,
}

/// Why bytes are not a valid frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// Wrong length for the frame kind.
    #[error("frame is {got} bytes, expected {expected}")]
    Length {
        /// Expected length.
        expected: usize,
        /// Received length.
        got: usize,
    },
    /// Not this protocol.
    #[error("bad magic")]
    Magic,
    /// Another protocol version.
    #[error("unsupported version {0}")]
    Version(u8),
    /// Another frame kind.
    #[error("unexpected frame kind {0:#04x}")]
    Kind(u8),
    /// Checksum mismatch.
    #[error("CRC-32C mismatch: frame says {stated:#010x}, computed {computed:#010x}")]
    Checksum {
        /// CRC carried by the frame.
        stated: u32,
        /// CRC of the received bytes.
        computed: u32,
    },
    /// Unknown flag bits or non-zero reserved bytes.
    #[error("reserved bits set")]
    Reserved,
}

/// Why a value cannot be put on the wire.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EncodeError {
    /// NaN or infinite.
    #[error("axis {axis}: {value} is not finite")]
    NonFinite {
        /// Axis.
        axis: usize,
        /// The value.
        value: f64,
    },
    /// Beyond the integer range.
    #[error("axis {axis}: {value} is out of the wire range")]
    OutOfRange {
        /// Axis.
        axis: usize,
        /// The value.
        value: f64,
    },
}

/// Current in A → µA, refusing non-finite or out-of-range values (never a saturating cast).
pub fn current_to_ua(axis: usize, amps: f64) -> Result<i32, EncodeError> {
    if !amps.is_finite() {
        return Err(EncodeError::NonFinite { axis, value: amps });
    }
    let ua = (amps * 1e6).round();
    if ua < f64::from(i32::MIN) || ua > f64::from(i32::MAX) {
        return Err(EncodeError::OutOfRange { axis, value: amps });
    }
    Ok(ua as i32)
}

/// µA → A.
pub fn ua_to_current(ua: i32) -> f64 {
    f64::from(ua) / 1e6
}

/// Position in m → nm, refusing non-finite or out-of-range values.
pub fn position_to_nm(axis: usize, metres: f64) -> Result<i64, EncodeError> {
    if !metres.is_finite() {
        return Err(EncodeError::NonFinite {
            axis,
            value: metres,
        });
    }
    let nm = (metres * 1e9).round();
    // ±9.2e18 nm; stay well inside so the f64 → i64 conversion is exact in range.
    if nm.abs() >= 9.0e18 {
        return Err(EncodeError::OutOfRange {
            axis,
            value: metres,
        });
    }
    Ok(nm as i64)
}

/// nm → m.
pub fn nm_to_position(nm: i64) -> f64 {
    nm as f64 / 1e9
}

/// Whether sequence number `a` is newer than `b` (serial-number arithmetic, RFC 1982: `a`
/// is newer when it is ahead of `b` by less than 2³¹).
pub fn seq_newer(a: u32, b: u32) -> bool {
    let d = a.wrapping_sub(b);
    d != 0 && d < 0x8000_0000
}

fn header(buf: &mut [u8], kind: u8, seq: u32) {
    buf[0..2].copy_from_slice(&MAGIC);
    buf[2] = VERSION;
    buf[3] = kind;
    buf[4..8].copy_from_slice(&seq.to_le_bytes());
}

fn seal(buf: &mut [u8]) {
    let n = buf.len() - 4;
    let crc = CRC32C.checksum(&buf[..n]);
    buf[n..].copy_from_slice(&crc.to_le_bytes());
}

fn check(bytes: &[u8], len: usize, kind: u8) -> Result<(), DecodeError> {
    if bytes.len() != len {
        return Err(DecodeError::Length {
            expected: len,
            got: bytes.len(),
        });
    }
    let n = len - 4;
    let stated = u32::from_le_bytes([bytes[n], bytes[n + 1], bytes[n + 2], bytes[n + 3]]);
    let computed = CRC32C.checksum(&bytes[..n]);
    if stated != computed {
        return Err(DecodeError::Checksum { stated, computed });
    }
    if bytes[0..2] != MAGIC {
        return Err(DecodeError::Magic);
    }
    if bytes[2] != VERSION {
        return Err(DecodeError::Version(bytes[2]));
    }
    if bytes[3] != kind {
        return Err(DecodeError::Kind(bytes[3]));
    }
    Ok(())
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

fn i64_at(b: &[u8], i: usize) -> i64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[i..i + 8]);
    i64::from_le_bytes(a)
}

impl CommandFrame {
    /// The frame's bytes.
    pub fn encode(&self) -> [u8; COMMAND_LEN] {
        let mut b = [0u8; COMMAND_LEN];
        header(&mut b, KIND_COMMAND, self.seq);
        b[8..12].copy_from_slice(&self.current_ua[0].to_le_bytes());
        b[12..16].copy_from_slice(&self.current_ua[1].to_le_bytes());
        b[16..18].copy_from_slice(&self.flags.to_le_bytes());
        seal(&mut b);
        b
    }

    /// Parse and check a command frame.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        check(bytes, COMMAND_LEN, KIND_COMMAND)?;
        let flags = u16_at(bytes, 16);
        if flags & !CMD_KNOWN != 0 || u16_at(bytes, 18) != 0 {
            return Err(DecodeError::Reserved);
        }
        Ok(CommandFrame {
            seq: u32_at(bytes, 4),
            current_ua: [u32_at(bytes, 8) as i32, u32_at(bytes, 12) as i32],
            flags,
        })
    }

    /// Whether both axes are enabled.
    pub fn enabled(&self) -> bool {
        self.flags & (CMD_ENABLE_X | CMD_ENABLE_Y) == CMD_ENABLE_X | CMD_ENABLE_Y
    }
}

impl FeedbackFrame {
    /// The frame's bytes.
    pub fn encode(&self) -> [u8; FEEDBACK_LEN] {
        let mut b = [0u8; FEEDBACK_LEN];
        header(&mut b, KIND_FEEDBACK, self.seq);
        b[8..12].copy_from_slice(&self.echo.to_le_bytes());
        b[12..20].copy_from_slice(&self.position_nm[0].to_le_bytes());
        b[20..28].copy_from_slice(&self.position_nm[1].to_le_bytes());
        b[28..30].copy_from_slice(&self.status.to_le_bytes());
        b[32..36].copy_from_slice(&self.tick.to_le_bytes());
        seal(&mut b);
        b
    }

    /// Parse and check a feedback frame.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        check(bytes, FEEDBACK_LEN, KIND_FEEDBACK)?;
        let status = u16_at(bytes, 28);
        if status & !ST_KNOWN != 0 || u16_at(bytes, 30) != 0 {
            return Err(DecodeError::Reserved);
        }
        Ok(FeedbackFrame {
            seq: u32_at(bytes, 4),
            echo: u32_at(bytes, 8),
            position_nm: [i64_at(bytes, 12), i64_at(bytes, 20)],
            status,
            tick: u32_at(bytes, 32),
        })
    }

    /// Whether both axes report enabled.
    pub fn enabled(&self) -> bool {
        self.status & (ST_ENABLED_X | ST_ENABLED_Y) == ST_ENABLED_X | ST_ENABLED_Y
    }

    /// Whether a fault is latched.
    pub fn faulted(&self) -> bool {
        self.status & ST_FAULT != 0
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_check_value() {
        assert_eq!(CRC32C.checksum(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn frames_round_trip_and_have_a_fixed_layout() {
        let c = CommandFrame {
            seq: 0x0102_0304,
            current_ua: [-1_500_000, 250_000],
            flags: CMD_ENABLE_X | CMD_ENABLE_Y,
        };
        let b = c.encode();
        assert_eq!(&b[0..4], &[b'X', b'Y', 1, 1]);
        assert_eq!(&b[4..8], &[4, 3, 2, 1], "little-endian seq");
        assert_eq!(CommandFrame::decode(&b), Ok(c));
        let f = FeedbackFrame {
            seq: 7,
            echo: 0xFFFF_FFFF,
            position_nm: [25_000_000, -3],
            status: ST_ENABLED_X | ST_ENABLED_Y,
            tick: 99,
        };
        assert_eq!(FeedbackFrame::decode(&f.encode()), Ok(f));
    }

    #[test]
    fn the_documented_test_vector() {
        let c = CommandFrame {
            seq: 0x0102_0304,
            current_ua: [-1_500_000, 250_000],
            flags: CMD_ENABLE_X | CMD_ENABLE_Y,
        };
        let expect = [
            0x58, 0x59, 0x01, 0x01, 0x04, 0x03, 0x02, 0x01, 0xa0, 0x1c, 0xe9, 0xff, 0x90, 0xd0,
            0x03, 0x00, 0x03, 0x00, 0x00, 0x00, 0x9b, 0xf9, 0x49, 0xc8,
        ];
        assert_eq!(c.encode(), expect);
    }

    #[test]
    fn every_single_bit_flip_is_rejected() {
        let b = CommandFrame {
            seq: 42,
            current_ua: [1, 2],
            flags: CMD_ENABLE_X,
        }
        .encode();
        for bit in 0..COMMAND_LEN * 8 {
            let mut x = b;
            x[bit / 8] ^= 1 << (bit % 8);
            assert!(CommandFrame::decode(&x).is_err(), "bit {bit}");
        }
    }

    #[test]
    fn wrong_kind_length_and_reserved_bits_are_rejected() {
        let f = FeedbackFrame::default().encode();
        assert_eq!(
            CommandFrame::decode(&f),
            Err(DecodeError::Length {
                expected: COMMAND_LEN,
                got: FEEDBACK_LEN
            })
        );
        let mut c = CommandFrame {
            flags: 1 << 9,
            ..Default::default()
        }
        .encode();
        assert_eq!(CommandFrame::decode(&c), Err(DecodeError::Reserved));
        c[3] = KIND_FEEDBACK;
        seal(&mut c);
        assert_eq!(
            CommandFrame::decode(&c),
            Err(DecodeError::Kind(KIND_FEEDBACK))
        );
    }

    #[test]
    fn units_refuse_nan_and_overflow_instead_of_saturating() {
        assert_eq!(current_to_ua(0, 1.5), Ok(1_500_000));
        assert!(current_to_ua(0, f64::NAN).is_err());
        assert!(current_to_ua(1, f64::INFINITY).is_err());
        assert!(current_to_ua(0, 1e4).is_err(), "10 kA is beyond i32 µA");
        assert_eq!(position_to_nm(0, 0.025), Ok(25_000_000));
        assert!(position_to_nm(0, f64::NAN).is_err());
        assert!((nm_to_position(25_000_000) - 0.025).abs() < 1e-15);
    }

    #[test]
    fn sequence_numbers_compare_across_the_wrap() {
        assert!(seq_newer(1, 0));
        assert!(seq_newer(0, u32::MAX));
        assert!(!seq_newer(5, 5));
        assert!(!seq_newer(4, 5));
        assert!(!seq_newer(0x8000_0000, 0));
    }
}
