//! The HUD (egui): the vehicle's state, each channel's command against its range and each
//! actuator's actual state ([`crate::actuator_readout`]), time and real-time factor, live plots
//! of depth and heading over the last minute, the help panel with what the flight keys move on
//! this vehicle, file and divergence errors; and the trail of the path (gizmos). The windows take no input: every key and drag goes to the demo
//! (egui would otherwise move its focus with Tab and press buttons with Space).

use std::collections::VecDeque;

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use bevy_hydrodynamics::prelude::*;
use egui_plot::{Line, LineStyle, Plot, PlotPoints};

use crate::actuator_readout::{ActuatorLine, actuator_lines, allocation_line, with_unit};
use crate::camera::CameraMode;
use crate::flight_keys::FlightKeys;
use crate::key_bindings::{BINDINGS, keys_of};
use crate::keyboard::HelpVisible;
use crate::options::StartPlan;
use crate::policy::{PolicyStatus, flying_line};
use crate::simulation::{
    DemoVehicle, HISTORY_SECONDS, Pilot, SimClock, SimStatus, Telemetry, VehiclePlaced,
};
use crate::vehicle_files::CurrentVehicle;
use hydro_scenario::policy::PolicyPilot;

/// Simulation time against wall-clock time over the last seconds.
#[derive(Resource, Default, Debug)]
pub struct RealTimeFactor {
    samples: VecDeque<(f64, f64)>,
}

impl RealTimeFactor {
    /// Simulated seconds per real second over the last two seconds (none before two samples).
    pub fn value(&self) -> Option<f64> {
        let (first, last) = (self.samples.front()?, self.samples.back()?);
        let real = last.0 - first.0;
        (real > 0.0).then(|| (last.1 - first.1) / real)
    }

    fn sample(&mut self, real: f64, sim: f64) {
        if self.samples.back().is_some_and(|s| sim < s.1) {
            self.samples.clear();
        }
        self.samples.push_back((real, sim));
        while self.samples.front().is_some_and(|s| s.0 < real - 2.0) {
            self.samples.pop_front();
        }
    }
}

/// The path behind the vehicle (Bevy world positions).
#[derive(Resource, Default, Debug)]
pub struct Trail(pub VecDeque<Vec3>);

/// Points kept in the trail.
const TRAIL_POINTS: usize = 2000;

/// HUD, help and trail.
pub struct HudPlugin;

impl Plugin for HudPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<RealTimeFactor>()
            .init_resource::<Trail>()
            .add_systems(
                Update,
                (
                    measure_real_time,
                    grow_trail,
                    draw_trail,
                    crate::autopilot::draw_missions,
                ),
            )
            .add_systems(
                EguiPrimaryContextPass,
                (state_panel, plots_panel, help_panel, errors_panel),
            );
    }
}

fn measure_real_time(time: Res<Time<Real>>, clock: Res<SimClock>, mut rtf: ResMut<RealTimeFactor>) {
    rtf.sample(time.elapsed_secs_f64(), clock.time());
}

fn grow_trail(
    mut trail: ResMut<Trail>,
    mut placed: MessageReader<VehiclePlaced>,
    vehicle: Query<(&Transform, &HydroBody), With<DemoVehicle>>,
) {
    if placed.read().count() > 0 {
        trail.0.clear();
    }
    let Ok((t, body)) = vehicle.single() else {
        return;
    };
    let spacing = 0.1 * body.model.spec.hull.length as f32;
    if trail
        .0
        .back()
        .is_none_or(|p| p.distance(t.translation) > spacing)
    {
        trail.0.push_back(t.translation);
        if trail.0.len() > TRAIL_POINTS {
            trail.0.pop_front();
        }
    }
}

fn draw_trail(trail: Res<Trail>, mut gizmos: Gizmos) {
    gizmos.linestrip(trail.0.iter().copied(), Color::srgb(0.3, 1.0, 0.8));
}

fn degrees(rad: f64) -> String {
    format!("{:+.1}°", rad.to_degrees())
}

/// An actuator's row: its name, its command in its range as a bar, its actual state.
fn actuator_row(ui: &mut egui::Ui, line: &ActuatorLine) {
    ui.label(line.name.as_str());
    let text = if line.clamped {
        format!("{} (clamped)", line.command)
    } else {
        line.command.clone()
    };
    ui.add(
        egui::ProgressBar::new(line.fraction)
            .text(text)
            .desired_width(130.0),
    );
    ui.monospace(line.state.as_str());
    ui.end_row();
}

/// The commands that acted over the last step against their ranges, each actuator's actual
/// state, and the allocation's forces.
fn actuator_grid(
    ui: &mut egui::Ui,
    body: &HydroBody,
    actuators: &ActuatorStates,
    allocation: Option<&Allocation>,
) {
    egui::Grid::new("actuators").num_columns(3).show(ui, |ui| {
        for line in actuator_lines(&body.model, actuators) {
            actuator_row(ui, &line);
        }
    });
    if let Some(text) = allocation.and_then(|a| allocation_line(&body.model, a)) {
        ui.monospace(text);
    }
}

