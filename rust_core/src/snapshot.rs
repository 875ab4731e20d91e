//! The versioned binary snapshot format of engine objects (worlds, batches, planners).
//!
//! ```text
//! offset  size  field
//! 0       8     magic b"UAVSNAP\0"
//! 8       4     format version, u32 little-endian (FORMAT_VERSION)
//! 12      1     length n of the crate version text
//! 13      n     crate version that wrote it (UTF-8, e.g. "0.1.0"; reported in errors)
//! 13+n    1     kind of object (Kind)
//! 14+n    8     payload length, u64 little-endian (must equal the bytes that follow the header)
//! 22+n    4     CRC-32 of the header bytes before it and the payload, u32 little-endian
//! 26+n    ...   payload: the object's state, postcard-encoded
//! ```
//!
//! postcard (a stable, documented wire format since 1.0; varint lengths; serde-driven) encodes
//! the payload: it is compact and fast, and it checks every length prefix against the bytes that
//! remain before it allocates, so malformed bytes give an error, never a panic or a huge
//! allocation. The header is checked first (magic, version, kind, length, checksum), then the
//! decoded state is validated against the object it is restored into; any failure is
//! [`Error::Snapshot`] and leaves the object as it was.
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Leading bytes of every snapshot.
pub const MAGIC: &[u8; 8] = b"UAVSNAP\0";

/// Version of the payload layout. Bumped whenever a serialised state struct changes; snapshots of
/// another version are refused (no silent misreading).
pub const FORMAT_VERSION: u32 = 1;

/// The crate version written into every header.
pub const CRATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a snapshot holds (a World's bytes cannot be restored into a batch, and so on).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// A `World`.
    World = 1,
    /// A `BatchWorld`.
    BatchWorld = 2,
    /// An `ApfTeam`.
    ApfTeam = 3,
    /// A `Vehicle`.
    Vehicle = 4,
    /// The APF teams of a batch (`BatchTeams<ApfTeam>`).
    BatchApf = 5,
    /// A `SensorModel`.
    SensorModel = 6,
    /// A `Belief`.
    Belief = 7,
    /// A pickled `BatchWorld`'s output buffers (the bindings' part of its pickle).
    BatchOutputs = 8,
    /// The look-ahead teams of a batch (`BatchTeams<LookaheadTeam>`).
    BatchLookahead = 9,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::World => "World",
            Kind::BatchWorld => "BatchWorld",
            Kind::ApfTeam => "ApfTeam",
            Kind::Vehicle => "Vehicle",
            Kind::BatchApf => "BatchApf",
            Kind::SensorModel => "SensorModel",
            Kind::Belief => "Belief",
            Kind::BatchOutputs => "BatchWorld's buffers",
            Kind::BatchLookahead => "BatchLookahead",
        }
    }

    fn from_byte(byte: u8) -> Option<Kind> {
        [
            Kind::World,
            Kind::BatchWorld,
            Kind::ApfTeam,
            Kind::Vehicle,
            Kind::BatchApf,
            Kind::SensorModel,
            Kind::Belief,
            Kind::BatchOutputs,
            Kind::BatchLookahead,
        ]
        .into_iter()
        .find(|k| *k as u8 == byte)
    }
}

fn corrupt(message: impl Into<String>) -> Error {
    Error::Snapshot(message.into())
}

