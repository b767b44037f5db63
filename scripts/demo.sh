#!/usr/bin/env bash
# The README's first command: sets up what is missing, builds, and runs the demo.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$CHAIRLIFT_ROOT"
cargo build --release --workspace
echo "demo: the end-to-end episode does not exist yet; nothing more to run." >&2
