//! The bound `nswrist workspace merge` reads a shard within holds the largest shard an
//! analysis can write.

use nswrist_design::{MAX_POSES, PoseFigures};
use nswrist_sim::input::InputKind;

#[test]
fn a_shard_of_the_largest_analysis_fits_the_shard_input_bound() {
    // The longest pose: every figure with the most characters serde_json writes.
    let x = -1.234_567_890_123_456_7e-300;
    let f = PoseFigures {
        condition: x,
        fk_condition: x,
        det: x,
        lengths: [x, x],
        speed: x,
        clearance: x,
    };
    let pose = serde_json::to_string(&f).expect("figures serialise").len() as u64 + 1;
    assert!(pose <= 320, "{pose}");
    // 1 MiB for the header: the analysis, the geometry, the shard.
    assert!(InputKind::WorkspaceShard.limit() >= MAX_POSES * 320 + (1 << 20));
}
