#!/bin/sh
# The engines of `marie sweep` give the same results (docs/sweep.md): a
# sweep of four runs with --jobs 1, --jobs 2, through --list and GNU
# parallel, and as two shards collected together, compared byte for byte;
# the distance each run drove against the hand figure; a failed run reported
# in its row without stopping the sweep; an interrupted sweep resumed runs
# only what is missing; bad input refused before any run starts.
#
# usage: run.sh MARIE SOURCE_DIR
set -eu
marie=$1
src=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/marie-sweep-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

# One cart of the hall accelerating at 0.25 m/s^2 for 1 s: 0.125 m.
cat > base.yaml <<EOS
world: $src/worlds/hall.yaml
duration: 1
robots:
  cart1:
    script:
      - {at: 0, bicycle: {length: 4, velocity: 0.5, acceleration: 0.25, curvature: 0}}
EOS
cat > grid.yaml <<'EOS'
scenario: base.yaml
axes:
  robots.cart1.plant.rear_left_wheel_radius: [0.099, 0.101]
  seed: {range: [1, 2]}
metrics: [cart1.distance, cart1.dead_reckoning_error.position, cart1.true_pose.x]
EOS

"$marie" sweep grid.yaml --out j1 --jobs 1 --quiet
"$marie" sweep grid.yaml --out j2 --jobs 2 --quiet
"$marie" sweep grid.yaml --out gp --list > commands.txt
[ "$(wc -l < commands.txt)" -eq 4 ] || fail "--list printed $(wc -l < commands.txt) commands, not 4"
(cd / && parallel --will-cite -j 2 < "$tmp/commands.txt")
"$marie" sweep --collect gp --quiet
"$marie" sweep grid.yaml --out sh --shard 1/2 --quiet
"$marie" sweep grid.yaml --out sh --shard 2/2 --quiet
"$marie" sweep --collect sh --quiet
for d in j2 gp sh; do
    cmp j1/results.csv $d/results.csv || fail "results.csv of $d differs from --jobs 1"
done
[ "$(wc -l < j1/results.csv)" -eq 5 ] || fail "results.csv has not 4 rows"
[ "$(grep -c ',completed,$' j1/results.csv)" -eq 4 ] || fail "not every run completed"
for f in cart1.distance__seed.png cart1.true_pose.x__robots.cart1.plant.rear_left_wheel_radius.png; do
    [ -s "j1/plots/$f" ] || fail "no plot $f"
done
# Distance within 2 % of 0.125 m; the same wheels give the same drift
# whatever the seed (dead reckoning has no noise).
awk -F, 'NR > 1 { if ($4 < 0.1225 || $4 > 0.1275) { print "distance " $4; exit 1 } }' \
    j1/results.csv || fail "a distance is not 0.125 m within 2 %"
r0=$(awk -F, 'NR == 2 { print $5 }' j1/results.csv)
r1=$(awk -F, 'NR == 3 { print $5 }' j1/results.csv)
[ "$r0" = "$r1" ] || fail "the seed changed the drift of a noiseless straight run: $r0 $r1"

# Frames: the contact sheet, a row per run and a column per time (PNG:
# its width and height in the header are 220 + 2 x 196 and 24 + 2 x 148).
cat > sheet.yaml <<EOS
scenario: frames.yaml
axes:
  seed: [1, 2]
contact_sheet: {times: [0.5, 1]}
EOS
sed 's/^duration: 1$/duration: 1\nframes: {rate: 10, size: [160, 120], view: top}/' base.yaml > frames.yaml
"$marie" sweep sheet.yaml --out sheet --jobs 2 --quiet
[ -s sheet/runs/0001/frames/000010.png ] || fail "the runs wrote no frames"
size=$(od -A n -t u1 -j 16 -N 8 sheet/contact_sheet.png | tr -s ' ')
[ "$size" = " 0 0 2 100 0 0 1 64" ] || fail "contact_sheet.png is not 612 x 320: $size"

