# The lasso starts at the initial state: both robots already stand at their
# meeting point 5 and nothing asks them to move, so the optimal plan stays
# put: an empty prefix and the one-step cycle (5, 5) -> (5, 5).
#
#   1 2 3
#   4 5 6
#   7 8 9
name: already-there
workspace:
  grid: {rows: 3, cols: 3, moves: 4}
  move_cost: 1
  stay_cost: 1
robots:
  a: {start: 5}
  b: {start: 5}
groups:
  - robots: [a, b]
    meet_at: [5]
task: |
  G !(a@1 | b@9)
alpha: 1
# Satisfiable by staying at 5 forever: every step costs at least 1 per robot,
# so the optimum is prefix 0 + suffix 2 with the initial state on the cycle.
expect: {satisfiable: true, cost: 2}