/// Encodes `state` as a snapshot of `kind`: header + postcard payload. The payload's size is
/// counted first and the bytes allocated once at their final length, the payload written in
/// place: the peak memory is the state plus the snapshot, no growing buffer or second copy.
pub fn encode<T: Serialize>(kind: Kind, state: &T) -> Result<Vec<u8>> {
    let cannot = |e: postcard::Error| corrupt(format!("cannot encode the {}: {e}", kind.name()));
    let payload_len = postcard::experimental::serialized_size(state).map_err(cannot)?;
    let version = CRATE_VERSION.as_bytes();
    let header_len = 26 + version.len();
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(header_len + payload_len)
        .map_err(|_| {
            corrupt(format!(
                "cannot encode the {}: no memory for {payload_len} bytes",
                kind.name()
            ))
        })?;
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.push(version.len() as u8);
    bytes.extend_from_slice(version);
    bytes.push(kind as u8);
    bytes.extend_from_slice(&(payload_len as u64).to_le_bytes());
    bytes.resize(header_len + payload_len, 0);
    let written = postcard::to_slice(state, &mut bytes[header_len..])
        .map_err(cannot)?
        .len();
    if written != payload_len {
        return Err(corrupt(format!(
            "cannot encode the {}: {written} payload bytes written, {payload_len} counted",
            kind.name()
        )));
    }
    let crc = checksum(&bytes[..header_len - 4], &bytes[header_len..]);
    bytes[header_len - 4..header_len].copy_from_slice(&crc.to_le_bytes());
    Ok(bytes)
}

/// Reads `len` bytes at `*at`, advancing it; `what` names the field in the error.
fn take<'a>(bytes: &'a [u8], at: &mut usize, len: usize, what: &str) -> Result<&'a [u8]> {
    let end = at
        .checked_add(len)
        .filter(|&end| end <= bytes.len())
        .ok_or_else(|| {
            corrupt(format!(
                "truncated snapshot: {what} needs {len} bytes at offset {at}, only {} left",
                bytes.len().saturating_sub(*at)
            ))
        })?;
    let field = &bytes[*at..end];
    *at = end;
    Ok(field)
}

/// CRC-32 of the header (everything before the checksum field) and the payload: any flipped
/// byte, the crate version text included, is detected.
fn checksum(header: &[u8], payload: &[u8]) -> u32 {
    let mut hasher = crc32fast::Hasher::new();
    hasher.update(header);
    hasher.update(payload);
    hasher.finalize()
}

fn le_u32(field: &[u8]) -> u32 {
    u32::from_le_bytes(field.try_into().expect("4 bytes taken"))
}

/// Checks the header of `bytes` (magic, format version, kind, length, checksum) and decodes the
/// payload as `T`. Errors: [`Error::Snapshot`] naming what is wrong.
pub fn decode<T: DeserializeOwned>(kind: Kind, bytes: &[u8]) -> Result<T> {
    let (state, tail) = decode_with_tail::<T, ()>(kind, bytes)?;
    tail.map_or(Ok(state), |()| {
        Err(corrupt(format!(
            "malformed {} snapshot: bytes left after the state",
            kind.name()
        )))
    })
}

/// The kind of object `bytes` claims to be a snapshot of, read from its header alone (`None`
/// when the header is cut short or not a snapshot's, or the kind byte unknown): to choose the
/// type to [`decode`] it as, which checks everything.
pub fn peek_kind(bytes: &[u8]) -> Option<Kind> {
    let at = MAGIC.len() + 4;
    if bytes.get(..MAGIC.len())? != MAGIC {
        return None;
    }
    let writer_len = *bytes.get(at)? as usize;
    Kind::from_byte(*bytes.get(at + 1 + writer_len)?)
}

/// Encodes `state` followed by the optional `tail` (state that older snapshots of this format
/// version do not carry; a snapshot without it reads as before).
pub fn encode_with_tail<T: Serialize, U: Serialize>(
    kind: Kind,
    state: &T,
    tail: &U,
) -> Result<Vec<u8>> {
    encode(kind, &(state, tail))
}

/// [`encode_with_tail`] with a second tail after the first (state that older snapshots with
/// one tail do not carry).
pub fn encode_with_tails<T: Serialize, U: Serialize, V: Serialize>(
    kind: Kind,
    state: &T,
    tail: &U,
    second: &V,
) -> Result<Vec<u8>> {
    encode(kind, &(state, tail, second))
}

