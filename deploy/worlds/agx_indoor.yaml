# AGX-like indoor track: a room of 6.4 m x 4.4 m with a closed two-lane loop road, furniture
# as boxes and a few poles. Modelled on the paper's Agilex (AGX) sandbox at LIMO scale (a LIMO
# is about 0.32 m x 0.22 m; lanes are 0.45 m wide). Format: docs/worlds.md.
#
# Frame W: origin at the centre of the room, x along its long side, z up; metres, degrees.
# Instance ids: ground 1, then every object in the order it appears below (loop = 2, ...).
name: agx_indoor
description: Small indoor loop track modelled on the AGX sandbox.

ground:
  material: floor
  size_m: 10

lighting:                # ceiling lights: nearly overhead, bright ambient
  sun_azimuth_deg: 120
  sun_elevation_deg: 75
  ambient: 0.5
  sky_color: [0.9, 0.9, 0.88]    # the ceiling, seen above the walls

materials:
  - name: floor          # grey linoleum tiles, 0.5 m
    base_color: [0.42, 0.42, 0.44]
    pattern: checker
    pattern_color: [0.36, 0.36, 0.38]
    pattern_scale_m: 0.5
    pattern_contrast: 0.5
    reflectivity: 0.35
  - name: track_mat      # the printed road mat: dark grey with fine grain
    base_color: [0.16, 0.16, 0.17]
    pattern: noise
    pattern_color: [0.22, 0.22, 0.23]
    pattern_scale_m: 0.03
    pattern_contrast: 0.6
    reflectivity: 0.2
  - name: tape           # white tape for lane markings
    base_color: [0.95, 0.95, 0.95]
    reflectivity: 0.85

roads:
  # The loop: a rounded rectangle, 4.4 m x 2.4 m along the centreline, corner radius 0.8 m
  # (15 deg steps), counter-clockwise from the middle of the south straight. Lane 0 is the
  # outer lane (counter-clockwise traffic), lane 1 the inner one (clockwise). Inner lane
  # centre radius 0.575 m, outer edge radius 1.25 m. Centreline length 12.23 m.
  - id: loop
    closed: true
    points: [
          0, -1.2, 1.4, -1.2, 1.6071, -1.1727, 1.8, -1.0928,
          1.9657, -0.9657, 2.0928, -0.8, 2.1727, -0.6071, 2.2, -0.4,
          2.2, 0.4, 2.1727, 0.6071, 2.0928, 0.8, 1.9657, 0.9657,
          1.8, 1.0928, 1.6071, 1.1727, 1.4, 1.2, -1.4, 1.2,
          -1.6071, 1.1727, -1.8, 1.0928, -1.9657, 0.9657, -2.0928, 0.8,
          -2.1727, 0.6071, -2.2, 0.4, -2.2, -0.4, -2.1727, -0.6071,
          -2.0928, -0.8, -1.9657, -0.9657, -1.8, -1.0928, -1.6071, -1.1727,
          -1.4, -1.2]
    lanes: 2
    lane_width_m: 0.45
    material: track_mat
    marking_material: tape
    marking_width_m: 0.025
    dashed_center: true
    dash_length_m: 0.15
    gap_length_m: 0.15

stop_lines:
  # Before the east curve in the outer lane: where the red-light and car-following scenarios
  # stop (s along the loop's centreline, from its first point).
  - id: stop_east
    road: loop
    s_m: 1.2
    lanes: [0]
    width_m: 0.04
    material: tape

walls:
  # The room: a closed rectangle, wall centres at x = +-3.2, y = +-2.2 (inner faces 0.05 m in).
  - id: room_walls
    closed: true
    points: [-3.2, -2.2, 3.2, -2.2, 3.2, 2.2, -3.2, 2.2]
    height_m: 1.2
    thickness_m: 0.1
    material: wall
  # A low skirting board along the outside of the north straight, 0.15 m off the road edge.
  - id: skirting_north
    points: [-1.4, 1.8, 1.4, 1.8]
    height_m: 0.06
    thickness_m: 0.02
    material: wood

boxes:
  # In the infield (inside the inner road edge: |x| < 1.75, |y| < 0.75).
  - {id: table, x: 0.0, y: 0.0, yaw_deg: 0, size: [1.2, 0.6, 0.4], material: wood}
  - {id: crate_a, x: -1.05, y: 0.15, yaw_deg: 0, size: [0.3, 0.3, 0.3], material: wood}
  - {id: crate_b, x: 1.05, y: -0.15, yaw_deg: 20, size: [0.3, 0.25, 0.25], material: wood}
  # Between the outer road edge and the walls.
  - {id: cabinet_ne, x: 2.8, y: 1.8, yaw_deg: 0, size: [0.5, 0.5, 0.9], material: metal}
  - {id: shelf_sw, x: -2.85, y: -1.7, yaw_deg: 0, size: [0.4, 0.8, 1.0], material: wood}
  - {id: chair, x: 0.2, y: 1.97, yaw_deg: 0, size: [0.4, 0.3, 0.45], material: metal}
  - {id: toolbox, x: 2.0, y: -1.95, yaw_deg: -10, size: [0.45, 0.25, 0.2], material: building}

cylinders:
  # Poles: thin, lidar-visible landmarks around the loop and in the infield.
  - {id: pole_east, x: 2.95, y: 0.0, radius_m: 0.03, height_m: 1.0, material: pole}
  - {id: pole_west, x: -2.95, y: 0.3, radius_m: 0.03, height_m: 1.0, material: pole}
  - {id: pole_south, x: -0.8, y: -1.95, radius_m: 0.03, height_m: 1.0, material: pole}
  - {id: pole_infield, x: 0.95, y: 0.45, radius_m: 0.04, height_m: 0.6, material: pole}
  - {id: plant, x: -2.75, y: 1.8, radius_m: 0.15, height_m: 0.5, material: foliage}

traffic_lights:
  # Governs stop_east (the outer lane, counter-clockwise traffic) for the red-light and
  # car-following scenarios. Listed last so every older object keeps its instance id. On the
  # right of the approach, 0.05 m before the line and 0.1 m outside the road edge (y = -1.65),
  # head facing the oncoming (eastbound) traffic. Cycle 18 s from t = 0: red 0..8 s (a car
  # arriving in the first seconds of a scenario waits), green 8..16 s, yellow 16..18 s.
  - id: light_east
    x: 1.15
    y: -1.75
    yaw_deg: 180
    stop_line: stop_east
    offset_s: 0
    phases:
      - {state: red, duration_s: 8}
      - {state: green, duration_s: 8}
      - {state: yellow, duration_s: 2}
