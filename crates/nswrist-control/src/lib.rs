//! Placeholder of the `nswrist-control` layer; see ARCHITECTURE.md for what it will own.
#![deny(missing_docs)]
