//! Figures from telemetry files (`hydro-headless plot`): the track in the horizontal plane
//! (east across, north up, equal scales) or depth and pitch against time, one line per run,
//! as a PNG. With an autopilot's columns in the telemetry the depth figure draws the depth
//! set-point and the commanded pitch dashed in the run's colour; the track figure draws a
//! scenario's path (waypoints, circles, goto targets, stations) dashed in grey when given one.

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use hydro_scenario::scenario::LoadedScenario;

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figure {
    /// The horizontal track: north x against east y (m).
    Track,
    /// Depth z (m) and pitch θ (deg) against time (s).
    Depth,
}

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A telemetry file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A telemetry file lacks a column the figure needs.
    #[error("{path}: no column `{column}` in its header (is it a telemetry.csv?)")]
    Column {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
    },
    /// A value is not a number.
    #[error("{path}:{line}: `{value}` is not a number")]
    Number {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What was there.
        value: String,
    },
    /// The drawing failed (the output folder, the PNG encoder).
    #[error("drawing {path}: {message}")]
    Draw {
        /// The figure's file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// The columns of one telemetry file that a figure uses.
struct Series {
    label: String,
    columns: Vec<Vec<f64>>,
    /// The optional columns asked for, `None` where the file has none.
    optional: Vec<Option<Vec<f64>>>,
}

/// What a scenario asks the vehicle to follow, for the track figure (north, east \[m\]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// Waypoint paths, each from the start position.
    pub paths: Vec<Vec<(f64, f64)>>,
    /// Circles: centre north, east, radius \[m\].
    pub circles: Vec<(f64, f64, f64)>,
    /// Targets with a heading: north, east \[m\], heading \[rad\] (goto targets, stations).
    pub targets: Vec<(f64, f64, f64)>,
}

impl Overlay {
    /// The mission's waypoints and every circle, goto target and station of the set-points.
    pub fn of_scenario(loaded: &LoadedScenario) -> Self {
        let mut overlay = Self::default();
        let Some(a) = &loaded.autopilot else {
            return overlay;
        };
        if let Some(m) = &a.mission {
            overlay
                .paths
                .push(m.waypoints.iter().map(|w| (w.0, w.1)).collect());
        }
        for s in &a.schedule.setpoints {
            let circle = s.circle.map(|c| (c.north, c.east, c.radius));
            let targets = [
                s.goto.map(|g| (g.north, g.east, g.heading)),
                s.station.map(|st| (st.north, st.east, st.heading)),
            ];
            if let Some(c) = circle.filter(|c| !overlay.circles.contains(c)) {
                overlay.circles.push(c);
            }
            for t in targets.into_iter().flatten() {
                if !overlay.targets.contains(&t) {
                    overlay.targets.push(t);
                }
            }
        }
        overlay
    }

    /// Every point it draws through (north, east) \[m\], for the figure's extent.
    fn extent(&self) -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = self.paths.iter().flatten().copied().collect();
        for &(n, e, r) in &self.circles {
            points.extend([(n - r, e - r), (n + r, e + r)]);
        }
        points.extend(self.targets.iter().map(|&(n, e, _)| (n, e)));
        points
    }
}

