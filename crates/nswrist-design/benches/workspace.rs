//! The workspace grid of `nswrist workspace` (62,197 poses) on 1 and 2 threads, and one
//! pose's figures.
//!
//! ```sh
//! cargo bench -p nswrist-design --bench workspace
//! ```

use nswrist_design::{PoseFigures, Sampling, WorkspaceSpec, analyse};
use nswrist_geometry::{Euler, Geometry};

fn main() {
    divan::main();
}

#[divan::bench(args = [1, 2], sample_count = 20)]
fn default_grid(bencher: divan::Bencher<'_, '_>, threads: usize) {
    let spec = WorkspaceSpec::new(1.0, Sampling::DEFAULT_GRID, [0.15, 0.6]).expect("spec");
    let g = Geometry::default();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    bencher.bench_local(|| pool.install(|| analyse(&g, &spec).report()));
}

#[divan::bench]
fn pose_figures(bencher: divan::Bencher<'_, '_>) {
    let g = Geometry::default();
    let r = Euler::new(0.3, -0.2, 2.0).rotation();
    bencher.bench_local(|| PoseFigures::at(divan::black_box(&g), divan::black_box(&r)));
}
