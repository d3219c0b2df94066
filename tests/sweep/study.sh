#!/bin/sh
# `marie study` on docs/study.md's worked example (worlds/study_oil.yaml):
# the combined case's dead-reckoning drift within 5 % of a run written by
# hand with the same overrides; with both rear wheels 1 % large the cart
# drives 1 % further than it believes, so dead reckoning is short by 1 %
# of the distance (within 5 %); the nominal plant drifts less than 1 cm.
#
# usage: study.sh MARIE SOURCE_DIR
set -eu
marie=$1
src=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/marie-study-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$marie" study "$src/worlds/study_oil.yaml" --out "$tmp/study" --jobs 2 --quiet
for f in report.md study.csv error_vs_distance.csv plots/paths.png \
         plots/dr_position_vs_distance.png plots/model_position_vs_distance.png; do
    [ -s "$tmp/study/$f" ] || fail "no $f"
done
"$marie" run "$src/worlds/study_straight.yaml" --out "$tmp/hand" --quiet \
    --set robots.cart1.plant.rear_left_wheel_radius=0.101 \
    --set robots.cart1.plant.rear_right_wheel_radius=0.101 \
    --set robots.cart1.plant.tyre_friction_scale=0.25 2> /dev/null
hand=$(/usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print([r for r in d['robots'] if r['name']=='cart1'][0]['dead_reckoning_error']['position'])" "$tmp/hand/summary.json")
awk -F, -v hand="$hand" '
    $1 == "combined" { found = 1; d = $4 - hand; if (d < 0) d = -d
                       if (d > 0.05 * hand) { print "study " $4 " hand " hand; exit 1 } }
    $1 == "rear wheels 1 % large" { want = 0.01 * $3 / 1.01; d = $4 - want; if (d < 0) d = -d
                       if (d > 0.05 * want) { print "drift " $4 " want " want; exit 1 } }
    $1 == "nominal" && $4 > 0.01 { print "nominal drift " $4; exit 1 }
    END { if (!found) { print "no combined row"; exit 1 } }' "$tmp/study/study.csv" ||
    fail "the study's figures are not those of the hand run or of hand physics"
echo "study worked example: 1 passed, 0 failed"
