//! meshoptimizer's codecs, through its own C++ (the `meshopt` crate, meshoptimizer 1.3,
//! compiled by `cc`): what a glTF `EXT_meshopt_compression` (or `KHR_meshopt_compression`)
//! buffer view holds.
//!
//! * [`decode`]: one compressed stream into `count × stride` bytes — `ATTRIBUTES` (the
//!   vertex codec, versions 0 and 1), `TRIANGLES` (the index buffer codec), `INDICES` (the
//!   index sequence codec) — then the filter in place (`OCTAHEDRAL`, `QUATERNION`,
//!   `EXPONENTIAL`, and KHR's `COLOR`).
//! * [`encode_attributes`]: the vertex codec at a chosen version (`EXT_meshopt_compression`
//!   allows version 0 only: first byte `0xa0`).
//! * [`encode_quaternions`]: the quaternion filter's encoder (three components of `bits`
//!   bits and the index of the largest one, in four int16 per quaternion).
//!
//! Every precondition meshoptimizer asserts (stride sizes, counts, filter strides, bits) is
//! checked here first and returned as a [`CoreError`]; the decoders are meshoptimizer's
//! "safe for untrusted input" ones, and a stream they reject is an error too. The decoded
//! size is bounded by [`MAX_EXPANSION`] times the stream's (each codec spends at least a
//! few bits per 16 values), so a file cannot ask for more memory than it holds.

use crate::base::error::{try_vec, CoreError, Result};
use meshopt::ffi;
use std::os::raw::c_void;

/// The most decoded bytes a stream of `n` bytes may stand for: `MAX_EXPANSION · n + 4096`
/// (the vertex codec's best case, a block of 16 equal values per byte lane in 2 header bits,
/// is 64×; the index codecs' is below 32×).
pub const MAX_EXPANSION: usize = 256;

/// How a stream is coded (the extension's `mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Attributes,
    Triangles,
    Indices,
}

/// The filter applied after decoding (the extension's `filter`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
    Color,
}

