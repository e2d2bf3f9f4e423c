# The MoCAM sandbox as built: how the physical stand-in differs from the twin mocam_city.yaml.
# Load with LoadPhysicalWorld("mocam_city.yaml", "mocam_city.physical.yaml"). Format:
# docs/worlds.md ("Perturbation files").
world: mocam_city

# X_physical_virtual: |(x, y)| = 0.3 m, yaw 2 deg. Planar: z, roll and pitch stay 0.
offset:
  x: 0.18
  y: 0.24
  yaw_deg: -2.0

object_errors:
  - {id: bldg_nw_1, dx: 0.04, dyaw_deg: 1.5}
  - {id: bldg_se_2, scale: 1.03}
  - {id: tree_3, dx: -0.03, dy: 0.02}
  - {id: light_w_wb, dy: 0.02, dyaw_deg: 3}
  - {id: curb_north, dx: 0.02, dyaw_deg: 0.2}
  - {id: west_ns, dx: 0.01}                # the tape of this road was laid 1 cm north

# In the twin only.
remove: [tree_7]

# In the physical world only (in the twin's frame; the offset moves them): a parcel and a
# traffic cone on the sidewalk south of the avenue, between its curb and the buildings.
add:
  boxes:
    - {id: parcel, x: -0.6, y: -1.3, yaw_deg: 30, size: [0.25, 0.2, 0.2], material: wood}
  cylinders:
    - {id: cone, x: 0.3, y: -1.2, radius_m: 0.05, height_m: 0.15, material: curb}

appearance:
  texture_contrast: 0.7
  materials:
    - {name: asphalt, base_color: [0.09, 0.09, 0.1]}
    - {name: marking, base_color: [0.88, 0.86, 0.75], reflectivity: 0.7}
    - {name: city_floor, base_color: [0.5, 0.52, 0.5]}
    - {name: glass_office, reflectivity: 0.2, pattern_contrast: 0.9}
  lighting:
    sun_azimuth_deg: 210
    sun_elevation_deg: 45
    ambient: 0.25
  camera:
    noise_sigma: 0.015
    blur_sigma_px: 1.0
    exposure_gain: 0.9
    gamma: 1.1
