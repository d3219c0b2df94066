#!/bin/sh
# tests/ci/run.sh - the CI recipe of docs/ci.md, run as written there (the
# ctest ci_recipe): in a copy of the repository's worlds and examples/ci/,
#   1. makes the goldens from a run of examples/ci/ci.yaml;
#   2. runs the recipe (the sh block between the recipe marks of docs/ci.md):
#      it passes, its JUnit report has one passing case per frame;
#   3. changes one golden: the recipe fails with exit status 1, its report
#      names that frame, the contact sheet is written;
#   4. refreshes the goldens with `marie diff --update`: the recipe passes.
#
# usage: sh run.sh SOURCE_DIR MARIE
set -eu

if [ $# -ne 2 ]; then
    echo "usage: sh run.sh SOURCE_DIR MARIE" >&2
    exit 2
fi
src=$1 marie=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/marie-ci.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
unset MARIE_PATH

fail() {
    echo "ci_recipe: $*" >&2
    exit 1
}

# marie on the PATH, as in the CI job.
mkdir "$tmp/bin"
ln -s "$marie" "$tmp/bin/marie"
PATH="$tmp/bin:$PATH"
export PATH

repo="$tmp/repo"
mkdir -p "$repo/examples"
cp -r "$src/worlds" "$repo/worlds"
cp -r "$src/examples/ci" "$repo/examples/ci"

# The recipe: the lines of the sh block between the marks.
sed -n '/^<!-- recipe -->$/,/^<!-- \/recipe -->$/p' "$src/docs/ci.md" |
    sed -e '/^<!--/d' -e '/^```/d' > "$tmp/recipe.sh"
grep -q '^marie run ' "$tmp/recipe.sh" || fail "no recipe found in docs/ci.md"
grep -q '^marie diff ' "$tmp/recipe.sh" || fail "the recipe has no marie diff"

recipe() {
    rm -rf "$repo/out"
    (cd "$repo" && sh -e "$tmp/recipe.sh") > "$tmp/recipe.log" 2>&1
}

cd "$repo"
echo "== goldens"
marie run examples/ci/ci.yaml --out "$tmp/gold" > /dev/null 2>&1 || fail "the golden run failed"
mkdir goldens
cp -r "$tmp/gold/frames" goldens/ci
n=$(ls goldens/ci | wc -l)
[ "$n" -eq 5 ] || fail "expected 5 golden frames, found $n"

echo "== the recipe, goldens as made"
recipe || { cat "$tmp/recipe.log"; fail "the recipe failed on its own goldens"; }
grep -q 'tests="5" failures="0" errors="0"' out/ci/frames.xml ||
    fail "the JUnit report does not have 5 passing cases"
[ ! -e out/ci/failing.png ] || fail "a contact sheet was written with nothing failing"

echo "== the recipe, one golden changed"
cp goldens/ci/000000.png goldens/ci/000003.png
status=0
recipe || status=$?
[ "$status" -eq 1 ] || { cat "$tmp/recipe.log"; fail "exit status $status, expected 1"; }
grep -q 'tests="5" failures="1" errors="0"' out/ci/frames.xml ||
    fail "the JUnit report does not have one failure"
grep -A1 'name="000003.png"' out/ci/frames.xml | grep -q '<failure type="fail"' ||
    fail "the JUnit report does not name 000003.png as failing"
[ -s out/ci/failing.png ] || fail "no contact sheet"
grep -q '000003.png: FAIL' "$tmp/recipe.log" || fail "the text report does not name 000003.png"

echo "== refreshed with --update"
marie diff goldens/ci out/ci/frames --update > "$tmp/update.log" 2>&1 ||
    { cat "$tmp/update.log"; fail "marie diff --update failed"; }
grep -q 'updated goldens/ci/000003.png' "$tmp/update.log" || fail "--update did not name the frame"
recipe || { cat "$tmp/recipe.log"; fail "the recipe failed after --update"; }
echo "ci_recipe: ok"
