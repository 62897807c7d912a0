//! Placeholder of the `nswrist-kinematics` layer; see ARCHITECTURE.md.
#![deny(missing_docs)]
