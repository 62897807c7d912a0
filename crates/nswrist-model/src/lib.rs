//! Placeholder of the `nswrist-model` layer; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
