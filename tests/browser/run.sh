#!/usr/bin/env bash
# The results page in headless Chromium: a fresh run of every scenario, copied to
# target/browser-results/, then page.test.mjs opens its index.html from the file system, and the
# synthetic identification page that tests/view.rs leaves in target/tmp/.
# Needs Debian's chromium (/usr/bin/chromium, or CHROMIUM=path) and `npm ci` in this folder;
# .ci/run does both. With --update-screenshot the screenshot replaces docs/results-page.png
# (the README's); otherwise it goes to target/browser-results/.
set -euo pipefail
cd "$(dirname "$0")/../.."
# The workspace's build (the binary `cargo run --release` runs), without resolving features anew.
cargo build --workspace --release
# The page is tested in a copy of the folder, the run's own folder gone: nothing may point back.
run=target/browser-run
out=target/browser-results
rm -rf "$run" "$out"
target/release/js10 simulate all --out "$run" >/dev/null
cp -r "$run" "$out"
rm -rf "$run"
identification=target/tmp/identification-page.html
[ -e "$identification" ] || cargo test --workspace --release --test view an_identification_fit_gets_its_section
screenshot="$out/results-page.png"
[ "${1:-}" = --update-screenshot ] && screenshot=docs/results-page.png
node tests/browser/page.test.mjs "$out" "$screenshot" "$identification"
