//! Small documented behaviours of the chain-form types, each pinned by value.

use nswrist_model::ChainState;

/// max_abs is the largest magnitude, whichever coordinate and sign it has.
#[test]
fn max_abs_is_the_largest_magnitude() {
    assert_eq!(ChainState::new(0.5, -2.0, 1.0).max_abs(), 2.0);
    assert_eq!(ChainState::new(-3.0, 0.25, 1.0).max_abs(), 3.0);
    assert_eq!(ChainState::new(0.0, 0.0, -0.75).max_abs(), 0.75);
    assert_eq!(ChainState::new(0.0, 0.0, 0.0).max_abs(), 0.0);
}