impl Mode {
    /// The extension's spellings, in order.
    pub const NAMES: [&'static str; 3] = ["ATTRIBUTES", "TRIANGLES", "INDICES"];

    /// The mode named `s` (the extension's spelling).
    pub fn parse(s: &str) -> Result<Mode> {
        match s {
            "ATTRIBUTES" => Ok(Mode::Attributes),
            "TRIANGLES" => Ok(Mode::Triangles),
            "INDICES" => Ok(Mode::Indices),
            _ => Err(crate::base::error::one_of("mode", &Self::NAMES, s)),
        }
    }
}

impl Filter {
    /// The extension's spellings, in order.
    pub const NAMES: [&'static str; 5] =
        ["NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", "COLOR"];

    /// The filter named `s` (the extension's spelling).
    pub fn parse(s: &str) -> Result<Filter> {
        match s {
            "NONE" => Ok(Filter::None),
            "OCTAHEDRAL" => Ok(Filter::Octahedral),
            "QUATERNION" => Ok(Filter::Quaternion),
            "EXPONENTIAL" => Ok(Filter::Exponential),
            "COLOR" => Ok(Filter::Color),
            _ => Err(crate::base::error::one_of("filter", &Self::NAMES, s)),
        }
    }
}

fn bad(arg: &'static str, what: String) -> CoreError {
    CoreError::InvalidArgument { arg, what }
}

/// Checks `count` and `stride` for `mode` and `filter` (the extension's rules, which are
/// also meshoptimizer's asserts); returns the decoded size in bytes.
pub fn check(count: usize, stride: usize, mode: Mode, filter: Filter) -> Result<usize> {
    match mode {
        Mode::Attributes => {
            if stride == 0 || !stride.is_multiple_of(4) || stride > 256 {
                return Err(bad(
                    "byteStride",
                    format!("must be a multiple of 4 in 4..256 for ATTRIBUTES, got {stride}"),
                ));
            }
        }
        Mode::Triangles | Mode::Indices => {
            if stride != 2 && stride != 4 {
                return Err(bad(
                    "byteStride",
                    format!("must be 2 or 4 for {mode:?} (indices), got {stride}"),
                ));
            }
            if mode == Mode::Triangles && !count.is_multiple_of(3) {
                return Err(bad(
                    "count",
                    format!("must be a multiple of 3 for TRIANGLES, got {count}"),
                ));
            }
            if filter != Filter::None {
                return Err(bad(
                    "filter",
                    format!("{filter:?} applies to ATTRIBUTES only, not {mode:?}"),
                ));
            }
        }
    }
    let ok = match filter {
        Filter::None | Filter::Exponential => true,
        Filter::Octahedral | Filter::Color => stride == 4 || stride == 8,
        Filter::Quaternion => stride == 8,
    };
    if !ok {
        let need = if filter == Filter::Quaternion {
            "8"
        } else {
            "4 or 8"
        };
        return Err(bad(
            "byteStride",
            format!("must be {need} for the {filter:?} filter, got {stride}"),
        ));
    }
    count
        .checked_mul(stride)
        .ok_or_else(|| bad("count", format!("{count} × {stride} bytes overflows")))
}

/// Decodes one stream (`src`, the compressed bytes) of `count` elements of `stride` bytes
/// into a new vector of `count · stride` bytes, filter applied.
pub fn decode(
    src: &[u8],
    count: usize,
    stride: usize,
    mode: Mode,
    filter: Filter,
) -> Result<Vec<u8>> {
    let size = check(count, stride, mode, filter)?;
    if size > MAX_EXPANSION.saturating_mul(src.len()).saturating_add(4096) {
        return Err(bad(
            "count",
            format!(
                "{count} elements of {stride} bytes ({size} bytes) cannot come from a \
                 {}-byte stream",
                src.len()
            ),
        ));
    }
    // 4-byte aligned scratch: the filters read and write 16- and 32-bit components
    let mut words: Vec<u32> = try_vec("count", size.div_ceil(4), 0u32)?;
    let dst = words.as_mut_ptr() as *mut c_void;
    // SAFETY: `dst` holds at least `count * stride` bytes (checked above), the sizes passed
    // are those meshoptimizer asserts on (checked by `check`), and `src` is a valid slice;
    // the decoders read at most `src.len()` bytes and write at most `count * stride`.
    let rc = unsafe {
        match mode {
            Mode::Attributes => {
                ffi::meshopt_decodeVertexBuffer(dst, count, stride, src.as_ptr(), src.len())
            }
            Mode::Triangles => {
                ffi::meshopt_decodeIndexBuffer(dst, count, stride, src.as_ptr(), src.len())
            }
            Mode::Indices => {
                ffi::meshopt_decodeIndexSequence(dst, count, stride, src.as_ptr(), src.len())
            }
        }
    };
    if rc != 0 {
        return Err(CoreError::Degenerate {
            arg: "data",
            index: 0,
            what: format!(
                "is not a valid meshopt {} stream of {count} × {stride} bytes \
                 (meshoptimizer's decoder returned {rc})",
                Mode::NAMES[mode as usize]
            ),
        });
    }
    // SAFETY: as above; the filters work in place on `count` elements of `stride` bytes
    // (their stride preconditions checked by `check`), on 4-byte aligned memory.
    unsafe {
        match filter {
            Filter::None => {}
            Filter::Octahedral => ffi::meshopt_decodeFilterOct(dst, count, stride),
            Filter::Quaternion => ffi::meshopt_decodeFilterQuat(dst, count, stride),
            Filter::Exponential => ffi::meshopt_decodeFilterExp(dst, count, stride),
            Filter::Color => ffi::meshopt_decodeFilterColor(dst, count, stride),
        }
    }
    let mut out: Vec<u8> = try_vec("count", size, 0u8)?;
    for (o, w) in out.chunks_exact_mut(4).zip(words.iter()) {
        o.copy_from_slice(&w.to_ne_bytes());
    }
    let tail = size % 4;
    if tail != 0 {
        let w = words[size / 4].to_ne_bytes();
        out[size - tail..].copy_from_slice(&w[..tail]);
    }
    Ok(out)
}

/// The vertex codec's version of a stream (its first byte's low nibble, `0xa0` → 0), or
/// `None` when the header is not a vertex codec's.
pub fn vertex_version(src: &[u8]) -> Option<i32> {
    // SAFETY: reads at most `src.len()` bytes of a valid slice.
    let v = unsafe { ffi::meshopt_decodeVertexVersion(src.as_ptr(), src.len()) };
    (v >= 0).then_some(v)
}

/// `data` (`data.len() / stride` elements of `stride` bytes) through the vertex codec at
/// `version` (0: `EXT_meshopt_compression`'s, first byte `0xa0`; 1: KHR's).
pub fn encode_attributes(data: &[u8], stride: usize, version: i32) -> Result<Vec<u8>> {
    check(1, stride, Mode::Attributes, Filter::None)?;
    if !data.len().is_multiple_of(stride) {
        return Err(CoreError::Length {
            arg: "data",
            expected: format!("a multiple of the stride {stride} (bytes)"),
            got: data.len(),
        });
    }
    if version != 0 && version != 1 {
        return Err(bad("version", format!("must be 0 or 1, got {version}")));
    }
    let count = data.len() / stride;
    // SAFETY: pure arithmetic on the sizes.
    let bound = unsafe { ffi::meshopt_encodeVertexBufferBound(count, stride) };
    let mut out: Vec<u8> = try_vec("data", bound, 0u8)?;
    // SAFETY: `out` holds the encoder's bound, `data` holds `count * stride` bytes, the stride
    // passed `check` (a multiple of 4, at most 256); version 0 or 1 ignores the level.
    let n = unsafe {
        ffi::meshopt_encodeVertexBufferLevel(
            out.as_mut_ptr(),
            out.len(),
            data.as_ptr() as *const c_void,
            count,
            stride,
            2,
            version,
        )
    };
    if n == 0 {
        // only a too small output buffer fails, and `bound` is the encoder's own bound
        return Err(bad("data", "meshoptimizer's encoder failed".into()));
    }
    out.truncate(n);
    Ok(out)
}

/// The quaternion filter's encoding of unit quaternions `q` (`(x, y, z, w)` items, any sign)
/// with `bits` bits per component (4..16): four int16 per quaternion, which
/// `decode(.., Filter::Quaternion)` turns back into normalised int16 components.
pub fn encode_quaternions(q: &[f64], bits: u32) -> Result<Vec<i16>> {
    if !(4..=16).contains(&bits) {
        return Err(bad("bits", format!("must be in 4..16, got {bits}")));
    }
    if !q.len().is_multiple_of(4) {
        return Err(CoreError::Length {
            arg: "q",
            expected: "a multiple of 4 (x, y, z, w items)".into(),
            got: q.len(),
        });
    }
    if let Some(i) = q.iter().position(|x| !x.is_finite()) {
        return Err(CoreError::NonFinite {
            arg: "q",
            index: i / 4,
        });
    }
    let f: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let count = q.len() / 4;
    let mut out: Vec<i16> = try_vec("q", q.len(), 0i16)?;
    // SAFETY: `out` holds 4 int16 (stride 8 bytes) and `f` 4 floats per quaternion; stride 8
    // and bits in 4..16 are the encoder's preconditions.
    unsafe {
        ffi::meshopt_encodeFilterQuat(
            out.as_mut_ptr() as *mut c_void,
            count,
            8,
            bits as i32,
            f.as_ptr(),
        )
    };
    Ok(out)
}

/// One unit quaternion through the quaternion filter at `bits` (4..16, not checked: the
/// caller's) and back: the SHORT normalised components a decoder reads (a non-finite `q` is
/// returned as the identity's components). The same float32 path as [`encode_quaternions`]
/// then [`decode`].
pub fn quaternion_round_trip(q: [f64; 4], bits: u32) -> [i16; 4] {
    if !q.iter().all(|x| x.is_finite()) || !(4..=16).contains(&bits) {
        return [0, 0, 0, 32767];
    }
    let f = q.map(|x| x as f32);
    let mut c = [0i16; 4];
    let p = c.as_mut_ptr() as *mut c_void;
    // SAFETY: `c` holds one quaternion (8 bytes, the stride both functions assert) and `f`
    // four floats; bits is in 4..16 (checked above).
    unsafe {
        ffi::meshopt_encodeFilterQuat(p, 1, 8, bits as i32, f.as_ptr());
        ffi::meshopt_decodeFilterQuat(p, 1, 8);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(i: usize) -> [f64; 4] {
        let a = i as f64 * 0.37 + 0.1;
        let v = [
            a.sin(),
            (2.0 * a).cos(),
            (0.5 * a).sin() - 0.2,
            a.cos() + 0.3,
        ];
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        [v[0] / n, v[1] / n, v[2] / n, v[3] / n]
    }

    #[test]
    fn attributes_round_trip_bit_for_bit_version_0() {
        let data: Vec<u8> = (0..400u32)
            .flat_map(|i| (i * 7919 % 1013).to_le_bytes())
            .collect();
        let enc = encode_attributes(&data, 16, 0).unwrap();
        assert_eq!(enc[0], 0xa0);
        assert_eq!(vertex_version(&enc), Some(0));
        let dec = decode(&enc, 100, 16, Mode::Attributes, Filter::None).unwrap();
        assert_eq!(dec, data);
        let enc1 = encode_attributes(&data, 16, 1).unwrap();
        assert_eq!(enc1[0], 0xa1);
        assert_eq!(
            decode(&enc1, 100, 16, Mode::Attributes, Filter::None).unwrap(),
            data
        );
    }

    #[test]
    fn quaternion_filter_within_its_bits() {
        let q: Vec<f64> = (0..50).flat_map(unit).collect();
        for bits in [16u32, 12, 8] {
            let e = encode_quaternions(&q, bits).unwrap();
            let bytes: Vec<u8> = e.iter().flat_map(|c| c.to_le_bytes()).collect();
            let enc = encode_attributes(&bytes, 8, 0).unwrap();
            let dec = decode(&enc, 50, 8, Mode::Attributes, Filter::Quaternion).unwrap();
            let tol = 1.5 / ((1u32 << (bits - 1)) as f64 - 1.0) + 1.0 / 32767.0;
            for k in 0..50 {
                let c: Vec<f64> = (0..4)
                    .map(|m| {
                        i16::from_le_bytes([dec[8 * k + 2 * m], dec[8 * k + 2 * m + 1]]) as f64
                            / 32767.0
                    })
                    .collect();
                let dot: f64 = (0..4).map(|m| c[m] * q[4 * k + m]).sum();
                let err = (0..4)
                    .map(|m| (c[m] - dot.signum() * q[4 * k + m]).abs())
                    .fold(0.0, f64::max);
                assert!(err <= tol, "bits {bits} item {k} err {err}");
            }
        }
    }

    #[test]
    fn one_quaternion_round_trip_is_the_stream_decoder() {
        let q: Vec<f64> = (0..9).flat_map(unit).collect();
        let raw = encode_quaternions(&q, 12).unwrap();
        let bytes: Vec<u8> = raw.iter().flat_map(|c| c.to_le_bytes()).collect();
        let dec = decode(
            &encode_attributes(&bytes, 8, 0).unwrap(),
            9,
            8,
            Mode::Attributes,
            Filter::Quaternion,
        )
        .unwrap();
        for k in 0..9 {
            let one =
                quaternion_round_trip([q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]], 12);
            let want: Vec<i16> = (0..4)
                .map(|m| i16::from_le_bytes([dec[8 * k + 2 * m], dec[8 * k + 2 * m + 1]]))
                .collect();
            assert_eq!(one.to_vec(), want);
        }
    }

    #[test]
    fn bad_input_is_an_error_not_an_abort() {
        assert!(decode(&[0u8; 3], 4, 6, Mode::Attributes, Filter::None).is_err());
        assert!(decode(&[0u8; 3], 4, 16, Mode::Attributes, Filter::Quaternion).is_err());
        assert!(decode(&[0u8; 3], 4, 4, Mode::Triangles, Filter::None).is_err());
        assert!(decode(&[0u8; 30], 3, 4, Mode::Triangles, Filter::Octahedral).is_err());
        assert!(decode(&[0xa0, 1, 2], 4, 4, Mode::Attributes, Filter::None).is_err());
        assert!(decode(&[0xa0; 8], 1 << 40, 4, Mode::Attributes, Filter::None).is_err());
        assert!(encode_quaternions(&[0.0, 0.0, 0.0, 1.0], 17).is_err());
        assert!(encode_quaternions(&[f64::NAN, 0.0, 0.0, 1.0], 16).is_err());
        assert!(encode_attributes(&[0u8; 10], 4, 0).is_err());
    }
}