/// The runs of consecutive finite values of `y` against `x`, as separate lines (a set-point
/// is NaN while its loop is disengaged).
fn finite_runs(x: &[f64], y: &[f64], scale: f64) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for (&x, &y) in x.iter().zip(y) {
        if y.is_finite() {
            current.push((x, y * scale));
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

fn read_columns(path: &Path, names: &[&str], optional: &[&str]) -> Result<Series, PlotError> {
    let text = std::fs::read_to_string(path).map_err(|source| PlotError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let index: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .ok_or_else(|| PlotError::Column {
                    path: path.to_path_buf(),
                    column: n.to_string(),
                })
        })
        .collect::<Result<_, _>>()?;
    let optional_index: Vec<Option<usize>> = optional
        .iter()
        .map(|n| header.iter().position(|h| h == n))
        .collect();
    let wanted: Vec<usize> = index
        .iter()
        .copied()
        .chain(optional_index.iter().flatten().copied())
        .collect();
    let mut columns = vec![Vec::new(); wanted.len()];
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        for (col, &i) in columns.iter_mut().zip(&wanted) {
            let cell = cells.get(i).copied().unwrap_or("");
            col.push(cell.parse().map_err(|_| PlotError::Number {
                path: path.to_path_buf(),
                line: k + 2,
                value: cell.to_string(),
            })?);
        }
    }
    let label = path.parent().and_then(|p| p.file_name()).map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into(),
    );
    let mut extra = columns.split_off(names.len()).into_iter();
    let optional = optional_index
        .iter()
        .map(|i| i.and_then(|_| extra.next()))
        .collect();
    Ok(Series {
        label,
        columns,
        optional,
    })
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
}

/// Pads a range by 5 % (and opens an empty one).
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

fn draw_error(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    }
}

/// Draws `figure` from the telemetry files `inputs` (each line labelled by its folder's name)
/// into the PNG `out`, with `title` above it; the track figure draws `overlay` under the runs.
pub fn plot(
    figure: Figure,
    inputs: &[PathBuf],
    out: &Path,
    title: &str,
    overlay: &Overlay,
) -> Result<(), PlotError> {
    // the font ships inside a crate: the figure looks the same on every machine
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::HACK_REGULAR,
    );
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| draw_error(out)(e.to_string()))?;
    }
    match figure {
        Figure::Track => {
            let series = inputs
                .iter()
                .map(|p| read_columns(p, &["x", "y"], &[]))
                .collect::<Result<Vec<_>, _>>()?;
            draw_track(&series, overlay, out, title).map_err(draw_error(out))
        }
        Figure::Depth => {
            let series = inputs
                .iter()
                .map(|p| {
                    read_columns(
                        p,
                        &["t", "z", "theta"],
                        &["setpoint.depth", "autopilot.pitch_command"],
                    )
                })
                .collect::<Result<Vec<_>, _>>()?;
            draw_depth(&series, out, title).map_err(draw_error(out))
        }
    }
}

fn colour(k: usize) -> RGBColor {
    const COLOURS: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
    ];
    COLOURS[k % COLOURS.len()]
}

