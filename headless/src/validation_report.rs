//! `hydro-headless validate`: the validation report, `docs/validation.md`, written from the
//! runs themselves. One section per seed vehicle: a table of the checks that reproduce a
//! published result or a closed form (expected, ours, deviation, pass, source), the figures
//! the seeds draw (tracks, depth and pitch against time) as PNG beside it, and the regression
//! pins. CI regenerates it and fails when the committed report differs, so that the docs never
//! state a figure the code no longer produces.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use hydro_scenario::check::{CheckResult, ScenarioReport, significant};

use crate::plot::{self, Figure, Overlay};

/// A figure of the report: `figure` drawn from the runs of `scenarios` (file stems in
/// `assets/scenarios`), with the path of `overlay` under a track.
pub struct FigureSpec {
    /// The PNG's name in the report's folder.
    pub file: &'static str,
    /// Track or depth and pitch.
    pub figure: Figure,
    /// The runs drawn, one line each.
    pub scenarios: &'static [&'static str],
    /// The title above it.
    pub title: &'static str,
    /// A scenario whose path (waypoints, circle, target) the track draws.
    pub overlay: Option<&'static str>,
}

/// A section of the report: one seed vehicle.
pub struct Group {
    /// Its heading.
    pub title: &'static str,
    /// The documents its published results come from.
    pub documents: &'static str,
    /// The vehicle files (stems) whose scenarios it holds.
    pub vehicles: &'static [&'static str],
    /// Scenarios it holds whatever their vehicle (claimed before the vehicles' match).
    pub scenarios: &'static [&'static str],
    /// Its figures.
    pub figures: &'static [FigureSpec],
}

/// The report's sections, in order.
pub const GROUPS: &[Group] = &[
    Group {
        title: "REMUS 100",
        documents: "seed 001 (Thakur: Prestero's 6-DOF model, the depth/pitch cascade) and Prestero 2001 through `reference/remus100_prestero.md`",
        vehicles: &["remus100", "remus100_seed", "remus100_geometry"],
        scenarios: &[],
        figures: &[
            FigureSpec {
                file: "remus_turns.png",
                figure: Figure::Track,
                scenarios: &["remus_turn_10", "remus_turn_20", "remus_turn_depth_held"],
                title: "REMUS 100: rudder +10 and +20 deg open loop, +10 deg with the depth held",
                overlay: None,
            },
            FigureSpec {
                file: "remus_depth_steps.png",
                figure: Figure::Depth,
                scenarios: &["remus_depth_step_1m", "remus_depth_step_10m"],
                title: "REMUS 100: depth steps under the seed 001 cascade",
                overlay: None,
            },
            FigureSpec {
                file: "remus_mission.png",
                figure: Figure::Track,
                scenarios: &["remus_mission"],
                title: "REMUS 100: LOS waypoint mission",
                overlay: Some("remus_mission"),
            },
        ],
    },
    Group {
        title: "Hybrid AUV",
        documents: "seed 002 (Altoufaily & Shreim) and seed 004 (the same vehicle's slides)",
        vehicles: &["hybrid_auv"],
        scenarios: &[],
        figures: &[
            FigureSpec {
                file: "hybrid_turns.png",
                figure: Figure::Track,
                scenarios: &["hybrid_turn_10", "hybrid_turn_20", "hybrid_turn_30"],
                title: "Hybrid AUV: rudder 10, 20, 30 deg (seed 002 Fig. 17)",
                overlay: None,
            },
            FigureSpec {
                file: "hybrid_dives.png",
                figure: Figure::Depth,
                scenarios: &["hybrid_dive_10", "hybrid_dive_20", "hybrid_dive_30"],
                title: "Hybrid AUV: stern planes 10, 20, 30 deg for 5 s (seed 002 Fig. 16)",
                overlay: None,
            },
            FigureSpec {
                file: "hybrid_glider.png",
                figure: Figure::Depth,
                scenarios: &["hybrid_glider_zigzag"],
                title: "Hybrid AUV, glider mode: pump switched every 100 s (seed 002 Figs. 19-20)",
                overlay: None,
            },
        ],
    },
    Group {
        title: "mini CyberSeal",
        documents: "seed 000 (Przybylski)",
        vehicles: &["cyberseal"],
        scenarios: &[],
        figures: &[FigureSpec {
            file: "cyberseal_tracks.png",
            figure: Figure::Track,
            scenarios: &[
                "cyberseal_case1",
                "cyberseal_case2",
                "cyberseal_case3",
                "cyberseal_case4",
            ],
            title: "mini CyberSeal: seed 000 cases 1-4 at 2 Hz, 60 s from rest",
            overlay: None,
        }],
    },
    Group {
        title: "RRC ROV",
        documents: "seed 003 §VI",
        vehicles: &["rrc_rov"],
        scenarios: &[],
        figures: &[
            FigureSpec {
                file: "rov_station_keeping.png",
                figure: Figure::Track,
                scenarios: &["rov_station_keeping"],
                title: "RRC ROV: holding a station in a 0.3 m/s current",
                overlay: Some("rov_station_keeping"),
            },
            FigureSpec {
                file: "rov_roll_pitch_decay.png",
                figure: Figure::Depth,
                scenarios: &["rov_roll_pitch_decay"],
                title: "RRC ROV: released at 0.1 rad of pitch, passive (seed 003 §VI)",
                overlay: None,
            },
        ],
    },
    Group {
        title: "X4-AUV",
        documents: "seed 003 §VII",
        vehicles: &["x4_auv_sphere", "x4_auv_ellipsoid"],
        scenarios: &[],
        figures: &[
            FigureSpec {
                file: "x4_go_to_point.png",
                figure: Figure::Track,
                scenarios: &["x4_go_to_point"],
                title: "X4-AUV: to a target point with a heading (seed 003 §VII)",
                overlay: Some("x4_go_to_point"),
            },
            FigureSpec {
                file: "x4_manoeuvres.png",
                figure: Figure::Track,
                scenarios: &["x4_sphere_manoeuvre", "x4_ellipsoid_manoeuvre"],
                title: "X4-AUV: the combined manoeuvre, sphere and ellipsoid hulls",
                overlay: None,
            },
        ],
    },
    Group {
        title: "The underactuated tracking law",
        documents: "seed 003 §V (eqs. 28-73), on the X4 sphere",
        vehicles: &[],
        scenarios: &["x4_circle_tracking"],
        figures: &[FigureSpec {
            file: "x4_circle_tracking.png",
            figure: Figure::Track,
            scenarios: &["x4_circle_tracking"],
            title: "Tracking law: a 3 m circle at 0.3 m/s from 1 m out and 30 deg off",
            overlay: Some("x4_circle_tracking"),
        }],
    },
];

