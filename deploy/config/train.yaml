# `svr train --config deploy/config/train.yaml --data DIR [--data DIR ...] --output DIR`
# The CIL trainer (common/cil/README.md, "Trainer"). Every value is CIL's (Codevilla et al.
# 2018; carla-simulator/imitation-learning; coiltraine for the loss weights) except
# width_multiplier: 0.25 is the reduced network that trains on a CPU; 1.0 is CIL's network
# (about 30 times slower to train; common/cil/README.md, "Throughput", has the measured rates). Every key is
# optional: what is left out keeps the value shown here.

network:
  width_multiplier: 0.25    # 1.0 = CIL's widths (6 967 085 parameters); 0.25: 437 909
  conv_dropout: 0.0
  image_fc_dropout: 0.3
  speed_fc_dropout: 0.5
  join_fc_dropout: 0.5
  branch_fc1_dropout: 0.5
  branch_fc2_dropout: 0.0
  speed_scale_mps: 1.0      # the LIMO's top speed: the speed input lies in [0, 1]

loss:
  norm: l2
  steer_weight: 0.5
  throttle_weight: 0.45
  brake_weight: 0.05
  branch_weight: 0.95
  speed_weight: 0.05

training:
  batch_size: 120
  learning_rate: 0.0002
  adam_beta1: 0.7
  adam_beta2: 0.85
  iterations: 10000         # or epochs: N (not both)
  validation_fraction: 0.1
  validation_block_frames: 100   # 6.7 s of the 15 Hz camera per held-out block
  validate_every: 500
  checkpoint_every: 1000
  progress_every: 50
  lr_drop_factor: 0.5
  lr_patience: 3
  seed: 1
  threads: 1                # 1: bit-reproducible; more: faster on an idle machine, not reproducible
  augmentation:
    enabled: true
    colour:     {probability: 0.5, min_gain: 0.85, max_gain: 1.15}
    brightness: {probability: 0.5, max_delta: 20}
    contrast:   {probability: 0.5, min_factor: 0.7, max_factor: 1.3}
    blur:       {probability: 0.2, max_sigma_px: 1.3}
    noise:      {probability: 0.2, max_sigma: 8}
    dropout:    {probability: 0.2, max_rectangles: 4, max_size: 0.2}