/// [`decode_with_tail`], then the second tail [`encode_with_tails`] wrote, if the payload has
/// one (`None` for a snapshot written without it).
pub fn decode_with_tails<'a, T: Deserialize<'a>, U: Deserialize<'a>, V: Deserialize<'a>>(
    kind: Kind,
    bytes: &'a [u8],
) -> Result<(T, Option<U>, Option<V>)> {
    let malformed =
        |e: postcard::Error| corrupt(format!("malformed {} snapshot: {e}", kind.name()));
    let payload = checked_payload(kind, bytes)?;
    let (state, rest) = postcard::take_from_bytes(payload).map_err(malformed)?;
    if rest.is_empty() {
        return Ok((state, None, None));
    }
    let (tail, rest) = postcard::take_from_bytes(rest).map_err(malformed)?;
    if rest.is_empty() {
        return Ok((state, Some(tail), None));
    }
    let (second, rest) = postcard::take_from_bytes(rest).map_err(malformed)?;
    if !rest.is_empty() {
        return Err(corrupt(format!(
            "malformed {} snapshot: {} bytes left after the state",
            kind.name(),
            rest.len()
        )));
    }
    Ok((state, Some(tail), Some(second)))
}

/// [`decode`], then the tail [`encode_with_tail`] wrote, if the payload has one (`None` for a
/// snapshot written without it).
pub fn decode_with_tail<'a, T: Deserialize<'a>, U: Deserialize<'a>>(
    kind: Kind,
    bytes: &'a [u8],
) -> Result<(T, Option<U>)> {
    let payload = checked_payload(kind, bytes)?;
    let malformed =
        |e: postcard::Error| corrupt(format!("malformed {} snapshot: {e}", kind.name()));
    let (state, rest) = postcard::take_from_bytes(payload).map_err(malformed)?;
    if rest.is_empty() {
        return Ok((state, None));
    }
    let (tail, rest) = postcard::take_from_bytes(rest).map_err(malformed)?;
    if !rest.is_empty() {
        return Err(corrupt(format!(
            "malformed {} snapshot: {} bytes left after the state",
            kind.name(),
            rest.len()
        )));
    }
    Ok((state, Some(tail)))
}

/// The payload of `bytes` once its header is checked (magic, format version, kind, length,
/// checksum).
fn checked_payload(kind: Kind, bytes: &[u8]) -> Result<&[u8]> {
    let mut at = 0;
    if take(bytes, &mut at, MAGIC.len(), "the magic")? != MAGIC {
        return Err(corrupt(
            "not a uav_info_env snapshot (the magic bytes differ)",
        ));
    }
    let version = le_u32(take(bytes, &mut at, 4, "the format version")?);
    let writer_len = take(bytes, &mut at, 1, "the crate version length")?[0] as usize;
    let writer = take(bytes, &mut at, writer_len, "the crate version")?;
    let writer = String::from_utf8_lossy(writer);
    if version != FORMAT_VERSION {
        return Err(corrupt(format!(
            "snapshot format version {version} (written by uav_info_env {writer}) cannot be read \
             by this build (format version {FORMAT_VERSION}, uav_info_env {CRATE_VERSION})"
        )));
    }
    let found = take(bytes, &mut at, 1, "the kind")?[0];
    if found != kind as u8 {
        let found = Kind::from_byte(found).map_or("unknown", Kind::name);
        return Err(corrupt(format!(
            "this is a snapshot of a {found} (kind byte {}), not of a {}",
            bytes[at - 1],
            kind.name()
        )));
    }
    let declared = u64::from_le_bytes(
        take(bytes, &mut at, 8, "the payload length")?
            .try_into()
            .expect("8 bytes taken"),
    );
    let header = &bytes[..at];
    let expected = le_u32(take(bytes, &mut at, 4, "the checksum")?);
    let payload = &bytes[at..];
    if declared != payload.len() as u64 {
        return Err(corrupt(format!(
            "truncated or padded snapshot: the header declares {declared} payload bytes, {} follow",
            payload.len()
        )));
    }
    if checksum(header, payload) != expected {
        return Err(corrupt("corrupted snapshot: the checksum does not match"));
    }
    Ok(payload)
}

