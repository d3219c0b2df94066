#!/bin/sh
# tests/fuzz/run.sh - one bounded libFuzzer run of a fuzz target, the ctest
# fuzz_TARGET (docs/fuzzing.md):
#
#   sh run.sh FUZZER TARGET SOURCE_DIR WORK_DIR
#
# FUZZER is the target built in the clang tree; it starts from the seed
# corpus and the regression inputs of tests/fuzz/ (read only) and keeps what
# it finds in WORK_DIR/corpus/TARGET, and any crash, leak or input slower
# than 1 s in WORK_DIR/artifacts/TARGET/. MARIE_FUZZ_SECONDS is the length
# of the run (default 60); 0 skips it (exit 125, which ctest counts as
# skipped; not 77, libFuzzer's status for a crash). MARIE_FUZZ_RUNS=N runs N inputs instead, however long that
# takes: the long run of docs/fuzzing.md.
set -eu
fuzzer=$1
target=$2
src=$3
work=$4
seconds=${MARIE_FUZZ_SECONDS:-60}
runs=${MARIE_FUZZ_RUNS:-}
case $seconds in
'' | *[!0-9]*)
    echo "run.sh: MARIE_FUZZ_SECONDS=$seconds: a whole number of seconds" >&2
    exit 2
    ;;
esac
case $runs in
*[!0-9]*)
    echo "run.sh: MARIE_FUZZ_RUNS=$runs: a whole number of inputs" >&2
    exit 2
    ;;
esac
if [ -n "$runs" ]; then
    bound="-runs=$runs"
elif [ "$seconds" = 0 ]; then
    echo "run.sh: MARIE_FUZZ_SECONDS=0: the fuzz run of $target is skipped"
    exit 125
else
    bound="-max_total_time=$seconds"
fi
case $target in
png) dict=$src/tests/fuzz/png.dict ;;
serve) dict=$src/tests/fuzz/json.dict ;;
*) dict=$src/tests/fuzz/yaml.dict ;;
esac
mkdir -p "$work/corpus/$target" "$work/artifacts/$target"
# Undefined behaviour stops the run with its stack (the build does not
# recover from it); leaks are looked for after every input that allocated.
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export UBSAN_OPTIONS
# The corpus libFuzzer writes to comes first; the folders of the source
# tree are read only (a target without regressions has no such folder).
set -- "$work/corpus/$target" "$src/tests/fuzz/corpus/$target"
if [ -d "$src/tests/fuzz/regressions/$target" ]; then
    set -- "$@" "$src/tests/fuzz/regressions/$target"
fi
exec "$fuzzer" "$bound" -timeout=1 -rss_limit_mb=2048 \
    -print_final_stats=1 -dict="$dict" -artifact_prefix="$work/artifacts/$target/" "$@"
