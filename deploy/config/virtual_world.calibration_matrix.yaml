# As deploy/config/virtual_world.calibration.yaml, with the calibration as a row-major 4x4
# rigid transform (p_V = X_virtual_physical * p_P), e.g. from an external calibration tool.
virtual_world:
  scenario: ../scenarios/cut_in.yaml
  passthrough:
    X_virtual_physical_matrix: [0.9993908270, -0.0348994967, 0, -0.1715,
                                0.0348994967,  0.9993908270, 0, -0.2461,
                                0,             0,            1,  0,
                                0,             0,            0,  1]
node:
  passthrough_calibration: config
