//! Placeholder of the `nswrist-calib` crate; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
