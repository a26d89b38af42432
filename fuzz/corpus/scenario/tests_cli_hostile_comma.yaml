# expect: 3:1 YAML syntax: unexpected ','
# Row 1 of issue 12: a lone comma made yaml-cpp 0.7's LoadAll loop for ever (2 GB, then abort).
,
