# expect: 4:9 YAML syntax: end of sequence flow not found
# YAML syntax error: a flow sequence that is never closed.
name: [bad
duration: 3.0
