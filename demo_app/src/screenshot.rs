//! `--screenshot PATH --frames N`: render N frames, save the window as a PNG, exit.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};

/// Takes one screenshot after `frames` frames and exits (code 0 when saved, 1 when not).
pub struct ScreenshotPlugin {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// Frames to render first.
    pub frames: u32,
}

#[derive(Resource, Clone, Debug)]
struct ScreenshotPlan {
    path: PathBuf,
    frames: u32,
}

impl Plugin for ScreenshotPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(ScreenshotPlan {
            path: self.path.clone(),
            frames: self.frames,
        })
        .add_systems(Update, take_screenshot);
    }
}

/// Frames left out of the frame-rate figure (start-up, shader compilation).
const WARM_UP_FRAMES: u32 = 5;

fn take_screenshot(
    mut commands: Commands,
    plan: Res<ScreenshotPlan>,
    time: Res<Time<Real>>,
    mut frame: Local<u32>,
    mut warm_at: Local<Option<f64>>,
) {
    *frame += 1;
    if *frame == WARM_UP_FRAMES {
        *warm_at = Some(time.elapsed_secs_f64());
    }
    if *frame != plan.frames.max(1) {
        return;
    }
    if let Some(start) = *warm_at {
        let frames = *frame - WARM_UP_FRAMES;
        let seconds = time.elapsed_secs_f64() - start;
        info!(
            "{frames} frames in {seconds:.2} s after warm-up: {:.2} frames/s",
            frames as f64 / seconds.max(1e-9)
        );
    }
    let path = plan.path.clone();
    commands.spawn(Screenshot::primary_window()).observe(
        move |captured: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
            let result = captured
                .image
                .clone()
                .try_into_dynamic()
                .map_err(|e| e.to_string())
                .and_then(|image| {
                    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
                    }
                    image.to_rgb8().save(&path).map_err(|e| e.to_string())
                });
            match result {
                Ok(()) => {
                    info!("screenshot saved to {}", path.display());
                    exit.write(AppExit::Success);
                }
                Err(e) => {
                    error!("{}: cannot save the screenshot: {e}", path.display());
                    exit.write(AppExit::error());
                }
            }
        },
    );
}
