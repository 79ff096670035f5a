//! Conformance helpers. (Being written.)
