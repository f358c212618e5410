//! The demo renders without a GPU: under Xvfb with Mesa's software Vulkan it saves a screenshot
//! that shows the scene and the vehicle (not a blank or single-colour frame).
//!
//! Needs Xvfb and Mesa's Vulkan drivers: `demo_app/scripts/install-deps.sh` installs them and
//! `.ci/run` runs this test with `cargo test -p hydro_demo --test screenshot -- --ignored`.

use std::path::Path;
use std::process::Command;

/// What the screenshot test measures of a frame.
#[derive(Debug)]
struct FrameStats {
    width: u32,
    height: u32,
    /// Distinct colours (quantised to 5 bits a channel).
    colours: usize,
    /// Standard deviation of the luminance [0–255].
    luminance_spread: f64,
    /// Fraction of the pixels of the middle of the frame in the hull's yellow.
    hull_fraction: f64,
}

/// The hull's yellow as the blue-green water light renders it: bright red and green, little
/// blue (the seabed, rocks, pipe, particles, trail and water all fail one of these).
fn is_hull_yellow([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (r as i32, g as i32, b as i32);
    r > 90 && g > 90 && (r + g) / 2 - b > 50 && (r - g).abs() < 60
}

fn stats(path: &Path) -> FrameStats {
    let image = image::open(path)
        .unwrap_or_else(|e| panic!("{}: cannot read the PNG: {e}", path.display()))
        .to_rgb8();
    let (width, height) = image.dimensions();
    let mut seen = std::collections::HashSet::new();
    let (mut sum, mut sum2) = (0.0, 0.0);
    let (mut hull, mut middle) = (0usize, 0usize);
    for (x, y, p) in image.enumerate_pixels() {
        let [r, g, b] = p.0;
        seen.insert((r >> 3, g >> 3, b >> 3));
        let l = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
        sum += l;
        sum2 += l * l;
        if (width / 4..3 * width / 4).contains(&x) && (height / 4..3 * height / 4).contains(&y) {
            middle += 1;
            hull += is_hull_yellow(p.0) as usize;
        }
    }
    let n = (width * height) as f64;
    FrameStats {
        width,
        height,
        colours: seen.len(),
        luminance_spread: (sum2 / n - (sum / n).powi(2)).max(0.0).sqrt(),
        hull_fraction: hull as f64 / middle.max(1) as f64,
    }
}

#[test]
#[ignore = "needs Xvfb and Mesa's Vulkan: demo_app/scripts/install-deps.sh, then --ignored"]
fn the_demo_renders_the_vehicle_without_a_gpu() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("demo_screenshot.png");
    let _ = std::fs::remove_file(&out);
    let status = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x720x24"])
        .arg(env!("CARGO_BIN_EXE_hydro_demo"))
        .arg("--screenshot")
        .arg(&out)
        .args(["--frames", "30", "--size", "1280x720"])
        .status()
        .expect("xvfb-run starts (install it with demo_app/scripts/install-deps.sh)");
    assert!(status.success(), "the demo exited with {status}");
    let s = stats(&out);
    println!("{}: {s:?}", out.display());
    assert_eq!((s.width, s.height), (1280, 720));
    assert!(s.colours > 200, "a blank or flat frame: {s:?}");
    assert!(
        s.luminance_spread > 8.0,
        "a nearly single-colour frame: {s:?}"
    );
    assert!(
        s.hull_fraction > 0.005,
        "the vehicle's hull is not in the middle of the frame: {s:?}"
    );
}
