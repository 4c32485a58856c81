# Two groups sharing a relay robot: a works on the left of a 3x6 grid, b on the
# right; neither may enter the other's half, so they never meet. The relay
# robot c meets a at 8 and b at 11 infinitely often, which keeps the group
# graph {a, c} - {b, c} connected (paper, Section III).
#
#    1  2  3 |  4  5  6
#    7  8  9 | 10 11 12
#   13 14 15 | 16 17 18
name: relay
workspace:
  grid: {rows: 3, cols: 6, moves: 4}
  move_cost: 1
  stay_cost: 1
robots:
  a: {start: 1}
  b: {start: 18}
  c: {start: 3}
groups:
  - robots: [a, c]
    meet_at: [8]
  - robots: [b, c]
    meet_at: [11]
task: |
  G F a@13 & G F b@6
  & G !(a@4 | a@10 | a@16) & G !(b@3 | b@9 | b@15)
alpha: 1
# Satisfiable: a patrols 1 -> 7 -> 13 -> 14 -> 8 on the left, b patrols 18 ->
# 12 -> 6 -> 5 -> 11 on the right, and c shuttles 8 <-> 11 through 9 and 10;
# waiting makes the meetings line up. The optimum, 21 = prefix 3 + suffix 18,
# is one six-step turn in which c meets a at 8 and b at 11 once each.
expect: {satisfiable: true, cost: 21}
