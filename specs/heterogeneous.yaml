# A heterogeneous team: two ground robots u, v on a 4x4 grid with a wall, and a
# drone d that flies over it on its own graph (a few waypoints, any two of
# them one flight apart, costing 2). Region ids are the grid's cells, so
# `d@6` and `u@6` speak of the same place.
#
#    1  2  3  4
#    5  6  #  8
#    9  # 11 12
#   13 14 15 16
name: heterogeneous
workspace:
  grid: {rows: 4, cols: 4, moves: 4, obstacles: [7, 10]}
  move_cost: 1
robots:
  u: {start: 1}
  v: {start: 16}
  d:
    start: 6
    workspace:
      regions: [1, 6, 11, 16]
      edges: [[1, 6], [1, 11], [1, 16], [6, 11], [6, 16], [11, 16]]
      move_cost: 2
      stay_cost: 1
      labels: {16: [roof]}
groups:
  - robots: [u, v, d]
    meet_at: [6, 11]
task: |
  G F d@roof & G F u@4 & G F v@13 & G !(u@14 & v@14)
alpha: 1
# Satisfiable: the grid minus 7 and 10 is connected, so u and v can reach 4,
# 13, 6 and 11 forever; the drone flies 6 -> 16 (roof) -> 6 or 11; meeting at
# 6 (or 11) only needs all three to be there at one time, which waiting allows.
# The optimum, 29 = prefix 9 + suffix 20: u and v shuttle 4 <-> 6 and 13 <-> 6
# on a six-step cycle, the drone waits at 6 and flies to the roof once a turn.
expect: {satisfiable: true, cost: 29}