/// The section of a scenario (by its file stem and its vehicle file's stem); `None` for one
/// no section holds.
pub fn group_of(scenario: &str, vehicle: &str) -> Option<usize> {
    GROUPS
        .iter()
        .position(|g| g.scenarios.contains(&scenario))
        .or_else(|| GROUPS.iter().position(|g| g.vehicles.contains(&vehicle)))
}

/// A checked scenario as the report lists it.
pub struct Entry {
    /// Its file stem.
    pub name: String,
    /// Its vehicle file's stem (a fleet's first vehicle).
    pub vehicle: String,
    /// Its checks.
    pub report: ScenarioReport,
}

/// The stem of a path.
pub fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// Escapes a table cell's `|`.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A check's deviation in the measured value's unit (the unit taken from its measured text).
fn deviation(r: &CheckResult) -> String {
    let Some(d) = r.deviation else {
        return "–".into();
    };
    let unit = r
        .measured_text
        .split_once(' ')
        .map(|(_, u)| format!(" {u}"))
        .unwrap_or_default();
    let sign = if d > 0.0 { "+" } else { "" };
    format!("{sign}{}{unit}", significant(d, 3))
}

/// The rows of `entries`' checks that `keep` selects: (scenario, check).
fn rows<'a>(
    entries: &[&'a Entry],
    keep: impl Fn(&CheckResult) -> bool,
) -> Vec<(&'a str, &'a CheckResult)> {
    entries
        .iter()
        .flat_map(|e| e.report.results.iter().map(move |r| (e.name.as_str(), r)))
        .filter(|(_, r)| keep(r))
        .collect()
}

/// The report's markdown; its figures are `figures_dir` (relative to the report) /FILE.
pub fn markdown(entries: &[Entry], figures_dir: &str) -> String {
    let mut md = String::new();
    let total: usize = entries.iter().map(|e| e.report.results.len()).sum();
    let failed: usize = entries.iter().map(|e| e.report.failures().count()).sum();
    let count = |kind: &str| {
        entries
            .iter()
            .flat_map(|e| &e.report.results)
            .filter(|r| r.kind == kind)
            .count()
    };
    let _ = writeln!(
        md,
        "# Validation report\n\n\
         Written by `hydro-headless validate` from the runs themselves: do not edit it by hand.\n\
         CI regenerates it and fails when it differs from the committed one. Each figure below is\n\
         what the shipped scenarios (`assets/scenarios/`) produce today; each check is the\n\
         scenario's own `expect` section, which `hydro-headless test assets/` runs.\n\n\
         - **validation**: a result the seed documents publish (a number, an ordering, a sign), with its citation;\n\
         - **analytic**: a closed form worked out from the vehicle file's own numbers;\n\
         - **regression**: today's value pinned where no document gives one (a change that moves it fails; it says nothing of who is right).\n\n\
         {} scenarios, {total} checks ({} validation, {} analytic, {} regression): {}.\n\
         Why some published figures are not met (the CyberSeal's radii, the hybrid AUV's 30° dive) is in\n\
         [the seed notes](seed-notes.md).\n\n\
         Regenerate: `cargo run -p hydro_headless -- validate` (writes this file and `{figures_dir}/*.png`).\n",
        entries.len(),
        count("validation"),
        count("analytic"),
        count("regression"),
        if failed == 0 {
            "all pass".to_string()
        } else {
            format!("**{failed} fail**")
        },
    );
    for (k, group) in GROUPS.iter().enumerate() {
        let members: Vec<&Entry> = entries
            .iter()
            .filter(|e| group_of(&e.name, &e.vehicle) == Some(k))
            .collect();
        section(&mut md, group, &members, figures_dir);
    }
    let others: Vec<&Entry> = entries
        .iter()
        .filter(|e| group_of(&e.name, &e.vehicle).is_none())
        .collect();
    if !others.is_empty() {
        let group = Group {
            title: "Other scenarios",
            documents: "no seed",
            vehicles: &[],
            scenarios: &[],
            figures: &[],
        };
        section(&mut md, &group, &others, figures_dir);
    }
    md
}

