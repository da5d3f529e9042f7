#!/usr/bin/env bash
# Coverage-guided fuzzing of one target (issue 18 item 2), seeded from the project's
# scenes and the third-party ones in ../shared/scenes (copied into target/, never
# into the project):
#
#   bash fuzz/run.sh TARGET SECONDS      # TARGET: nff toml smf obj texture pipeline
#
# Built with debug assertions (overflow checks too: an overflow is a bug even where
# release wraps). Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). Crashes
# land in fuzz/artifacts/TARGET/ (reproduce: cargo +nightly fuzz run TARGET FILE);
# the last lines of libFuzzer's log (executions, coverage) go to target/fuzz-logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?target: nff toml smf obj texture pipeline}
seconds=${2:-600}
shared=${RT_SHARED_SCENES:-../shared/scenes}
corpus=target/fuzz-corpus/$target
mkdir -p "$corpus" target/fuzz-logs
seed() { # copy the seed files (at most $max bytes each) into the corpus
  local max=$1; shift
  for f in "$@"; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le "$max" ] && cp -n "$f" "$corpus/seed-$(basename "$f")" || true
  done
}
shopt -s nullglob globstar
case $target in
  nff) seed 65536 "$shared"/spd/*.nff; max_len=65536 ;;
  toml | pipeline) seed 65536 scenes/*.toml; max_len=16384 ;;
  smf) seed 65536 scenes/*.smf "$shared"/smf/*.smf; max_len=65536 ;;
  obj) seed 65536 "$shared"/obj/**/*.obj; max_len=65536 ;;
  texture) seed 262144 "$shared"/textures/*.png "$shared"/textures/*.exr; max_len=262144 ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
log=target/fuzz-logs/$target-$(date +%Y%m%d-%H%M%S).log
cd fuzz
cargo +nightly fuzz run --release --debug-assertions "$target" "../$corpus" -- \
  -max_total_time="$seconds" -max_len="$max_len" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
  2>&1 | tee "../$log" | grep -E "^#[0-9]+.*(pulse|DONE)|ERROR|panicked|SUMMARY|stat::" || true
echo "log: $log"