/// The demo's vehicle as the HUD reads it.
type VehicleReadout<'a> = (
    &'a HydroBody,
    &'a ActuatorStates,
    Option<&'a Allocation>,
    Option<&'a Autopilot>,
    Option<&'a PolicyPilot>,
);

#[allow(clippy::too_many_arguments)]
fn state_panel(
    mut contexts: EguiContexts,
    telemetry: Res<Telemetry>,
    clock: Res<SimClock>,
    rtf: Res<RealTimeFactor>,
    time: Res<Time<Virtual>>,
    pilot: Res<Pilot>,
    camera: Res<CameraMode>,
    current: Res<CurrentVehicle>,
    plan: Res<StartPlan>,
    policy_status: Res<PolicyStatus>,
    vehicle: Query<VehicleReadout, With<DemoVehicle>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Vehicle")
        .anchor(egui::Align2::LEFT_TOP, [8.0, 8.0])
        .resizable(false)
        .collapsible(false)
        .interactable(false)
        .show(ctx, |ui| {
            let file = plan
                .vehicle_files
                .get(current.index)
                .map_or("-", |s| s.as_str());
            let Ok((body, actuators, allocation, autopilot, policy)) = vehicle.single() else {
                ui.label(format!("{file}: no valid vehicle yet"));
                return;
            };
            ui.strong(format!("{}  ({file})", body.model.spec.name));
            ui.label(flying_line(pilot.mode, autopilot, policy));
            if let Some(unfit) = &policy_status.unfit {
                ui.label(format!("policy: {unfit}"));
            }
            if let Some(note) = policy.and_then(|p| p.missing_sensor()) {
                ui.label(format!("policy: {note}"));
            }
            ui.label(format!("camera: {}", camera.name()));
            if let Some(a) = autopilot {
                ui.label(crate::autopilot::autopilot_line(a));
            }
            ui.separator();
            egui::Grid::new("state").num_columns(2).show(ui, |ui| {
                if let Some(row) = &telemetry.latest {
                    let speed = row.nu.fixed_rows::<3>(0).norm();
                    for (name, value) in [
                        ("depth", format!("{:.2} m", row.eta[2])),
                        ("speed", format!("{speed:.3} m/s (u {:+.3})", row.nu[0])),
                        (
                            "heading",
                            format!("{:.1}°", row.eta[5].to_degrees().rem_euclid(360.0)),
                        ),
                        ("pitch", degrees(row.eta[4])),
                        ("roll", degrees(row.eta[3])),
                    ] {
                        ui.label(name);
                        ui.monospace(value);
                        ui.end_row();
                    }
                }
            });
            ui.separator();
            actuator_grid(ui, body, actuators, allocation);
            ui.separator();
            let rtf = rtf.value().map_or("-".into(), |r| format!("{r:.2}"));
            let state = if time.is_paused() { "  PAUSED" } else { "" };
            ui.monospace(format!(
                "t = {:.2} s   step {}\nreal-time factor {rtf}   time scale ×{}{state}",
                clock.time(),
                clock.steps,
                time.relative_speed_f64()
            ));
        });
    Ok(())
}

fn plots_panel(mut contexts: EguiContexts, telemetry: Res<Telemetry>) -> Result {
    let ctx = contexts.ctx_mut()?;
    let t_end = telemetry.history.back().map_or(0.0, |h| h[0]);
    let series = |k: usize| -> PlotPoints {
        telemetry
            .history
            .iter()
            .filter(|h| h[k].is_finite())
            .map(|h| [h[0] - t_end, h[k]])
            .collect::<Vec<_>>()
            .into()
    };
    egui::Window::new("Last minute")
        .anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0])
        .resizable(false)
        .collapsible(false)
        .interactable(false)
        .show(ctx, |ui| {
            for (id, label, k, invert, span) in [
                ("depth", "depth [m] (dashed: set-point)", 1, true, 1.0),
                (
                    "heading",
                    "heading [°], unwrapped (dashed: set-point)",
                    2,
                    false,
                    10.0,
                ),
            ] {
                ui.label(label);
                // at least `span` tall around the data, so a steady value is a line, not noise
                let (lo, hi) = telemetry
                    .history
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
                        (lo.min(h[k]), hi.max(h[k]))
                    });
                let middle = if lo.is_finite() { 0.5 * (lo + hi) } else { 0.0 };
                Plot::new(id)
                    .width(300.0)
                    .height(90.0)
                    .include_x(-HISTORY_SECONDS)
                    .include_x(0.0)
                    .include_y(middle - 0.5 * span)
                    .include_y(middle + 0.5 * span)
                    .invert_y(invert)
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .show(ui, |plot| {
                        plot.line(Line::new(label, series(k)));
                        plot.line(
                            Line::new("set-point", series(k + 2)).style(LineStyle::dashed_loose()),
                        );
                    });
            }
        });
    Ok(())
}

