//! The README's minimal app is `examples/minimal.rs`, line for line (less the lines the example
//! marks `// example only`), so the app a newcomer copies is one CI builds and runs.

#[test]
fn the_readme_app_is_the_minimal_example() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("../README.md")).expect("README.md");
    let example = std::fs::read_to_string(root.join("examples/minimal.rs")).expect("example");
    let from_example: Vec<&str> = example
        .lines()
        .skip_while(|l| *l != "// README: begin")
        .skip(1)
        .take_while(|l| *l != "// README: end")
        .filter(|l| !l.ends_with("// example only"))
        .collect();
    let from_readme: Vec<&str> = readme
        .lines()
        .skip_while(|l| *l != "```rust,no_run")
        .skip(1)
        .take_while(|l| *l != "```")
        .collect();
    assert!(
        from_example.len() > 20,
        "the example lost its README markers"
    );
    assert_eq!(
        from_readme, from_example,
        "README.md's first Rust block and examples/minimal.rs differ: change both"
    );
}
