//! The Rust examples of the repository's README and of the documentation site's pages,
//! compiled and run by `cargo test` (their doc-tests): a package of its own, with no dependency
//! but the crate, so that the first `cargo test` of a clone builds nothing the examples do not
//! need (not the benchmarks' criterion).

/// The README's Rust examples.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeExamples;

/// The examples of the site's getting-started page.
#[cfg(doctest)]
#[doc = include_str!("../../docs/getting-started.md")]
pub struct GettingStartedExamples;

/// The examples of the site's page on the Rust crate.
#[cfg(doctest)]
#[doc = include_str!("../../docs/rust.md")]
pub struct RustPageExamples;
