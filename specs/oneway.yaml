# Unsatisfiable: conflicting G F and F on a one-way track. The robot must
# come back home infinitely often and also reach the yard, but the roads are
# one-way and nothing leads back from the yard.
#
#   home --> road --> yard     (every place has a stay move)
name: oneway
workspace:
  regions: [home, road, yard]
  edges: [[home, road], [road, yard]]
  directed: true
robots:
  t: {start: home}
task: |
  G F t@home & F t@yard
alpha: 1
# Unsatisfiable: once t is in the yard it stays there forever (its only move
# is the stay), so t@home is false from then on and G F t@home fails.
expect: {satisfiable: false}
