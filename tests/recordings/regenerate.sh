#!/usr/bin/env bash
# Regenerate the recorded-run fixtures after an intended model change:
#   tests/recordings/regenerate.sh
# Each fixture is the recording of a one-process run of its configuration (aris run --record);
# tests/recorded_runs.rs replays them and compares every message with the recording. Beside
# each NAME.mcap the script writes NAME.txt, the output of `aris inspect NAME.mcap` run from
# this folder, a text summary that shows in a diff (tests/recorded_runs.rs checks it is current).
# Only the summaries, from the committed recordings (no new run):
#   tests/recordings/regenerate.sh --summaries
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
summaries_only=false
case "${1:-}" in
    "") ;;
    --summaries) summaries_only=true ;;
    *) echo "usage: $0 [--summaries]" >&2; exit 2 ;;
esac
cd "$here/../.."
cargo build --release --quiet
aris="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/release/aris"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
for config in "$here"/*.toml; do
    name="$(basename "$config" .toml)"
    if ! $summaries_only; then
        "$aris" run --config "$config" --record --quiet --out "$scratch/$name" >/dev/null
        cp "$scratch/$name/run.mcap" "$here/$name.mcap"
        echo "$name.mcap: $(stat -c %s "$here/$name.mcap") bytes"
    fi
    # From this folder, so the path inspect prints is the bare file name. A golden recording
    # is whole: inspect exits 0, and anything else stops the script.
    (cd "$here" && "$aris" inspect "$name.mcap" > "$name.txt")
    echo "$name.txt: written"
done
