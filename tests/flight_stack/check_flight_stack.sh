#!/usr/bin/env bash
# Checks examples/flight_stack's program: check_flight_stack.sh MODE BINARY
#   tracks:     seeds 1 and 2 fly, exit 0, print 20 log records, 2000 position and 10000
#               attitude updates, and a result line within its limits (0.04 m RMS, 0.10 m max)
#   heap_trap:  --check-heap-trap allocates once after setup: exit 3 and the trap's message
#   usage:      a bad argument: exit 2 and one error line
set -uo pipefail
mode="$1"
bin="$2"
fail() { echo "check_flight_stack: FAIL: $*"; exit 1; }
case "$mode" in
  tracks)
    for seed in 1 2; do
      out=$("$bin" --seed "$seed"); rc=$?
      echo "$out"
      [ "$rc" -eq 0 ] || fail "seed $seed: exit $rc"
      [ "$(grep -c '^t=' <<< "$out")" -eq 20 ] || fail "seed $seed: expected 20 log records"
      grep -q '^flight_stack: position updates 2000, attitude updates 10000,' <<< "$out" || fail "seed $seed: update counts"
      line=$(grep '^flight_stack: result ' <<< "$out") || fail "seed $seed: no result line"
      rms=$(sed -n 's/.* rms_error_m=\([0-9.]*\) .*/\1/p' <<< "$line")
      max=$(sed -n 's/.* max_error_m=\([0-9.]*\) .*/\1/p' <<< "$line")
      [ -n "$rms" ] && [ -n "$max" ] || fail "seed $seed: unparsable result line: $line"
      awk -v r="$rms" -v m="$max" 'BEGIN { exit !(r > 0 && r <= 0.04 && m >= r && m <= 0.10) }' \
        || fail "seed $seed: rms $rms m or max $max m past the limits"
      grep -q ' status=pass$' <<< "$line" || fail "seed $seed: status is not pass"
    done ;;
  heap_trap)
    out=$("$bin" --check-heap-trap); rc=$?
    echo "$out"
    [ "$rc" -eq 3 ] || fail "expected exit 3, got $rc"
    grep -q '^flight_stack: heap allocation after setup: malloc(64)$' <<< "$out" || fail "no trap message" ;;
  usage)
    # a bad --seed value is named in the error; an unknown argument gets the usage line
    for value in -1 x 18446744073709551616; do
      out=$("$bin" --seed "$value" 2>&1); rc=$?
      echo "$out"
      [ "$rc" -eq 2 ] || fail "--seed $value: expected exit 2, got $rc"
      [ "$(wc -l <<< "$out")" -eq 1 ] && grep -qxF "flight_stack: error: --seed: expected an integer in [0, 2^64 - 1], got '$value'" <<< "$out" \
        || fail "--seed $value: error line"
    done
    out=$("$bin" --seed 2>&1); rc=$?
    echo "$out"
    [ "$rc" -eq 2 ] && grep -qxF "flight_stack: error: --seed: expected an integer in [0, 2^64 - 1], got nothing" <<< "$out" \
      || fail "--seed without a value"
    out=$("$bin" --bogus 2>&1); rc=$?
    echo "$out"
    [ "$rc" -eq 2 ] || fail "expected exit 2, got $rc"
    [ "$(wc -l <<< "$out")" -eq 1 ] && grep -q "^flight_stack: error: usage: .*got '--bogus'$" <<< "$out" || fail "error line" ;;
  *) fail "unknown mode $mode" ;;
esac
echo "check_flight_stack: $mode: ok"
