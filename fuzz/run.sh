#!/usr/bin/env bash
# Runs one fuzz target for a bounded time: fuzz/run.sh table|urdf|log [SECONDS] [extra libFuzzer flags]
# Seeds come from the repository's own tables and example logs (and, for urdf, the hand-made
# documents at the importer's input limits in seeds/urdf/); crashes land in fuzz/artifacts/TARGET/.
# Needs cargo-fuzz (`cargo install cargo-fuzz`). On the stable toolchain it runs without a
# sanitizer (`--sanitizer none`): Rust's own checks (bounds, overflow in debug assertions,
# panics) are what it finds.
set -euo pipefail
cd "$(dirname "$0")"
target=${1:?usage: fuzz/run.sh table|urdf|log [SECONDS]}
seconds=${2:-60}
shift $(( $# > 2 ? 2 : $# ))
corpus=corpus/$target
mkdir -p "$corpus"
case $target in
  table) cp ../robots/*.toml ../js10-dynamics/js10.toml "$corpus"/ ;;
  urdf) cp ../robots/*.urdf seeds/urdf/*.urdf "$corpus"/ ;;
  log) cp ../identify/tests/data/*.csv "$corpus"/ ;;
  *) echo "unknown target $target (table, urdf or log)" >&2; exit 2 ;;
esac
exec cargo fuzz run "$target" --sanitizer none -O "$corpus" -- -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=5 "$@"
