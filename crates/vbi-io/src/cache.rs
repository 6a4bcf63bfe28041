//! # A cache record that verifies what it reads
//!
//! A cached result (a passage's columns of samples) is only as good as the proof that it belongs
//! to the inputs at hand and arrived whole. A record therefore carries its **whole key** (the
//! text of every input that determines it, not just a hash in the file name) and a **checksum of
//! its payload**; [`decode`] refuses, with the reason, a record whose key differs (another train of
//! the same axle count, another model), whose layout or length is not the expected one (a
//! shortened file, self-consistent or not), whose checksum fails (flipped bits) or that holds a
//! value that is not finite. The caller recomputes what does not verify and overwrites it.
//!
//! Layout (version 1, all integers u64 little-endian):
//!
//! ```text
//! "VBICACHE"  version  key_len  key (UTF-8, key_len bytes)
//! n_columns  n_rows  checksum (FNV-1a 64 of the payload)
//! payload: n_columns × n_rows f64 little-endian, column after column
//! ```
//!
//! Records are written atomically under a unique temporary name by the caller's writer, so runs
//! that share a cache directory (concurrently, too) see either a whole record or none.

/// The magic bytes of a record.
pub const MAGIC: &[u8; 8] = b"VBICACHE";
/// The layout version written.
pub const VERSION: u64 = 1;

/// FNV-1a 64 over `parts`, each followed by a separator byte (so `["ab", "c"]` ≠ `["a", "bc"]`).
pub fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for &b in p.iter().chain(&[0xffu8]) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// Why a record was not used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Miss {
    /// Not a record of this layout or version.
    #[error("not a cache record of version {VERSION}")]
    Layout,
    /// A record of other inputs.
    #[error("its key is of other inputs")]
    Key,
    /// Dimensions other than expected.
    #[error("{columns} columns of {rows} rows where {want} columns were expected")]
    Shape {
        /// Columns in the record.
        columns: u64,
        /// Rows in the record.
        rows: u64,
        /// Columns expected.
        want: usize,
    },
    /// Shorter or longer than its header says.
    #[error("{have} bytes where its header needs {need}")]
    Length {
        /// Bytes there.
        have: usize,
        /// Bytes needed.
        need: u64,
    },
    /// The payload does not match its checksum.
    #[error("its checksum does not match (corrupted)")]
    Checksum,
    /// A value that is not finite.
    #[error("column {column}, row {row} is {value}")]
    NotFinite {
        /// Column (0-based).
        column: usize,
        /// Row (0-based).
        row: usize,
        /// The value.
        value: f64,
    },
}

/// The bytes of a record of `columns` (all of one length) under `key`.
pub fn encode<C: AsRef<[f64]>>(key: &str, columns: &[C]) -> Vec<u8> {
    let rows = columns.first().map_or(0, |c| c.as_ref().len());
    let mut payload = Vec::with_capacity(8 * rows * columns.len());
    for c in columns {
        for v in c.as_ref() {
            payload.extend_from_slice(&v.to_le_bytes());
        }
    }
    let mut b = Vec::with_capacity(64 + key.len() + payload.len());
    b.extend_from_slice(MAGIC);
    for v in [VERSION, key.len() as u64] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(key.as_bytes());
    for v in [columns.len() as u64, rows as u64, fnv1a64(&[&payload])] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&payload);
    b
}

/// Decode a record made under `key` with `want` columns (see the module docs for what is
/// refused).
pub fn decode(b: &[u8], key: &str, want: usize) -> Result<Vec<Vec<f64>>, Miss> {
    let mut at = 0usize;
    let mut take = |n: usize| -> Option<&[u8]> {
        let s = b.get(at..at.checked_add(n)?)?;
        at += n;
        Some(s)
    };
    let u64_at = |s: Option<&[u8]>| s.and_then(|s| s.try_into().ok()).map(u64::from_le_bytes);
    if take(8) != Some(&MAGIC[..]) || u64_at(take(8)) != Some(VERSION) {
        return Err(Miss::Layout);
    }
    let key_len = u64_at(take(8)).ok_or(Miss::Layout)?;
    if key_len != key.len() as u64 || take(key.len()) != Some(key.as_bytes()) {
        return Err(Miss::Key);
    }
    let (columns, rows, sum) = match (u64_at(take(8)), u64_at(take(8)), u64_at(take(8))) {
        (Some(c), Some(r), Some(s)) => (c, r, s),
        _ => return Err(Miss::Layout),
    };
    if columns != want as u64 || rows < 2 {
        return Err(Miss::Shape { columns, rows, want });
    }
    let payload = b.get(at..).unwrap_or_default();
    let need = columns.checked_mul(rows).and_then(|n| n.checked_mul(8));
    if need != Some(payload.len() as u64) {
        return Err(Miss::Length { have: b.len(), need: need.map_or(u64::MAX, |n| n.saturating_add(at as u64)) });
    }
    if fnv1a64(&[payload]) != sum {
        return Err(Miss::Checksum);
    }
    let rows = rows as usize;
    let mut out = Vec::with_capacity(want);
    for (c, chunk) in payload.chunks_exact(8 * rows).enumerate() {
        let col: Vec<f64> = chunk.chunks_exact(8).map(|v| f64::from_le_bytes(v.try_into().unwrap_or([0; 8]))).collect();
        if let Some((r, &value)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Miss::NotFinite { column: c, row: r, value });
        }
        out.push(col);
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn cols() -> Vec<Vec<f64>> {
        vec![vec![0.0, 0.001, 0.002], vec![1.5, -2.0, 3.25], vec![7.0, 8.0, 9.0]]
    }

    #[test]
    fn a_record_round_trips_and_every_corruption_is_refused() {
        let b = encode("train=ec1-5|dt=0.001", &cols());
        assert_eq!(decode(&b, "train=ec1-5|dt=0.001", 3).unwrap(), cols());
        assert_eq!(decode(&b, "train=ec1-6|dt=0.001", 3), Err(Miss::Key), "another train of the same shape");
        assert_eq!(decode(&b, "train=ec1-5", 3), Err(Miss::Key));
        assert!(matches!(decode(&b, "train=ec1-5|dt=0.001", 4), Err(Miss::Shape { .. })));
        // every single flipped bit is caught
        for i in 0..b.len() {
            for bit in 0..8 {
                let mut c = b.clone();
                c[i] ^= 1 << bit;
                assert!(decode(&c, "train=ec1-5|dt=0.001", 3).is_err(), "bit {bit} of byte {i}");
            }
        }
        // truncated at every length, and a shortened record whose header was rewritten to match
        for n in 0..b.len() {
            assert!(decode(&b[..n], "train=ec1-5|dt=0.001", 3).is_err(), "truncated to {n}");
        }
        let short: Vec<Vec<f64>> = cols().into_iter().map(|c| c[..2].to_vec()).collect();
        let mut forged = encode("train=ec1-5|dt=0.001", &short);
        let sum_at = forged.len() - 6 * 8 - 8;
        forged[sum_at..sum_at + 8].copy_from_slice(&0u64.to_le_bytes());
        assert_eq!(decode(&forged, "train=ec1-5|dt=0.001", 3), Err(Miss::Checksum));
        let nan = encode("k", &[vec![0.0, f64::NAN], vec![1.0, 2.0]]);
        assert_eq!(decode(&nan, "k", 2).unwrap_err().to_string(), "column 0, row 1 is NaN");
        assert_eq!(decode(b"garbage", "k", 2), Err(Miss::Layout));
    }
}
