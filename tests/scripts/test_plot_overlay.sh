#!/usr/bin/env bash
# ctest driver for scripts/plot_results.py --overlay and for what the figures say, read from
# the script's --manifest (a JSON description of every title, legend entry and line drawn).
#
#   tests/scripts/test_plot_overlay.sh FORMATION_SIM SOURCE_DIR SCRATCH_DIR
#
# Runs Scenario 1, the same with another position gain (gains.position.c1 = 5, a modified copy
# of the YAML named c1_5) and the physical Scenario 1 (where RBF-BSMC diverges), then checks:
#   - RUN_A RUN_B --overlay draws both runs in one figure: for every controller and UAV one line
#     per run, each line's data that run's errors.csv (points, last time, largest |e|), the runs
#     told apart by colour and marker, the legend naming each run by its folder (and scenario);
#   - the gain change shows: BSMC's lines differ between the runs;
#   - a run that diverged: every title, legend entry and subplot title gives the divergence
#     time of summary.csv's first UAV to diverge (one source), in the single-run figures and in
#     an overlay;
#   - no text uses a combining hat (d + U+0302), the settle marker is in words (not the YAML
#     key settle_time), and a scenario that is not a mission gets no mission figures;
#   - usage errors (--overlay with one folder, two folders without --overlay): exit 2, one line.
# Exits 77 (ctest's SKIP) when neither /usr/bin/python3 nor python3 can import matplotlib.
set -euo pipefail

