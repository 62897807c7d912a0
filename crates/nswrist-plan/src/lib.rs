//! Placeholder of the `nswrist-plan` crate; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
