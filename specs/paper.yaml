# The case study of the paper, Section V: three robots on a 5x5 grid with
# obstacles 7, 8 and 12, formula (3) as the task, and one communication group
# {r, g, b} that must meet infinitely often at region 17 or 19.
#
#    1  2  3  4  5
#    6  #  #  9 10
#   11  # 13 14 15
#   16 17 18 19 20
#   21 22 23 24 25
name: paper-case-study
workspace:
  grid: {rows: 5, cols: 5, moves: 4, obstacles: [7, 8, 12]}
  move_cost: 1
  stay: true
  stay_cost: 1
robots:
  r: {start: 1}
  g: {start: 5}
  b: {start: 21}
groups:
  - robots: [r, g, b]
    meet_at: [17, 19]
task: |
  G F (r@13 & g@14) & (!(r@13 & g@14) U b@23)
  & G F b@15 & (!b@15 U b@23)
alpha: 1
# Satisfiable: every free cell is reachable from every other one (the grid minus
# 7, 8, 12 stays connected), b can walk 21 -> 22 -> 23 before anything else, and
# a cycle 13/14 -> 19 (all meet) -> 15 for b can be repeated forever.
expect: {satisfiable: true, cost: 27}
