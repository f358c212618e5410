#!/usr/bin/env bash
# Renders the demo without a GPU (Xvfb + Mesa's software Vulkan) and saves a screenshot.
# Usage: demo_app/scripts/screenshot.sh [PATH.png] [FRAMES] [extra hydro_demo options...]
# Installs what it needs first (demo_app/scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."

out="${1:-out/demo/screenshot.png}"
frames="${2:-40}"
shift $(( $# > 2 ? 2 : $# ))

bash demo_app/scripts/install-deps.sh
cargo build --release -p hydro_demo
xvfb-run -a -s "-screen 0 1280x720x24" \
    target/release/hydro_demo --screenshot "$out" --frames "$frames" "$@"
echo "screenshot: $out"