/// Fails with [`Error::Snapshot`] unless `actual == expected` (a length of the snapshot's state
/// against the object restored into it).
pub fn check_len(what: &str, actual: usize, expected: usize) -> Result<()> {
    if actual != expected {
        return Err(corrupt(format!(
            "{what}: the snapshot has {actual}, the object needs {expected}"
        )));
    }
    Ok(())
}

/// Fails with [`Error::Snapshot`] if any of `values` is not finite.
pub fn check_finite(what: &str, values: impl IntoIterator<Item = f64>) -> Result<()> {
    match values.into_iter().position(|v| !v.is_finite()) {
        Some(i) => Err(corrupt(format!("{what}[{i}] is not finite"))),
        None => Ok(()),
    }
}

/// Largest deviation of a restored quaternion's norm from 1 (the integrator renormalises every
/// sub-step, so a written one is within rounding of it).
pub const UNIT_TOLERANCE: f64 = 1e-6;

/// Fails with [`Error::Snapshot`] unless `coords` is a unit quaternion (norm within
/// [`UNIT_TOLERANCE`] of 1).
pub(crate) fn check_unit(what: &str, coords: impl IntoIterator<Item = f64>) -> Result<()> {
    let norm = coords.into_iter().map(|c| c * c).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > UNIT_TOLERANCE {
        return Err(corrupt(format!(
            "{what} is not a unit quaternion (norm {norm})"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        encode(
            Kind::ApfTeam,
            &(7u32, vec![1.5f64, -2.0], String::from("x")),
        )
        .unwrap()
    }

    type Sample = (u32, Vec<f64>, String);

    #[test]
    fn round_trip_and_header_layout() {
        let bytes = sample();
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(le_u32(&bytes[8..12]), FORMAT_VERSION);
        let n = bytes[12] as usize;
        assert_eq!(&bytes[13..13 + n], CRATE_VERSION.as_bytes());
        assert_eq!(bytes[13 + n], Kind::ApfTeam as u8);
        let decoded: Sample = decode(Kind::ApfTeam, &bytes).unwrap();
        assert_eq!(decoded, (7, vec![1.5, -2.0], "x".into()));
    }

    #[test]
    fn another_format_version_is_refused() {
        let mut bytes = sample();
        bytes[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        let err = decode::<Sample>(Kind::ApfTeam, &bytes).unwrap_err();
        assert!(matches!(err, Error::Snapshot(ref m) if m.contains("format version")));
    }

    #[test]
    fn wrong_kind_magic_truncation_and_corruption_are_refused() {
        let bytes = sample();
        assert!(decode::<Sample>(Kind::World, &bytes).is_err());
        let mut bad_magic = bytes.clone();
        bad_magic[0] ^= 1;
        assert!(decode::<Sample>(Kind::ApfTeam, &bad_magic).is_err());
        for len in 0..bytes.len() {
            assert!(
                decode::<Sample>(Kind::ApfTeam, &bytes[..len]).is_err(),
                "{len}"
            );
        }
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 0x40;
        assert!(decode::<Sample>(Kind::ApfTeam, &flipped).is_err());
    }

    #[test]
    fn a_huge_declared_length_allocates_nothing_and_errors() {
        // A valid header around a payload whose Vec length prefix claims 2^60 elements.
        let mut payload = vec![7u8];
        payload.extend_from_slice(&[0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x10]);
        let mut bytes = sample();
        let header = bytes.len()
            - postcard::to_stdvec(&(7u32, vec![1.5f64, -2.0], "x"))
                .unwrap()
                .len();
        bytes.truncate(header - 12);
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&checksum(&bytes, &payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        let err = decode::<Sample>(Kind::ApfTeam, &bytes).unwrap_err();
        assert!(
            matches!(err, Error::Snapshot(ref m) if m.contains("malformed")),
            "{err}"
        );
    }
}
