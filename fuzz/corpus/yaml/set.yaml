version: 1
name: x
stages:
  - name: stage1
    lr: {vlm: 1e-4, action: 2}
  - name: stage2
#set stages.stage2.lr.vlm=1e-6
#set stages.0.name=first
#set a.b=[x, y]
#set c={k: v}
list: [a, b, 'c']
flag: TRUE
null_value: ~
anchor: &x 3
alias: *x
