#!/bin/sh
# tests/install/run.sh - the installed package, used from outside the source
# tree (the ctest test_install):
#   1. cmake --install BUILD into a fresh temporary prefix P;
#   2. builds tests/install/main.c against P three ways: find_package(marie)
#      through CMAKE_PREFIX_PATH, `pkg-config --cflags --libs marie` through
#      PKG_CONFIG_PATH, and `pkg-config --static` against the archives alone,
#      and runs each;
#   3. moves P elsewhere and runs its marie from a folder outside the source
#      tree with MARIE_PATH unset (the demo scenario; a controller plugin
#      built with the package's flags and no library; a robot type from the
#      data folder, then from MARIE_PATH; the places an unknown type and a
#      missing bench world were looked for);
#   4. checks that the source tree's path is in none of the installed
#      binaries.
#
# usage: sh run.sh SOURCE_DIR BUILD_DIR CMAKE CC PKG_CONFIG GENERATOR [FLAGS]
# FLAGS are added to every compile and link of the consumer: the sanitizers
# of a MARIE_SANITIZE build. With FLAGS, step 4 is skipped: AddressSanitizer
# and UndefinedBehaviorSanitizer keep in their report strings each source
# file's path as given to the compiler (absolute, from CMake), which GCC 12's
# -ffile-prefix-map does not rewrite; a sanitized build is for testing, not
# for installing.
set -eu

if [ $# -lt 6 ] || [ $# -gt 7 ]; then
    echo "usage: sh run.sh SOURCE_DIR BUILD_DIR CMAKE CC PKG_CONFIG GENERATOR [FLAGS]" >&2
    exit 2
fi
src=$1 build=$2 cmake=$3 cc=$4 pkgconfig=$5 generator=$6 flags=${7:-}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/marie-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)
unset MARIE_PATH