prog=test_plot_overlay.sh
if [ $# -ne 3 ]; then
  echo "usage: $prog FORMATION_SIM SOURCE_DIR SCRATCH_DIR" >&2
  exit 2
fi
sim="$1"
src="$(cd "$2" && pwd)"
scratch="$3"
script="$src/scripts/plot_results.py"
failures=0
fail() { echo "$prog: FAIL: $*" >&2; failures=$((failures + 1)); }

py=""
for p in /usr/bin/python3 python3; do
  if command -v "$p" >/dev/null 2>&1 && "$p" -c 'import matplotlib' >/dev/null 2>&1; then py="$p"; break; fi
done
if [ -z "$py" ]; then
  echo "$prog: SKIP: matplotlib is not importable by /usr/bin/python3 nor python3" \
       "(install it with: sudo bash scripts/install_deps.sh --plots)"
  exit 77
fi

rm -rf "$scratch"
mkdir -p "$scratch"
scratch="$(cd "$scratch" && pwd)"

# ---- the runs --------------------------------------------------------------------------------
sed -e 's/^name: scenario1$/name: c1_5/' \
    -e 's/^\(  position: {lambda: 3, gamma: 2, \)c1: 2,/\1c1: 5,/' \
    "$src/config/scenario1.yaml" >"$scratch/c1_5.yaml"
grep -q '^  position: {lambda: 3, gamma: 2, c1: 5,' "$scratch/c1_5.yaml" \
  || { echo "$prog: FAIL: config/scenario1.yaml's gains.position line changed: the copy has no c1: 5" >&2; exit 1; }
"$sim" "$src/config/scenario1.yaml" --out "$scratch/scenario1" --quiet 2>/dev/null
"$sim" "$scratch/c1_5.yaml" --out "$scratch/c1_5" --quiet 2>/dev/null
st=0
"$sim" "$src/config/physical/scenario1.yaml" --out "$scratch/physical" --quiet 2>/dev/null || st=$?
[ "$st" -eq 3 ] || fail "physical Scenario 1: exit status $st, expected 3 (a divergence)"

plot() {  # NAME ARGS... : runs plot_results.py, its stdout/stderr in SCRATCH/NAME.{out,err}
  local name="$1" st=0
  shift
  "$py" "$script" "$@" >"$scratch/$name.out" 2>"$scratch/$name.err" || st=$?
  if [ "$st" -ne 0 ]; then fail "plot_results.py $*: exit status $st:"; sed 's/^/    /' "$scratch/$name.err" >&2; fi
  return 0
}
plot overlay "$scratch/scenario1" "$scratch/c1_5" --overlay --out "$scratch/overlay" \
     --manifest "$scratch/overlay.json"
plot overlay3 "$scratch/scenario1" "$scratch/c1_5" "$scratch/physical" --overlay --out "$scratch/overlay3" \
     --manifest "$scratch/overlay3.json"
plot single "$scratch/physical" --out "$scratch/physical_figures" --manifest "$scratch/physical.json"
plot single1 "$scratch/scenario1" --out "$scratch/scenario1_figures" --manifest "$scratch/scenario1.json"

# ---- what was drawn --------------------------------------------------------------------------
"$py" - "$scratch" <<'PYEOF' || fail "the manifest checks (above)"
import csv, json, math, os, re, sys
scratch = sys.argv[1]
bad = []
def check(cond, what):
    if not cond:
        bad.append(what)
    return cond

def load(name):
    with open(os.path.join(scratch, name)) as f:
        return json.load(f)["figures"]

def errors(run):
    """{(controller, uav): (points, last t, max |e|)} of RUN/errors.csv."""
    out = {}
    with open(os.path.join(scratch, run, "errors.csv")) as f:
        for r in csv.DictReader(f):
            k = (r["controller"], int(r["uav"]))
            n, t, m = out.get(k, (0, -math.inf, -math.inf))
            v = float(r["norm"])
            out[k] = (n + 1, max(t, float(r["t"])), max(m, v))
    return out

def first_divergence(run):
    """{controller: (uav, diverged_at)} of the first UAV to diverge, from summary.csv."""
    out = {}
    with open(os.path.join(scratch, run, "summary.csv")) as f:
        for r in csv.DictReader(f):
            if r["diverged_at"]:
                t, u = float(r["diverged_at"]), int(r["uav"])
                if r["controller"] not in out or (t, u) < out[r["controller"]][::-1]:
                    out[r["controller"]] = (u, t)
    return out

def every_text(fig):
    return [fig["title"]] + fig["legend"] + fig["texts"] + [a["title"] for a in fig["axes"]] + \
        [t for a in fig["axes"] for t in a["texts"]]

# 1. the overlay of two runs
(fig,) = load("overlay.json")
check(fig["file"] == "overlay_errors_norm.png", f"overlay figure {fig['file']}")
png = os.path.join(scratch, "overlay", "overlay_errors_norm.png")
check(os.path.isfile(png) and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n", f"{png}: not a PNG")
check("scenario1 (scenario1)" not in fig["legend"], "a run named twice")
for label in ("scenario1", "c1_5"):
    check(label in fig["legend"], f"overlay legend {fig['legend']} lacks the run {label}")
lines = {(l["run"], l["controller"], l["uav"]): l for l in fig["lines"]}
check(len(lines) == len(fig["lines"]), "a line drawn twice")
for run in ("scenario1", "c1_5"):
    e = errors(run)
    for (c, u), (n, t_end, e_max) in e.items():
        l = lines.get((run, c, u))
        if not check(l is not None, f"overlay: no line for run {run}, {c}, UAV {u}"):
            continue
        check(l["points"] == n and abs(l["t_end"] - t_end) < 1e-9 and abs(l["y_max"] - e_max) <= 1e-9 * e_max,
              f"overlay: the line of {run} {c} UAV {u} ({l['points']} points to {l['t_end']}, max {l['y_max']}) "
              f"is not its errors.csv ({n} points to {t_end}, max {e_max})")
    check(sum(1 for k in lines if k[0] == run) == len(e), f"overlay: run {run} has extra lines")
styles = {run: {(l["color"], l["marker"]) for k, l in lines.items() if k[0] == run} for run in ("scenario1", "c1_5")}
check(all(len(v) == 1 for v in styles.values()) and styles["scenario1"] != styles["c1_5"],
      f"overlay: the runs are not told apart by colour and marker: {styles}")
a, b = lines[("scenario1", "bsmc", 1)], lines[("c1_5", "bsmc", 1)]
check(abs(a["y_mean"] - b["y_mean"]) > 1e-3 * a["y_mean"],
      f"overlay: BSMC's |e| is the same in both runs ({a['y_mean']}, {b['y_mean']}): is c1 = 5 applied?")

# 2. a divergence: the one time (summary.csv's first UAV) in every title and legend
first = first_divergence("physical")
check(set(first) == {"rbf_bsmc"}, f"physical Scenario 1: diverged {first}, expected RBF-BSMC only")
u, t = first.get("rbf_bsmc", (0, 0.0))
want = f"UAV {u} at {t:.3g} s"
others = re.compile(r"(UAV \d+ at [0-9.e+-]+ s)")
for fig in load("physical.json") + load("overlay3.json"):
    if fig["file"] != "wind.png":  # the true wind: no controller's divergence to tell
        check(want in fig["title"] or any(want in a["title"] for a in fig["axes"]),
              f"{fig['file']}: neither the title nor a subplot's gives the first divergence, {want}")
    timed = [x for x in every_text(fig) if "diverged" in x and others.search(x)]
    for x in timed:
        if x.count(" at ") > 1:  # a 3D subplot's title lists every UAV, the first to diverge first
            check(others.findall(x)[0] == want, f"{fig['file']}: '{x}' does not begin with {want}")
        else:
            check(others.findall(x) == [want], f"{fig['file']}: '{x}' gives another time than summary.csv's "
                                               f"first divergence, {want}")
    legend = [x for x in fig["legend"] if "RBF-BSMC" in x]
    if fig["file"] in ("errors.png", "errors_norm.png", "disturbance.png"):
        check(legend and all(want in x for x in legend), f"{fig['file']}: legend {legend} lacks {want}")

# 3. words, not keys; hats by mathtext; no mission figures for a scenario that is not one
for name in ("physical.json", "scenario1.json", "overlay.json", "overlay3.json"):
    for fig in load(name):
        for x in every_text(fig):
            check("\u0302" not in x, f"{fig['file']}: a combining hat in '{x}'")
            check("settle_time" not in x, f"{fig['file']}: the YAML key in '{x}'")
s1 = load("scenario1.json")
files = [f["file"] for f in s1]
check(files == ["trajectories_3d.png", "errors.png", "disturbance.png", "wind.png", "errors_norm.png"],
      f"scenario1 (no take-off, no formation change) drew {files}")
norm = [f for f in s1 if f["file"] == "errors_norm.png"][0]
check(any(x.strip() == "settled from 2 s" for x in norm["axes"][0]["texts"]),
      f"errors_norm.png: the settle marker says {norm['axes'][0]['texts']}")
dist = [f for f in s1 if f["file"] == "disturbance.png"][0]
check(any(r"$\hat d$" in x for x in dist["legend"]), f"disturbance.png: legend {dist['legend']}")
# BSMC and SMC coincide after the transient: both visible (the earlier one wider, beneath)
ln = {(l["controller"], l["uav"]): l for l in norm["lines"]}
bs, sm = ln[("bsmc", 1)], ln[("smc", 1)]
check(bs["marker"] != sm["marker"] and bs["linewidth"] > sm["linewidth"] and bs["zorder"] < sm["zorder"],
      f"errors_norm.png: BSMC ({bs['marker']}, {bs['linewidth']}, z {bs['zorder']}) would vanish under "
      f"SMC ({sm['marker']}, {sm['linewidth']}, z {sm['zorder']})")
for x in bad:
    print("test_plot_overlay.sh: FAIL:", x, file=sys.stderr)
print(f"test_plot_overlay.sh: manifest checks: {len(bad)} failed")
sys.exit(1 if bad else 0)
PYEOF

[ -f "$scratch/scenario1_figures/mission_3d.png" ] && fail "mission_3d.png drawn for Scenario 1"
[ -f "$scratch/scenario1_figures/phases_errors.png" ] && fail "phases_errors.png drawn for Scenario 1"

# ---- usage errors ------------------------------------------------------------------------------
expect_usage_error() {  # WHAT PATTERN ARGS...
  local what="$1" pattern="$2" st=0 lines
  shift 2
  "$py" "$script" "$@" >"$scratch/bad.out" 2>"$scratch/bad.err" || st=$?
  lines=$(wc -l <"$scratch/bad.err" | tr -d ' ')
  [ "$st" -eq 2 ] || fail "$what: exit status $st, expected 2"
  [ "$lines" -eq 1 ] || { fail "$what: $lines lines on stderr, expected 1"; sed 's/^/    /' "$scratch/bad.err" >&2; }
  grep -q "^plot_results.py: error: .*$pattern" "$scratch/bad.err" || fail "$what: stderr does not say '$pattern'"
  echo "$prog: ok: $what -> $(cat "$scratch/bad.err")"
}
expect_usage_error "--overlay with one folder" "--overlay needs two or more" "$scratch/scenario1" --overlay --out "$scratch/unused"
expect_usage_error "two folders without --overlay" "with --overlay" "$scratch/scenario1" "$scratch/c1_5" --out "$scratch/unused"
expect_usage_error "--overlay with a missing folder" "no such folder" "$scratch/scenario1" "$scratch/none" --overlay
[ -e "$scratch/unused" ] && fail "a usage error created $scratch/unused"

if [ "$failures" -gt 0 ]; then
  echo "$prog: $failures check(s) failed" >&2
  exit 1
fi
echo "$prog: PASS (figures in $scratch/overlay, $scratch/overlay3)"
