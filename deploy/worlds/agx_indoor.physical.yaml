# The AGX track as built: how the physical stand-in differs from the twin agx_indoor.yaml.
# Load with LoadPhysicalWorld("agx_indoor.yaml", "agx_indoor.physical.yaml"). Format:
# docs/worlds.md ("Perturbation files").
world: agx_indoor

# X_physical_virtual, the calibration error colocation must find: p_P = X * p_V.
# |(x, y)| = 0.3 m, yaw 2 deg. The world model is planar: z, roll and pitch must stay 0.
offset:
  x: 0.24
  y: -0.18
  z: 0
  yaw_deg: 2.0
  roll_deg: 0
  pitch_deg: 0

# Built a few centimetres off, in each object's own frame (before the offset).
object_errors:
  - {id: crate_a, dx: 0.03, dy: -0.02, dyaw_deg: 4}
  - {id: table, dx: -0.015, scale: 1.02}
  - {id: pole_infield, dy: 0.025}
  - {id: room_walls, dyaw_deg: 0.3}      # about its first corner: 3 cm at the far end

# In the twin only: the chair was taken out of the real room.
remove: [chair]

# In the physical world only: a backpack left by the north-west curve. Written in the twin's
# frame like everything else here; the offset moves it with the rest.
add:
  boxes:
    - {id: backpack, x: -1.9, y: 1.92, yaw_deg: 10, size: [0.3, 0.2, 0.25], material: building}

appearance:
  texture_contrast: 0.8
  materials:
    - {name: floor, base_color: [0.47, 0.45, 0.42], pattern_contrast: 0.35, reflectivity: 0.4}
    - {name: track_mat, base_color: [0.2, 0.2, 0.21]}
    - {name: tape, base_color: [0.9, 0.9, 0.82], reflectivity: 0.75}
  lighting:
    sun_azimuth_deg: 160
    sun_elevation_deg: 65
    ambient: 0.4
  camera:
    noise_sigma: 0.01
    blur_sigma_px: 0.8
    exposure_gain: 1.15
    gamma: 1.0
