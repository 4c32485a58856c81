# Euclidean costs on an 8-neighbour grid: orthogonal moves cost 1, diagonal
# moves sqrt(2); a stay costs 1. A diagonal move is allowed only when both
# orthogonal cells it passes are free, so nobody cuts the corners of the
# obstacles 8, 12 and 14.
#
#    1  2  3  4  5
#    6  7  #  9 10
#   11  # 13  # 15
#   16 17 18 19 20
#   21 22 23 24 25
name: euclidean-8
workspace:
  grid: {rows: 5, cols: 5, moves: 8, obstacles: [8, 12, 14]}
  move_cost: euclidean
robots:
  p: {start: 1}
  q: {start: 25}
groups:
  - robots: [p, q]
    meet_at: [13]
task: |
  G F p@5 & G F q@21 & (!p@13 U q@13)
alpha: 1
# Satisfiable: 13 is boxed in by 8, 12 and 14; its diagonals 7, 9, 17 and 19
# each pass an obstacle, so the corner rule leaves only 13 <-> 18. q walks
# 25 -> 19 -> 18 -> 13 first (p waits, so !p@13 U q@13 holds), then both
# cycle: p through 5, q through 21, meeting at 13 on every turn.
expect: {satisfiable: true}
