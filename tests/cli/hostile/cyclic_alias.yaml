# expect: 3:25 refers to a node that contains it (a cycle)
# An alias inside its own anchor makes a cyclic node graph.
formation: &f {offsets: *f}
