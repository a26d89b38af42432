"""scripts/envelope_split.py: the needed tilt by hand, the split and the counts, bad input."""
import math
import os
import subprocess
import sys

from conftest import SOURCE_DIR

SCRIPT = SOURCE_DIR / "scripts" / "envelope_split.py"

SCENARIO = """name: envelope
duration: 4.0
dt: 0.01
vehicle: {{mass: 0.68, gravity: 9.81, max_tilt: 0.7853981633974483}}
plant: {{drag: [0.2, 0.2, 0.1]}}
leader: {{type: hover, position: [0, 0, 5]}}
formation: {{offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}}
wind:
{wind}
"""

HEADER = "run_id,plant.mass,wind_scale,controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_separation\n"


def split(work, wind, runs, *extra):
    (work / "s.yaml").write_text(SCENARIO.format(wind=wind))
    (work / "batch").mkdir(exist_ok=True)
    (work / "batch" / "runs.csv").write_text(HEADER + "".join(runs))
    return subprocess.run([sys.executable, str(SCRIPT), str(work / "batch"), "--scenario", str(work / "s.yaml"), *extra],
                          capture_output=True, text=True, env=dict(os.environ))


def test_needed_tilt_by_hand_and_the_counts(work):
    # A 3 N sideways force from t = 1 s (a step) and a 1 N updraught rectangle over [2, 3).
    wind = ("  - {type: step, start: 1.0, amplitude: [3.0, 0, 0]}\n"
            "  - {type: rectangle, start: 2.0, duration: 1.0, amplitude: [0, 0, 1.0]}")
    runs = [
        "0,0.68,1.0,bsmc,1,0.1,0.02,0.05,,,\n",  # inside: atan(3 / (6.6708 - 1)) = 27.9 deg
        "1,0.68,2.0,bsmc,1,0.5,,,,3.5,\n",      # outside: atan(6 / (6.6708 - 2)) = 52.1 deg, diverged
        "2,0.50,1.0,bsmc,1,2.0,1.5,3.0,,,\n",   # inside: atan(3 / (4.905 - 1)) = 37.5 deg, lost (> 1 m)
    ]
    p = split(work, wind, runs)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    lo = math.degrees(math.atan2(3.0, 0.68 * 9.81 - 1.0))
    hi = math.degrees(math.atan2(6.0, 0.68 * 9.81 - 2.0))
    assert "3 runs, 2 inside the envelope" in lines[0] and "1 outside" in lines[0]
    assert f"{lo:.1f} to {hi:.1f} deg" in lines[0], lines[0]
    rows = {tuple(line.split(",")[:2]): line.split(",") for line in lines[2:]}
    inside, outside = rows[("bsmc", "inside")], rows[("bsmc", "outside")]
    assert inside[2:5] == ["2", "0", "1"]  # pairs, diverged, pairs > 1 m
    assert inside[5] == "760.0 mm"  # mean of 0.02 and 1.5
    assert outside[2:5] == ["1", "1", "0"]
    # A larger margin moves run 2 (37.5 deg) outside: 45 - 8 = 37 deg.
    p = split(work, wind, runs, "--margin", "8")
    assert "3 runs, 1 inside the envelope" in p.stdout.splitlines()[0]


def test_air_velocity_counts_as_the_drag_of_a_vehicle_at_rest(work):
    # 10 m/s of air through kx = 0.2 N s/m: 2 N sideways; Dryden (zero mean) is left out.
    wind = ("  - {type: constant, kind: velocity, amplitude: [10.0, 0, 0]}\n"
            "  - {type: dryden, intensity: moderate, airspeed: 10.0, altitude: 5.0}")
    p = split(work, wind, ["0,0.68,1.0,bsmc,1,0.1,0.02,0.05,,,\n"])
    assert p.returncode == 0, p.stderr
    tilt = math.degrees(math.atan2(2.0, 0.68 * 9.81))
    assert f"{tilt:.1f} to {tilt:.1f} deg" in p.stdout.splitlines()[0]


def test_bad_input_is_one_line(work):
    p = subprocess.run([sys.executable, str(SCRIPT), str(work / "nothing"), "--scenario", str(work / "s.yaml")],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("envelope_split.py: error: ")
    # No tilt limit: no envelope.
    (work / "s.yaml").write_text(SCENARIO.format(wind="  - {type: constant, amplitude: [1, 0, 0]}")
                                 .replace(", max_tilt: 0.7853981633974483", ""))
    (work / "b").mkdir()
    (work / "b" / "runs.csv").write_text(HEADER + "0,0.68,1.0,bsmc,1,0.1,0.02,0.05,,,\n")
    p = subprocess.run([sys.executable, str(SCRIPT), str(work / "b"), "--scenario", str(work / "s.yaml")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "vehicle.max_tilt is not set" in p.stderr