/// What the flight keys move on this vehicle: `W / S  propeller  -25.0 … +25.0 rev/s`.
pub fn flight_key_lines(map: &FlightKeys) -> Vec<(String, String)> {
    let label = |a| {
        BINDINGS
            .iter()
            .find(|b| b.action == a)
            .map_or("?", |b| b.label.split(" / ").next().unwrap_or(b.label))
    };
    map.axes
        .iter()
        .filter(|a| !keys_of(a.increase).is_empty())
        .map(|a| {
            (
                format!("{} / {}", label(a.increase), label(a.decrease)),
                format!(
                    "{}  {} … {}",
                    a.name,
                    with_unit(a.range.0, a.unit),
                    with_unit(a.range.1, a.unit)
                ),
            )
        })
        .collect()
}

/// The keys: with the help hidden, one line at the bottom (`H` for the help, then what the
/// flight keys move on this vehicle); with it shown, a panel at the top right, this vehicle's
/// keys first, then the demo's keys two to a row (it fits a 1280×720 window without reaching
/// the vehicle in the middle of the frame).
fn help_panel(
    mut contexts: EguiContexts,
    help: Res<HelpVisible>,
    vehicle: Query<&FlightKeys, With<DemoVehicle>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let lines = vehicle.single().map(flight_key_lines).unwrap_or_default();
    if !help.0 {
        egui::Area::new(egui::Id::new("key hint"))
            .anchor(egui::Align2::CENTER_BOTTOM, [0.0, -8.0])
            .interactable(false)
            .show(ctx, |ui| {
                // one line on a dark band, readable over the bright seabed
                egui::Frame::new()
                    .fill(egui::Color32::from_black_alpha(170))
                    .inner_margin(6.0)
                    .corner_radius(4.0)
                    .show(ui, |ui| {
                        ui.add(
                            egui::Label::new(
                                egui::RichText::new(key_hint(&lines))
                                    .color(egui::Color32::from_gray(230)),
                            )
                            .extend(),
                        )
                    })
            });
        return Ok(());
    }
    egui::Window::new("Keys (H to hide)")
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .resizable(false)
        .collapsible(false)
        .interactable(false)
        .show(ctx, |ui| {
            if !lines.is_empty() {
                ui.strong("On this vehicle");
                egui::Grid::new("flight keys")
                    .num_columns(2)
                    .striped(true)
                    .show(ui, |ui| {
                        for (keys, what) in &lines {
                            ui.monospace(keys);
                            ui.label(what);
                            ui.end_row();
                        }
                    });
                ui.separator();
            }
            egui::Grid::new("keys")
                .num_columns(4)
                .striped(true)
                .show(ui, |ui| {
                    let mouse = ("mouse drag", "look / orbit; wheel: zoom");
                    let all: Vec<(&str, &str)> = BINDINGS
                        .iter()
                        .map(|b| (b.label, b.what))
                        .chain([mouse])
                        .collect();
                    for pair in all.chunks(2) {
                        for (keys, what) in pair {
                            ui.monospace(*keys);
                            ui.label(*what);
                        }
                        ui.end_row();
                    }
                });
        });
    Ok(())
}

/// The one-line hint shown while the help is hidden: `H keys · W/S propeller · A/D rudder …`.
pub fn key_hint(lines: &[(String, String)]) -> String {
    let mut parts = vec!["H: all keys".to_string()];
    parts.extend(lines.iter().map(|(keys, what)| {
        let channel = what.split("  ").next().unwrap_or(what);
        format!("{} {channel}", keys.replace(" / ", "/"))
    }));
    parts.push("Space pause".into());
    parts.push("R reset".into());
    parts.join("  ·  ")
}

fn errors_panel(
    mut contexts: EguiContexts,
    current: Res<CurrentVehicle>,
    status: Res<SimStatus>,
) -> Result {
    let messages: Vec<(&str, &String)> = [
        ("Vehicle file", current.error.as_ref()),
        ("Simulation", status.diverged.as_ref()),
    ]
    .into_iter()
    .filter_map(|(k, m)| m.map(|m| (k, m)))
    .collect();
    if messages.is_empty() {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Problem")
        .anchor(egui::Align2::CENTER_TOP, [0.0, 8.0])
        .resizable(false)
        .collapsible(false)
        .interactable(false)
        .show(ctx, |ui| {
            for (kind, message) in messages {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 110, 90),
                    format!("{kind}: {message}"),
                );
            }
            if current.model.is_some() && current.error.is_some() {
                ui.label("Still flying the last good version; save a fixed file to reload.");
            }
        });
    Ok(())
}
