//! `cargo afl fuzz -i seeds -o out target/release/obj`: mesh bytes (OBJ, STL, PLY) through load → weld →
//! adjacency → classify → visibility → chain → SVG and JSON, and the inspect report.

#[path = "../../tests/fuzz_one.rs"]
mod fuzz_one;

fn main() {
    // No thread may start before `fuzz!`: AFL forks the process for every input, and
    // a thread pool started before the fork is gone in the child. Run with
    // RAYON_NUM_THREADS=1 so the pool the child starts has one worker: the same input
    // then takes the same path every time (AFL calls a target unstable otherwise).
    afl::fuzz!(|data: &[u8]| {
        fuzz_one::run(data);
    });
}
