# command: batch
# expect: 4:1 YAML syntax: unexpected ','
# A lone comma as the batch file.
,
