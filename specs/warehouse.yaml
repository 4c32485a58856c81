# A warehouse as a graph of named places: two forklifts share one map with
# labels (both shelves are a `shelf`, the charger is `power`). Costs are travel
# times; the aisle is a crossing both forklifts must use.
#
#   dock --2-- aisle --1-- shelf_a
#     \          | \
#      4         3  1-- shelf_b
#       \        |
#        `--- charger
name: warehouse
workspace:
  regions: [dock, aisle, shelf_a, shelf_b, charger]
  edges:
    - [dock, aisle, 2]
    - [aisle, shelf_a]
    - [aisle, shelf_b]
    - [aisle, charger, 3]
    - [dock, charger, 4]
  move_cost: 1
  stay_cost: 1
  labels:
    shelf_a: [shelf]
    shelf_b: [shelf]
    charger: [power]
robots:
  f1: {start: dock}
  f2: {start: charger}
groups:
  - robots: [f1, f2]
    meet_at: [charger]
task: |
  G F f1@shelf_a & G F f2@shelf_b & G F f1@dock
  & G (f2@shelf -> F f2@power)
  & G !(f1@aisle & f2@aisle)
alpha: 1
# Satisfiable: f1 cycles dock -> aisle -> shelf_a -> aisle -> charger -> dock
# while f2 waits at the charger, then f2 goes charger -> aisle -> shelf_b ->
# aisle -> charger while f1 is elsewhere; they meet at the charger on each turn
# and never stand in the aisle together (waiting is allowed: stay moves).
# The optimum, 22, has no prefix: both start on the cycle, f1 leaving the dock
# while f2 waits at the charger, and f2 taking the aisle one step behind f1.
expect: {satisfiable: true, cost: 22}
