//! The fuzzer's seeds and every input it ever crashed on (`fuzz/regressions/`), replayed
//! through the same pipeline as the fuzz target (`fuzz_one::run`).

#[path = "fuzz_one.rs"]
mod fuzz_one;

#[test]
fn fuzz_seeds_and_regressions_run_through_the_pipeline() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut n = 0;
    for dir in ["seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            if path.extension().is_some_and(|x| x == "md") {
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            eprintln!("{}", path.display());
            fuzz_one::run(&bytes);
            n += 1;
        }
    }
    assert!(n >= 8, "{n} inputs");
}
