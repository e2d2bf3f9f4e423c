# MoCAM-like city-block sandbox: a ring road around six blocks, an east-west 4-lane avenue and
# two north-south roads crossing it at two 4-way intersections with traffic lights, buildings
# as boxes, trees as cylinders, curbs as low walls. Modelled on the paper's Macao Car Racing
# Metaverse (MoCAM) sandbox at LIMO scale (lanes 0.45 m). About 17 m x 12 m. Format:
# docs/worlds.md. Scenarios on it: deploy/scenarios/.
#
# Frame W: origin at the centre of the sandbox, x east, y north, z up; metres, degrees.
# Roads (right-hand traffic, lanes numbered from the right of the centreline direction):
#   ring     2 lanes, closed rounded rectangle, 14 m x 9 m on the centreline, corner radius
#            1 m, CCW
#   main_ew  4 lanes (1.8 m wide), y = 0 from x = -7 to 7 (west to east): lanes 0 and 1
#            eastbound (y = -0.675, -0.225), lanes 2 and 3 westbound (y = 0.225, 0.675); two
#            lanes a direction for the cut-in scenario. Meets the ring at T junctions.
#   west_ns  2 lanes, x = -2.5 from y = -4.5 to 4.5 (south to north)
#   east_ns  2 lanes, x = 2.5 from y = -4.5 to 4.5
# 4-way intersections at (-2.5, 0) (x_west) and (2.5, 0) (x_east), 1.8 m squares (the avenue's
# width), each with a stop line and a traffic light on all four approaches, 1.0 m from the
# intersection centre (0.1 m before the square).
# Instance ids: ground 1, then every object in the order it appears below.
name: mocam_city
description: City-block sandbox with two signalised 4-way intersections, modelled on MoCAM.

ground:
  material: city_floor
  size_m: 24

lighting:
  sun_azimuth_deg: 135
  sun_elevation_deg: 55
  ambient: 0.35
  sky_color: [0.6, 0.75, 0.95]

materials:
  - name: city_floor     # the sandbox's base boards (blocks and sidewalks)
    base_color: [0.55, 0.55, 0.52]
    pattern: noise
    pattern_color: [0.6, 0.6, 0.57]
    pattern_scale_m: 0.1
    pattern_contrast: 0.4
    reflectivity: 0.4
  - name: glass_office   # office towers; the other buildings keep the built-in "building"
    base_color: [0.55, 0.62, 0.7]
    pattern: checker
    pattern_color: [0.2, 0.25, 0.3]
    pattern_scale_m: 0.12
    pattern_contrast: 0.7
    reflectivity: 0.3

roads:
  - id: ring
    closed: true
    points: [
          0, -4.5, 6, -4.5, 6.2588, -4.4659, 6.5, -4.366,
          6.7071, -4.2071, 6.866, -4, 6.9659, -3.7588, 7, -3.5,
          7, 3.5, 6.9659, 3.7588, 6.866, 4, 6.7071, 4.2071,
          6.5, 4.366, 6.2588, 4.4659, 6, 4.5, -6, 4.5,
          -6.2588, 4.4659, -6.5, 4.366, -6.7071, 4.2071, -6.866, 4,
          -6.9659, 3.7588, -7, 3.5, -7, -3.5, -6.9659, -3.7588,
          -6.866, -4, -6.7071, -4.2071, -6.5, -4.366, -6.2588, -4.4659,
          -6, -4.5]
    lanes: 2
    lane_width_m: 0.45
  - id: main_ew
    points: [-7, 0, 7, 0]
    lanes: 4
    lane_width_m: 0.45
  - id: west_ns
    points: [-2.5, -4.5, -2.5, 4.5]
    lanes: 2
    lane_width_m: 0.45
  - id: east_ns
    points: [2.5, -4.5, 2.5, 4.5]
    lanes: 2
    lane_width_m: 0.45

intersections:
  # Squares as wide as the avenue (1.8 m); they cover the 0.9 m crossing roads.
  - {id: x_west, x: -2.5, y: 0, size_m: 1.8}
  - {id: x_east, x: 2.5, y: 0, size_m: 1.8}
  # T junctions where the inner roads meet the ring (unsignalised). Where the avenue ends at
  # the ring the square is 1.8 m and spans the ring's width (x = 6.55 .. 7.45 on the east
  # side), so its centre is 0.45 m inside the ring's centreline and it stays off the outer
  # curb (x = 7.5).
  - {id: t_west, x: -6.55, y: 0, size_m: 1.8}
  - {id: t_east, x: 6.55, y: 0, size_m: 1.8}
  - {id: t_southwest, x: -2.5, y: -4.5, size_m: 1.0}
  - {id: t_northwest, x: -2.5, y: 4.5, size_m: 1.0}
  - {id: t_southeast, x: 2.5, y: -4.5, size_m: 1.0}
  - {id: t_northeast, x: 2.5, y: 4.5, size_m: 1.0}

