# expect: usage --controllers: unknown controller 'pid'
# args: --controllers bsmc,pid
# Unknown controller on the command line: the error names the option (no place in a file).
# The file itself is valid.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
