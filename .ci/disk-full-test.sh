#!/usr/bin/env bash
# A sweep on a full disk: the error names the file being written and says that --resume
# continues; after space is freed, --resume gives the bytes of an uninterrupted run. The disk
# is a small tmpfs, which needs the right to mount one: skipped, with the reason printed,
# where that is refused.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --release -p compare
compare=$PWD/target/release/compare

work=$(mktemp -d)
full=$work/full
mkdir -p "$full"
cleanup() {
  status=$?
  umount "$full" 2>/dev/null || true
  rm -rf "$work"
  exit $status
}
trap cleanup EXIT
if ! mount -t tmpfs -o size=256k tmpfs "$full" 2>/dev/null; then
  echo "SKIPPED: the disk-full test: this machine does not let the test mount a tmpfs"
  exit 0
fi

cat > "$work/sweep.json" <<'SWEEP'
{"name": "disk-full", "scenarios": [{"random": {"count": 1000, "seed": 28, "obstacles": [3, 12], "moving_fraction": 0.25}}],
 "planners": ["mouton", "wilschut/as-printed", "wilschut/corrected"]}
SWEEP
"$compare" sweep "$work/sweep.json" --out "$work/whole" --quiet

set +e
"$compare" sweep "$work/sweep.json" --out "$full/out" --batch 256 --quiet 2> "$work/err"
code=$?
set -e
echo "on a full disk: exit $code: $(cat "$work/err")"
[[ $code -ne 0 ]] || { echo "the sweep did not fail on a 256 KB disk"; exit 1; }
grep -q "out/episodes.csv.partial: cannot write\|out/manifest.json: cannot write\|out/summary.*: cannot write" "$work/err" ||
  { echo "the error does not name the file being written"; exit 1; }
grep -q -- "--resume" "$work/err" || { echo "the error does not say that --resume continues"; exit 1; }

mount -o remount,size=64m "$full"
"$compare" sweep "$work/sweep.json" --out "$full/out" --batch 256 --resume --quiet
diff -r "$work/whole" "$full/out"
echo "after freeing space, --resume gives the bytes of an uninterrupted run"