stop_lines:
  # s_m along each road's centreline from its first point; eb/wb/nb/sb = the approach's
  # direction of travel (east-, west-, north-, southbound). Lanes 0 and 1 carry eastbound
  # traffic on main_ew, lane 0 northbound traffic on the north-south roads. Every stop line is
  # 1.0 m from its intersection's centre, 0.1 m before the 1.8 m square.
  - {id: stop_w_eb, road: main_ew, s_m: 3.5, lanes: [0, 1]}    # x = -3.5
  - {id: stop_w_wb, road: main_ew, s_m: 5.5, lanes: [2, 3]}    # x = -1.5
  - {id: stop_w_nb, road: west_ns, s_m: 3.5, lanes: [0]}       # y = -1.0
  - {id: stop_w_sb, road: west_ns, s_m: 5.5, lanes: [1]}       # y = 1.0
  - {id: stop_e_eb, road: main_ew, s_m: 8.5, lanes: [0, 1]}    # x = 1.5
  - {id: stop_e_wb, road: main_ew, s_m: 10.5, lanes: [2, 3]}   # x = 3.5
  - {id: stop_e_nb, road: east_ns, s_m: 3.5, lanes: [0]}       # y = -1.0
  - {id: stop_e_sb, road: east_ns, s_m: 5.5, lanes: [1]}       # y = 1.0

traffic_lights:
  # On the right-hand side of each approach, 0.05 m before its stop line and 0.1 m behind the
  # curb, head facing the oncoming traffic (+x of the light's pose). One cycle of 16 s: green
  # 5, yellow 2, red 9. East-west and north-south approaches are 8 s apart (out of phase, with
  # 1 s all-red between). x_east runs 9 s behind x_west (offset 7 = -9 mod 16): a green wave
  # for eastbound traffic at about 0.5 m/s, the eastbound stop lines being 5 m apart. At
  # t = 0: x_west east-west green until 5 s, red 7..16 s; x_east east-west red until 9 s,
  # green 9..14 s, red 16..25 s (the scenarios in deploy/scenarios/ are timed on this).
  - id: light_w_eb
    x: -3.55
    y: -1.05
    yaw_deg: 180
    stop_line: stop_w_eb
    offset_s: 0
    phases: &ew_cycle
      - {state: green, duration_s: 5}
      - {state: yellow, duration_s: 2}
      - {state: red, duration_s: 9}
  - {id: light_w_wb, x: -1.45, y: 1.05, yaw_deg: 0, stop_line: stop_w_wb, offset_s: 0,
     phases: *ew_cycle}
  - {id: light_w_nb, x: -1.9, y: -1.05, yaw_deg: -90, stop_line: stop_w_nb, offset_s: 8,
     phases: *ew_cycle}
  - {id: light_w_sb, x: -3.1, y: 1.05, yaw_deg: 90, stop_line: stop_w_sb, offset_s: 8,
     phases: *ew_cycle}
  - {id: light_e_eb, x: 1.45, y: -1.05, yaw_deg: 180, stop_line: stop_e_eb, offset_s: 7,
     phases: *ew_cycle}
  - {id: light_e_wb, x: 3.55, y: 1.05, yaw_deg: 0, stop_line: stop_e_wb, offset_s: 7,
     phases: *ew_cycle}
  - {id: light_e_nb, x: 3.1, y: -1.05, yaw_deg: -90, stop_line: stop_e_nb, offset_s: 15,
     phases: *ew_cycle}
  - {id: light_e_sb, x: 1.9, y: 1.05, yaw_deg: 90, stop_line: stop_e_sb, offset_s: 15,
     phases: *ew_cycle}

