//! Placeholder of the `nswrist-sim` layer; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
