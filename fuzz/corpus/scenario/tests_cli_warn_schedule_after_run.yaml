# expect: 12:15 warning: formation.schedule[0].start: 10.0 s is not before the end of the run (3.0 s): this change has no effect
# status: 0
# Valid but pointless: the only change starts after the run.
name: warn_schedule
duration: 3.0
dt: 0.01
controllers: [bsmc]
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 1]]
  schedule:
    - {start: 10.0, transition: 1.0, offsets: [[1, 0, 0]]}
leader: {type: hover, position: [0, 0, 1]}
