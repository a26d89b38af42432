# expect: 3:1 the scenario: expected a mapping
# The document is a list, not a mapping.
- name: bad
- duration: 3.0
