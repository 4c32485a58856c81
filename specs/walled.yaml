# Unsatisfiable: region 16 is walled off. Its only neighbours 12 and 15 are
# obstacles and moves are 4-neighbour, so no run of r ever reaches it.
#
#    1  2  3  4
#    5  6  7  8
#    9 10 11  #
#   13 14  # 16
name: walled
workspace:
  grid: {rows: 4, cols: 4, moves: 4, obstacles: [12, 15]}
robots:
  r: {start: 1}
  s: {start: 4}
groups:
  - robots: [r, s]
    meet_at: [6]
task: |
  G F s@13 & F r@16
alpha: 1
# Unsatisfiable: F r@16 needs r at 16, which no move leads to (16 is a region,
# so the spec is valid, but it is unreachable from 1).
expect: {satisfiable: false}
