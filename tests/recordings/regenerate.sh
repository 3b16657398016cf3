#!/usr/bin/env bash
# Regenerate the recorded-run fixtures after an intended model change:
#   tests/recordings/regenerate.sh
# Each fixture is the recording of a one-process run of its configuration (aris run --record);
# tests/recorded_runs.rs replays them and compares every message with the recording.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cd "$here/../.."
cargo build --release --quiet
aris="${CARGO_TARGET_DIR:-target}/release/aris"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
for config in "$here"/*.toml; do
    name="$(basename "$config" .toml)"
    "$aris" run --config "$config" --record --quiet --out "$scratch/$name" >/dev/null
    cp "$scratch/$name/run.mcap" "$here/$name.mcap"
    echo "$name.mcap: $(stat -c %s "$here/$name.mcap") bytes"
done
