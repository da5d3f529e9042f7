//! Shared helpers of the integration tests: where the scenes are, rendering at a
//! small size, and reference-image comparison.
