# command: batch
# expect: 4:1 YAML syntax: unexpected ','
# Row 1: a lone comma as the batch file.
,
