# A map as data: `python recipes/evaluate.py scenario=examples/maps/warehouse.yaml` (or env=sapien policy=ours).
# Fields: pamc_torchrl.world.maps.MapSpec (and Box, Cylinder, CameraMount, CameraRing, Light, Person).
# Units: metres, radians for yaw_rad, degrees for camera aims; colours RGB in [0, 1].
name: warehouse
description: "example map: an indoor hall with long, tall shelves"
bounds_m: [-12.0, 12.0, -8.0, 8.0]   # walkable area x_min, x_max, y_min, y_max; walls stand outside it
wall_height_m: 6.0
ground_kind: room
ground_color: [0.55, 0.55, 0.52]
ground_texture: grid
wall_color: [0.75, 0.72, 0.65]
wall_texture: stripes
kinds:                               # new obstacle kinds this map uses (pamc_torchrl.world.looks.ObstacleKind)
  - {name: shelf, pattern: stripes, tile_m: [0.4, 0.7], description: "a warehouse shelf rack"}
boxes:
  - {x_m: -5.0, y_m: 0.0, half_size_m: [0.5, 5.0, 2.2], kind: shelf, color: [0.7, 0.45, 0.2]}
  - {x_m: 0.0, y_m: 1.5, half_size_m: [0.5, 4.5, 2.2], kind: shelf, color: [0.2, 0.4, 0.7], texture_seed: 7}
  - {x_m: 5.0, y_m: 0.0, half_size_m: [0.5, 5.0, 2.2], kind: shelf, color: [0.7, 0.45, 0.2]}
  - {x_m: 9.0, y_m: -3.5, half_size_m: [0.6, 0.6, 0.6], yaw_rad: 0.3, kind: block, color: [0.6, 0.5, 0.3], texture: noise}
cylinders:
  - {x_m: -9.0, y_m: 5.5, radius_m: 0.25, z_top_m: 6.0, kind: pillar, color: [0.5, 0.5, 0.5], texture: plain}
route:                                # the closed loop the person walks, around and between the shelves
  - [-10.0, -6.5]
  - [10.5, -6.5]
  - [10.5, 6.5]
  - [2.5, 6.5]
  - [2.5, -4.0]
  - [-2.5, -4.0]
  - [-2.5, 6.5]
  - [-10.0, 6.5]
cameras:                              # one mount per camera: this map runs with num_cameras=4
  - {x_m: -11.5, y_m: -7.5, height_m: 5.0}
  - {x_m: 11.5, y_m: -7.5, height_m: 5.0}
  - {x_m: 11.5, y_m: 7.5, height_m: 5.0}
  - {x_m: -11.5, y_m: 7.5, height_m: 4.0, pitch_deg: -20.0, yaw_deg: -30.0}   # starts looking this way
light:
  direction: [0.2, 0.1, -0.97]
  color: [2.2, 2.2, 2.0]
  ambient: [0.45, 0.45, 0.45]
person: {shirt_color: [0.2, 0.6, 0.3], trousers_color: [0.1, 0.1, 0.1], height_m: 1.7}
