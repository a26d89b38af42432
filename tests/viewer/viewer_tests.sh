#!/usr/bin/env bash
# ctest driver of the flight viewer (label "viewer"): one case per ctest test.
#
#   viewer_tests.sh CASE --sim FORMATION_SIM --work DIR [ARG...]
#
# Cases:
#   same SCENARIO [FORMAT]  formation_sim --view's flight.html is scripts/flight_view.py's page of
#                           the same folder: the same data (parsed JSON equal) and byte for byte
#                           the same outside it (compare_pages.py)
#   npy SCENARIO            the page of a --format npy run holds the data of the csv run
#   unchanged SCENARIO      --view adds flight.html and changes no other file (byte for byte)
#   batch BATCH             flight_view.py on one run of a batch's traces (runs/<id>/); the batch
#                           folder itself is refused with a hint
#   bad SCENARIO            bad input: one line `flight_view.py: error: ...`, exit 2 (exit 1 when
#                           three.js is missing), and no file written; formation_sim --view of a
#                           run past the page's samples: one line, exit 2, before running
#   animate SCENARIO        scripts/animate.py writes an MP4 (ffmpeg) and a GIF (Pillow) of the
#                           frames asked for, at the size asked for (ffprobe, Pillow); bad
#                           options give one line and exit 2 (skipped without matplotlib)
#   browser SCENARIO        formation_sim --view, then browser_check.py in headless Chromium
#                           (exit 77, ctest's SKIP, without Chromium)
set -uo pipefail
prog=viewer_tests.sh
sim="" work="" args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --sim) sim=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
[ ${#args[@]} -ge 1 ] && [ -n "$sim" ] && [ -n "$work" ] || { echo "usage: $prog CASE --sim FORMATION_SIM --work DIR [ARG...]" >&2; exit 2; }
case_=${args[0]}
set -- "${args[@]:1}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
view="$here/../../scripts/flight_view.py"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
rm -rf "$work" && mkdir -p "$work"
failures=0
fail() { echo "$prog: FAIL: $*" >&2; failures=$((failures + 1)); }
need_python() {
  "$py" -c "import numpy, yaml" 2>/dev/null || { echo "SKIP: $py cannot import numpy and yaml"; exit 77; }
}

case "$case_" in
  same)
    need_python
    "$sim" "$1" --out "$work/run" --quiet --view ${2:+--format $2} || fail "formation_sim --view: exit $?"
    "$py" "$view" "$work/run" --out "$work/py.html" >/dev/null || fail "flight_view.py: exit $?"
    "$py" "$here/compare_pages.py" "$work/run/flight.html" "$work/py.html" || fail "the two pages differ"
    ;;
  npy)
    need_python
    "$sim" "$1" --out "$work/csv" --quiet --view || fail "formation_sim csv: exit $?"
    "$sim" "$1" --out "$work/npy" --quiet --view --format npy || fail "formation_sim npy: exit $?"
    [ -f "$work/npy/states.npy" ] && [ ! -f "$work/npy/states.csv" ] || fail "the npy run has no states.npy alone"
    "$py" "$here/compare_pages.py" "$work/csv/flight.html" "$work/npy/flight.html" || fail "the npy page differs"
    ;;
  unchanged)
    "$sim" "$1" --out "$work/plain" --quiet || fail "formation_sim: exit $?"
    "$sim" "$1" --out "$work/view" --quiet --view || fail "formation_sim --view: exit $?"
    a=$(cd "$work/plain" && ls -A | sort | tr '\n' ' ')
    b=$(cd "$work/view" && ls -A | grep -vx flight.html | sort | tr '\n' ' ')
    [ "$a" = "$b" ] || fail "--view changed the set of files: '$a' vs '$b'"
    [ -s "$work/view/flight.html" ] || fail "no flight.html"
    for f in "$work/plain"/*; do
      cmp -s "$f" "$work/view/$(basename "$f")" || fail "--view changed $(basename "$f")"
    done
    # a later run without --view into the same folder removes the old page (flight.html is an
    # output file of the set: no stale replay of another run stays)
    "$sim" "$1" --out "$work/view" --quiet || fail "formation_sim: exit $?"
    [ ! -e "$work/view/flight.html" ] || fail "a run without --view left the old flight.html"
    ;;
  batch)
    need_python
    "$sim" batch "$1" --out "$work/batch" --traces --quiet || fail "formation_sim batch: exit $?"
    "$py" "$view" "$work/batch/runs/3" --out "$work/run3.html" >/dev/null || fail "flight_view.py runs/3: exit $?"
    "$py" -c "
import json, sys
s = open(sys.argv[1]).read()
o = '<script type=\"application/json\" id=\"formation-data\">'
a = s.index(o) + len(o)
d = json.loads(s[a:s.index('</script>', a)])
import csv
rows = list(csv.DictReader(open(sys.argv[2])))
want = []
for r in rows:
    if r['controller'] not in want: want.append(r['controller'])
assert d['controllers'] == want, (d['controllers'], want)
assert d['uavs'] == max(int(r['uav']) for r in rows)
n = d['runs'][want[0]]['n']
assert n == sum(1 for r in rows if r['controller'] == want[0] and r['uav'] == '1'), n
print('batch run 3:', want, d['uavs'], 'UAVs', n, 'samples')
" "$work/run3.html" "$work/batch/runs/3/states.csv" || fail "the batch run's page does not hold its traces"
    err=$("$py" "$view" "$work/batch" --out "$work/batch.html" 2>&1 >/dev/null); rc=$?
    [ $rc -eq 2 ] || fail "the batch folder itself: exit $rc, not 2"
    case "$err" in *"a batch folder: give one run's folder, e.g. "*runs/*) ;; *) fail "the batch folder: '$err'" ;; esac
    [ ! -e "$work/batch.html" ] || fail "a page was written for the batch folder"
    ;;
  bad)
    need_python
    "$sim" "$1" --out "$work/run" --quiet || fail "formation_sim: exit $?"
    check() {  # check STATUS WORDS ARGS...: exit STATUS, one line naming WORDS, no page written
      local want=$1 words=$2; shift 2
      local err rc
      err=$("$py" "$view" "$@" --out "$work/out.html" 2>&1 >/dev/null); rc=$?
      [ $rc -eq "$want" ] || fail "flight_view.py $*: exit $rc, not $want ($err)"
      [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "flight_view.py $*: not one line: $err"
      case "$err" in "flight_view.py: error: "*"$words"*) ;; *) fail "flight_view.py $*: '$err' does not say '$words'" ;; esac
      [ ! -e "$work/out.html" ] || fail "flight_view.py $*: wrote a page"
      rm -f "$work/out.html"
    }
    check 2 "no such folder" "$work/none"
    mkdir -p "$work/empty"
    check 2 "no scenario.yaml" "$work/empty"
    mkdir -p "$work/nostates" && cp "$work/run/scenario.yaml" "$work/nostates/"
    check 2 "no states.csv or states.npy" "$work/nostates"
    mkdir -p "$work/badcsv" && cp "$work/run/scenario.yaml" "$work/run/errors.csv" "$work/badcsv/"
    head -3 "$work/run/states.csv" > "$work/badcsv/states.csv" && echo "rbf_bsmc,1,x,1" >> "$work/badcsv/states.csv"
    check 2 "states.csv:4:1: not a row of numbers" "$work/badcsv"
    check 1 "three.js not found at $work/no-three.js" "$work/run" --three "$work/no-three.js"
    # formation_sim --view refuses, before running, a run too large for a page (5e6 samples)
    sed 's/^duration: .*/duration: 5000.0/; s/^output_dt: .*/output_dt: 0.01/' "$1" > "$work/long.yaml"
    err=$("$sim" "$work/long.yaml" --out "$work/long" --quiet --view --max-output 100G 2>&1 >/dev/null); rc=$?
    [ $rc -eq 2 ] || fail "formation_sim --view of 5e6 samples: exit $rc, not 2 ($err)"
    case "$err" in "formation_sim: error: --view: 5000000 output samples"*"at most 2000000"*) ;;
      *) fail "formation_sim --view of 5e6 samples: '$err'" ;; esac
    [ ! -e "$work/long" ] || fail "formation_sim --view of 5e6 samples wrote $work/long"
    ;;
  animate)
    need_python
    "$py" -c "import matplotlib, PIL" 2>/dev/null || { echo "SKIP: $py cannot import matplotlib and PIL"; exit 77; }
    anim="$here/../../scripts/animate.py"
    "$sim" "$1" --out "$work/run" --quiet || fail "formation_sim: exit $?"
    # 1.5 s of flight at 10 frames per second: frames at 0, 0.1, ..., 1.5 s = 16
    "$py" "$anim" "$work/run" --out "$work/f.gif" --fps 10 --end 1.5 --size 320x240 --controller smc --camera side \
      || fail "animate.py gif: exit $?"
    "$py" -c "