walls:
  # Curbs: 4 cm high, 4 cm thick, 0.05 m off the road edge: 0.95 m from the avenue's
  # centreline (y = +-0.95), 0.5 m from the other roads' centrelines; one closed loop per
  # block; the corners next to the ring's curves are rounded (r = 0.5 m).
  - id: curb_nw
    closed: true
    points: [
          -6.5, 0.95, -3, 0.95, -3, 4, -6, 4,
          -6.1294, 3.983, -6.25, 3.933, -6.3536, 3.8536, -6.433, 3.75,
          -6.483, 3.6294, -6.5, 3.5]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  - id: curb_north
    closed: true
    points: [-2, 0.95, 2, 0.95, 2, 4, -2, 4]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  - id: curb_ne
    closed: true
    points: [
          3, 0.95, 6.5, 0.95, 6.5, 3.5, 6.483, 3.6294,
          6.433, 3.75, 6.3536, 3.8536, 6.25, 3.933, 6.1294, 3.983,
          6, 4, 3, 4]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  - id: curb_sw
    closed: true
    points: [
          -6.5, -3.5, -6.483, -3.6294, -6.433, -3.75, -6.3536, -3.8536,
          -6.25, -3.933, -6.1294, -3.983, -6, -4, -3, -4,
          -3, -0.95, -6.5, -0.95]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  - id: curb_south
    closed: true
    points: [-2, -4, 2, -4, 2, -0.95, -2, -0.95]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  - id: curb_se
    closed: true
    points: [
          3, -4, 6, -4, 6.1294, -3.983, 6.25, -3.933,
          6.3536, -3.8536, 6.433, -3.75, 6.483, -3.6294, 6.5, -3.5,
          6.5, -0.95, 3, -0.95]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  # Outside the ring: 0.5 m beyond its centreline, corner radius 1.5 m.
  - id: curb_outer
    closed: true
    points: [
          0, -5, 6, -5, 6.3882, -4.9489, 6.75, -4.799,
          7.0607, -4.5607, 7.299, -4.25, 7.4489, -3.8882, 7.5, -3.5,
          7.5, 3.5, 7.4489, 3.8882, 7.299, 4.25, 7.0607, 4.5607,
          6.75, 4.799, 6.3882, 4.9489, 6, 5, -6, 5,
          -6.3882, 4.9489, -6.75, 4.799, -7.0607, 4.5607, -7.299, 4.25,
          -7.4489, 3.8882, -7.5, 3.5, -7.5, -3.5, -7.4489, -3.8882,
          -7.299, -4.25, -7.0607, -4.5607, -6.75, -4.799, -6.3882, -4.9489,
          -6, -5]
    height_m: 0.04
    thickness_m: 0.04
    material: curb
  # The sandbox's boundary boards.
  - id: boundary
    closed: true
    points: [-8.5, -6, 8.5, -6, 8.5, 6, -8.5, 6]
    height_m: 0.4
    thickness_m: 0.05
    material: wall

boxes:
  # Buildings, at least 0.2 m inside their block's curb (blocks: x in [-6.5, -3], [-2, 2],
  # [3, 6.5]; y in [0.95, 4] north and [-4, -0.95] south of main_ew).
  - {id: bldg_nw_1, x: -5.3, y: 1.8, size: [1.6, 1.2, 0.9]}
  - {id: bldg_nw_2, x: -3.9, y: 2.95, size: [1.0, 1.3, 1.3], material: glass_office}
  - {id: bldg_north_1, x: -0.8, y: 2.4, size: [1.4, 2.4, 1.1], material: glass_office}
  - {id: bldg_north_2, x: 0.9, y: 1.8, size: [1.2, 1.2, 0.7]}
  - {id: bldg_ne_1, x: 4.4, y: 2.3, size: [2.0, 2.2, 1.0]}
  - {id: bldg_ne_2, x: 6.0, y: 1.6, size: [0.6, 0.8, 0.6]}
  - {id: bldg_sw_1, x: -4.75, y: -2.25, size: [2.4, 2.0, 1.2], material: glass_office}
  - {id: bldg_south_1, x: -0.9, y: -2.6, size: [1.2, 1.6, 0.8]}
  - {id: bldg_south_2, x: 0.9, y: -2.0, yaw_deg: 15, size: [1.0, 1.0, 1.4]}
  - {id: bldg_se_1, x: 4.0, y: -1.8, size: [1.4, 1.2, 0.9]}
  - {id: bldg_se_2, x: 5.3, y: -3.1, size: [1.6, 1.2, 1.1], material: glass_office}
  # Between the outer curb and the boundary.
  - {id: annex_north, x: 0, y: 5.6, size: [3.0, 0.6, 0.8]}

cylinders:
  # Trees (crown as one cylinder) on the sidewalks (0.3 m inside the curb along the avenue),
  # and two lamp posts outside the ring.
  - {id: tree_1, x: -5.8, y: 3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_2, x: -4.0, y: 1.25, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_3, x: -1.7, y: 3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_4, x: 1.7, y: 3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_5, x: 3.3, y: 3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_6, x: 5.55, y: 1.25, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_7, x: -6.2, y: -1.25, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_8, x: -1.2, y: -1.25, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_9, x: 1.7, y: -3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_10, x: 3.3, y: -3.7, radius_m: 0.08, height_m: 0.7, material: foliage}
  - {id: tree_11, x: -8.0, y: 5.5, radius_m: 0.1, height_m: 0.8, material: foliage}
  - {id: tree_12, x: 8.0, y: -5.5, radius_m: 0.1, height_m: 0.8, material: foliage}
  - {id: lamp_west, x: -8.0, y: 0, radius_m: 0.03, height_m: 0.9, material: pole}
  - {id: lamp_east, x: 8.0, y: 0, radius_m: 0.03, height_m: 0.9, material: pole}
