//! Fuzzing of vehicle and scenario files: random byte mutations of the shipped files,
//! structure-aware random numbers in them, and random `PATH=VALUE` overrides. Loading never
//! panics, every refusal is an error that names the file and a line, a field or the override
//! (the CLI's exit 2), and a scenario that loads steps without panicking.
//!
//! `cargo test` runs `HYDRO_FUZZ_CASES` cases of each of the four properties (256 by default,
//! about a second); a longer run: `HYDRO_FUZZ_CASES=25000 cargo test -p hydro_tests --test
//! fuzz_files` (100 000 cases, 46 s in the dev profile on this machine).

use std::path::{Path, PathBuf};

use bevy_hydrodynamics::files::{FileError, load_vehicle};
use hydro_scenario::simulation::Simulation;
use proptest::prelude::*;
use proptest::test_runner::Config;

mod common;

/// Cases per property: `HYDRO_FUZZ_CASES`, else 256.
fn cases() -> u32 {
    std::env::var("HYDRO_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

fn config() -> Config {
    Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Pieces of RON and numbers that parsers and validation trip on.
const TOKENS: &[&str] = &[
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "\"",
    "\n",
    "//",
    "/*",
    "Some(",
    "None",
    "true",
    "\u{0}",
    "é",
    "\u{7f}",
    "\r",
    "Ellipsoid(",
    "Thruster(",
    "name: \"x\\ny\",",
];

/// Values that structure-aware cases write in place of a number.
const VALUES: &[&str] = &[
    "NaN", "inf", "-inf", "0.0", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "-1.0", "1e6",
    "1e-6", "2.5", "1e17", "-3", "1e-46",
];

fn shipped(kind: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::assets().join(kind))
        .expect("assets")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    files
}

/// One edit of a file's bytes.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(i, k)| Mutation::Insert(i, k)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn mutate(bytes: &mut Vec<u8>, m: &Mutation) {
    let at = |i: usize, len: usize| if len == 0 { 0 } else { i % len };
    match *m {
        Mutation::Flip(i, b) if !bytes.is_empty() => {
            let i = at(i, bytes.len());
            bytes[i] ^= b.max(1);
        }
        Mutation::Delete(i, n) if !bytes.is_empty() => {
            let i = at(i, bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Mutation::Insert(i, k) => {
            let i = at(i, bytes.len() + 1);
            bytes.splice(i..i, TOKENS[k].bytes());
        }
        Mutation::Truncate(i) => bytes.truncate(at(i, bytes.len() + 1)),
        _ => {}
    }
}

/// `text`'s bytes after `edits`.
fn mutated(text: String, edits: &[Mutation]) -> Vec<u8> {
    let mut bytes = text.into_bytes();
    for m in edits {
        mutate(&mut bytes, m);
    }
    bytes
}

/// Which numbers [`renumber`] replaces, and by what.
fn picks() -> impl Strategy<Value = Vec<(usize, usize, u64)>> {
    proptest::collection::vec((any::<usize>(), 0..VALUES.len() + 4, any::<u64>()), 1..4)
}

/// Byte ranges of the numbers written in `text` (a digit, or a `-` before one, not inside a
/// name).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (b[i] == b'-' && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        let after_name = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_name {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// `text` with some of its numbers replaced: `picks` are (which number, which value), a value
/// index past [`VALUES`] writing a random f64 (`bits`).
fn renumber(text: &str, picks: &[(usize, usize, u64)]) -> String {
    let spans = numbers(text);
    let mut chosen: Vec<(usize, usize, String)> = picks
        .iter()
        .map(|&(n, v, bits)| {
            let (a, b) = spans[n % spans.len()];
            let value = VALUES
                .get(v)
                .map_or_else(|| format!("{:?}", f64::from_bits(bits)), |s| s.to_string());
            (a, b, value)
        })
        .collect();
    chosen.sort_by_key(|c| std::cmp::Reverse(c.0));
    chosen.dedup_by_key(|c| c.0);
    let mut out = text.to_string();
    for (a, b, v) in chosen {
        out.replace_range(a..b, &v);
    }
    out
}

/// A refusal names the file it is about and says where: a line, a field or an override.
fn check_refusal(e: &FileError, files: &[&Path]) {
    let text = e.to_string();
    assert!(
        files
            .iter()
            .any(|f| text.starts_with(&f.display().to_string())),
        "names no file: {text}"
    );
    match e {
        FileError::Parse { line, .. } => assert!(*line >= 1, "{text}"),
        FileError::Invalid { field, .. } => assert!(!field.is_empty(), "{text}"),
        FileError::Override { spec, .. } => assert!(!spec.is_empty(), "{text}"),
        FileError::Io { .. } => panic!("an I/O error for a file that exists: {text}"),
    }
}

/// A scratch folder for this process and thread.
fn scratch() -> PathBuf {
    let id = format!("{:?}", std::thread::current().id());
    let dir = std::env::temp_dir().join(format!(
        "hydro-fuzz-{}-{}",
        std::process::id(),
        id.trim_matches(|c: char| !c.is_ascii_digit())
    ));
    std::fs::create_dir_all(&dir).expect("scratch");
    dir
}

/// Loads `bytes` as a vehicle file.
fn try_vehicle(bytes: &[u8], overrides: &[String]) {
    let path = scratch().join("vehicle.ron");
    std::fs::write(&path, bytes).expect("write");
    if let Err(e) = load_vehicle(&path, overrides) {
        check_refusal(&e, &[&path]);
    }
}

/// Loads `bytes` as a scenario file (its vehicle the shipped one, by absolute path), of one
/// vehicle or a fleet; one that loads runs three steps.
fn try_scenario(bytes: &[u8], overrides: &[String]) {
    let path = scratch().join("scenario.ron");
    std::fs::write(&path, bytes).expect("write");
    match hydro_scenario::fleet::load_any(&path, overrides) {
        Ok(hydro_scenario::fleet::Loaded::One(mut loaded)) => {
            loaded.scenario.duration = 3.0 * loaded.scenario.dt;
            let mut sim = Simulation::new(*loaded);
            for _ in 0..3 {
                if sim.step().is_some() {
                    break;
                }
            }
        }
        Ok(hydro_scenario::fleet::Loaded::Fleet(fleet)) => {
            let mut sim = hydro_scenario::simulation::Simulation::fleet(*fleet);
            for _ in 0..3 {
                sim.step();
            }
        }
        Err(e) => {
            let vehicles = shipped("vehicles");
            let mut files: Vec<&Path> = vehicles.iter().map(|p| p.as_path()).collect();
            files.push(&path);
            check_refusal(&e, &files);
        }
    }
}

/// A shipped scenario with its vehicle path made absolute.
fn scenario_text(k: usize) -> String {
    let files = shipped("scenarios");
    let text = std::fs::read_to_string(&files[k % files.len()]).expect("scenario");
    let vehicles = common::assets().join("vehicles").display().to_string();
    text.replace("\"../vehicles", &format!("\"{vehicles}"))
}

fn vehicle_text(k: usize) -> String {
    let files = shipped("vehicles");
    std::fs::read_to_string(&files[k % files.len()]).expect("vehicle")
}

/// Override paths that exist in some file, and some that do not.
const PATHS: &[&str] = &[
    "rigid_body.mass",
    "rigid_body.inertia[1]",
    "rigid_body.r_g",
    "buoyancy.force",
    "buoyancy.neutral",
    "hull.length",
    "hull.origin_from_nose",
    "name",
    "hydrodynamics.Coefficients.Yvv",
    "actuators[0].Thruster.diameter",
    "actuators[9].x",
    "reference_density",
    "no.such.field",
    "",
    "a[",
    "[0]",
    "dt",
    "duration",
    "environment.density",
    "initial.position[2]",
    "inputs[0].t",
    "inputs[0].commands.rudder",
    "record.every",
    "divergence.max_speed",
    "vehicle",
    "vehicle.rigid_body.mass",
    "vehicle.hull.length",
    "vehicle.actuators[0].Thruster.thrust_coefficient",
];

/// Values an override writes.
const OVERRIDE_VALUES: &[&str] = &[
    "NaN",
    "1e308",
    "-1",
    "0",
    "1e-320",
    "\"text\"",
    "text",
    "[1, 2]",
    "{\"a\": 1}",
    "null",
    "true",
    "2.5",
    "[0.1, 0.1, 5]",
];

fn overrides() -> impl Strategy<Value = Vec<String>> {
    proptest::collection::vec((0..PATHS.len(), 0..OVERRIDE_VALUES.len()), 0..3).prop_map(|v| {
        v.into_iter()
            .map(|(p, x)| format!("{}={}", PATHS[p], OVERRIDE_VALUES[x]))
            .collect()
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_vehicle_files_are_loaded_or_refused_with_a_place(
        k in 0usize..64,
        edits in proptest::collection::vec(mutation(), 1..5),
    ) {
        try_vehicle(&mutated(vehicle_text(k), &edits), &[]);
    }

    #[test]
    fn vehicle_files_with_random_numbers_are_loaded_or_refused_with_a_field(
        k in 0usize..64,
        picks in picks(),
        set in overrides(),
    ) {
        try_vehicle(renumber(&vehicle_text(k), &picks).as_bytes(), &set);
    }

    #[test]
    fn mutated_scenario_files_are_loaded_or_refused_with_a_place(
        k in 0usize..64,
        edits in proptest::collection::vec(mutation(), 1..5),
    ) {
        try_scenario(&mutated(scenario_text(k), &edits), &[]);
    }

    #[test]
    fn scenario_files_with_random_numbers_are_loaded_or_refused_with_a_field(
        k in 0usize..64,
        picks in picks(),
        set in overrides(),
    ) {
        try_scenario(renumber(&scenario_text(k), &picks).as_bytes(), &set);
    }
}
