# expect: 1:6 --controllers: unknown controller 'pid'
# args: --controllers bsmc,pid
# file: --controllers
# Unknown controller on the command line: the place is the option and the column in its value.
# The file itself is valid.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
