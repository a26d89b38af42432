# expect: 5:6 YAML syntax
# YAML syntax error: a tab used for indentation.
name: bad
leader:
	type: hover
