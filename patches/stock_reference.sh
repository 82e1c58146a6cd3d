#!/usr/bin/env bash
# Writes tests/fixtures/walk_10s_stock_rapier.csv from the stock rapier3d 0.36.1 and parry3d
# 0.31.1: the tree is
# copied to a scratch folder, the [patch.crates-io] section is removed from its Cargo.toml,
# and tests/engine_patch.rs runs there with GLISSADE_WRITE_ENGINE_REFERENCE set. The patched
# engine is then held to that trajectory by `cargo test --release --test engine_patch`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
scratch="${GLISSADE_STOCK_DIR:-$root/target/stock-rapier}"
mkdir -p "$scratch"
# The sources, not the build folder. The scratch copy builds in its own target/ (a cold
# release build, about 7 minutes on 2 cores, the first time): cargo names a path package's
# artifacts after its place in the workspace, so two copies sharing one target/ would
# overwrite each other's.
(cd "$root" && git ls-files -z --cached --others --exclude-standard |
    tar --null --ignore-failed-read -cf - -T -) | tar -xf - -C "$scratch"
python3 - "$scratch/Cargo.toml" <<'PY'
import re, sys
path = sys.argv[1]
text = open(path).read()
text = re.sub(r"\n\[patch\.crates-io\]\n(?:[^\[\n][^\n]*\n|\n)*", "\n", text)
open(path, "w").write(text)
PY
# Without the patch the sim crate cannot set the patched engine's options.
python3 - "$scratch/crates/sim/Cargo.toml" <<'PY'
import sys
path = sys.argv[1]
text = open(path).read()
feature = 'default = ["patched-rapier"]'
if feature not in text:
    sys.exit("no patched-rapier default feature in " + path)
open(path, "w").write(text.replace(feature, "default = []"))
PY
if grep -q "patch.crates-io" "$scratch/Cargo.toml"; then
    echo "could not remove the patch section" >&2
    exit 1
fi
out="$root/tests/fixtures/walk_10s_stock_rapier.csv"
(cd "$scratch" && GLISSADE_WRITE_ENGINE_REFERENCE="$out.tmp" \
    cargo test --release --test engine_patch -- --nocapture)
mv "$out.tmp" "$out"
echo "wrote $out ($(wc -l < "$out") rows)"
