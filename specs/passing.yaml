# Three robots on a corridor with two sidings must pass each other; they may
# never share a region nor trade places along an edge (collision avoidance).
#
#    1  2  3  4  5
#    #  7  #  9  #
#
# a goes from 1 to 5, b from 5 to 1, c stays near 3 but must visit 9.
name: passing
workspace:
  grid: {rows: 2, cols: 5, moves: 4, obstacles: [6, 8, 10]}
  move_cost: 1
  stay_cost: 1
robots:
  a: {start: 1}
  b: {start: 5}
  c: {start: 3}
collisions: {vertex: true, swap: true}
task: G F a@5 & G F b@1 & G F c@9
alpha: 1
# Satisfiable. Without the rules the robots walk through each other: a prefix
# of four steps (cost 12), then all three staying at their targets (cost 3),
# 15 in all. With them, c steps into siding 9 while b passes it, then a steps
# into siding 7 while b passes it, and c returns to 9: a prefix of eight steps
# (24), then the same stay (3), 27 in all. Collision rules are enforced on
# demand; on the full model every pair is needed (docs/optimality.md,
# "Collision rules on demand").
expect: {satisfiable: true, cost: 27}
