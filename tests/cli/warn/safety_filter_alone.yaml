# expect: 13:5 warning: safety.filter: one UAV and no scene.boxes: the filter has nothing to avoid (it only keeps the command within max_acceleration)
# status: 0
# outputs: safety.csv
# Valid but pointless: a lone UAV with no boxes has nothing for the filter to keep clear of.
name: warn_safety_filter
duration: 3.0
dt: 0.01
controllers: [bsmc]
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 1]]}
leader: {type: hover, position: [0, 0, 1]}
safety:
  filter:
    type: cbf
    min_separation: 0.6