/// One section: the published and analytic checks, the figures, the regression pins.
fn section(md: &mut String, group: &Group, members: &[&Entry], figures_dir: &str) {
    let _ = writeln!(md, "\n## {}\n\nFrom {}.\n", group.title, group.documents);
    let checked = rows(members, |r| r.kind != "regression");
    if checked.is_empty() {
        let _ = writeln!(md, "No check of this vehicle cites a published result.\n");
    } else {
        let _ = writeln!(
            md,
            "| scenario | check | kind | expected | ours | deviation | pass | source |\n|---|---|---|---|---|---|---|---|"
        );
        for (name, r) in checked {
            let _ = writeln!(
                md,
                "| `{name}` | {} | {} | {} | {} | {} | {} | {} |",
                cell(&r.label()),
                r.kind,
                cell(&r.expected),
                cell(&r.measured_text),
                deviation(r),
                if r.passed { "✓" } else { "**✗**" },
                cell(r.source.as_deref().unwrap_or("")),
            );
        }
        md.push('\n');
    }
    for f in group.figures {
        let _ = writeln!(md, "![{}]({figures_dir}/{})\n", f.title, f.file);
    }
    let pinned = rows(members, |r| r.kind == "regression");
    if pinned.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "<details><summary>Regression pins: {} checks of today's values</summary>\n\n\
         | scenario | check | pinned | ours | pass |\n|---|---|---|---|---|",
        pinned.len()
    );
    for (name, r) in pinned {
        let _ = writeln!(
            md,
            "| `{name}` | {} | {} | {} | {} |",
            cell(&r.label()),
            cell(&r.expected),
            cell(&r.measured_text),
            if r.passed { "✓" } else { "**✗**" },
        );
    }
    md.push_str("\n</details>\n");
}

/// Runs the scenarios every figure draws (from `scenarios`, into `runs/NAME`) and draws the
/// figures into `figures`.
pub fn draw_figures(scenarios: &Path, runs: &Path, figures: &Path) -> Result<(), String> {
    let mut done: Vec<&str> = Vec::new();
    for spec in GROUPS.iter().flat_map(|g| g.figures) {
        for &name in spec.scenarios {
            if done.contains(&name) {
                continue;
            }
            let path = scenarios.join(format!("{name}.ron"));
            let loaded = hydro_scenario::scenario::load(&path, &[]).map_err(|e| e.to_string())?;
            hydro_scenario::run::run_to_dir(loaded, &runs.join(name)).map_err(|e| e.to_string())?;
            done.push(name);
        }
        let telemetry: Vec<PathBuf> = spec
            .scenarios
            .iter()
            .map(|n| runs.join(n).join("telemetry.csv"))
            .collect();
        let overlay = match spec.overlay {
            Some(name) => {
                let path = scenarios.join(format!("{name}.ron"));
                let loaded =
                    hydro_scenario::scenario::load(&path, &[]).map_err(|e| e.to_string())?;
                Overlay::of_scenario(&loaded)
            }
            None => Overlay::default(),
        };
        plot::plot(
            spec.figure,
            &telemetry,
            &figures.join(spec.file),
            spec.title,
            &overlay,
        )
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_names_a_scenario_of_its_section() {
        for g in GROUPS {
            for f in g.figures {
                for s in f.scenarios {
                    let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
                        .join("../assets/scenarios")
                        .join(format!("{s}.ron"));
                    assert!(shipped.is_file(), "{s}");
                }
            }
        }
        assert_eq!(group_of("x4_circle_tracking", "x4_auv_sphere"), Some(5));
        assert_eq!(group_of("x4_go_to_point", "x4_auv_sphere"), Some(4));
        assert_eq!(group_of("anything", "sphere"), None);
    }
}
