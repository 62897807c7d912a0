//! Placeholder of the `nswrist-validate` crate; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
