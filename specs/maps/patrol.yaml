# Two robots patrol the two rooms of a floor-plan map and meet in the corridor.
# The map (floorplan/, written by make_floorplan.py) is 11 m x 8 m at 0.05 m
# per pixel; with 1 m cells and a 0.2 m robot radius, 41 of its 88 cells are
# free: a corridor of two rows (one cell blocked by an unseen patch), a door
# into each room, a table in the west room and a cabinet in the east room.
# a patrols the west room (window_a, desk_a), b the east room (window_b,
# desk_b); both must meet infinitely often in the middle of the corridor.
name: floorplan-patrol
workspace:
  map: floorplan/floorplan.yaml
  cell: 1.0
  inflate: 0.2
  moves: 4
  unknown: obstacle
  places:
    dock_a: [-0.5, 0.5]
    dock_b: [7.5, 0.5]
    west_room: [[-1.0, 3.0], [3.0, 6.0]]
    east_room: [[4.0, 3.0], [8.0, 6.0]]
    window_a: [-0.5, 5.5]
    desk_a: [2.5, 3.5]
    window_b: [7.5, 5.5]
    desk_b: [4.5, 3.5]
robots:
  a: {start: [-0.5, 0.5]}
  b: {start: [7.5, 0.5]}
groups:
  - robots: [a, b]
    meet_at: [[3.5, 1.5]]
task: |
  G F a@window_a & G F a@desk_a & G F b@window_b & G F b@desk_b
  & G !a@east_room & G !b@west_room
alpha: 1
expect: {satisfiable: true, cost: 44}