# A run that cannot start (its folder holds a file of the user's) fails in
# its row; the others complete; exit 1. Once the file is gone, the same
# command runs that run alone.
mkdir -p bad/runs/0002
echo mine > bad/runs/0002/notes.txt
rc=0
"$marie" sweep grid.yaml --out bad --jobs 2 --quiet || rc=$?
[ $rc -eq 1 ] || fail "a sweep with a failed run exited $rc, not 1"
grep -q '^2,.*,failed,.*notes.txt' bad/results.csv || fail "run 2 is not failed in its row"
[ "$(grep -c ',completed,$' bad/results.csv)" -eq 3 ] || fail "the other runs did not complete"
stamp() { stat -c '%y' bad/runs/0000/summary.json bad/runs/0001/summary.json bad/runs/0003/summary.json; }
before=$(stamp)
rm bad/runs/0002/notes.txt
"$marie" sweep grid.yaml --out bad --quiet
[ "$(stamp)" = "$before" ] || fail "a completed run was run again"
cmp j1/results.csv bad/results.csv || fail "the resumed sweep's results differ"

# Interrupted: longer runs, one at a time, SIGINT once the first is done.
cat > long.yaml <<'EOS'
scenario: base.yaml
set: {duration: 8}
axes:
  seed: {range: [1, 4]}
metrics: [cart1.distance]
EOS
"$marie" sweep long.yaml --out int --jobs 1 --quiet &
pid=$!
n=0
until grep -qs '"completed": true' int/runs/0000/summary.json; do
    n=$((n + 1))
    [ $n -lt 600 ] || fail "the first run did not complete in 60 s"
    sleep 0.1
done
kill -INT $pid
rc=0
wait $pid || rc=$?
[ $rc -eq 4 ] || fail "the interrupted sweep exited $rc, not 4"
done_before=$(grep -c ',completed,$' int/results.csv || true)
[ "$done_before" -ge 1 ] && [ "$done_before" -lt 4 ] || fail "$done_before runs completed before the interrupt"
first=$(stat -c '%y' int/runs/0000/summary.json)
"$marie" sweep long.yaml --out int --jobs 2 --quiet
[ "$(stat -c '%y' int/runs/0000/summary.json)" = "$first" ] || fail "run 0 was run again"
[ "$(grep -c ',completed,$' int/results.csv)" -eq 4 ] || fail "the resumed sweep did not complete"

# Bad input: located, before any run starts (no folder made).
expect() { # CODE PATTERN ARGS...
    code=$1 pattern=$2
    shift 2
    rc=0
    "$marie" "$@" 2> err.txt || rc=$?
    [ $rc -eq "$code" ] || fail "marie $* exited $rc, not $code"
    grep -q -- "$pattern" err.txt || fail "marie $*: no '$pattern' in: $(cat err.txt)"
}
expect 2 "--shard 3/2: expected K/N" sweep grid.yaml --out none --shard 3/2
printf 'scenario: base.yaml\naxes:\n  robots.cart1.plant.nope: [1]\n' > path.yaml
expect 2 "path.yaml:3:3: run 0000: --set robots.cart1.plant.nope=1: unknown plant parameter 'nope'" \
    sweep path.yaml --out none
printf 'scenario: base.yaml\naxes:\n  robots.cart1.plant.wheelbase: [0.5, 11]\n' > range.yaml
expect 2 "range.yaml:3:3: run 0001: --set robots.cart1.plant.wheelbase=11: 'wheelbase' is 11, outside 0.05..10" \
    sweep range.yaml --out none
printf 'scenario: base.yaml\naxes:\n  seed: [1]\nmetrics: [cart1.speed]\n' > metric.yaml
expect 2 "metric.yaml:4:11: unknown metric 'speed'" sweep metric.yaml --out none
expect 2 "another sweep" sweep long.yaml --out j1
expect 2 "--set robots.cart7.plant.mass=20: robot 'cart7' is not in the world" \
    run base.yaml --dry-run --set robots.cart7.plant.mass=20
[ ! -e none ] || fail "a refused sweep made its folder"
echo "sweep engines: 1 passed, 0 failed"