fail() {
    echo "test_install: $*" >&2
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
# FILE must contain the fixed string TEXT.
expect() {
    grep -q -F -e "$2" "$1" || { cat "$1"; fail "$1 does not say '$2'"; }
}

P=$tmp/prefix
step "cmake --install into $P"
logged "$tmp/install.log" "$cmake" --install "$build" --prefix "$P"
pc=$(find "$P" -name marie.pc)
[ -n "$pc" ] || fail "no marie.pc installed"
libdir=${pc%/pkgconfig/marie.pc}
for f in bin/marie include/marie/world.h include/marie/pmc_sim.h include/marie/sim.h \
         include/marie/serve.h include/marie/marie_client.h libexec/marie/marie-bench-module \
         share/marie/worlds/demo.yaml share/marie/worlds/robots/marie.yaml \
         share/man/man1/marie.1 share/doc/marie/worlds.md share/doc/marie/images; do
    [ -e "$P/$f" ] || fail "not installed: $f"
done
for l in yaml world plant pmc vcart sensors render sim serve client; do
    for f in libmarie_$l.so libmarie_$l.so.0 libmarie_$l.a; do
        [ -e "$libdir/$f" ] || fail "not installed: $libdir/$f"
    done
done
for f in marieConfig.cmake marieConfigVersion.cmake marieTargets.cmake; do
    [ -e "$libdir/cmake/marie/$f" ] || fail "not installed: $libdir/cmake/marie/$f"
done
version=$(PKG_CONFIG_PATH=$libdir/pkgconfig "$pkgconfig" --modversion marie)
"$P/bin/marie" --version >"$tmp/version.txt"
expect "$tmp/version.txt" "marie $version"

# The man page has every command of `marie --help` and every option of
# `marie COMMAND --help` (written \-\-option in roff).
man=$P/share/man/man1/marie.1
"$P/bin/marie" --help >"$tmp/help.txt"
commands=$(sed -n 's/^  \([a-z][a-z]*\)  .*/\1/p' "$tmp/help.txt")
[ -n "$commands" ] || fail "marie --help lists no command"
for c in $commands; do
    grep -q "^\.SS marie $c" "$man" || fail "marie.1 has no section for 'marie $c'"
    "$P/bin/marie" "$c" --help >"$tmp/help-$c.txt"
    for o in $(grep -o -e '--[a-z][a-z-]*' "$tmp/help-$c.txt" | sort -u); do
        roff=$(printf '%s\n' "$o" | sed 's/-/\\-/g')
        grep -q -F -e "$roff" "$man" || fail "marie.1 lacks option $o of 'marie $c'"
    done
done

# What every build of the consumer must print with hall.yaml.
check_consumer() {
    expect "$1" "world hall: 2 robots, 1 robot types"
    expect "$1" "robot cart1: type marie, pmc sample period 256 us"
}

step "consumer with find_package(marie) through CMAKE_PREFIX_PATH"
logged "$tmp/cmake.log" "$cmake" -S "$src/tests/install" -B "$tmp/cm" -G "$generator" \
    -DCMAKE_C_COMPILER="$cc" -DCMAKE_PREFIX_PATH="$P" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags"
logged "$tmp/cmake-build.log" "$cmake" --build "$tmp/cm"
logged "$tmp/cm.out" "$tmp/cm/consumer"
check_consumer "$tmp/cm.out"
# hall.yaml came from the data folder, found beside libmarie_world.so.
expect "$tmp/cm.out" "data folder $P/share/marie/worlds"

step "consumer with pkg-config through PKG_CONFIG_PATH"
# shellcheck disable=SC2046 # the flags are words
logged "$tmp/pc.log" "$cc" -std=c17 -Wall -Wextra $flags -o "$tmp/pc" \
    "$src/tests/install/main.c" \
    $(PKG_CONFIG_PATH=$libdir/pkgconfig "$pkgconfig" --cflags --libs marie) \
    -Wl,-rpath,"$libdir"
logged "$tmp/pc.out" "$tmp/pc"
check_consumer "$tmp/pc.out"
expect "$tmp/pc.out" "data folder $P/share/marie/worlds"

step "consumer with pkg-config --static against the archives"
mkdir "$tmp/archives"
ln -s "$libdir"/libmarie_*.a "$tmp/archives/"
# shellcheck disable=SC2046
logged "$tmp/static.log" "$cc" -std=c17 -Wall -Wextra $flags -o "$tmp/static" \
    "$src/tests/install/main.c" \
    $(PKG_CONFIG_PATH=$libdir/pkgconfig "$pkgconfig" --define-variable=libdir="$tmp/archives" \
      --static --cflags --libs marie)
if readelf -d "$tmp/static" | grep -q 'NEEDED.*libmarie_'; then
    fail "the static consumer needs a shared libmarie"
fi
# Outside any prefix it has no data folder: MARIE_PATH finds the world.
logged "$tmp/static.out" env MARIE_PATH="$P/share/marie/worlds" "$tmp/static"
check_consumer "$tmp/static.out"
expect "$tmp/static.out" "no data folder: $tmp/../share/marie/worlds is not a folder"

# A module over the C client, as docs/protocol.md says: marie-client alone,
# neither the simulator nor the virtual cart (whose calls it implements).
step "a module built with pkg-config marie-client (shared, and --static)"
# shellcheck disable=SC2046
logged "$tmp/module.log" "$cc" -std=c17 -Wall -Wextra $flags -o "$tmp/module-shared" \
    "$src/examples/trajectory_module/trajectory_module.c" \
    $(PKG_CONFIG_PATH=$libdir/pkgconfig "$pkgconfig" --cflags --libs marie-client) -lm
readelf -d "$tmp/module-shared" | grep -q 'NEEDED.*libmarie_client' ||
    fail "the module does not link libmarie_client"
if readelf -d "$tmp/module-shared" | grep 'NEEDED.*libmarie_' | grep -q -v libmarie_client; then
    fail "the module links a libmarie other than the client"
fi
# shellcheck disable=SC2046
logged "$tmp/module-static.log" "$cc" -std=c17 -Wall -Wextra $flags -o "$tmp/traj_module" \
    "$src/examples/trajectory_module/trajectory_module.c" \
    $(PKG_CONFIG_PATH=$libdir/pkgconfig "$pkgconfig" --define-variable=libdir="$tmp/archives" \
      --static --cflags --libs marie-client) -lm
if readelf -d "$tmp/traj_module" | grep -q 'NEEDED.*libmarie_'; then
    fail "the static module needs a shared libmarie"
fi

M=$tmp/moved
step "relocated to $M, run from $tmp/elsewhere, MARIE_PATH unset"
mv "$P" "$M"
mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
logged "$tmp/run.log" "$M/bin/marie" run "$M/share/marie/worlds/demo.yaml" --out "$tmp/demo" --force
[ -s "$tmp/demo/summary.json" ] || fail "marie run wrote no summary.json"

# A controller plugin built against the package as docs/api.md says: its
# headers, no library (its calls resolve in the marie that loads it).
step "a controller plugin built with pkg-config --cflags, loaded by the moved marie"
# shellcheck disable=SC2046
logged "$tmp/plugin.log" "$cc" -std=c17 -Wall -Wextra $flags -shared -fPIC \
    -o "$tmp/elsewhere/hold.so" "$src/tests/plugins/hold.c" \
    $(PKG_CONFIG_PATH=$M${libdir#"$P"}/pkgconfig "$pkgconfig" --cflags marie)
if readelf -d "$tmp/elsewhere/hold.so" | grep -q 'NEEDED.*libmarie_'; then
    fail "the plugin needs a shared libmarie: the process would hold two copies"
fi
cat >"$tmp/elsewhere/plugin.yaml" <<YAML
world: $M/share/marie/worlds/hall.yaml
duration: 2
robots:
  cart1:
    controllers:
      - {plugin: ./hold.so, rate: 10, args: {length: 0.2, tags: [installed]}}
YAML
logged "$tmp/plugin-check.out" "$M/bin/marie" check plugin.yaml
expect "$tmp/plugin-check.out" "robot cart1: rate 10 Hz, latency 0 s"
logged "$tmp/plugin-run.log" "$M/bin/marie" run plugin.yaml --out "$tmp/plugin" --quiet
expect "$tmp/plugin/events.csv" "hold: bicycle length=0.2 velocity=0.3"
expect "$tmp/plugin/events.csv" "tags installed:string"
if "$M/bin/marie" run plugin.yaml --out "$tmp/plugin-no" --no-plugins >"$tmp/no.out" 2>&1; then
    fail "marie run --no-plugins ran a plugin"
fi
expect "$tmp/no.out" "plugin.yaml:6:9: plugin ./hold.so refused (--no-plugins)"

# The module, started by the moved marie: cart1 of the hall (at -10, -2)
# drives to its goal 1.5 m ahead.
cp "$tmp/traj_module" "$tmp/elsewhere/traj_module"
cat >"$tmp/elsewhere/module.yaml" <<YAML
world: $M/share/marie/worlds/hall.yaml
duration: 8
sensors: {log: false}
modules:
  - {name: traj, command: [./traj_module, "-8.5,-2"], robot: cart1, rate: 20}
YAML
logged "$tmp/module-check.out" "$M/bin/marie" check module.yaml
expect "$tmp/module-check.out" "traj: robot cart1, rate 20 Hz"
logged "$tmp/module-run.log" "$M/bin/marie" run module.yaml --out "$tmp/module" --quiet
expect "$tmp/module/events.csv" "module 'traj': route done at x -8.49"

# A world of its own naming the type marie: found in the data folder...
cat >"$tmp/elsewhere/mine.yaml" <<'YAML'
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor: {extent: [[-5, -5], [5, 5]], material: stone}
robots:
  - {name: cart, type: marie, pose: [0, 0, 0]}
YAML
logged "$tmp/check.out" "$M/bin/marie" check mine.yaml
expect "$tmp/check.out" "marie ($M/share/marie/worlds/robots/marie.yaml)"
# ...or first in a folder of MARIE_PATH.
mkdir -p "$tmp/extra/robots"
cp "$M/share/marie/worlds/robots/marie.yaml" "$tmp/extra/robots/marie.yaml"
logged "$tmp/check2.out" env MARIE_PATH="$tmp/nothing:$tmp/extra" "$M/bin/marie" check mine.yaml
expect "$tmp/check2.out" "marie ($tmp/extra/robots/marie.yaml)"
# An unknown type: the message lists every place looked at.
sed 's/type: marie/type: tank/' mine.yaml >tank.yaml
if env MARIE_PATH="$tmp/extra" "$M/bin/marie" check tank.yaml >"$tmp/tank.out" 2>&1; then
    fail "marie check accepted an unknown robot type"
fi
expect "$tmp/tank.out" "unknown robot type 'tank'"
expect "$tmp/tank.out" "./robots/tank.yaml (beside the world)"
expect "$tmp/tank.out" "MARIE_PATH ($tmp/extra/robots/tank.yaml)"
expect "$tmp/tank.out" "the data folder ($M/share/marie/worlds/robots/tank.yaml)"
# The program alone, without its prefix: bench finds no default world and says where it looked.
mkdir -p "$tmp/lonely/bin"
cp "$M/bin/marie" "$tmp/lonely/bin/marie"
if "$tmp/lonely/bin/marie" bench --only plant >"$tmp/bench.out" 2>&1; then
    fail "marie bench ran without a world"
fi
expect "$tmp/bench.out" "no file hall.yaml in MARIE_PATH (not set) or the data folder"
expect "$tmp/bench.out" "$tmp/lonely/bin/../share/marie/worlds is not a folder"

if [ -n "$flags" ]; then
    echo "test_install: all passed (sanitized build: no check of the source path, see the top)"
    exit 0
fi
step "the source tree's path in the installed binaries"
srcreal=$(cd "$src" && pwd -P)
for f in "$M/bin/marie" "$M${libdir#"$P"}"/libmarie_*.so.*.*; do
    [ -f "$f" ] || fail "no $f"
    for s in "$src" "$srcreal"; do
        n=$(grep -c -F -e "$s" "$f" || true)
        [ "$n" = 0 ] || fail "$f contains $s ($n times)"
    done
done
echo "test_install: all passed"
