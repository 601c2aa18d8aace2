#!/usr/bin/env bash
# Renders a fixed list of images (scripts/regression-renders.list) with two mdlc binaries and
# checks that their pixel data is bit-identical: every channel of every pixel, of the EXR and of
# every PNG a render writes (--heatmap, --png). Headers (times, options) are ignored.
# See scripts/README-regression.md.
#
#   scripts/regression-renders.sh --baseline BIN_A --test BIN_B [--out DIR] [--jobs N]
#   scripts/regression-renders.sh --baseline-rev GITREV --test BIN_B [--out DIR] [--jobs N]
#   scripts/regression-renders.sh --only-baseline BIN --out DIR [--jobs N]
#   scripts/regression-renders.sh --only-baseline-rev GITREV --out DIR [--jobs N]
#   scripts/regression-renders.sh --compare DIR_A DIR_B
#
# Other options: --list FILE (default scripts/regression-renders.list), --select REGEX (only the
# renders whose name matches, for debugging), --timeout SECONDS per render (default 300),
# --threads N for the renders whose line has no --threads (default 1; the image must not change).
# Exit status: 0 when every render succeeded and every pair is identical, 1 when any differs or
# fails, 2 on a usage or setup error.
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
LIST="$ROOT/scripts/regression-renders.list"
JOBS=2
TIMEOUT=300
THREADS=1
SELECT=""
MODE=""
BASE_BIN="" BASE_REV="" TEST_BIN="" OUT="" CMP_A="" CMP_B=""

usage() {
  awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}" >&2
  exit 2
}
die() { echo "regression-renders: $*" >&2; exit 2; }

set_mode() {
  [ -z "$MODE" ] || [ "$MODE" = "$1" ] || die "conflicting options (--$MODE and --$1)"
  MODE=$1
}
need_arg() { [ "$2" -ge 2 ] || die "$1 needs an argument"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --baseline)          need_arg "$1" $#; set_mode full; BASE_BIN=$2; shift 2 ;;
    --baseline-rev)      need_arg "$1" $#; set_mode full; BASE_REV=$2; shift 2 ;;
    --test)              need_arg "$1" $#; set_mode full; TEST_BIN=$2; shift 2 ;;
    --only-baseline)     need_arg "$1" $#; set_mode only; BASE_BIN=$2; shift 2 ;;
    --only-baseline-rev) need_arg "$1" $#; set_mode only; BASE_REV=$2; shift 2 ;;
    --compare)           [ $# -ge 3 ] || die "--compare needs DIR_A DIR_B"
                         set_mode compare; CMP_A=$2; CMP_B=$3; shift 3 ;;
    --out)               need_arg "$1" $#; OUT=$2; shift 2 ;;
    --jobs|-j)           need_arg "$1" $#; JOBS=$2; shift 2 ;;
    --list)              need_arg "$1" $#; LIST=$2; shift 2 ;;
    --select)            need_arg "$1" $#; SELECT=$2; shift 2 ;;
    --timeout)           need_arg "$1" $#; TIMEOUT=$2; shift 2 ;;
    --threads)           need_arg "$1" $#; THREADS=$2; shift 2 ;;
    -h|--help)           usage ;;
    *)                   die "unknown argument '$1' (see --help)" ;;
  esac
done

[ -n "$MODE" ] || usage
[[ "$JOBS" =~ ^[1-9][0-9]*$ ]] || die "--jobs must be a positive integer"
[[ "$TIMEOUT" =~ ^[1-9][0-9]*$ ]] || die "--timeout must be a positive integer (seconds)"
[[ "$THREADS" =~ ^[0-9]+$ ]] || die "--threads must be a non-negative integer"
[ -f "$LIST" ] || die "no list file $LIST"
for tool in oiiotool iinfo; do
  command -v "$tool" >/dev/null || die "$tool not found (Debian: apt-get install openimageio-tools)"
done
if [ "$MODE" = full ]; then
  [ -n "$TEST_BIN" ] || die "--test BIN is required with --baseline/--baseline-rev"
  [ -n "$BASE_BIN$BASE_REV" ] || die "--baseline BIN or --baseline-rev GITREV is required with --test"
  [ -z "$BASE_BIN" ] || [ -z "$BASE_REV" ] || die "give --baseline or --baseline-rev, not both"
