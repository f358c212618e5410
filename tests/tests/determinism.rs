//! Same scenario, same bytes out.

mod common;

use hydro_scenario::record::CsvWriter;
use hydro_scenario::run::run_with;
use hydro_scenario::telemetry::csv_header;

fn csv_of(file: &str) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let scenario = common::scenario(file, &["duration=30"]);
        let mut csv = CsvWriter::new(&mut out, &csv_header(&scenario.vehicle)).expect("header");
        run_with(scenario, |row| csv.write(row)).expect("run");
    }
    out
}

#[test]
fn two_runs_give_identical_csv_bytes() {
    for file in ["remus_turn_10.ron", "remus_dive.ron"] {
        let (a, b) = (csv_of(file), csv_of(file));
        assert!(a.len() > 3000 * 16, "{file}: CSV has every row");
        assert!(a == b, "{file}: two runs differ");
    }
}
