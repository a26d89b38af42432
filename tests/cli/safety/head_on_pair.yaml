# Two UAVs 6 m apart swap places head-on through each other (a formation change whose straight
# references cross) with the safety filter on every controller: case_safety checks safety.csv,
# the separation kept, the echo and the thread count, and the run with the filter off.
name: head_on_pair
duration: 10.0
dt: 0.01
output_dt: 0.01
controllers: [bsmc, rbf_bsmc_robust]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-3, 0, 0], [3, 0, 0]]
  initial_positions: [[-3, 0, 2], [3, 0, 2]]
  schedule:
    - {start: 1.0, transition: 5.0, offsets: [[3, 0, 0], [-3, 0, 0]]}
safety:
  filter: {min_separation: 0.6, tie_break_angle: 0.05}