fi
[ "$MODE" != only ] || [ -n "$OUT" ] || die "--only-baseline needs --out DIR"

abspath() { # an absolute path (the file need not exist)
  case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac
}

# ---- the list ---------------------------------------------------------------------------------
NAMES=() ARGS=() SAME_A=() SAME_B=()
declare -A HAVE=()
lineno=0
while IFS= read -r line || [ -n "$line" ]; do
  lineno=$((lineno + 1))
  line=${line%%#*}
  read -r -a words <<<"$line"
  [ ${#words[@]} -gt 0 ] || continue
  if [ "${words[0]}" = "@same" ]; then
    [ ${#words[@]} -eq 3 ] || die "$LIST:$lineno: '@same A B' takes two names"
    SAME_A+=("${words[1]}"); SAME_B+=("${words[2]}")
    continue
  fi
  name=${words[0]}
  [[ "$name" =~ ^[A-Za-z0-9_.-]+$ ]] || die "$LIST:$lineno: bad render name '$name'"
  [ -z "${HAVE[$name]:-}" ] || die "$LIST:$lineno: render '$name' listed twice"
  [ ${#words[@]} -ge 2 ] || die "$LIST:$lineno: render '$name' has no arguments"
  HAVE[$name]=1
  if [ -n "$SELECT" ] && ! [[ "$name" =~ $SELECT ]]; then continue; fi
  NAMES+=("$name"); ARGS+=("${words[*]:1}")
done <"$LIST"
for k in "${!SAME_A[@]}"; do
  for n in "${SAME_A[$k]}" "${SAME_B[$k]}"; do
    [ -n "${HAVE[$n]:-}" ] || die "$LIST: @same names an unknown render '$n'"
  done
done
[ ${#NAMES[@]} -gt 0 ] || die "no render selected"
declare -A SELECTED=() INDEX=()
for i in "${!NAMES[@]}"; do SELECTED[${NAMES[$i]}]=1; INDEX[${NAMES[$i]}]=$i; done

# Output files of render i, relative to the set's directory: NAME.exr, then every argument that
# starts with @OUT@ (with @OUT@ replaced by NAME).
outputs_of() {
  local i=$1 w words
  printf '%s\n' "${NAMES[$i]}.exr"
  read -r -a words <<<"${ARGS[$i]}"
  for w in "${words[@]}"; do
    [[ "$w" == @OUT@* ]] && printf '%s\n' "${NAMES[$i]}${w#@OUT@}"
  done
  return 0
}

# ---- rendering --------------------------------------------------------------------------------
render_one() { # BIN DIR INDEX: renders one entry, writes NAME.rc, NAME.log, NAME.cmd, NAME.time
  local bin=$1 dir=$2 i=$3 name=${NAMES[$3]} w words cmd=() threads=0 t0 rc f
  read -r -a words <<<"${ARGS[$i]}"
  for w in "${words[@]}"; do
    [ "$w" = "--threads" ] && threads=1
    cmd+=("${w//@OUT@/$dir/$name}")
  done
  cmd+=(-o "$dir/$name.exr" --quiet)
  [ $threads = 1 ] || cmd+=(--threads "$THREADS")
  while IFS= read -r f; do rm -f "$dir/$f"; done < <(outputs_of "$i")
  rm -f "$dir/$name.rc" "$dir/$name.log" "$dir/$name.time"
  printf '%q ' "$bin" render "${cmd[@]}" >"$dir/$name.cmd"
  echo >>"$dir/$name.cmd"
  t0=$EPOCHREALTIME
  (cd "$ROOT" && timeout "$TIMEOUT" "$bin" render "${cmd[@]}") >"$dir/$name.log" 2>&1
  rc=$?
  awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f\n", b - a }' >"$dir/$name.time"
  if [ $rc -eq 0 ]; then # every listed output must exist
    while IFS= read -r f; do
      [ -s "$dir/$f" ] || { echo "regression-renders: $f was not written" >>"$dir/$name.log"; rc=125; }
    done < <(outputs_of "$i")
  fi
  echo $rc >"$dir/$name.rc"
  if [ $rc -eq 0 ]; then
    printf '  rendered %-34s %6s s\n' "$name" "$(cat "$dir/$name.time")"
  else
    [ $rc -eq 124 ] && echo "regression-renders: timed out after ${TIMEOUT}s" >>"$dir/$name.log"
    printf '  rendered %-34s FAILED (exit %s): %s\n' "$name" "$rc" "$(tail -n 1 "$dir/$name.log")"
  fi
}

list_body() { sed 's/#.*//; s/[[:space:]]\{1,\}/ /g; s/^ //; s/ $//; /^$/d' "$1"; }

inputs_digest() { # the scenes, environment maps and list the renders read
  (cd "$ROOT" && sha256sum scenes/*.gltf scenes/*.exr scripts/regression-scenes/*.gltf 2>/dev/null)
  list_body "$LIST" | sha256sum | sed 's/-$/the list (without comments)/'
}

render_set() { # LABEL BIN DIR
  local label=$1 bin=$2 dir=$3 i t0 running=0
  mkdir -p "$dir" || die "cannot create $dir"
  {
    echo "binary: $bin"
    echo "binary-sha256: $(sha256sum <"$bin" | cut -d' ' -f1)"
    echo "source: $(git -C "$ROOT" rev-parse HEAD 2>/dev/null || echo unknown)"
    echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "host: $(uname -n)"
    echo "jobs: $JOBS"
    echo "threads: $THREADS (where the list gives none)"
    echo "--- inputs"
    inputs_digest
  } >"$dir/manifest.txt"
  cp "$LIST" "$dir/renders.list"
  echo "== rendering the $label set (${#NAMES[@]} renders, $JOBS jobs) with $bin into $dir"
  t0=$EPOCHREALTIME
  for i in "${!NAMES[@]}"; do
    render_one "$bin" "$dir" "$i" &
    running=$((running + 1))
    if [ $running -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
  done
  wait
  awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f\n", b - a }' >"$dir/total-time.txt"
  echo "== $label set rendered in $(cat "$dir/total-time.txt") s"
}

BUILD_TMP=""
cleanup() { [ -z "$BUILD_TMP" ] || rm -rf "$BUILD_TMP"; }
trap cleanup EXIT

build_rev() { # GITREV: builds mdlc_cli of that revision in a temporary directory; sets BASE_BIN
  local rev=$1 sha
  sha=$(git -C "$ROOT" rev-parse --verify --quiet "$rev^{commit}") || die "unknown git revision '$rev'"
  BUILD_TMP=$(mktemp -d "${TMPDIR:-/tmp}/mdlc-regression-build.XXXXXX") || die "mktemp failed"
  echo "== building $rev ($sha) in $BUILD_TMP"
  mkdir -p "$BUILD_TMP/src"
  git -C "$ROOT" archive "$sha" | tar -x -C "$BUILD_TMP/src" || die "git archive $sha failed"
  cmake -S "$BUILD_TMP/src" -B "$BUILD_TMP/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DMDLC_BUILD_TESTS=OFF >"$BUILD_TMP/configure.log" 2>&1 \
    || { cat "$BUILD_TMP/configure.log" >&2; die "configuring $rev failed"; }
  cmake --build "$BUILD_TMP/build" --target mdlc_cli -j "$JOBS" >"$BUILD_TMP/build.log" 2>&1 \
    || { tail -n 40 "$BUILD_TMP/build.log" >&2; die "building $rev failed"; }
  BASE_BIN="$BUILD_TMP/build/bin/mdlc"
  [ -x "$BASE_BIN" ] || die "the build of $rev has no bin/mdlc"
  echo "== built $BASE_BIN"
}

# ---- comparing --------------------------------------------------------------------------------
img_key() { # the pixel data of an image: size, channels, windows and the SHA-1 of the pixels
  iinfo -v --hash "$1" 2>&1 | awk '
    NR == 1 { sub(/^.* : */, ""); print; next }
    /^ *(SHA-1|channel list|pixel data origin|full\/display|tile size):/ { sub(/^ */, ""); print }'
}

CMP_MSG=""
compare_file() { # A B: 0 identical, 1 different (CMP_MSG says how), 2 unreadable
  local a=$1 b=$2 ka kb d
  [ -f "$a" ] || { CMP_MSG="missing $a"; return 2; }
  [ -f "$b" ] || { CMP_MSG="missing $b"; return 2; }
  ka=$(img_key "$a"); kb=$(img_key "$b")
  if ! grep -q '^SHA-1:' <<<"$ka"; then CMP_MSG="cannot read $a"; return 2; fi
  if ! grep -q '^SHA-1:' <<<"$kb"; then CMP_MSG="cannot read $b"; return 2; fi
  [ "$ka" != "$kb" ] || return 0
  if [ "$(grep -v '^SHA-1:' <<<"$ka")" != "$(grep -v '^SHA-1:' <<<"$kb")" ]; then
    CMP_MSG="layout differs: $(diff <(echo "$ka") <(echo "$kb") | grep '^[<>]' | grep -v SHA-1 \
      | tr '\n' ' ' | sed 's/ *$//')"
    return 1
  fi
  d=$(oiiotool "$a" "$b" --fail 0 --warn 0 --diff 2>&1)
  if grep -q 'Max error' <<<"$d"; then
    CMP_MSG="max difference $(grep -m1 'Max error' <<<"$d" | sed 's/^ *Max error *= *//'); \
$(grep -m1 'pixels (' <<<"$d" | sed 's/^ *//; s/ over 0$/ differ/')"
  else
    CMP_MSG="max difference 0, yet the bits differ (-0 vs +0 or NaN payloads)"
  fi
  return 1
}

status_of() { # DIR NAME: the render's exit status, or "missing"
  if [ -f "$1/$2.rc" ]; then cat "$1/$2.rc"; else echo missing; fi
}

# Checks the @same pairs within one set; prints one line each. Returns the number that fail.
check_same() { # LABEL DIR
  local label=$1 dir=$2 k a b f rc bad=0 ok ra rb
  for k in "${!SAME_A[@]}"; do
    a=${SAME_A[$k]} b=${SAME_B[$k]}
    if [ -z "${SELECTED[$a]:-}" ] || [ -z "${SELECTED[$b]:-}" ]; then continue; fi
    ra=$(status_of "$dir" "$a"); rb=$(status_of "$dir" "$b")
    if [ "$ra" != 0 ] || [ "$rb" != 0 ]; then
      echo "$label: $a = $b: FAILED (render exit $ra / $rb)"; bad=$((bad + 1)); continue
    fi
    ok=1
    while IFS= read -r f; do # a's outputs, and b's of the same kind
      compare_file "$dir/$f" "$dir/$b${f#"$a"}"; rc=$?
      if [ $rc -ne 0 ]; then
        echo "$label: $a = $b: DIFFERENT ($f: $CMP_MSG)"; ok=0; break
      fi
    done < <(outputs_of "${INDEX[$a]}")
    if [ $ok = 1 ]; then echo "$label: $a = $b: identical"; else bad=$((bad + 1)); fi
  done
  return $bad
}

n_same() { # the @same checks whose two renders are both selected
  local k n=0
  for k in "${!SAME_A[@]}"; do
    if [ -n "${SELECTED[${SAME_A[$k]}]:-}" ] && [ -n "${SELECTED[${SAME_B[$k]}]:-}" ]; then n=$((n + 1)); fi
  done
  echo $n
}

compare_sets() { # LABEL_A DIR_A LABEL_B DIR_B; prints a line per render and a summary
  local la=$1 a=$2 lb=$3 b=$4 i name ra rb f rc msg n_ok=0 n_diff=0 n_fail=0 same_bad=0 ok
  for d in "$a" "$b"; do [ -d "$d" ] || die "no such directory $d"; done
  echo "== comparing $la ($a) with $lb ($b)"
  if [ -f "$a/manifest.txt" ] && [ -f "$b/manifest.txt" ] \
     && ! cmp -s <(sed -n '/^--- inputs/,$p' "$a/manifest.txt") \
                 <(sed -n '/^--- inputs/,$p' "$b/manifest.txt"); then
    echo "warning: the two sets were rendered from different scenes or list files" \
         "(see the '--- inputs' part of their manifest.txt)"
  fi
  for d in "$a" "$b"; do
    if [ -f "$d/renders.list" ] && ! cmp -s <(list_body "$d/renders.list") <(list_body "$LIST"); then
      echo "warning: $d was rendered from another version of $(basename "$LIST")"
    fi
  done
  for i in "${!NAMES[@]}"; do
    name=${NAMES[$i]}
    ra=$(status_of "$a" "$name"); rb=$(status_of "$b" "$name")
    if [ "$ra" != 0 ] || [ "$rb" != 0 ]; then
      msg="$la exit $ra, $lb exit $rb"
      [ "$ra" = 0 ] || [ ! -f "$a/$name.log" ] || msg+="; $la: $(tail -n 1 "$a/$name.log")"
      [ "$rb" = 0 ] || [ ! -f "$b/$name.log" ] || msg+="; $lb: $(tail -n 1 "$b/$name.log")"
      echo "$name: FAILED ($msg)"
      n_fail=$((n_fail + 1)); continue
    fi
    ok=1
    while IFS= read -r f; do
      compare_file "$a/$f" "$b/$f"; rc=$?
      if [ $rc -eq 1 ]; then echo "$name: DIFFERENT ($f: $CMP_MSG)"; ok=0; break; fi
      if [ $rc -eq 2 ]; then echo "$name: FAILED ($CMP_MSG)"; ok=2; break; fi
    done < <(outputs_of "$i")
    case $ok in
      1) echo "$name: identical"; n_ok=$((n_ok + 1)) ;;
      0) n_diff=$((n_diff + 1)) ;;
      2) n_fail=$((n_fail + 1)) ;;
    esac
  done
  check_same "$la" "$a"; same_bad=$?
  check_same "$lb" "$b"; same_bad=$((same_bad + $?))
  echo "== summary: ${#NAMES[@]} renders: $n_ok identical, $n_diff different, $n_fail failed;" \
       "$(n_same) within-set check(s) per set, $same_bad failed"
  if [ $n_diff -eq 0 ] && [ $n_fail -eq 0 ] && [ $same_bad -eq 0 ]; then
    echo "== PASS: every image is bit-identical"
    return 0
  fi
  echo "== FAIL"
  return 1
}

# ---- modes ------------------------------------------------------------------------------------
check_bin() {
  if ! [ -f "$1" ] || ! [ -x "$1" ]; then die "not an executable file: $1"; fi
}

case $MODE in
  compare)
    compare_sets A "$(abspath "$CMP_A")" B "$(abspath "$CMP_B")"
    exit $?
    ;;
  only)
    if [ -n "$BASE_REV" ]; then build_rev "$BASE_REV"; fi
    check_bin "$BASE_BIN"
    OUT=$(abspath "$OUT")
    render_set baseline "$(abspath "$BASE_BIN")" "$OUT"
    fails=0
    for n in "${NAMES[@]}"; do [ "$(status_of "$OUT" "$n")" = 0 ] || fails=$((fails + 1)); done
    check_same baseline "$OUT"; same_bad=$?
    echo "== summary: ${#NAMES[@]} renders, $fails failed; $same_bad within-set check(s) failed"
    if [ $fails -ne 0 ] || [ $same_bad -ne 0 ]; then echo "== FAIL"; exit 1; fi
    echo "== done: compare a new binary with: $0 --compare $OUT NEW_DIR (after --only-baseline NEW_BIN --out NEW_DIR)"
    ;;
  full)
    check_bin "$TEST_BIN"
    if [ -n "$BASE_REV" ]; then build_rev "$BASE_REV"; fi
    check_bin "$BASE_BIN"
    if [ -z "$OUT" ]; then
      OUT=$(mktemp -d "${TMPDIR:-/tmp}/mdlc-regression.XXXXXX") || die "mktemp failed"
    fi
    OUT=$(abspath "$OUT")
    render_set baseline "$(abspath "$BASE_BIN")" "$OUT/baseline"
    render_set test "$(abspath "$TEST_BIN")" "$OUT/test"
    compare_sets baseline "$OUT/baseline" test "$OUT/test"; rc=$?
    echo "== renders kept in $OUT"
    exit $rc
    ;;
esac
