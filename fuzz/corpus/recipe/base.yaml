version: 1
base: base.yaml
name: loop
set: [seed=1]
