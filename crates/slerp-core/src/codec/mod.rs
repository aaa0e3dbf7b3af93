//! Storage codecs of file formats: byte-level encoding and decoding, no I/O, no file
//! structure. [`meshopt`]: meshoptimizer's vertex / index codecs and filters (the
//! `EXT_meshopt_compression` / `KHR_meshopt_compression` buffer views of glTF).
//!
//! May use: `base`.

pub mod meshopt;