import sys
from PIL import Image
im = Image.open(sys.argv[1])
assert im.format == 'GIF' and im.size == (320, 240), (im.format, im.size)
assert im.n_frames == 16, im.n_frames
im.seek(8)
colours = len(set(im.convert('RGB').getdata()))
assert colours > 4, colours  # a drawn frame, not a blank one
print('gif:', im.n_frames, 'frames', im.size, colours, 'colours')
" "$work/f.gif" || fail "the GIF is not 16 frames of 320x240"
    if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null; then
      "$py" "$anim" "$work/run" --out "$work/f.mp4" --fps 20 --start 1 --end 2 --size 400x300 --camera top \
        || fail "animate.py mp4: exit $?"
      probe=$(ffprobe -v error -count_frames -select_streams v:0 \
              -show_entries stream=codec_name,width,height,nb_read_frames -of csv=p=0 "$work/f.mp4")
      [ "$probe" = "h264,400,300,21" ] || fail "the MP4 is '$probe', not h264,400,300,21 (1 s at 20 fps: 21 frames)"
    else
      echo "note: no ffmpeg/ffprobe: the MP4 was not written"
    fi
    for bad in "--out $work/x.avi" "--out $work/x.gif --fps 0" "--out $work/x.gif --controller nope" \
               "--out $work/x.gif --start 5 --end 1" "--out $work/x.gif --size big"; do
      err=$("$py" "$anim" "$work/run" $bad 2>&1 >/dev/null); rc=$?
      [ $rc -eq 2 ] || fail "animate.py $bad: exit $rc, not 2"
      [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] && case "$err" in "animate.py: error: "*) true ;; *) false ;; esac \
        || fail "animate.py $bad: not one error line: $err"
    done
    [ -z "$(ls "$work" | grep '^x\.')" ] || fail "a bad call wrote a file"
    ;;
  browser)
    command -v chromium >/dev/null || command -v chromium-browser >/dev/null || {
      echo "SKIP: no Chromium installed (Debian: apt-get install chromium); the viewer was not loaded in a browser"; exit 77; }
    "$sim" "$1" --out "$work/run" --quiet --view || fail "formation_sim --view: exit $?"
    shift
    "$py" "$here/browser_check.py" "$work/run/flight.html" "$work/run" --screenshot "$work/shot.png" "$@"
    rc=$?
    [ $rc -eq 77 ] && exit 77
    [ $rc -eq 0 ] || fail "browser_check.py: exit $rc"
    ;;
  *) echo "$prog: unknown case $case_" >&2; exit 2 ;;
esac
if [ $failures -ne 0 ]; then echo "$prog $case_: $failures failure(s)" >&2; exit 1; fi
echo "$prog $case_: PASS"
