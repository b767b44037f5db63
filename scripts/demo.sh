#!/usr/bin/env bash
# The README's first command: sets up what is missing, builds, and runs the
# largest part of the pipeline that exists today, stage by stage, leaving its
# results and pictures in out/demo/ (override with CHAIRLIFT_DEMO_OUT).
#
# Not yet: the LCM process set and its episode state machine (scripts/launch.sh,
# issue 9). The stages below call the same library code through the command-line
# tools, one after the other, instead of over the bus.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$CHAIRLIFT_ROOT"

cargo build --release --workspace
BIN="${CARGO_TARGET_DIR:-$CHAIRLIFT_ROOT/target}/release"
OUT="${CHAIRLIFT_DEMO_OUT:-$CHAIRLIFT_ROOT/out/demo}"
CHAIR="${CHAIRLIFT_DEMO_CHAIR:-dining:3}"   # the observed chair
TEMPLATE="dining:0"                          # the database's template
mkdir -p "$OUT"

stage() { printf '\n== %s\n' "$*" >&2; }

stage "1. the observed chair $CHAIR"
"$BIN/chairlift-sim" chair --chair "$CHAIR" --out "$OUT/chair.obj" --png "$OUT/chair.png" --json > "$OUT/chair.json"

stage "2. both depth cameras render it"
"$BIN/chairlift-sim" render --chair "$CHAIR" --out-dir "$OUT/scene" --preview "$OUT/scene.png" --seed 1 --json > "$OUT/render.json"

stage "3. perception segments the chair out of the two clouds"
"$BIN/chairlift-perception" segment "$OUT/scene/cam0.ply" "$OUT/scene/cam1.ply" \
  --out "$OUT/object.ply" --png "$OUT/segmentation.png" --json | tee "$OUT/segment.json"

DB="$OUT/db-cell-reach.clgrasp"
if [ ! -f "$DB" ]; then
  stage "4. grasp database of template $TEMPLATE (built once, cached in $DB)"
  # --cell-reach keeps only grasps that the arm they fall to can reach, approach
  # and lift (DESIGN.md cell layout); --max-evaluations caps the exact synthesis.
  "$BIN/chairlift-grasping" build-db --chair "$TEMPLATE" --samples 10000 --seed 1 \
    --cell-reach --max-evaluations 1500 --out "$DB" --png "$OUT/db.png" --json | tee "$OUT/build-db.json"
else
  stage "4. grasp database: cached $DB"
fi
"$BIN/chairlift-grasping" show-db "$DB" --json > "$OUT/show-db.json"

stage "5. detection: register the template onto the chair, transfer, re-simulate and rank its grasps"
"$BIN/chairlift-grasping" detect --db "$DB" --cloud "$OUT/object.ply" --png "$OUT/detect.png" --json > "$OUT/detect.json"
python3 - "$OUT/detect.json" <<'PY' >&2
import json, sys
d = json.load(open(sys.argv[1]))
r = d["registration"]
print(f"template {d['template']}, fit {r['fit']:.3f} m, coverage {r['coverage']:.2f}, accepted {r['accepted']}; "
      f"{len(d['grasps'])} grasps transferred, {d['reachable']} reachable by both arms")
PY

stage "6. Bullet: two UR10 arms lift $CHAIR by hand-placed grasps (back post and front leg)"
"$BIN/chairlift-sim" physics-bench --chair "$CHAIR" --arms --json | tee "$OUT/lift.json"

stage "done: results and pictures in $OUT"
ls "$OUT" >&2
