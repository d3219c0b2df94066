#!/bin/sh
# tests/examples/run.sh - the example controllers (examples/), as a user
# builds and runs them (the ctest test_examples):
#   1. cmake --install BUILD into a fresh temporary prefix P;
#   2. configures and builds examples/ against P with find_package(marie);
#   3. writes the SBC worlds: the hall with 20 boxes for seeds 1, 2, 3
#      (HALL_BOXES, tests/examples/hall_boxes.c), and a scenario per seed
#      made from examples/sbc/sbc.yaml;
#   4. runs with P's marie, MARIE_PATH unset, two at a time: the trajectory
#      and pmc_direct scenarios, the SBC on seeds 1, 2, 3, seed 1 once more,
#      seed 1 with the SBC off (sbc_off.yaml), and seed 1 with the ring's
#      forward transducers dropped out (sbc_dropout.yaml);
#   5. checks their figures with CHECK (tests/test_examples.c).
#
# usage: sh run.sh SOURCE_DIR BUILD_DIR CMAKE CC GENERATOR HALL_BOXES CHECK [FLAGS]
# FLAGS are added to the plugins' compile and link: the sanitizers of a
# MARIE_SANITIZE build.
set -eu

if [ $# -lt 7 ] || [ $# -gt 8 ]; then
    echo "usage: sh run.sh SOURCE_DIR BUILD_DIR CMAKE CC GENERATOR HALL_BOXES CHECK [FLAGS]" >&2
    exit 2
fi
src=$1 build=$2 cmake=$3 cc=$4 generator=$5 hall_boxes=$6 check=$7 flags=${8:-}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/marie-examples.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)
unset MARIE_PATH

fail() {
    echo "test_examples: $*" >&2
    exit 1
}
step() {
    echo "== $*"
}
# Runs a command with its output in LOG; shows the log and fails if it fails.
logged() {
    log=$1
    shift
    "$@" >"$log" 2>&1 || { cat "$log"; fail "failed: $*"; }
}

P=$tmp/prefix
step "cmake --install into $P"
logged "$tmp/install.log" "$cmake" --install "$build" --prefix "$P"
marie=$P/bin/marie
hall=$P/share/marie/worlds/hall.yaml
[ -x "$marie" ] || fail "no $marie"
[ -f "$hall" ] || fail "no $hall"

E=$tmp/examples
step "examples/ built against $P with find_package(marie)"
logged "$tmp/cmake.log" "$cmake" -S "$src/examples" -B "$E" -G "$generator" \
    -DCMAKE_C_COMPILER="$cc" -DCMAKE_PREFIX_PATH="$P" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags"
logged "$tmp/build.log" "$cmake" --build "$E"
for f in trajectory/libtrajectory.so sbc/libsbc.so pmc_direct/libpmc_direct.so \
         trajectory_module/trajectory_module; do
    [ -f "$E/$f" ] || fail "the examples' build made no $f"
done

O=$tmp/out
mkdir "$O"
step "SBC worlds and scenarios for seeds 1 2 3"
for s in 1 2 3; do
    logged "$tmp/world$s.log" "$hall_boxes" "$hall" "$s" 20 "$O/hall_boxes_$s.yaml"
    # The example's scenario with this world and seed (the plugin's seed
    # is an alias of the scenario's).
    sed -e "s|^world: .*|world: $O/hall_boxes_$s.yaml|" -e "s|^seed: &seed 1\$|seed: \&seed $s|" \
        "$E/sbc/sbc.yaml" >"$E/sbc/seed$s.yaml"
    grep -q "^seed: &seed $s\$" "$E/sbc/seed$s.yaml" || fail "sbc.yaml has no line 'seed: &seed 1'"
done
sed -e "s|^world: .*|world: $O/hall_boxes_1.yaml|" "$E/sbc/sbc_off.yaml" >"$E/sbc/off1.yaml"
sed -e "s|^world: .*|world: $O/hall_boxes_1.yaml|" "$E/sbc/sbc_dropout.yaml" >"$E/sbc/dropout1.yaml"

# Two runs at a time (the machine's cores), each in a folder of O.
step "marie run, from $tmp/work"
mkdir "$tmp/work"
cd "$tmp/work"
pending=""
run() {
    name=$1 scenario=$2
    "$marie" run "$scenario" --out "$O/$name" >"$O/$name.log" 2>&1 &
    pending="$pending $!:$name"
}
finish() {
    for job in $pending; do
        wait "${job%%:*}" || { cat "$O/${job#*:}.log"; fail "marie run ${job#*:} failed"; }
        tail -n 1 "$O/${job#*:}.log"
    done
    pending=""
}
run sbc1 "$E/sbc/seed1.yaml"
run sbc1_again "$E/sbc/seed1.yaml"
finish
run sbc2 "$E/sbc/seed2.yaml"
run sbc3 "$E/sbc/seed3.yaml"
finish
run sbc_off "$E/sbc/off1.yaml"
run trajectory "$E/trajectory/trajectory.yaml"
run pmc_direct "$E/pmc_direct/pmc_direct.yaml"
finish
run sbc_dropout "$E/sbc/dropout1.yaml"
run trajectory_module "$E/trajectory_module/trajectory_module.yaml"
finish
# The module example stops on its last waypoint, (5, 1.5) m.
grep -q "module 'traj': route done at x 5.0" "$O/trajectory_module/events.csv" ||
    fail "the trajectory module did not end its route at x 5.0 m"

step "the figures"
"$check" "$O" || fail "the examples' figures are off (above)"
echo "test_examples: all passed"