fn draw_track(series: &[Series], overlay: &Overlay, out: &Path, title: &str) -> Result<(), String> {
    let root = BitMapBackend::new(out, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // equal scales: the larger of the two spans on both axes
    let extent = overlay.extent();
    let (n0, n1) = span(
        series
            .iter()
            .flat_map(|s| s.columns[0].iter().copied())
            .chain(extent.iter().map(|p| p.0)),
    );
    let (e0, e1) = span(
        series
            .iter()
            .flat_map(|s| s.columns[1].iter().copied())
            .chain(extent.iter().map(|p| p.1)),
    );
    let half = 0.5 * (n1 - n0).max(e1 - e0);
    let (cn, ce) = (0.5 * (n0 + n1), 0.5 * (e0 + e1));
    let (e_lo, e_hi) = padded((ce - half, ce + half));
    let (n_lo, n_hi) = padded((cn - half, cn + half));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(e_lo..e_hi, n_lo..n_hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("east y [m]")
        .y_desc("north x [m]")
        .draw()
        .map_err(|e| e.to_string())?;
    draw_overlay(&mut chart, overlay, 0.05 * half)?;
    let lines = series.iter().map(|s| {
        let points = s.columns[1]
            .iter()
            .copied()
            .zip(s.columns[0].iter().copied());
        (s.label.clone(), points.collect())
    });
    draw_lines(&mut chart, lines)?;
    root.present().map_err(|e| e.to_string())
}

fn draw_depth(series: &[Series], out: &Path, title: &str) -> Result<(), String> {
    let root = BitMapBackend::new(out, (1000, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, bottom) = root.split_vertically(400);
    let t = span(series.iter().flat_map(|s| s.columns[0].iter().copied()));
    for (area, col, desc, scale) in [
        (&top, 1, "depth z [m]", 1.0),
        (&bottom, 2, "pitch θ [deg]", 180.0 / std::f64::consts::PI),
    ] {
        // the run and its set-point (NaN while disengaged: min and max pass over it)
        let (lo, hi) = padded(span(series.iter().flat_map(|s| {
            let reference = s.optional[col - 1].iter().flatten();
            s.columns[col]
                .iter()
                .chain(reference)
                .map(move |v| v * scale)
        })));
        // depth grows downwards, as on seed 001's figures
        let y = if col == 1 { hi..lo } else { lo..hi };
        let mut chart = ChartBuilder::on(area)
            .caption(if col == 1 { title } else { "" }, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t.0..t.1, y)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(desc)
            .draw()
            .map_err(|e| e.to_string())?;
        let lines = series.iter().map(|s| {
            let points = s.columns[0]
                .iter()
                .copied()
                .zip(s.columns[col].iter().map(|v| v * scale));
            (s.label.clone(), points.collect())
        });
        draw_lines(&mut chart, lines)?;
        // the set-point (depth) and the commanded pitch, where the telemetry has them
        let reference = col - 1;
        for (k, s) in series.iter().enumerate() {
            if let Some(values) = &s.optional[reference] {
                for run in finite_runs(&s.columns[0], values, scale) {
                    draw_dashed(&mut chart, run, colour(k))?;
                }
            }
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// A dashed line through `points`.
fn draw_dashed(chart: &mut Chart, points: Vec<(f64, f64)>, c: RGBColor) -> Result<(), String> {
    chart
        .draw_series(DashedLineSeries::new(points, 8, 5, c.stroke_width(1)))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// The scenario's path in grey, (east, north) on the chart: waypoint legs dashed with a ring
/// at each waypoint, circles dashed, targets as a ring with a tick `tick` \[m\] long in their
/// heading.
fn draw_overlay(chart: &mut Chart, overlay: &Overlay, tick: f64) -> Result<(), String> {
    let grey = RGBColor(110, 110, 110);
    let ring = |(n, e): (f64, f64)| plotters::element::Circle::new((e, n), 5, grey.stroke_width(2));
    for path in &overlay.paths {
        draw_dashed(chart, path.iter().map(|&(n, e)| (e, n)).collect(), grey)?;
        chart
            .draw_series(path.iter().skip(1).map(|&p| ring(p)))
            .map_err(|e| e.to_string())?;
    }
    for &(n, e, r) in &overlay.circles {
        let points = (0..=120).map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 120.0;
            (e + r * a.sin(), n + r * a.cos())
        });
        draw_dashed(chart, points.collect(), grey)?;
    }
    for &(n, e, psi) in &overlay.targets {
        chart
            .draw_series(std::iter::once(ring((n, e))))
            .map_err(|e| e.to_string())?;
        let end = (e + tick * psi.sin(), n + tick * psi.cos());
        chart
            .draw_series(LineSeries::new([(e, n), end], grey.stroke_width(2)))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A chart of the figures: metres, seconds or degrees on both axes.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one labelled line per run, in the run's colour, and the legend.
fn draw_lines<'b>(
    chart: &mut Chart<'b, 'b>,
    lines: impl Iterator<Item = (String, Vec<(f64, f64)>)>,
) -> Result<(), String> {
    for (k, (label, points)) in lines.enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(points, c.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_point_is_drawn_where_it_is_finite() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let z = [f64::NAN, 10.0, 10.0, f64::NAN, 11.0, 11.0];
        let runs = finite_runs(&t, &z, 1.0);
        assert_eq!(
            runs,
            vec![
                vec![(1.0, 10.0), (2.0, 10.0)],
                vec![(4.0, 11.0), (5.0, 11.0)]
            ]
        );
        assert!(finite_runs(&t, &[f64::NAN; 6], 1.0).is_empty());
    }
}
